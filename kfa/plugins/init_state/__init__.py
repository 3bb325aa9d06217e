"""init_state plugins (one per file)."""
