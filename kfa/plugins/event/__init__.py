"""event plugins (one per file): domain randomisation at startup, at resets or at intervals (kfa.env.events)."""
