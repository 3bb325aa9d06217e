"""observation plugins (one per file)."""
