# unit tests for roachlab_protocol
