"""algorithm plugins (one per file)."""
