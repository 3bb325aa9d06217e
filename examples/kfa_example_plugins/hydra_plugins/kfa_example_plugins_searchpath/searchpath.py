"""Puts this package's YAML (reward sets, experiments) on Hydra's config search path."""

from hydra.core.config_search_path import ConfigSearchPath
from hydra.plugins.search_path_plugin import SearchPathPlugin


class KfaExamplePluginsSearchPath(SearchPathPlugin):
    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        search_path.append(provider="kfa-example-plugins", path="pkg://kfa_example_plugins.conf")
