# benchmarks for roachlab_sim
