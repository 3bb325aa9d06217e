"""Example kfa plugins: importing this package registers them (the ``kfa.plugins`` entry point)."""

from kfa_example_plugins import rewards, terminations  # noqa: F401
