# roachlab_sim: see the issue that builds this library (work in progress).
