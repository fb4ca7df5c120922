# benchmarks for roachlab_protocol
