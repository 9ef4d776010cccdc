"""The ``puma`` command line, evaluation campaigns (thesis ch. 7) and identification experiments."""
