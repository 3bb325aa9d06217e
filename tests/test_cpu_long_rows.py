"""The cpu_long study's rows (experiments/cpu_long/rows.sh) compose and validate as run.sh calls them."""
import shlex
import subprocess
from pathlib import Path

import pytest

from conftest import compose
from kfa.launch.schema import validate_config

REPO = Path(__file__).resolve().parents[1]


def study_rows() -> dict[str, list[str]]:
    """Each row of rows.sh and its overrides, read by bash itself (the first stage's path left as @stage1@ or
    @tracking@)."""
    script = f'repo={shlex.quote(str(REPO))} compute=cpu_long seed=0; source experiments/cpu_long/rows.sh; ' \
             'for k in "${!V[@]}"; do printf "%s\\t%s\\n" "$k" "${V[$k]}"; done'
    out = subprocess.run(["bash", "-c", script], cwd=REPO, capture_output=True, text=True, check=True).stdout
    return {name: args.split() for name, args in (line.split("\t") for line in out.splitlines())}


ROWS = study_rows()


@pytest.mark.parametrize("row", sorted(ROWS))
def test_every_study_row_composes_and_validates(row, tmp_path):
    args = [a.replace("@stage1@", str(tmp_path / "model_1500.pt")).replace("@tracking@", str(tmp_path / "model_2999.pt"))
            for a in ROWS[row]]
    cfg = compose([*args, "compute=cpu_long"])
    validate_config(cfg)


def test_the_termination_probe_changes_only_the_tracking_episodes_terminations():
    row = compose([*ROWS["recover_tracking_first"], "compute=cpu_long"])
    probe = compose([*ROWS["recover_tracking_first_zonly"], "compute=cpu_long"])
    assert probe.termination.terms.bad_tracking.episodes == "recovery"
    assert {k: probe.termination.terms[k].episodes for k in ("anchor_height_error", "anchor_gravity_error",
                                                             "body_height_error")} == dict.fromkeys(
        ("anchor_height_error", "anchor_gravity_error", "body_height_error"), "tracking")
    assert set(row.termination.terms) == {"bad_tracking"}
    for group in ("reward", "recovery", "sampler", "init_state", "algo", "env", "observation"):
        assert probe[group] == row[group], group


def binding_arms() -> dict[str, list[str]]:
    """binding.sh's arms and their overrides, read by bash from the script's own table."""
    script = f'repo={shlex.quote(str(REPO))} compute=cpu_long seed=0; source experiments/cpu_long/rows.sh; ' \
             'eval "$(sed -n "/^declare -A ARM=(/,/^)/p" experiments/cpu_long/binding.sh)"; ' \
             'for k in "${!ARM[@]}"; do printf "%s\\t%s\\n" "$k" "${ARM[$k]}"; done'
    out = subprocess.run(["bash", "-c", script], cwd=REPO, capture_output=True, text=True, check=True).stdout
    return {name: args.split() for name, args in (line.split("\t") for line in out.splitlines())}


ARMS = binding_arms()


@pytest.mark.parametrize("arm", sorted(ARMS))
def test_every_binding_arm_of_the_recovery_row_composes_and_validates(arm):
    cfg = compose([*ROWS["recover_tracking_first"], "recovery.fallen_starts_after_steps=0", *ARMS[arm],
                   "compute=cpu_long"])
    validate_config(cfg)


def test_the_action_rate_probe_arm_changes_that_one_weight_only():
    assert {"same", "updates_x2", "samples_x2", "entropy_x4", "action_rate_tenth"} <= set(ARMS)
    row = compose([*ROWS["recover_tracking_first"], "compute=cpu_long"])
    probe = compose([*ROWS["recover_tracking_first"], *ARMS["action_rate_tenth"], "compute=cpu_long"])
    assert row.reward.terms.penalty_action_rate_before_stand.weight == -2.0
    assert probe.reward.terms.penalty_action_rate_before_stand.weight == -0.2
    probe.reward.terms.penalty_action_rate_before_stand.weight = -2.0
    assert probe == row


def test_the_patience_arm_changes_only_how_long_a_fallen_episode_may_track_badly():
    row = compose([*ROWS["recover_tracking_first"], "compute=cpu_long"])
    probe = compose([*ROWS["recover_tracking_first"], *ARMS["patience_10s"], "compute=cpu_long"])
    bad = row.termination.terms.bad_tracking
    assert (bad.patience_s, bad.patience_episodes) == (3.0, "recovery")
    assert probe.termination.terms.bad_tracking.patience_s == 10.0
    probe.termination.terms.bad_tracking.patience_s = 3.0
    assert probe == row


def test_the_getup_arm_changes_only_where_fallen_episodes_start_and_its_file_loads(robot):
    from kfa.grsi.store import load_states

    row = compose([*ROWS["recover_tracking_first"], "compute=cpu_long"])
    probe = compose([*ROWS["recover_tracking_first"], *ARMS["getup_starts"], "compute=cpu_long"])
    path = Path(probe.recovery.fallen.path)
    assert row.recovery.fallen.path is None and path.parent == REPO / "experiments" / "cpu_long" / "getup_states"
    states = load_states(path, robot)  # the committed file, validated as training loads it
    assert states.provenance["stood"] == states.provenance["trials"] and states.num_states > states.provenance["trials"]
    probe.recovery.fallen.path = None
    assert probe == row


def test_the_binding_table_knows_every_arm_of_binding_sh():
    import importlib.util
    import sys

    sys.path.insert(0, str(REPO / "experiments" / "cpu_long"))  # binding_table imports its sibling collect
    try:
        spec = importlib.util.spec_from_file_location("binding_table", REPO / "experiments/cpu_long/binding_table.py")
        table = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(table)
    finally:
        sys.path.remove(str(REPO / "experiments" / "cpu_long"))
    assert set(table.ARMS) == set(ARMS)
