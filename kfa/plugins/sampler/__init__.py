"""sampler plugins (one per file)."""
