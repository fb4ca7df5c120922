# benchmarks for roachlab_vision
