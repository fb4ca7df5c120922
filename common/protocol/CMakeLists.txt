# roachlab_protocol: see the issue that builds this library (work in progress).
