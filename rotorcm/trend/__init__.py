"""Machine history: the trend store (SQLite) and the alarm state machine (no ROS)."""
