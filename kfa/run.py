"""``python -m kfa.run +experiment=<name> [overrides]``: the command; the app is :mod:`kfa.launch.run`."""

from kfa.launch.run import cli, main  # noqa: F401  (importing registers kfa's schema, resolvers, config sources)

if __name__ == "__main__":
    cli()
