"""rclpy nodes of the recording and replay: the recorder and the player."""
