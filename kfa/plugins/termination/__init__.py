"""termination plugins (one per file)."""
