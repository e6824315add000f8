"""The application: the ``mbs`` command line, the model registry, scenario runs, sweeps and
``mbs view``."""
