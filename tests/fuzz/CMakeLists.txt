# libFuzzer targets (ROACHLAB_BUILD_FUZZERS=ON, clang): see tests/fuzz/README.md
