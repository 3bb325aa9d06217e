"""Bad config values end in kfa's own one line before anything is written: composition errors
(misspelt keys, unknown group options, wrong types) and out-of-range numbers, for every numeric
value that kfa's configs hold."""

from __future__ import annotations

import copy
import math
import re

import pytest
from omegaconf import OmegaConf

from conftest import REPO, compose, run_kfa
from kfa.errors import ConfigError
from kfa.ranges import Range, is_number, recording
from kfa.launch.schema import validate_config

# every experiment, and every option of the groups that experiments do not pick themselves
CONFIGS = [
    ["+experiment=ablation_beyondmimic"], ["+experiment=ablation_recover"], ["+experiment=ablation_feet_slip_w3"],
    ["+experiment=ablation_feet_slip_w5"], ["+experiment=beyondmimic_feet_slip_w5"], ["+experiment=kfa"],
    ["+experiment=kfa_fastsac"], ["+experiment=ablation_beyondmimic", "algo=rsl_sac"],
    ["+experiment=kfa", "domain_rand=kfa_authors"], ["+experiment=kfa", "observation=holosoma_wbt"],
    ["+experiment=kfa", "reward=kfa_authors_969", "termination=kfa_authors"], ["+experiment=kfa", "reward=kfa_authors_0203"],
    ["+experiment=kfa", "env=tracking_beyondmimic_action_scale", "sampler=beyondmimic_adaptive"],
    ["compute=gpu", "compute.device=cpu"], ["compute=smoke"], ["algo=reference_replay"],
]


def numeric_leaves(node, path=()):
    """(path, value) of every number in a plain config container."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from numeric_leaves(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from numeric_leaves(v, (*path, i))
    elif is_number(node):
        yield path, node


def key_of(path) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def checked_ranges(cfg) -> dict[str, Range | None]:
    with recording() as seen:
        validate_config(cfg)
    return seen


@pytest.mark.parametrize("overrides", CONFIGS, ids=lambda o: " ".join(o))
def test_every_numeric_value_has_a_declared_range(overrides):
    cfg = compose(overrides)
    seen = checked_ranges(cfg)
    leaves = [key_of(p) for p, _ in numeric_leaves(OmegaConf.to_container(cfg, resolve=True))]
    unchecked = sorted(k for k in leaves if seen.get(k) is None)
    assert leaves and not unchecked, f"numbers without a declared range: {unchecked}"


def violation(rng: Range, value):
    """A value just outside ``rng`` (an int for an int ``value``), or NaN for an unbounded one."""
    step = 1 if isinstance(value, int) else 0.5
    if rng.ge is not None:
        out = rng.ge - step * max(1, abs(rng.ge))
    elif rng.gt is not None:
        out = rng.gt
    elif rng.le is not None:
        out = rng.le + step * max(1, abs(rng.le))
    elif rng.lt is not None:
        out = rng.lt
    else:
        return float("nan")
    return int(out) if isinstance(value, int) else float(out)


def kind_of(key: str) -> str:
    """One representative per declared field: list elements, actuator groups and pose patterns alike."""
    key = re.sub(r"\[\d+\]", "[]", key)
    key = re.sub(r"^robot\.actuators\.[^.]+\.", "robot.actuators.*.", key)
    return re.sub(r"^robot\.default_joint_pos\..*$", "robot.default_joint_pos.*", key)


def test_a_value_out_of_its_range_is_refused_naming_its_key():
    """Every numeric field of the configs, set just outside its declared range (NaN where any finite
    number is allowed): validation fails with one line that starts with that value's key (or its
    list's key, for a plugin's own check of a whole list)."""
    done: set[str] = set()
    for overrides in (["+experiment=kfa", "domain_rand=kfa_authors"], ["+experiment=kfa_fastsac"],
                      ["+experiment=ablation_beyondmimic", "algo=rsl_sac"]):
        cfg = compose(overrides)
        seen = checked_ranges(cfg)
        base = OmegaConf.to_container(cfg, resolve=True)
        for path, value in numeric_leaves(base):
            key = key_of(path)
            if kind_of(key) in done:
                continue
            done.add(kind_of(key))
            bad = copy.deepcopy(base)
            node = bad
            for p in path[:-1]:
                node = node[p]
            node[path[-1]] = violation(seen[key], value)
            with pytest.raises(ConfigError) as err:
                validate_config(OmegaConf.create(bad))
            msg = str(err.value)
            named = msg.split(": ", 1)[0]
            assert named in (key, re.sub(r"\[\d+\]$", "", key)) and "\n" not in msg, (key, msg)
    assert len(done) > 100


def test_range_messages_read_as_a_sentence():
    assert Range(ge=1).problem(0) == "must be >= 1, got 0"
    assert Range(gt=0, unit="m").problem(-0.3) == "must be > 0 (m), got -0.3"
    assert Range(ge=0, le=1).problem(1.5) == "must be in [0, 1], got 1.5"
    assert Range(gt=0, le=1, unit="s").problem(0) == "must be in (0, 1] (s), got 0"
    assert Range(ge=0, lt=1).problem(1.0) == "must be in [0, 1), got 1.0"
    assert Range().problem(math.inf) == "must be a finite number, got inf"
    assert Range(gt=0).problem(2) is None


COMPOSITION = [
    ("env.num_env=4", "env.num_env: no such key (did you mean 'num_envs'?)"),
    ("reward.terms.action_rate.joints=[a]", "reward.terms.action_rate.joints: no such key; to set a key the config does not "
                                        "list yet (a plugin parameter left at its default), write "
                                        "+reward.terms.action_rate.joints=[a]"),
    ("algo=ppo2", "algo: unknown option 'ppo2' (did you mean 'rsl_ppo'?); known: ['fast_sac', 'onnx_policy', "
                  "'reference_replay', 'rsl_ppo', 'rsl_sac', 'zero_action']"),
    ("reward=kfa_paperr", "reward: unknown option 'kfa_paperr' (did you mean 'kfa_paper'?)"),
    ("env.num_envs=abc", "env.num_envs: expected an integer, got 'abc'"),
    ("eval.recovery_time_s=soon", "eval.recovery_time_s: expected a number, got 'soon'"),
    ("reward.terms.action_rate.wieght=1", "reward.terms.action_rate.wieght: no such key (did you mean 'weight'?)"),
    ("~env.num_envs", "env.num_envs: a core key cannot be deleted"),
    ("env.num_envs=[1", "env.num_envs=[1: not a valid override ("),
]


@pytest.mark.parametrize("override,expected", COMPOSITION, ids=[c[0] for c in COMPOSITION])
def test_composition_errors_are_one_kfa_line(capsys, override, expected):
    import kfa.run  # noqa: F401  (registers kfa's schema, resolvers and config sources, as the command does)
    from kfa.launch.compose_errors import check_composition

    with pytest.raises(SystemExit) as code:
        check_composition(["+experiment=ablation_beyondmimic", override])
    err = capsys.readouterr().err.strip().splitlines()
    assert code.value.code == 2 and len(err) == 1 and err[0].startswith(f"kfa: error: {expected}"), err
    assert "did you mean" not in expected or "write +" not in err[0]  # a typo is not offered as a new key


def test_a_good_command_line_passes_the_composition_check(capsys):
    import kfa.run  # noqa: F401
    from kfa.launch.compose_errors import check_composition

    check_composition(["+experiment=kfa", "env.num_envs=4", "reward.terms.action_rate.weight=-0.5"])
    assert capsys.readouterr().err == ""


BAD = [  # what users typed (issue 20), end to end: one line, exit 2, no run folder
    ("env.num_env=4", "env.num_env: no such key (did you mean 'num_envs'?)"),
    ("algo=ppo2", "algo: unknown option 'ppo2' (did you mean 'rsl_ppo'?); known: ["),
    ("env.num_envs=abc", "env.num_envs: expected an integer, got 'abc'"),
    ("env.num_envs=0", "env.num_envs: must be >= 1, got 0"),
    ("env.num_envs=-4", "env.num_envs: must be >= 1, got -4"),
    ("compute.num_envs=0", "compute.num_envs: must be >= 1, got 0"),
    ("algo.max_iterations=-1", "algo.max_iterations: must be >= 1, got -1"),
    ("eval.num_trials=0", "eval.num_trials: must be >= 1, got 0"),
]


@pytest.mark.slow
@pytest.mark.parametrize("override,expected", BAD, ids=[b[0] for b in BAD])
def test_bad_values_are_one_line_exit_2_and_leave_no_run_folder(tmp_path, override, expected):
    out = tmp_path / "run"
    res = run_kfa(["+experiment=ablation_beyondmimic", override, f"hydra.run.dir={out}"], cwd=tmp_path, timeout=120)
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert res.returncode == 2 and len(lines) == 1, res.stderr[-3000:]
    assert lines[0].startswith(f"kfa: error: {expected}"), lines[0]
    assert not out.exists() and not (tmp_path / "outputs").exists()


@pytest.mark.slow
def test_hydra_full_error_still_shows_the_traceback(tmp_path):
    res = run_kfa(["+experiment=ablation_beyondmimic", "env.num_env=4", f"hydra.run.dir={tmp_path / 'o'}"],
                  cwd=REPO, env={"HYDRA_FULL_ERROR": "1"}, timeout=120)
    assert res.returncode != 0 and "Traceback" in res.stderr and "num_env" in res.stderr
    res = run_kfa(["+experiment=ablation_beyondmimic", "env.num_envs=0", f"hydra.run.dir={tmp_path / 'v'}"],
                  cwd=REPO, env={"HYDRA_FULL_ERROR": "1"}, timeout=120)
    assert res.returncode == 1 and "Traceback" in res.stderr and "env.num_envs: must be >= 1, got 0" in res.stderr
    assert not (tmp_path / "v").exists()  # bad input leaves no run folder in this mode either
