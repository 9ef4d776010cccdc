"""What every node process of the graph shares: rclpy helpers, DDS domain isolation,
real-time priority, shared-memory clean-up."""
