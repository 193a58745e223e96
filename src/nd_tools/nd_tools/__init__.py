"""The nd command: orchestrator, rosbag2-layout MCAP recorder, echo/topics/record/play/info/plot, metrics."""
