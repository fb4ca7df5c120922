# roachlab_learning: see the issue that builds this library (work in progress).
