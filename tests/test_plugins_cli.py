"""``python -m kfa.plugins list|show``: what a plugin author looks up."""

import subprocess
import sys

import pytest

from kfa.plugins.__main__ import main, parameters, summary
from kfa.registry import KINDS, REGISTRY


def test_list_names_every_registered_plugin_of_every_kind(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for kind in KINDS:
        assert f"{kind} ({len(REGISTRY.names(kind))}):" in out
    assert "low_kinetic_energy    [kfa-humanoid]" in out


def test_the_distribution_name_is_the_one_pyproject_installs():
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    from conftest import REPO
    from kfa import DISTRIBUTION

    assert tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["name"] == DISTRIBUTION == "kfa-humanoid"


def test_list_reads_the_installed_distributions_once(capsys, monkeypatch):
    """``packages_distributions()`` scans every installed distribution (about 0.4 s): at most once
    per process, not once per plugin (in-tree and entry-point plugins need none;
    ``benchmarks/plugins_list.py`` times the command)."""
    import importlib.metadata

    import kfa.registry

    calls = []
    real = importlib.metadata.packages_distributions
    kfa_dist = real()["kfa"][0]  # the distribution that ships kfa (its name in pyproject.toml)

    def counted():
        calls.append(1)
        return real()

    monkeypatch.setattr(importlib.metadata, "packages_distributions", counted)
    monkeypatch.setattr(kfa.registry, "_distributions", {}, raising=False)  # a fresh cache
    assert main(["list"]) == 0 and main(["show", "reward", "action_rate"]) == 0
    out = capsys.readouterr().out
    assert out.count(f"[{kfa_dist}]") > 50 and f"reward action_rate  [{kfa_dist}: " in out
    assert len(calls) <= 1


def test_show_gives_parameters_types_defaults_and_the_docstring(capsys):
    assert main(["show", "sampler", "low_kinetic_energy"]) == 0
    out = capsys.readouterr().out
    assert "alpha          float  default 0.1" in out and "w_max          float  default 10.0" in out
    assert "anchors b_k are the local" in out
    assert parameters(REGISTRY.get("reward", "action_rate")) == [("joints", "list[str]", "['.*']")]
    assert summary(REGISTRY.get("sampler", "uniform")).startswith("t0 ~ U{0 .. T−1}")


def test_unknown_plugin_is_one_line_exit_2(tmp_path):
    res = subprocess.run([sys.executable, "-m", "kfa.plugins", "show", "reward", "feet_slipp"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=120)
    err = [line for line in res.stderr.splitlines() if line.strip()]
    assert res.returncode == 2 and len(err) == 1 and "did you mean 'feet_slip'?" in err[0]


def test_a_broken_external_package_does_not_break_other_commands(tmp_path):
    """Its entry point fails to import: commands that never need it work (with one warning), and a
    lookup that fails names the broken package."""
    import os

    from conftest import REPO, run_kfa

    dist = tmp_path / "site" / "kfa_broken-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: kfa-broken\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[kfa.plugins]\nbroken = kfa_broken_mod\n")
    (tmp_path / "site" / "kfa_broken_mod.py").write_text("raise ImportError('needs a package that is not installed')\n")
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "site")}
    from kfa.motion.default_motion import SHIPPED

    info = subprocess.run([sys.executable, "-m", "kfa.data", "info", str(SHIPPED)], cwd=tmp_path, capture_output=True,
                          text=True, env=env, timeout=120)
    assert info.returncode == 0, info.stderr
    assert "entry point 'broken' (kfa_broken_mod) failed to load: ImportError" in info.stderr
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "+reward.terms.mine={weight:1.0}",
                   f"hydra.run.dir={tmp_path / 'o'}"], cwd=REPO, env={"PYTHONPATH": str(tmp_path / "site")})
    err = [line for line in res.stderr.splitlines() if line.startswith("kfa: error:")]
    assert res.returncode == 2 and len(err) == 1 and "unknown reward 'mine'" in err[0]
    assert "entry point 'broken' (kfa_broken_mod) failed to load" in err[0]


def test_a_search_path_plugin_hydra_would_skip_is_reported(tmp_path):
    from conftest import REPO, run_kfa

    plug = tmp_path / "site" / "hydra_plugins" / "mine_searchpath"
    plug.mkdir(parents=True)
    (plug / "plugin.py").write_text("# a SearchPathPlugin, but its folder lacks __init__.py\n")
    res = run_kfa(["+experiment=mine_experiment", f"hydra.run.dir={tmp_path / 'o'}"], cwd=REPO,
                  env={"PYTHONPATH": str(tmp_path / "site")})
    assert res.returncode == 2
    assert f"kfa: warning: {plug} has no __init__.py, so Hydra ignores the search-path plugin" in res.stderr
