"""gymnasium environments on the supertwist plant: ``HoverEnv`` and ``WaypointEnv``,
registered as ``supertwist/Hover-v0`` and ``supertwist/Waypoint-v0`` (importing this module,
or ``gymnasium.make`` through the package's ``gymnasium.envs`` entry point, registers them).

Both environments fly the scenario's plant (Table I quadrotor, motor dynamics, drag, its wind
and sensors) with a policy in place of the flight modes:

- **observation** (float32, 15 values): the controller's estimate, position (m), velocity
  (m/s), Euler angles (rad), Euler-angle rates (rad/s), world ENU, then the target minus the
  estimated position (m);
- **action** (float32 in [-1, 1]^4), chosen by ``action=``:

  - ``"rotor"``: normalised rotor-speed commands; 0 is the hover speed, +1 omega_max and -1
    omega_min (piecewise linear), rotor numbering of ``docs/conventions.md``;
  - ``"attitude"``: roll and pitch references (times the tilt limit, 35 deg), a yaw reference
    (times pi rad) and a thrust offset (times half the hover thrust m g, N), executed by the
    controller's shared stack (the paper's attitude STA, eq. 9-18, and the mixer);

  an action is held for ``control_every`` plant steps (default 10: 100 Hz at dt = 1 ms);
- **termination**: the run's status is a failure (``crashed``, ``diverged``, ``flyaway``) or
  the vehicle is more than ``max_distance_m`` (default 5 m) from its target (``out_of_bounds``);
  ``WaypointEnv`` also terminates when its last waypoint is reached; **truncation**: the
  episode's duration (``episode_s``, default 10 s) is over (status ``completed``);
- **seeding**: ``reset(seed=...)`` seeds ``self.np_random`` (gymnasium), from which each
  episode draws its start, its targets and the seed of the scenario's sensor noise; the same
  seed gives the same episode.

The ``info`` dict carries ``status`` (the run status, or ``out_of_bounds``), ``distance_m``
(true distance to the target) and ``t_s``.
"""

from __future__ import annotations

import math
from typing import Any, Optional

import gymnasium
import numpy as np
from gymnasium import spaces

import supertwist

__all__ = ["HoverEnv", "WaypointEnv", "register_envs", "FAILURE_PENALTY"]

#: Reward of the step that ends an episode by a failure (crash, divergence, flyaway, out of
#: bounds).
FAILURE_PENALTY = -10.0
#: Tilt limit of the attitude action, rad (PX4's MPC_MAN_TILT_MAX, 35 deg, as the controller).
TILT_MAX_RAD = math.radians(35.0)
_FAILED = frozenset({"crashed", "diverged", "flyaway", "io_error", "invalid"})


class _SupertwistEnv(gymnasium.Env):
    metadata = {"render_modes": []}

    def __init__(self, scenario: supertwist.ScenarioLike = None, *, action: str = "rotor",
                 control_every: int = 10, episode_s: float = 10.0,
                 max_distance_m: float = 5.0, render_mode: Optional[str] = None):
        if action not in ("rotor", "attitude"):
            raise ValueError(f"action must be 'rotor' or 'attitude', got {action!r}")
        if control_every < 1:
            raise ValueError(f"control_every must be at least 1, got {control_every}")
        if render_mode is not None:
            raise ValueError("supertwist environments do not render (render_mode=None)")
        self.render_mode = None
        self.scenario = supertwist.Scenario(scenario if scenario is not None else {})
        self.action_kind = action
        self.control_every = int(control_every)
        self.episode_s = float(episode_s)
        self.max_distance_m = float(max_distance_m)
        d = self.scenario.to_dict()
        v = d["vehicle"]
        self._hover_w = self.scenario.hover_rotor_speed
        self._w_min, self._w_max = self.scenario.rotor_speed_range
        self._hover_thrust_n = v["mass"] * v["gravity"]
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(15,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self.sim: Optional[supertwist.Simulation] = None
        self.target = np.zeros(3)

    # -- helpers -------------------------------------------------------------------------

    def _start(self, position) -> None:
        seed = int(self.np_random.integers(0, 2**63 - 1))
        self.sim = supertwist.Simulation(self.scenario, seed=seed,
                                         initial_position=[float(x) for x in position],
                                         duration_s=self.episode_s)

    def _obs(self) -> np.ndarray:
        e = self.sim.estimate_array
        o = np.empty(15, dtype=np.float32)
        o[:12] = e[:12]
        o[12:] = self.target - e[:3]
        return o

    def _rotor(self, a: np.ndarray) -> list[float]:
        up = self._w_max - self._hover_w
        down = self._hover_w - self._w_min
        return [float(self._hover_w + (x * up if x > 0 else x * down)) for x in a]

    def _act(self, action) -> Optional[str]:
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(4), -1.0, 1.0)
        if self.action_kind == "rotor":
            return self.sim.step_with_rotor_commands(self._rotor(a), self.control_every)
        self.sim.set_attitude_setpoint(a[0] * TILT_MAX_RAD, a[1] * TILT_MAX_RAD,
                                       a[2] * math.pi, a[3] * 0.5 * self._hover_thrust_n)
        return self.sim.step(self.control_every)

    def _distance(self) -> float:
        return float(np.linalg.norm(self.sim.state_array[:3] - self.target))

    def _outcome(self, status: Optional[str]) -> tuple[bool, bool, str]:
        """(terminated by failure, truncated, status name)."""
        if status in _FAILED:
            return True, False, status
        if self._distance() > self.max_distance_m:
            return True, False, "out_of_bounds"
        if status == "completed":
            return False, True, status
        return False, False, "running"

    def _info(self, status: str) -> dict[str, Any]:
        return {"status": status, "distance_m": self._distance(), "t_s": self.sim.t}


class HoverEnv(_SupertwistEnv):
    """Hold a hover point: the episode starts hovering within +-0.5 m (per axis, drawn from
    ``np_random``) of ``target`` (default (0, 0, 2) m ENU).

    Reward per step (true state): ``1 - d/max_distance_m - 0.1 min(|v|, 1)``, d the distance to
    the target (m) and v the velocity (m/s): at most 1, for holding still on the target; a
    failure ends the episode with ``FAILURE_PENALTY`` (-10).
    """

    def __init__(self, scenario: supertwist.ScenarioLike = None, *,
                 target=(0.0, 0.0, 2.0), **kwargs):
        super().__init__(scenario, **kwargs)
        self.hover_target = np.asarray(target, dtype=np.float64).reshape(3)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        self.target = self.hover_target.copy()
        start = self.target + self.np_random.uniform(-0.5, 0.5, size=3)
        start[2] = max(start[2], 0.5)
        self._start(start)
        return self._obs(), self._info("running")

    def step(self, action):
        status = self._act(action)
        terminated, truncated, name = self._outcome(status)
        if terminated:
            reward = FAILURE_PENALTY
        else:
            v = float(np.linalg.norm(self.sim.state_array[3:6]))
            reward = 1.0 - self._distance() / self.max_distance_m - 0.1 * min(v, 1.0)
        return self._obs(), float(reward), terminated, truncated, self._info(name)


class WaypointEnv(_SupertwistEnv):
    """Fly through ``n_waypoints`` waypoints (default 3), each drawn from ``np_random`` in the box
    x, y in [-3, 3] m, z in [1, 4] m ENU, starting hovering at (0, 0, 2) m. A waypoint is reached
    within ``acceptance_radius_m`` (default 0.5 m); the target of the observation is the current
    waypoint, and ``max_distance_m`` (default 10 m) bounds the distance to it.

    Reward per step: the progress toward the current waypoint (the decrease of the true
    distance, m), plus 10 for each waypoint reached; a failure ends the episode with
    ``FAILURE_PENALTY``. Reaching the last waypoint terminates the episode (``info["status"]``
    ``"done"``).
    """

    def __init__(self, scenario: supertwist.ScenarioLike = None, *, n_waypoints: int = 3,
                 acceptance_radius_m: float = 0.5, max_distance_m: float = 10.0,
                 episode_s: float = 20.0, **kwargs):
        super().__init__(scenario, max_distance_m=max_distance_m, episode_s=episode_s, **kwargs)
        if n_waypoints < 1:
            raise ValueError(f"n_waypoints must be at least 1, got {n_waypoints}")
        self.n_waypoints = int(n_waypoints)
        self.acceptance_radius_m = float(acceptance_radius_m)
        self.waypoints = np.zeros((self.n_waypoints, 3))
        self.index = 0

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        lo, hi = np.array([-3.0, -3.0, 1.0]), np.array([3.0, 3.0, 4.0])
        self.waypoints = self.np_random.uniform(lo, hi, size=(self.n_waypoints, 3))
        self.index = 0
        self.target = self.waypoints[0].copy()
        self._start([0.0, 0.0, 2.0])
        self._last_distance = self._distance()
        info = self._info("running")
        info["waypoint_index"] = 0
        return self._obs(), info

    def step(self, action):
        status = self._act(action)
        terminated, truncated, name = self._outcome(status)
        if terminated:
            reward = FAILURE_PENALTY
        else:
            d = self._distance()
            reward = self._last_distance - d
            if d < self.acceptance_radius_m:
                reward += 10.0
                self.index += 1
                if self.index == self.n_waypoints:
                    terminated, truncated, name = True, False, "done"
                else:
                    self.target = self.waypoints[self.index].copy()
            self._last_distance = self._distance()
        info = self._info(name)
        info["waypoint_index"] = self.index
        return self._obs(), float(reward), terminated, truncated, info


def register_envs() -> None:
    """Registers ``supertwist/Hover-v0`` and ``supertwist/Waypoint-v0`` with gymnasium (also
    called by gymnasium's plugin loader through the ``gymnasium.envs`` entry point)."""
    for name, entry in (("supertwist/Hover-v0", "supertwist.gym:HoverEnv"),
                        ("supertwist/Waypoint-v0", "supertwist.gym:WaypointEnv")):
        if name not in gymnasium.registry:
            gymnasium.register(id=name, entry_point=entry)


register_envs()
