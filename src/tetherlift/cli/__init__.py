"""The ``tetherlift`` command line: ``demo``, ``bench``."""
