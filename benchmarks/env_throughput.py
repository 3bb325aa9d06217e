"""Control steps per second of kfa's TrackingEnv with an experiment's rewards, terminations,
observations and episode starts on, against raw ``mujoco.rollout`` stepping of the same model
measured in the same run.

    python benchmarks/env_throughput.py [--experiment ablation_beyondmimic|kfa|...] [--envs 64 256]
        [--steps 200] [--threads 2] [--domain-rand kfa_authors]

``--experiment kfa`` has every paper term plus the recovery task on (GRSI starts, gates).
Both sides start from the same states and use the same thread pool; the ratio is what kfa's
per-step work (observations, rewards, terminations, resets, reference lookups) costs, plus the
difference in physics between the env's states and freely falling robots (the second bound below
removes that). Target ratio ≥ 0.6 (the throughput issue asks ≥ 0.85).

``--domain-rand NAME`` measures each size twice in the same run, without (``domain_rand=none``) and
with ``domain_rand=NAME`` (events, model variants, pushes); the raw baseline always steps the
nominal model (one MjModel for every environment), so the ratio includes what stepping the
variants costs. Target with ``kfa_authors``: ratio ≥ 0.55 at 256 envs.

``--backend mujoco_warp [--device cuda]`` measures the MuJoCo Warp backend: kfa's env against raw
``mujoco_warp`` stepping of the same worlds (the same captured CUDA graph of ``decimation``
substeps) in the same run, plus the device memory per 1k envs (CUDA only). Target ratio ≥ 0.7;
on a GPU ≥ 200k env steps/s at 4096 envs with the BeyondMimic terms. Without CUDA it runs on CPU
warp, says so, and takes few steps (CPU warp is a correctness path: ~100 env steps/s on 2 cores).

    python benchmarks/env_throughput.py --backend mujoco_warp --envs 1024 4096 8192

``--library N`` measures the same env over a motion library of N clips (slices of the default
motion, 2–11 s from different offsets; kfa.motion.library) against the env on the one default clip,
both in the same run: the ratio library / one clip is what drawing clips, per-clip frame samplers
and per-clip ends cost. Target ≥ 0.95 at N = 100.

    python benchmarks/env_throughput.py --library 100

``--profile`` profiles ``env.step`` (cProfile, after the warm-up) at each size instead of timing it,
and prints the functions with the most time of their own and the share spent stepping the physics.

    python benchmarks/env_throughput.py --experiment kfa --envs 256 --profile

Two raw bounds are printed. ``raw rollout`` (the first ratio, the one the throughput targets
were set against) lets the same start states run on with the same PD targets and no resets: the
robots fall and lie. ``raw on env states`` steps, one control step at a time, exactly the states
and PD targets that the env's own ``sim.step`` received (recorded while the env ran), so it is the
same physics work as the env, and its ratio is what kfa's per-step Python costs alone.

Measured 2026-12-21 on 2 cores (AMD EPYC, a training paused meanwhile), 200 steps, best of 3.
Between two runs of the same code the numbers moved by up to 13 % (the raw bound on identical
states: 10459 against 11877 steps/s), so differences below that are noise:

    experiment            envs  kfa env steps/s  raw rollout  ratio  raw on env states  ratio
    ablation_beyondmimic    64             5532        11404   0.49               9189   0.60
    ablation_beyondmimic   256             7611        12460   0.61               9675   0.79
    kfa                     64             7639        12614   0.61              11877   0.64
    kfa                    256             9471        12011   0.79              12036   0.79
    kfa, kfa_authors DR     64             5348         8897   0.60               8781   0.61
    kfa, kfa_authors DR    256             7225         9472   0.76               9925   0.73

What binds, measured: kfa's own work per control step is about 3–4 ms whatever the number of
envs (ablation_beyondmimic at 64 envs: 12.8 ms per step, of which 8.9 ms in ``mujoco.rollout``;
256 envs: 41.0 and 34.7 ms), so at 64 envs it is a third of the step and at 256 a sixth to a
fifth. The env's own states also cost more physics than the free-running bound's lying robots at
64 envs with BeyondMimic's terms (9189 against 11404 steps/s above; 8.4 against 6.6 ms per step in
a separate run), which no change to kfa's Python can recover: against the first bound 0.85 is out
of reach there. The profile (``--profile``, 2026-12-20): with the kfa experiment at 256 envs a
control step took 31.1 ms under the profiler, 23.9 ms of it (77 %) inside ``mujoco.rollout``;
with ablation_beyondmimic at 64 envs 13.8 ms, 8.9 ms (65 %) in the rollout. The rest is spread
thin over about a thousand small numpy calls: no kfa function has more than 2 % of the time of
its own. The largest are the observation and reward terms (about 2.4 ms of a 12.2 ms profiled
step for kfa at 64 envs, 37 terms), the per-step state refresh (``TrackingEnv._refresh_state``,
0.8 ms, twice in steps with resets), the quaternion helpers of ``kfa.geometry`` (``quat_apply``,
``_cross``, ``quat_mul``, ``np.stack``), and resets (``mj_forward`` and the init-state sources,
0.4–0.6 ms). Since then each manager checks finiteness once per step (on all its terms' values joined,
not term by term) and a term listed in several observation groups is computed once; the same runs with the code before these changes gave 5798 / 6673 / 7359 / 9402
steps/s, within the noise.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def slices_library(robot, n: int):
    """A MotionLibrary of ``n`` slices of the default motion (lengths 2–11 s, offsets spread over it)."""
    from dataclasses import replace

    from kfa.motion import load_motion
    from kfa.motion.default_motion import SHIPPED
    from kfa.motion.library import MotionLibrary

    m = load_motion(SHIPPED, robot)
    rng = np.random.default_rng(0)
    clips = []
    for i in range(n):
        length = min(m.num_frames, int(rng.uniform(2.0, 11.0) * m.fps))
        a = int(rng.integers(0, m.num_frames - length + 1))
        clips.append(replace(m, root_pos=m.root_pos[a:a + length], root_quat=m.root_quat[a:a + length],
                             joint_pos=m.joint_pos[a:a + length], source=f"slice_{i}", meta={}))
    return MotionLibrary(clips, [f"slice_{i}" for i in range(n)], [1.0] * n, [[] for _ in range(n)], "slices")


def build(num_envs: int, threads: int, experiment: str, domain_rand: str = "none", backend: str = "mujoco",
          device: str = "cpu", library: int = 0):
    from hydra import compose, initialize_config_module

    from kfa.launch.context import RunContext
    from kfa.launch.schema import register_schema, validate_config
    from kfa.motion import load_motion
    from kfa.motion.default_motion import SHIPPED
    from kfa.robot import robot_from_config

    register_schema()
    with initialize_config_module(version_base="1.3", config_module="kfa.conf"):
        cfg = compose("config", overrides=[f"+experiment={experiment}", f"compute.num_envs={num_envs}",
                                           f"compute.sim_threads={threads}", f"domain_rand={domain_rand}",
                                           f"env.backend={backend}", f"env.device={device}"])
    robot = robot_from_config(cfg.robot)
    motion = slices_library(robot, library) if library else load_motion(SHIPPED, robot)
    ctx = RunContext(spec=validate_config(cfg), robot=robot, motion=motion, run_dir=None)
    return ctx.make_env(training=True)


def measure(num_envs: int, steps: int, threads: int, repeats: int, experiment: str,
            domain_rand: str = "none", library: int = 0) -> tuple[float, float, float, int]:
    """(kfa env steps/s, raw rollout steps/s, raw rollout on the env's states steps/s, resets),
    best of ``repeats``. The second bound steps, one control step at a time, exactly the states and
    PD targets that ``sim.step`` received inside the env (recorded while the env ran; the copy is
    counted in the env's time), so it costs the same physics work as the env and leaves out only
    kfa's per-step work. The first lets the same start states run on freely (robots fall and lie)."""
    env = build(num_envs, threads, experiment, domain_rand, library=library)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.2, 0.2, size=(steps, num_envs, env.num_actions))
    for k in range(20):
        env.step(actions[k])
    sim, sim_step = env.sim, env.sim.step
    seen: list[tuple[np.ndarray, np.ndarray]] = []  # (state, PD targets) of each sim.step inside the env

    def recording_step(targets: np.ndarray) -> None:
        seen.append((sim.state.copy(), np.array(targets)))
        sim_step(targets)

    best_env, best_raw, best_same = np.inf, np.inf, np.inf
    resets = 0
    for _ in range(repeats):
        start_state = sim.state.copy()
        seen.clear()
        sim.step = recording_step
        t = time.perf_counter()
        for k in range(steps):
            res = env.step(actions[k])
            resets += int((res.terminated | res.truncated).sum())
        best_env = min(best_env, time.perf_counter() - t)
        del sim.step  # back to the class's method
        end_state = sim.state.copy()
        variants, sim.models = sim.models, [sim.model] * num_envs  # raw: the nominal model
        t = time.perf_counter()
        for state, targets in seen:
            sim.state[:] = state
            sim.step(targets)
        best_same = min(best_same, (time.perf_counter() - t) * steps / max(len(seen), 1))
        sim.state[:] = start_state  # raw physics from the same start states, same PD targets
        targets = env.robot.default_joint_pos + env.action_scale * actions
        t = time.perf_counter()
        for k in range(steps):
            sim.step(targets[k])
        best_raw = min(best_raw, time.perf_counter() - t)
        sim.models = variants
        sim.state[:] = end_state
    env.close()
    return steps * num_envs / best_env, steps * num_envs / best_raw, steps * num_envs / best_same, resets


def profile(num_envs: int, steps: int, threads: int, experiment: str, domain_rand: str = "none",
            top: int = 25) -> None:
    """Print where ``env.step`` spends its time at ``num_envs`` envs: the ``top`` functions by own
    time (cProfile) and the share of the physics (``sim.step``: mujoco.rollout's threads)."""
    import cProfile
    import pstats

    env = build(num_envs, threads, experiment, domain_rand)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.2, 0.2, size=(steps, num_envs, env.num_actions))
    for k in range(20):
        env.step(actions[k])
    prof = cProfile.Profile()
    t = time.perf_counter()
    prof.enable()
    for k in range(steps):
        env.step(actions[k])
    prof.disable()
    wall = time.perf_counter() - t
    stats = pstats.Stats(prof)
    physics = sum(v[3] for f, v in stats.stats.items() if f[2] == "step" and f[0].endswith("env/sim.py"))
    print(f"\n{num_envs} envs, {steps} steps: {1e3 * wall / steps:.1f} ms per control step under the profiler, "
          f"of which the physics (sim.step) {1e3 * physics / steps:.1f} ms ({physics / wall:.0%})")
    stats.sort_stats("tottime").print_stats(top)
    env.close()


def measure_warp(num_envs: int, steps: int, repeats: int, experiment: str, device: str,
                 domain_rand: str = "none") -> tuple[float, float, int, float]:
    """(kfa env steps/s, raw warp steps/s, resets, device MiB per 1k envs or NaN) on MuJoCo Warp."""
    import torch

    cuda = device.startswith("cuda")
    free0 = torch.cuda.mem_get_info()[0] if cuda else 0
    env = build(num_envs, 1, experiment, domain_rand, "mujoco_warp", device)
    mib = (free0 - torch.cuda.mem_get_info()[0]) / 2**20 / (num_envs / 1000) if cuda else float("nan")
    gen = torch.Generator(device=env.sim.torch_device).manual_seed(0)
    actions = (torch.rand((steps, num_envs, env.num_actions), generator=gen, device=env.sim.torch_device) - 0.5) * 0.4
    for k in range(min(steps, 3)):  # compiles kernels and captures the graph
        env.step(actions[k])
    sync = torch.cuda.synchronize if cuda else (lambda: None)
    best_env, best_raw, resets = float("inf"), float("inf"), 0
    for _ in range(repeats):
        qpos, qvel = env.sim.qpos.clone(), env.sim.qvel.clone()
        sync()
        t = time.perf_counter()
        for k in range(steps):
            res = env.step(actions[k])
            resets += int((res.terminated | res.truncated).sum())
        sync()
        best_env = min(best_env, time.perf_counter() - t)
        env.sim.qpos.copy_(qpos)
        env.sim.qvel.copy_(qvel)
        targets = env._default_pos + env._scale * actions
        sync()
        t = time.perf_counter()
        for k in range(steps):
            env.sim.step(targets[k])
        sync()
        best_raw = min(best_raw, time.perf_counter() - t)
    env.close()
    return steps * num_envs / best_env, steps * num_envs / best_raw, resets, mib


def main_warp(args) -> None:
    import torch

    device = args.device or ("cuda" if torch.cuda.is_available() else "cpu")
    steps, repeats = args.steps, args.repeats
    if not device.startswith("cuda"):
        steps, repeats = min(steps, 3), 1
        print(f"no CUDA device: MuJoCo Warp on the CPU ({steps} steps per size, 1 repeat); these are not GPU numbers")
    else:
        print(f"MuJoCo Warp on {torch.cuda.get_device_name(0)}")
    print(f"experiment={args.experiment} backend=mujoco_warp device={device}")
    sets = ["none"] if args.domain_rand in (None, "none") else ["none", args.domain_rand]
    print(f"{'envs':>6} {'domain_rand':>12} {'kfa env steps/s':>16} {'raw warp steps/s':>17} {'ratio':>7} "
          f"{'MiB/1k envs':>12} {'resets':>7}")
    for n in args.envs:
        for dr in sets:
            env_sps, raw_sps, resets, mib = measure_warp(n, steps, repeats, args.experiment, device, dr)
            print(f"{n:>6} {dr:>12} {env_sps:>16.0f} {raw_sps:>17.0f} {env_sps / raw_sps:>7.2f} {mib:>12.1f} {resets:>7}",
                  flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--experiment", default="ablation_beyondmimic")
    ap.add_argument("--envs", type=int, nargs="+", default=[64, 256])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--domain-rand", default=None, metavar="NAME",
                    help="also measure with domain_rand=NAME (conf/domain_rand/NAME.yaml), beside domain_rand=none")
    ap.add_argument("--backend", choices=["mujoco", "mujoco_warp"], default="mujoco")
    ap.add_argument("--device", default=None, help="mujoco_warp: cpu | cuda (default: cuda when available)")
    ap.add_argument("--library", type=int, default=0, metavar="N",
                    help="also measure over a library of N clips, against the one default clip, in the same run")
    ap.add_argument("--profile", action="store_true", help="profile env.step at each size instead of timing it")
    args = ap.parse_args()
    if args.profile:
        for n in args.envs:
            profile(n, args.steps, args.threads, args.experiment, args.domain_rand or "none")
        return
    if args.backend == "mujoco_warp":
        return main_warp(args)
    if args.library:
        return main_library(args)
    sets = ["none"] if args.domain_rand in (None, "none") else ["none", args.domain_rand]
    print(f"experiment={args.experiment}")
    print(f"{'envs':>6} {'domain_rand':>12} {'kfa env steps/s':>16} {'raw rollout steps/s':>20} {'ratio':>7} "
          f"{'raw on env states':>18} {'ratio':>7} {'resets':>7}")
    for n in args.envs:
        for dr in sets:
            env_sps, raw_sps, same_sps, resets = measure(n, args.steps, args.threads, args.repeats, args.experiment, dr)
            print(f"{n:>6} {dr:>12} {env_sps:>16.0f} {raw_sps:>20.0f} {env_sps / raw_sps:>7.2f} "
                  f"{same_sps:>18.0f} {env_sps / same_sps:>7.2f} {resets:>7}", flush=True)


def main_library(args) -> None:
    """One clip against a library of ``--library`` clips, alternating, best of ``--repeats`` each."""
    if args.library < 1:
        raise SystemExit("--library: expected a number of clips >= 1")
    print(f"experiment={args.experiment}, library of {args.library} clips (slices of the default motion)")
    print(f"{'envs':>6} {'one clip steps/s':>17} {'library steps/s':>16} {'ratio':>7} {'raw rollout steps/s':>20}")
    for n in args.envs:
        one = lib = raw = 0.0
        for _ in range(args.repeats):  # alternate, so that drift in the machine's speed hits both alike
            a, r, _, _ = measure(n, args.steps, args.threads, 1, args.experiment)
            b, r2, _, _ = measure(n, args.steps, args.threads, 1, args.experiment, library=args.library)
            one, lib, raw = max(one, a), max(lib, b), max(raw, r, r2)
        print(f"{n:>6} {one:>17.0f} {lib:>16.0f} {lib / one:>7.2f} {raw:>20.0f}", flush=True)


if __name__ == "__main__":
    main()
