"""motion_format plugins (one per file)."""
