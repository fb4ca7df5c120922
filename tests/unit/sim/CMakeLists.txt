# unit tests for roachlab_sim
