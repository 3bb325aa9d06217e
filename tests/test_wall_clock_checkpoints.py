"""Wall-clock checkpoints (``algo.save_every_s``, compute=cpu_long: 600 s) beside the iteration or
step interval, so a killed long run loses at most that much; and the cpu_long preset itself."""

import pytest
import torch
from conftest import REPO, compose, run_kfa

pytestmark = pytest.mark.slow
QUICK = ["+experiment=ablation_beyondmimic", "compute=smoke", "eval.video=false", "eval.plot=false",
         "eval.recovery_trials=0", "eval.num_trials=1"]


def _checkpoints(run_dir):
    return sorted(int(p.stem.split("_")[1]) for p in (run_dir / "train").glob("model_*.pt"))


@pytest.mark.parametrize("every, expected", [(None, [0, 3]), (1e-9, [0, 1, 2, 3])])
def test_rsl_ppo_saves_when_the_clock_is_due_besides_its_interval(tmp_path, every, expected):
    out = tmp_path / "ppo"
    extra = [] if every is None else [f"algo.save_every_s={every}"]
    res = run_kfa([*QUICK, "algo.max_iterations=4", "compute.save_interval=100", *extra, f"hydra.run.dir={out}"],
                  cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    assert _checkpoints(out) == expected
    assert torch.load(out / "train" / f"model_{expected[-2]}.pt", weights_only=False)["iter"] == expected[-2]


def test_fast_sac_saves_when_the_clock_is_due_and_resumes_from_such_a_checkpoint(tmp_path):
    out = tmp_path / "fast"
    res = run_kfa([*QUICK, "algo=fast_sac", "algo.max_steps=6", "algo.save_interval=100", "algo.save_every_s=1e-9",
                   "algo.log_interval=2", f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    assert _checkpoints(out) == [1, 2, 3, 4, 5, 6]
    resumed = tmp_path / "resumed"
    res = run_kfa([*QUICK, "algo=fast_sac", "algo.max_steps=6", "algo.save_interval=100", "algo.log_interval=2",
                   f"resume={out / 'train' / 'model_4.pt'}", f"hydra.run.dir={resumed}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    assert _checkpoints(resumed) == [6]  # went on from step 4 to the end


def test_cpu_long_has_its_measured_sizes_per_algorithm_and_ten_minute_checkpoints():
    """experiments/cpu_long/sizes.md: PPO 512 envs, FastSAC 256 envs with two updates per step."""
    from kfa.launch.schema import validate_config

    cpu, long = validate_config(compose(["compute=cpu"])), validate_config(compose(["compute=cpu_long"]))
    assert long.compute.iterations == 10 * cpu.compute.iterations
    assert long.cfg.algo.save_every_s == 600 and cpu.cfg.algo.save_every_s is None
    assert long.env.num_envs == 2 * cpu.env.num_envs == 512
    assert long.compute.actor_hidden_dims == cpu.compute.actor_hidden_dims
    sac = validate_config(compose(["compute=cpu_long", "algo=fast_sac"]))
    assert sac.env.num_envs == 256 and sac.cfg.algo.num_updates == 2 and sac.cfg.algo.max_steps == 36000
    assert sac.cfg.algo.save_every_s == 600
    cpu_sac = validate_config(compose(["compute=cpu", "algo=fast_sac", "compute.num_envs=128"]))
    assert cpu_sac.env.num_envs == 128  # without its own count FastSAC follows compute.num_envs
    assert validate_config(compose(["compute=cpu_long", "algo=fast_sac", "env.num_envs=8"])).env.num_envs == 8
