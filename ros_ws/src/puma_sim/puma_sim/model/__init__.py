"""The PUMA 560 plant model (thesis chapter 2): parameters, dynamics, motors, RK4."""
