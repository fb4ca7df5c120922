# benchmarks for roachlab_learning
