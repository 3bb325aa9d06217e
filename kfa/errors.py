"""User-facing errors: one line that names the file or config key and what was expected."""

from pathlib import Path


class KfaError(Exception):
    """An error caused by user input (a file, a config key, an override).

    ``kfa.run`` prints it as a single line and exits non-zero, without a traceback unless
    ``HYDRA_FULL_ERROR=1`` is set.
    """


class MotionFileError(KfaError):
    """A motion file is missing, corrupt or inconsistent with the robot."""


class ConfigError(KfaError):
    """A config key has an unknown name, an unknown parameter or a wrong value type."""


class ParamError(ConfigError):
    """Raise from a plugin parameter dataclass's ``__post_init__``: ``ParamError("w_max", "must be
    >= w_min (1.0), got 0.5")``. kfa prefixes the config key the parameters came from, so the user
    reads one line such as ``sampler.w_max: must be >= w_min (1.0), got 0.5``."""

    def __init__(self, param: str, message: str) -> None:
        super().__init__(f"{param}: {message}")
        self.param, self.message = param, message


class PluginError(KfaError):
    """A plugin misbehaved: it raised, or returned a wrong shape or non-finite values."""


def missing_file(path, what: str) -> str:
    """``<path>: no such <what>``, naming the working directory a relative path was read against."""
    where = "" if Path(path).is_absolute() else f" (relative to the working directory {Path.cwd()})"
    return f"{path}: no such {what}{where}"
