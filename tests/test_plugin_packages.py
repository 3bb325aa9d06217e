"""External plugin packages as users make and install them: the package is built from the code
blocks of CONTRIBUTING.md's recipe, installed with plain ``pip install`` (``--target`` +
``PYTHONPATH``) and ``pip install -e`` in a fresh virtual environment (setuptools' default and
strict editable modes), and used by ``python -m kfa.run`` from outside the repository."""

from __future__ import annotations

import json
import os
import re
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from conftest import REPO, run_kfa

pytestmark = pytest.mark.slow
RECIPE_SECTION = "## Add plugins from your own package"
TINY = ["compute=smoke", "algo.max_iterations=1", "eval.num_trials=1", "eval.recovery_trials=0",
        "eval.video=false", "eval.plot=false"]


def recipe_files() -> dict[str, str]:
    """path → text of every code block in CONTRIBUTING.md's plugin-package recipe that follows a
    line **`<path>`** (a .toml, .py or .yaml file)."""
    text = (REPO / "CONTRIBUTING.md").read_text()
    section = text[text.index(RECIPE_SECTION):]
    section = section[:section.index("\n## ", 1)]
    files = {}
    for path, block in re.findall(r"\*\*`(\S+\.(?:toml|py|yaml))`\*\*\n\n```[a-z]*\n(.*?)```", section, flags=re.S):
        files[path] = block
    return files


def write_package(root: Path, files: dict[str, str]) -> Path:
    for rel, body in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(body)
    return root


def recipe_package(root: Path) -> Path:
    files = {k: v for k, v in recipe_files().items() if not k.startswith("hydra_plugins/")}
    return write_package(root, files)


def pip(*args: str, python: str = sys.executable) -> None:
    cmd = [sys.executable, "-m", "pip", *(["--python", python] if python != sys.executable else []), "install",
           "-q", "--no-deps", "--no-build-isolation", *args]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]


def fresh_venv(path: Path) -> str:
    """A new virtual environment that sees this one's packages (kfa among them) through a .pth
    line, so that an editable install into it is processed exactly as in a user's venv."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(path)], check=True, timeout=120)
    python = str(path / "bin" / "python")
    purelib = subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    ours = [p for p in {sysconfig.get_paths()["purelib"], *site.getsitepackages()} if Path(p).is_dir()]
    lines = "".join(f"import site; site.addsitedir({p!r})\n" for p in ours)
    Path(purelib, "zz_parent_env.pth").write_text(lines)
    return python


def kfa_cmd(python: str, module: str, args: list[str], cwd: Path, env: dict | None = None):
    return subprocess.run([python, "-m", module, *args], cwd=cwd, capture_output=True, text=True, timeout=600,
                          env={**os.environ, **(env or {})})


def trains_with_the_package_term(python: str, cwd: Path, out: Path, env: dict | None = None) -> None:
    res = kfa_cmd(python, "kfa.run", ["+experiment=my_row", *TINY, f"hydra.run.dir={out}"], cwd, env)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "warning" not in res.stderr.lower().replace("userwarning", ""), res.stderr[-2000:]
    keys = set().union(*(json.loads(x) for x in (out / "train" / "metrics.jsonl").read_text().splitlines()))
    assert {"Episode_Reward/anchor_above", "Episode_Reward/motion_relative_body_position"} <= keys


def test_the_recipe_has_every_file():
    files = recipe_files()
    assert {"pyproject.toml", "my_kfa_plugins/__init__.py", "my_kfa_plugins/rewards.py",
            "my_kfa_plugins/conf/__init__.py", "my_kfa_plugins/conf/reward/with_anchor_above.yaml",
            "my_kfa_plugins/conf/experiment/my_row.yaml",
            "hydra_plugins/my_kfa_plugins_searchpath/__init__.py"} <= set(files)
    assert '"my_kfa_plugins.conf" = ["**/*.yaml"]' in files["pyproject.toml"]
    assert 'dependencies = ["kfa-humanoid"]' in files["pyproject.toml"]


def test_recipe_package_installed_into_a_target_folder(tmp_path):
    site_dir = tmp_path / "site"
    pip("--target", str(site_dir), str(recipe_package(tmp_path / "pkg")))
    env = {"PYTHONPATH": str(site_dir)}
    work = tmp_path / "elsewhere"
    work.mkdir()
    trains_with_the_package_term(sys.executable, work, tmp_path / "run", env)
    bad = run_kfa(["+experiment=my_row", *TINY, "reward.terms.anchor_above.height=-1",
                   f"hydra.run.dir={tmp_path / 'bad'}"], cwd=work, env=env)
    err = [line for line in bad.stderr.splitlines() if line.strip()]
    assert bad.returncode == 2 and err == ["kfa: error: reward.terms.anchor_above.height: must be > 0 (m), got -1.0"], \
        bad.stderr
    listed = kfa_cmd(sys.executable, "kfa.plugins", ["list", "reward"], work, env)
    assert listed.returncode == 0, listed.stderr
    lines = {line.split()[0]: line for line in listed.stdout.splitlines()[1:]}
    assert "[my-kfa-plugins]" in lines["anchor_above"] and "[kfa-humanoid]" in lines["feet_slip"]


def test_recipe_package_in_setuptools_default_editable_mode(tmp_path):
    """setuptools' default editable install maps packages through an import hook; kfa.run used to
    crash on it (iterdir of a non-folder ``hydra_plugins`` path entry)."""
    python = fresh_venv(tmp_path / "venv")
    pkg = recipe_package(tmp_path / "pkg")
    pip("-e", str(pkg), python=python)
    assert list((tmp_path / "venv").rglob("__editable__*my_kfa_plugins*finder.py"))  # the import-hook mode
    work = tmp_path / "elsewhere"
    work.mkdir()
    trains_with_the_package_term(python, work, tmp_path / "run")
    (pkg / "my_kfa_plugins" / "conf" / "reward" / "with_anchor_above.yaml").write_text(
        "defaults:\n  - beyondmimic\n  - _self_\nterms:\n  anchor_above: {weight: 0.5, height: 0.7}\n")
    res = kfa_cmd(python, "kfa.run", ["+experiment=my_row", "--cfg", "job"], work)  # edits show without reinstall
    assert res.returncode == 0 and "height: 0.7" in res.stdout, res.stderr[-2000:]


def test_recipe_package_in_strict_editable_mode(tmp_path):
    python = fresh_venv(tmp_path / "venv")
    pip("-e", str(recipe_package(tmp_path / "pkg")), "--config-settings", "editable_mode=strict", python=python)
    work = tmp_path / "elsewhere"
    work.mkdir()
    res = kfa_cmd(python, "kfa.run", ["+experiment=my_row", *TINY, "+dry_run=true"], work)
    assert res.returncode == 0 and "passes the checks" in res.stdout, res.stderr[-3000:]


def test_hydra_search_path_plugin_in_default_editable_mode(tmp_path):
    """CONTRIBUTING's alternative: a Hydra search-path plugin instead of the ``kfa.configs`` entry
    point. Hydra's own scan misses it under a default editable install; kfa registers it."""
    files = recipe_files()
    toml = re.sub(r'\[project\.entry-points\."kfa\.configs"\]\n[^\n]*\n\n', "", files["pyproject.toml"])
    toml = toml.replace('packages = ["my_kfa_plugins", "my_kfa_plugins.conf"]',
                        'packages = ["my_kfa_plugins", "my_kfa_plugins.conf", "hydra_plugins.my_kfa_plugins_searchpath"]')
    assert "kfa.configs" not in toml and "hydra_plugins.my_kfa_plugins_searchpath" in toml
    pkg = write_package(tmp_path / "pkg", {**files, "pyproject.toml": toml})
    python = fresh_venv(tmp_path / "venv")
    pip("-e", str(pkg), python=python)
    work = tmp_path / "elsewhere"
    work.mkdir()
    res = kfa_cmd(python, "kfa.run", ["--info", "searchpath"], work)
    assert res.returncode == 0 and "pkg://my_kfa_plugins.conf" in res.stdout, res.stdout + res.stderr[-2000:]
    res = kfa_cmd(python, "kfa.run", ["+experiment=my_row", *TINY, "+dry_run=true"], work)
    assert res.returncode == 0 and "passes the checks" in res.stdout, res.stderr[-3000:]


def test_config_packages_that_give_no_configs_are_named_in_one_line(tmp_path):
    """A ``kfa.configs`` entry whose package cannot be imported, and one whose package holds no YAML
    (the package-data line forgotten): one warning line each, naming the package."""
    files = recipe_files()
    no_yaml = files["pyproject.toml"].replace('"my_kfa_plugins.conf" = ["**/*.yaml"]', "")
    no_yaml = no_yaml.replace('my_kfa_plugins = "my_kfa_plugins.conf"',
                              'my_kfa_plugins = "my_kfa_plugins.conf"\nmissing = "not_a_package.conf"')
    pkg = write_package(tmp_path / "pkg", {**{k: v for k, v in files.items() if not k.startswith("hydra_")},
                                           "pyproject.toml": no_yaml})
    site_dir = tmp_path / "site"
    pip("--target", str(site_dir), str(pkg))
    res = kfa_cmd(sys.executable, "kfa.run", ["+experiment=my_row", "--cfg", "job"], tmp_path,
                  {"PYTHONPATH": str(site_dir)})
    warnings = [line for line in res.stderr.splitlines() if line.startswith("kfa: warning: search path")]
    assert len(warnings) == 2, res.stderr
    assert any("'not_a_package.conf' cannot be imported" in w for w in warnings)
    assert any("'my_kfa_plugins.conf' holds no YAML files" in w and "package-data" in w for w in warnings)
    assert "experiment/my_row.yaml" in res.stderr  # and the experiment it lacks is named


def test_example_package_installs_and_runs(tmp_path):
    """examples/kfa_example_plugins (the recipe plus a termination), installed as a user would."""
    site_dir = tmp_path / "site"
    pip("--target", str(site_dir), str(REPO / "examples" / "kfa_example_plugins"))
    out = tmp_path / "ext_run"
    res = run_kfa(["+experiment=example_upright", *TINY, f"hydra.run.dir={out}"], cwd=tmp_path,
                  env={"PYTHONPATH": str(site_dir)})
    assert res.returncode == 0, res.stderr[-3000:]
    keys = set().union(*(json.loads(x) for x in (out / "train" / "metrics.jsonl").read_text().splitlines()))
    assert {"Episode_Reward/upright_bonus", "Episode_Reward/action_rate", "Episode_Termination/torso_below"} <= keys
    shown = kfa_cmd(sys.executable, "kfa.plugins", ["show", "termination", "torso_below"], tmp_path,
                    {"PYTHONPATH": str(site_dir)})
    assert shown.returncode == 0 and "height  float  default 0.3" in shown.stdout, shown.stdout + shown.stderr
