"""After a run: metrics, the log file and the figures (these read the truth in the log)."""
