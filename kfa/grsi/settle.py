"""Zero-torque settling on ``mujoco.rollout`` threads: states are stepped in chunks and their
speeds checked in numpy between chunks; a finished slot of the batch takes the next state.

A state's trajectory depends only on its start and its model (each rollout starts from the full
physics state, chunk boundaries fall at the same times for every state), so results do not
depend on the batch size, the thread count or the order of the states.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS

OK, TIMEOUT, DIVERGED = 0, 1, 2  # status of a simulated state


@dataclass(frozen=True)
class Criterion:
    """Settled = every joint slower than ``joint_speed`` (rad/s), the root slower than
    ``root_lin_speed`` (m/s) and turning slower than ``root_ang_speed`` (rad/s), at every physics
    step for ``hold`` s (counted in whole chunks)."""

    joint_speed: float
    root_lin_speed: float
    root_ang_speed: float
    hold: float


@dataclass
class SettleResult:
    """Per state: qpos (N, nq) at the end (NaN where diverged); status (N,) OK / TIMEOUT /
    DIVERGED; time (N,) s simulated; speed (N, 3) the largest joint speed (rad/s), root linear
    speed (m/s) and root angular speed (rad/s) over the last chunk; steps: physics steps run."""

    qpos: np.ndarray
    status: np.ndarray
    time: np.ndarray
    speed: np.ndarray
    steps: int


class Settler:
    """A persistent ``rollout.Rollout`` pool over model variants that differ only in parameters
    (e.g. floor friction). Close it (or use it as a context manager) to stop its threads."""

    def __init__(self, models: list[mujoco.MjModel], nthread: int, chunk_steps: int, batch_size: int,
                 diverge_speed: float) -> None:
        self.models = np.empty(len(models), dtype=object)
        self.models[:] = models
        m = models[0]
        self.nq, self.nv, self.nu = m.nq, m.nv, m.nu
        self.dt = float(m.opt.timestep)
        self.chunk = int(chunk_steps)
        self.batch = int(batch_size)
        self.diverge_speed = float(diverge_speed)
        self.nthread = max(1, int(nthread))
        self.nstate = mujoco.mj_stateSize(m, STATE_SPEC)
        self.datas = [mujoco.MjData(m) for _ in range(self.nthread)]
        self._pool = rollout.Rollout(nthread=self.nthread)
        self._out = np.zeros((self.batch, self.chunk, self.nstate))
        self._ctrl = np.zeros((self.batch, self.chunk, self.nu))
        self._qpos = slice(1, 1 + self.nq)
        self._qvel = slice(1 + self.nq, 1 + self.nq + self.nv)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool = None

    def __enter__(self) -> "Settler":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def chunks(self, seconds: float) -> int:
        """Whole chunks that cover ``seconds`` of simulated time (at least one)."""
        return max(1, int(np.ceil(round(seconds / self.dt, 6) / self.chunk)))

    def step_chunk(self, state: np.ndarray, model_idx: np.ndarray) -> np.ndarray:
        """Advance ``state`` (n, nstate), n ≤ batch size, by one chunk; returns the (n, chunk,
        nstate) trajectory (a view into a reused buffer)."""
        n = len(state)
        out = self._out[:n]
        self._pool.rollout(list(self.models[model_idx]), self.datas, np.ascontiguousarray(state),
                           self._ctrl[:n], nstep=self.chunk, state=out, skip_checks=True)
        return out

    def run(self, qpos: np.ndarray, model_idx: np.ndarray, duration: float, criterion: Criterion | None = None,
            bar=None) -> SettleResult:
        """Release every pose ``qpos`` (N, nq) at rest on model ``model_idx`` (N,) under zero torque.
        With a criterion a state ends when settled (OK) or at ``duration`` s (TIMEOUT); without
        one every state runs ``duration`` s (OK). Non-finite states or speeds above
        ``diverge_speed`` end as DIVERGED. ``bar`` (tqdm) advances by one per finished state."""
        N = len(qpos)
        res = SettleResult(np.full((N, self.nq), np.nan), np.full(N, TIMEOUT, dtype=np.int8), np.zeros(N),
                           np.full((N, 3), np.nan), 0)
        max_chunks = self.chunks(duration)
        hold_chunks = self.chunks(criterion.hold) if criterion and criterion.hold > 0 else 0
        B = min(self.batch, N)
        item = np.full(B, -1)  # state held by each slot (-1: empty)
        state = np.zeros((B, self.nstate))
        age = np.zeros(B, dtype=int)  # chunks run
        calm = np.zeros(B, dtype=int)  # consecutive chunks below the thresholds
        queue = 0

        def refill(slots: np.ndarray) -> None:
            nonlocal queue
            take = slots[: max(0, min(len(slots), N - queue))]
            item[slots] = -1
            item[take] = np.arange(queue, queue + len(take))
            state[take] = 0.0
            state[take, self._qpos] = qpos[item[take]]
            age[take] = 0
            calm[take] = 0
            queue += len(take)

        refill(np.arange(B))
        while True:
            act = np.flatnonzero(item >= 0)
            if not len(act):
                break
            traj = self.step_chunk(state[act], model_idx[item[act]])
            state[act] = traj[:, -1]
            res.steps += len(act) * self.chunk
            qv = traj[:, :, self._qvel]
            speed = np.stack([np.abs(qv[:, :, 6:]).max(axis=(1, 2)),
                              np.linalg.norm(qv[:, :, 0:3], axis=2).max(axis=1),
                              np.linalg.norm(qv[:, :, 3:6], axis=2).max(axis=1)], axis=1)
            age[act] += 1
            bad = ~np.isfinite(traj).all(axis=(1, 2)) | ~(np.abs(qv).max(axis=(1, 2)) <= self.diverge_speed)
            if criterion is None:
                settled = np.zeros(len(act), dtype=bool)
            else:
                quiet = ((speed[:, 0] < criterion.joint_speed) & (speed[:, 1] < criterion.root_lin_speed)
                         & (speed[:, 2] < criterion.root_ang_speed))
                calm[act] = np.where(quiet, calm[act] + 1, 0)
                settled = calm[act] >= max(1, hold_chunks)
            ended = age[act] >= max_chunks
            done = bad | settled | ended
            if not done.any():
                continue
            slots, ids = act[done], item[act[done]]
            res.qpos[ids] = state[slots, self._qpos]
            res.status[ids] = np.where(bad[done], DIVERGED, np.where(settled[done] | (criterion is None), OK, TIMEOUT))
            res.qpos[ids[bad[done]]] = np.nan
            res.time[ids] = age[slots] * self.chunk * self.dt
            res.speed[ids] = speed[done]
            if bar is not None:
                bar.update(len(ids))
            refill(slots)
        return res
