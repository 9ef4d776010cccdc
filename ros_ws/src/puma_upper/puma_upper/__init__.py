"""Upper level: kinematics and trajectory planning (chapter 3), setpoint download, CLI."""
