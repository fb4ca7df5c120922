# roachlab_vision: see the issue that builds this library (work in progress).
