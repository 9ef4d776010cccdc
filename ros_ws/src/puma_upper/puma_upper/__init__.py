"""Upper level: kinematics and trajectory planning (thesis ch. 3), goal validation, the node."""
