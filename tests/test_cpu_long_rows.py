"""The cpu_long study's rows (experiments/cpu_long/rows.sh) compose and validate as run.sh calls them."""
import shlex
import subprocess
from pathlib import Path

import pytest

from conftest import compose
from kfa.launch.schema import validate_config

REPO = Path(__file__).resolve().parents[1]


def study_rows() -> dict[str, list[str]]:
    """Each row of rows.sh and its overrides, read by bash itself (the first stage's path left as @stage1@)."""
    script = f'repo={shlex.quote(str(REPO))} compute=cpu_long seed=0; source experiments/cpu_long/rows.sh; ' \
             'for k in "${!V[@]}"; do printf "%s\\t%s\\n" "$k" "${V[$k]}"; done'
    out = subprocess.run(["bash", "-c", script], cwd=REPO, capture_output=True, text=True, check=True).stdout
    return {name: args.split() for name, args in (line.split("\t") for line in out.splitlines())}


ROWS = study_rows()


@pytest.mark.parametrize("row", sorted(ROWS))
def test_every_study_row_composes_and_validates(row, tmp_path):
    args = [a.replace("@stage1@", str(tmp_path / "model_1500.pt")) for a in ROWS[row]]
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
