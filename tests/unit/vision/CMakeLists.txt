# unit tests for roachlab_vision
