"""experiments/cpu_long/assist_zero_action.py: the evaluation's held-out fallen states held at the
zero action with the hoist assist at full scale (here on the default motion; the study uses 969)."""
import importlib.util

from conftest import REPO
from kfa.motion.default_motion import SHIPPED


def _script():
    spec = importlib.util.spec_from_file_location("assist_zero_action", REPO / "experiments/cpu_long/assist_zero_action.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_assist_lifts_the_held_out_states_that_the_zero_action_leaves_lying():
    measure = _script().measure
    none, strong = measure(str(SHIPPED), 0.0), measure(str(SHIPPED), 1.5)
    for row in (none, strong):
        assert row["trials"] == 16 and 0 <= row["stood"] <= 16
        low, final = row["smallest_shoulder_gap_m"], row["final_shoulder_gap_m"]
        assert low["min"] <= low["median"] <= final["median"] + 1e-9  # the smallest gap is at most the final one
    assert none["stood"] == 0 and none["smallest_shoulder_gap_m"]["median"] > 0.5  # lying, far below τ_h
    assert strong["smallest_shoulder_gap_m"]["median"] < none["smallest_shoulder_gap_m"]["median"] - 0.3
