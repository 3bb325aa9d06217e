"""rsl-rl-lib ``VecEnv`` adapter around :class:`~kfa.env.tracking_env.TrackingEnv` (torch ↔ numpy on the
CPU MuJoCo backend; tensors pass through on MuJoCo Warp)."""

from __future__ import annotations

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict


class RslVecEnv(VecEnv):
    """Observations as a TensorDict of the env's groups; ``extras['time_outs']`` marks truncations
    (bootstrapped by PPO), ``extras['final_obs']`` the observations before the automatic reset
    (when the env was made with ``final_obs=True``; rsl-rl's SAC needs them), ``extras['log']`` carries per-episode term statistics,
    ``extras['episode_kind']`` is True where the step belonged to a recovery episode (before its reset)."""

    def __init__(self, env, device: str = "cpu", cfg: dict | None = None) -> None:
        self.env = env
        self.num_envs = env.num_envs
        self.num_actions = env.num_actions
        self.max_episode_length = env.max_episode_steps
        self.device = torch.device(device)
        self.cfg = cfg or {}
        self.step_dt = env.dt

    @property
    def unwrapped(self):  # rsl-rl extensions look here
        return self

    @property
    def episode_length_buf(self) -> torch.Tensor:
        return torch.as_tensor(self.env.state.episode_step, device=self.device)

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        # rsl-rl's init_at_random_ep_len spreads the first time-outs over an episode
        steps = value.detach().to(torch.int64) % self.env.max_episode_steps
        self.env.state.episode_step = steps.cpu().numpy() if self.env.xp is np else self.env.sim.to_device(steps)

    def _obs(self, obs: dict[str, np.ndarray]) -> TensorDict:
        return TensorDict({k: torch.as_tensor(v, device=self.device) for k, v in obs.items()}, batch_size=[self.num_envs])

    def get_observations(self) -> TensorDict:
        return self._obs(self.env.obs)

    def step(self, actions: torch.Tensor):
        a = actions.detach()  # the MuJoCo Warp backend takes tensors on its device; CPU MuJoCo numpy
        kind = torch.as_tensor(self.env.state.recovery_episode, device=self.device).clone()  # before the step's resets
        res = self.env.step(a.cpu().numpy().astype(np.float64) if self.env.xp is np else a)
        done = res.terminated | res.truncated
        extras = {"time_outs": torch.as_tensor(res.truncated, device=self.device), "episode_kind": kind}
        if "final_obs" in res.info:  # rows of done environments: the observation before the reset
            extras["final_obs"] = self._obs(res.info["final_obs"])
        if "log" in res.info:
            extras["log"] = dict(res.info["log"])
        extras.setdefault("log", {})["Sim/nonfinite_resets_total"] = float(self.env.nonfinite_resets)
        return (self._obs(res.obs), torch.as_tensor(res.reward, dtype=torch.float32, device=self.device),
                torch.as_tensor(done, device=self.device), extras)

    def close(self) -> None:
        self.env.close()
