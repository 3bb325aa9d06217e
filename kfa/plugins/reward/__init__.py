"""reward plugins (one per file)."""
