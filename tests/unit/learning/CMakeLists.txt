# unit tests for roachlab_learning
