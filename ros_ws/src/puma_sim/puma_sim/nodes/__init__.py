"""rclpy nodes of the plant and the interface board (thin adapters over the library)."""
