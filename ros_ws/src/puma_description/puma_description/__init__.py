"""The PUMA 560 description (thesis ch. 2, 3, 8): parameters and their loaders, closed-form
dynamics, linear joint models, the board spec and calibration, the DH table."""
