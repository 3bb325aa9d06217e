"""Motion data pipeline (python -m kfa.data)."""
