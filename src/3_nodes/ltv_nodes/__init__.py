"""ROS 2 node runtime (LtvNode base, readiness, timing, main) and the thin node adapters around the blocks."""
