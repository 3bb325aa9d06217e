"""``python -m kfa.eval TARGET [key=value ...]``: the command; it lives in :mod:`kfa.launch.eval`."""

from kfa.launch.eval import cli, main  # noqa: F401

if __name__ == "__main__":
    cli()
