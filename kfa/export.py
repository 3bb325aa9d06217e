"""``python -m kfa.export RUN --clip NAME``: the command; it lives in :mod:`kfa.launch.export`."""

from kfa.launch.export import cli, main  # noqa: F401

if __name__ == "__main__":
    cli()
