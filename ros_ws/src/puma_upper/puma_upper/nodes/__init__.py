"""rclpy nodes of the upper level (the thesis's PC): :mod:`puma_upper.nodes.upper`."""
