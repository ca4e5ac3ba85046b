"""Gymnasium environments on dynasim (needs `gymnasium`; importing this module registers them).

    import gymnasium, dynasim.gym
    env = gymnasium.make("dynasim/DepthHeading-v0")
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Every environment acts on the fins with actions in [-1, 1] (a fraction of the fins' limit,
the vehicle's own sign convention: +1 is the fins' positive angle), one action per control
period; observations are float32 in physical units (m, rad, m/s, rad/s) as each class's
docstring lists. Resets are seeded through `reset(seed=...)`: the same seed, the same episode,
bit for bit. `render_mode="rgb_array"` draws frames with dynasim's offscreen renderer (a
graphics adapter: Mesa's lavapipe or llvmpipe where there is no GPU); Recovery also has
`plan_view()`, a numpy picture of the approach that needs none.
"""

from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Tuple

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

import dynasim

__all__ = [
    "DepthHeadingEnv",
    "DepthHeadingVectorEnv",
    "PathFollowingEnv",
    "PathFollowingVectorEnv",
    "RecoveryEnv",
    "RecoveryVectorEnv",
    "register",
]


#: Bounds of the observations where nothing tighter holds: speeds (m/s) and body rates (rad/s)
#: as the step guard bounds them (a step past either ends the episode), angles (rad), and a
#: distance (m) no run of the environments' length can pass at the guard's speed.
_MPS, _RADPS, _RAD = 50.0, 20.0, math.pi
_M = 50.0 * 300.0 + 100.0


def _sq(x):
    """x squared as one product (Python's `x ** 2` goes through pow(), which may differ from it
    in the last bit): the single and the vector environments square alike."""
    return x * x


def _depth_heading_space(control_period_s: float) -> spaces.Box:
    """DepthHeading's observations: the depth error ends the episode past 50 m, so it stays
    within 50 m and one control period's travel at the guard's speed; heading error and roll
    within pi, pitch within pi/2."""
    e_z = 50.0 + _MPS * control_period_s
    return _box(e_z, _RAD, _RAD, _RAD / 2.0, _MPS, _MPS, _MPS, _RADPS, _RADPS)


def _targets(options: Optional[dict], n: int, depth: np.ndarray, heading: np.ndarray) -> None:
    """`reset(options=...)`'s targets over the drawn ones: `target_depth_m` (5 to 30 m is
    what is drawn) and `target_heading_rad`, each a number or one per environment."""
    for key, out in (("target_depth_m", depth), ("target_heading_rad", heading)):
        if options and key in options:
            v = np.broadcast_to(np.asarray(options[key], dtype=np.float64), (n,))
            if not np.all(np.isfinite(v)):
                raise dynasim.InputError(f"reset: options: {key}: expected finite numbers")
            out[:] = v


#: The initial-state fields `reset(options={"initial": {...}})` may set, with DepthHeading's.
_DEPTH_HEADING_INITIAL = {"z_m": 10.0, "yaw_deg": 0.0, "u_mps": 1.5}


def _initial(options: Optional[dict], rpm: float) -> Dict[str, Any]:
    initial = dict(_DEPTH_HEADING_INITIAL)
    extra = (options or {}).get("initial") or {}
    unknown = set(extra) - {"x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg", "u_mps"}
    if unknown:
        raise dynasim.InputError(
            f"reset: options: initial: unknown {', '.join(sorted(unknown))}: expected x_m, y_m, "
            "z_m, roll_deg, pitch_deg, yaw_deg, u_mps"
        )
    initial.update({k: float(v) for k, v in extra.items()})
    initial["rpm"] = rpm
    return initial


def _box(*highs: float) -> spaces.Box:
    high = np.array(highs, dtype=np.float32)
    return spaces.Box(-high, high, dtype=np.float32)


def _wrap(a: float) -> float:
    """An angle wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _fin_timing(env: Any, vehicle: str, rpm: float, control_period_s: float, max_time_s: float,
                dt_s: float) -> None:
    """The fin environments' common settings: vehicle, screw rpm, the physics step, the
    control period (whole steps of it) and the episode's length."""
    env.vehicle = vehicle
    env.rpm = float(rpm)
    env.dt_s = float(dt_s)
    env.steps_per_action = max(1, round(control_period_s / dt_s))
    env.control_period_s = env.steps_per_action * env.dt_s
    env.max_time_s = float(max_time_s)


def _fin_scenario(env: Any, initial: Dict[str, Any]) -> "dynasim.Scenario":
    """The scenario a fin environment's episodes start from (nothing random in it)."""
    return dynasim.Scenario.build(
        vehicle=env.vehicle,
        duration_s=env.max_time_s,
        dt_s=env.dt_s,
        seed=0,
        initial=initial,
    )


class _FinEnv(gymnasium.Env):
    """Common ground: a dynasim Session of one vehicle stepped `control_period_s` at a time,
    the fins (rudder, stern planes) from the action, the main screws at a fixed rpm."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        vehicle: str,
        rpm: float,
        control_period_s: float,
        max_time_s: float,
        render_mode: Optional[str],
        dt_s: float = 0.01,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise dynasim.InputError(
                f"render_mode: expected None or 'rgb_array', got {render_mode!r}"
            )
        self.render_mode = render_mode
        _fin_timing(self, vehicle, rpm, control_period_s, max_time_s, dt_s)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.sim: Optional[dynasim.Session] = None
        #: Scenarios built for the starts seen so far (at most 64), by their initial fields.
        self._scenarios: Dict[Any, "dynasim.Scenario"] = {}
        self._fin_limits: Tuple[float, float] = (0.0, 0.0)

    def _start(self, initial: Dict[str, Any], seed: int) -> None:
        # The scenario has nothing random in it (no current, no sensor noise), so one built
        # for these initial fields serves every episode that starts from them: a reset costs
        # a new session, not a new scenario (`seed` is kept for the day one is random).
        key = tuple(sorted(initial.items()))
        cache = self._scenarios
        scenario = cache.get(key)
        if scenario is None:
            scenario = _fin_scenario(self, initial)
            if len(cache) < 64:
                cache[key] = scenario
        self.sim = dynasim.Session(scenario, endless=True)
        lim = self.sim.actuator_limits
        rudder = self.sim.groups.get("rudder", [])
        plane = self.sim.groups.get("stern_plane", [])
        if not rudder or not plane:
            raise dynasim.InputError(
                f"vehicle {self.vehicle}: the environment needs rudder and stern_plane groups"
            )
        self._fin_limits = (lim[rudder[0]][1], lim[plane[0]][1])
        self.sim.command(rpm=self.rpm)

    def _act(self, action: np.ndarray) -> None:
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        assert self.sim is not None
        self.sim.command(
            rudder_rad=float(a[0]) * self._fin_limits[0],
            stern_plane_rad=float(a[1]) * self._fin_limits[1],
        )
        self.sim.step(self.steps_per_action)

    def render(self) -> Optional[np.ndarray]:
        if self.render_mode != "rgb_array" or self.sim is None:
            return None
        return self.sim.render(480, 270, "follow", "dist=4")

    def close(self) -> None:
        self.sim = None


class DepthHeadingEnv(_FinEnv):
    """Hold a depth and a heading: the vehicle (REMUS 100 by default) starts at 10 m depth,
    heading north at 1.5 m/s, its screw at 1500 rpm; each reset draws a target depth from 5 to
    30 m and a target heading from -180 to 180 degrees.

    Action (2,): rudder and stern planes, fractions of the fins' limit.
    Observation (9,), float32: depth error z - z_target (m), heading error psi - psi_target
    wrapped to [-pi, pi) (rad), roll, pitch (rad), u, v, w (m/s), q, r (rad/s).
    Reward: -(e_z / 10 m)^2 - (e_psi / pi)^2 - 0.01 |a|^2 per control period (0.1 s).
    Ends: terminated if the depth error passes 50 m or the guard stops a step; truncated after
    `max_time_s` (60 s).
    `reset(options=...)`: `target_depth_m`, `target_heading_rad` (instead of the drawn ones),
    `initial` (a dict of x_m, y_m, z_m, roll_deg, pitch_deg, yaw_deg, u_mps over the start
    above). The observation space's bounds hold: the depth error within 50 m plus one control
    period at the guard's 50 m/s, angles within pi (pitch pi/2), speeds within the guard's
    50 m/s, rates within its 20 rad/s.
    """

    def __init__(
        self,
        vehicle: str = "remus100",
        rpm: float = 1500.0,
        control_period_s: float = 0.1,
        max_time_s: float = 60.0,
        render_mode: Optional[str] = None,
    ):
        super().__init__(vehicle, rpm, control_period_s, max_time_s, render_mode)
        self.observation_space = _depth_heading_space(self.control_period_s)
        self.target_depth_m = 10.0
        self.target_heading_rad = 0.0

    def _obs(self) -> np.ndarray:
        assert self.sim is not None
        s = self.sim.state
        roll, pitch, yaw = s.attitude_rad
        u, v, w = s.velocity_body_mps
        _, q, r = s.rates_body_radps
        return np.array(
            [
                s.position_ned_m[2] - self.target_depth_m,
                _wrap(yaw - self.target_heading_rad),
                roll,
                pitch,
                u,
                v,
                w,
                q,
                r,
            ],
            dtype=np.float32,
        )

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        depth = np.array([self.np_random.uniform(5.0, 30.0)])
        heading = np.array([self.np_random.uniform(-math.pi, math.pi)])
        _targets(options, 1, depth, heading)
        self.target_depth_m, self.target_heading_rad = float(depth[0]), float(heading[0])
        self._start(_initial(options, self.rpm), int(self.np_random.integers(0, 2**31)))
        return self._obs(), {"target_depth_m": self.target_depth_m,
                             "target_heading_rad": self.target_heading_rad}

    def step(self, action):
        a = np.asarray(action, dtype=np.float64)
        try:
            self._act(a)
        except dynasim.SimulationError as e:
            return self._obs(), -100.0, True, False, {"error": str(e)}
        obs = self._obs()
        e_z, e_psi = float(obs[0]), float(obs[1])
        reward = -_sq(e_z / 10.0) - _sq(e_psi / math.pi) - 0.01 * float(np.sum(a * a))
        assert self.sim is not None
        terminated = abs(e_z) > 50.0
        truncated = self.sim.t_s >= self.max_time_s - 1e-9
        return obs, reward, terminated, truncated, {"t_s": self.sim.t_s}


def _vector_seeds(seed: Optional[Any], n: int) -> List[Optional[int]]:
    """A vector env's `reset(seed=...)` for each of its `n` environments: s + i for an int s
    (as Gymnasium's vector envs seed), or one each."""
    if seed is None:
        return [None] * n
    if isinstance(seed, int):
        return [seed + i for i in range(n)]
    seeds = list(seed)
    if len(seeds) != n:
        raise dynasim.InputError(f"reset: seed: expected an int or {n} seeds, got {len(seeds)}")
    return seeds


class _FinVectorEnv(VectorEnv):
    """Common ground of the fin environments' native vector envs: one `dynasim.VectorSession`
    of `num_envs` runs, the fins from the actions, per-environment generators seeded as
    Gymnasium's vector API seeds (s + i), NEXT_STEP autoreset, and a run the guard stops
    ending its episode as the single environment ends it (reward -100, terminated)."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def _setup(self, num_envs, vehicle, rpm, control_period_s, max_time_s, max_episode_steps,
               dt_s, observation_space, start: Dict[str, Any]) -> None:
        if int(num_envs) < 1:
            raise dynasim.InputError(f"num_envs: expected at least 1, got {num_envs}")
        n = self.num_envs = int(num_envs)
        _fin_timing(self, vehicle, rpm, control_period_s, max_time_s, dt_s)
        self.max_episode_steps = max_episode_steps
        self.render_mode = None
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.single_observation_space = observation_space
        self.action_space = batch_space(self.single_action_space, n)
        self.observation_space = batch_space(self.single_observation_space, n)
        self._scenario = _fin_scenario(self, start)
        self.sim = dynasim.VectorSession([self._scenario] * n, endless=True)
        groups, acts = self.sim.groups[0], self.sim.actuators[0]
        if not groups.get("rudder") or not groups.get("stern_plane"):
            raise dynasim.InputError(
                f"vehicle {vehicle}: the environment needs rudder and stern_plane groups"
            )
        self._limits = np.array(
            [acts[groups["rudder"][0]][2], acts[groups["stern_plane"][0]][2]]
        )
        self._rngs: List[Optional[np.random.Generator]] = [None] * n
        self._steps = np.zeros(n, dtype=np.int64)
        self._autoreset = np.zeros(n, dtype=bool)
        self._states = np.empty((n, len(dynasim.VectorSession.STATE_COLUMNS)))
        self._groups = ["rudder", "stern_plane"]

    def _rng(self, i: int, seed: Optional[int]) -> np.random.Generator:
        """Env i's generator: seeded anew by `seed`, else the one it has."""
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)
        rng = self._rngs[i]
        assert rng is not None
        return rng

    def _drive(self, actions) -> Tuple[np.ndarray, int]:
        """The fins from the actions, one control period of every run (into `_states`);
        returns the actions (float64) and how many runs the guard has stopped."""
        a = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, 2)
        fins = np.clip(a, -1.0, 1.0) * self._limits
        raw, stopped = self.sim._v.drive(self._groups, fins.tobytes(), self.steps_per_action)
        np.copyto(self._states, np.frombuffer(raw, dtype=np.float64).reshape(self.num_envs, -1))
        self._steps += 1
        return a, stopped

    def _finish(self, obs, rewards, terminated, truncated, info, stopped, resetting):
        """The step's end: stopped runs end their episodes, resetting envs report their new
        episode's start, the next step's autoresets."""
        if self.max_episode_steps is not None:
            truncated |= self._steps >= self.max_episode_steps
        if stopped:
            errors = self.sim._v.errors()
            failed = [i for i, e in enumerate(errors) if e is not None and not resetting[i]]
            if failed:
                info["error"] = np.array([e or "" for e in errors], dtype=object)
                info["_error"] = np.array([e is not None for e in errors])
                rewards[failed] = -100.0
                terminated[failed] = True
                truncated[failed] = False
        rewards[resetting] = 0.0
        terminated[resetting] = False
        truncated[resetting] = False
        self._autoreset = terminated | truncated
        return obs.copy(), rewards, terminated, truncated, info

    def close_extras(self, **kwargs: Any) -> None:
        self.sim = None  # type: ignore[assignment]


class DepthHeadingVectorEnv(_FinVectorEnv):
    """`num_envs` DepthHeading-v0 environments stepped together in Rust (one
    `dynasim.VectorSession`; the physics of the whole batch runs across the cores with the GIL
    released), observations, rewards, terminations and truncations computed for the batch at
    once with numpy into arrays the environment keeps. Environment i after `reset(seed=s)` is
    `DepthHeading-v0` after `reset(seed=s + i)`, bit for bit, under the same actions
    (`gymnasium.make_vec("dynasim/DepthHeading-v0", num_envs=64,
    vectorization_mode="vector_entry_point")`).

    Autoreset as Gymnasium's vector API has it by default (`AutoresetMode.NEXT_STEP`): the step
    after an environment's episode ends resets it (its action is ignored; reward 0, not
    terminated or truncated) and returns the new episode's first observation. A reset reuses
    the environment's run (its scenario is built once), so it costs a restart, not a new
    session (an environment reset by autoreset starts from where `reset(options=...)` last
    put it). `reset(options=...)` as DepthHeading-v0's, `target_depth_m` and
    `target_heading_rad` a number or one per environment. `info["t_s"]` holds each
    environment's time.
    """

    def __init__(
        self,
        num_envs: int = 1,
        vehicle: str = "remus100",
        rpm: float = 1500.0,
        control_period_s: float = 0.1,
        max_time_s: float = 60.0,
        max_episode_steps: Optional[int] = None,
        dt_s: float = 0.01,
    ):
        self._setup(num_envs, vehicle, rpm, control_period_s, max_time_s, max_episode_steps,
                    dt_s, _depth_heading_space(control_period_s), _initial(None, rpm))
        self._initial = [self._scenario] * self.num_envs
        self.target_depth_m = np.full(self.num_envs, 10.0)
        self.target_heading_rad = np.zeros(self.num_envs)
        self._obs = np.empty((self.num_envs, 9), dtype=np.float32)
        c = dynasim.VectorSession.column
        self._cols = [c(n) for n in ("z", "yaw", "roll", "pitch", "u", "v", "w", "q", "r")]
        self._t = c("t_s")

    def _reset_one(self, i: int, seed: Optional[int], scenario: Any = None) -> None:
        """Env i's new episode: DepthHeadingEnv.reset's draws from env i's generator, its run
        restarted (from `scenario` when given: a new start)."""
        rng = self._rng(i, seed)
        self.target_depth_m[i] = float(rng.uniform(5.0, 30.0))
        self.target_heading_rad[i] = float(rng.uniform(-math.pi, math.pi))
        # DepthHeadingEnv draws its scenario's seed next; the scenario has nothing random, so
        # the draw only keeps the two generators in step.
        rng.integers(0, 2**31)
        if scenario is not None and scenario is not self._initial[i]:
            self._initial[i] = scenario
            self.sim._v.restart(i, scenario)
        else:
            self.sim._v.restart(i, None)
        self._steps[i] = 0

    def _observe(self) -> np.ndarray:
        s = self._states
        obs = self._obs
        obs[:] = s[:, self._cols]  # z, yaw, roll, pitch, u, v, w, q, r
        obs[:, 0] = s[:, self._cols[0]] - self.target_depth_m
        obs[:, 1] = (s[:, self._cols[1]] - self.target_heading_rad + math.pi) % (
            2.0 * math.pi
        ) - math.pi
        return obs

    def reset(self, *, seed: Optional[Any] = None, options: Optional[dict] = None):
        seeds = _vector_seeds(seed, self.num_envs)
        scenario = None
        if options and options.get("initial"):
            scenario = _fin_scenario(self, _initial(options, self.rpm))
        elif any(s is not self._scenario for s in self._initial):
            scenario = self._scenario
        for i, si in enumerate(seeds):
            self._reset_one(i, si, scenario)
        _targets(options, self.num_envs, self.target_depth_m, self.target_heading_rad)
        self._autoreset[:] = False
        self.sim.states(self._states)
        return self._observe().copy(), {
            "target_depth_m": self.target_depth_m.copy(),
            "target_heading_rad": self.target_heading_rad.copy(),
        }

    def step(self, actions):
        a, stopped = self._drive(actions)
        resetting = self._autoreset
        if resetting.any():
            for i in np.flatnonzero(resetting):
                self._reset_one(int(i), None)
            self.sim.states(self._states)  # the restarted runs' states are new
        obs = self._observe()
        e_z = obs[:, 0].astype(np.float64)
        e_psi = obs[:, 1].astype(np.float64)
        rewards = -_sq(e_z / 10.0) - _sq(e_psi / math.pi) - 0.01 * np.einsum("ij,ij->i", a, a)
        terminated = np.abs(e_z) > 50.0
        t = self._states[:, self._t].copy()
        truncated = t >= self.max_time_s - 1e-9
        info: Dict[str, Any] = {"t_s": t}
        return self._finish(obs, rewards, terminated, truncated, info, stopped, resetting)


class PathFollowingEnv(_FinEnv):
    """Follow a path of straight legs at depth: each reset draws four waypoints ahead of the
    start (legs of 40 to 80 m, turns up to 60 degrees each way) at one depth from 5 to 20 m;
    the vehicle (REMUS 100 by default) starts at the first, at 1.5 m/s, 1500 rpm, heading along
    the first leg. A leg is done when the vehicle passes the plane square to it at its end.

    Action (2,): rudder and stern planes, fractions of the fins' limit.
    Observation (10,), float32: cross-track error (m, positive to starboard of the leg),
    heading error to the leg's direction (rad), depth error (m), distance along the leg to its
    end (m), roll, pitch (rad), u, v (m/s), q, r (rad/s).
    Reward: progress along the path (m) / 10 - (e_cross / 10 m)^2 - (e_z / 5 m)^2 per control
    period (0.1 s), +10 at the last waypoint.
    Ends: terminated at the last waypoint, or when the cross-track error passes 50 m;
    truncated after `max_time_s` (300 s).
    """

    def __init__(
        self,
        vehicle: str = "remus100",
        rpm: float = 1500.0,
        control_period_s: float = 0.1,
        max_time_s: float = 300.0,
        render_mode: Optional[str] = None,
    ):
        super().__init__(vehicle, rpm, control_period_s, max_time_s, render_mode)
        self.observation_space = _box(_M, _RAD, _M, _M, _RAD, _RAD, _MPS, _MPS, _RADPS, _RADPS)
        self.waypoints = np.zeros((4, 3))
        self.leg = 0

    def _leg_errors(self) -> Tuple[float, float, float, float]:
        assert self.sim is not None
        s = self.sim.state
        return _leg_errors(
            self.waypoints[self.leg],
            self._legs[1][self.leg],
            float(self._legs[2][self.leg]),
            float(s.position_ned_m[0]),
            float(s.position_ned_m[1]),
            float(s.attitude_rad[2]),
        ) + (float(self._legs[0][self.leg]),)

    def _obs(self) -> np.ndarray:
        assert self.sim is not None
        s = self.sim.state
        cross, heading_err, along, length = self._leg_errors()
        return np.array(
            [
                cross,
                heading_err,
                s.position_ned_m[2] - self.waypoints[self.leg][2],
                length - along,
                s.attitude_rad[0],
                s.attitude_rad[1],
                s.velocity_body_mps[0],
                s.velocity_body_mps[1],
                s.rates_body_radps[1],
                s.rates_body_radps[2],
            ],
            dtype=np.float32,
        )

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        depth, self.waypoints = _draw_path(self.np_random)
        self._legs = _legs(self.waypoints)
        self.leg = 0
        self._start(_path_start(depth, self.rpm), int(self.np_random.integers(0, 2**31)))
        return self._obs(), {"waypoints_ned_m": self.waypoints.copy()}

    def _path_progress(self) -> float:
        _, _, along, length = self._leg_errors()
        return float(self._legs[3][self.leg]) + min(along, length)

    def step(self, action):
        a = np.asarray(action, dtype=np.float64)
        before = self._path_progress()
        try:
            self._act(a)
        except dynasim.SimulationError as e:
            return self._obs(), -100.0, True, False, {"error": str(e)}
        arrived = False
        while True:
            _, _, along, length = self._leg_errors()
            if along < length:
                break
            if self.leg + 2 >= len(self.waypoints):
                arrived = True
                break
            self.leg += 1
        obs = self._obs()
        reward = (self._path_progress() - before) / 10.0
        reward -= _sq(float(obs[0]) / 10.0) + _sq(float(obs[2]) / 5.0)
        if arrived:
            reward += 10.0
        assert self.sim is not None
        terminated = arrived or abs(float(obs[0])) > 50.0
        truncated = (not terminated) and self.sim.t_s >= self.max_time_s - 1e-9
        return obs, reward, terminated, truncated, {"leg": self.leg, "t_s": self.sim.t_s}


def _draw_path(rng: np.random.Generator) -> Tuple[float, np.ndarray]:
    """PathFollowing's path: a depth from 5 to 20 m, then three legs of 40 to 80 m from the
    origin, heading north first and turning up to 60 degrees each way at each waypoint."""
    depth = float(rng.uniform(5.0, 20.0))
    heading = 0.0
    p = np.array([0.0, 0.0, depth])
    points = [p.copy()]
    for _ in range(3):
        length = float(rng.uniform(40.0, 80.0))
        p = p + length * np.array([math.cos(heading), math.sin(heading), 0.0])
        points.append(p.copy())
        heading += float(rng.uniform(-math.pi / 3, math.pi / 3))
    return depth, np.array(points)


def _path_start(depth: float, rpm: float) -> Dict[str, Any]:
    return {"x_m": 0.0, "y_m": 0.0, "z_m": depth, "yaw_deg": 0.0, "u_mps": 1.5, "rpm": rpm}


def _legs(points: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Each leg's length (m), unit direction (north, east) and direction (rad), and the path's
    length before each leg (m; one more: the whole path's)."""
    lengths, units, angles, before = [], [], [], [0.0]
    for a, b in zip(points[:-1], points[1:]):
        dx, dy = float(b[0] - a[0]), float(b[1] - a[1])
        length = math.hypot(dx, dy)
        tx, ty = dx / length, dy / length
        lengths.append(length)
        units.append((tx, ty))
        angles.append(math.atan2(ty, tx))
        before.append(before[-1] + length)
    return np.array(lengths), np.array(units), np.array(angles), np.array(before)


def _leg_errors(start, unit, angle, x, y, yaw):
    """Cross-track (m, positive to starboard), heading error (rad) and distance along a leg
    from `start` in direction `unit` (`angle`), for the vehicle at x, y heading `yaw`: numbers
    or arrays alike, the same arithmetic for both."""
    rx = x - start[..., 0]
    ry = y - start[..., 1]
    tx, ty = unit[..., 0], unit[..., 1]
    along = rx * tx + ry * ty
    cross = tx * ry - ty * rx
    heading_err = (yaw - angle + math.pi) % (2.0 * math.pi) - math.pi
    return cross, heading_err, along


class PathFollowingVectorEnv(_FinVectorEnv):
    """`num_envs` PathFollowing-v0 environments stepped together in Rust (one
    `dynasim.VectorSession`), the legs followed for the batch at once with numpy. Environment i
    after `reset(seed=s)` is `PathFollowing-v0` after `reset(seed=s + i)`, bit for bit, under
    the same actions; autoreset `NEXT_STEP`. Each new episode builds its start (the depth is
    drawn), so a reset costs a scenario and a run (about 0.4 ms), once per episode of up to
    3000 steps. `info["leg"]`, `info["t_s"]`: each environment's leg and time.
    """

    def __init__(
        self,
        num_envs: int = 1,
        vehicle: str = "remus100",
        rpm: float = 1500.0,
        control_period_s: float = 0.1,
        max_time_s: float = 300.0,
        max_episode_steps: Optional[int] = None,
        dt_s: float = 0.01,
    ):
        self._setup(num_envs, vehicle, rpm, control_period_s, max_time_s, max_episode_steps,
                    dt_s, _box(_M, _RAD, _M, _M, _RAD, _RAD, _MPS, _MPS, _RADPS, _RADPS),
                    _path_start(10.0, rpm))
        n = self.num_envs
        self.waypoints = np.zeros((n, 4, 3))
        self._lengths = np.ones((n, 3))
        self._units = np.zeros((n, 3, 2))
        self._angles = np.zeros((n, 3))
        self._before = np.zeros((n, 4))
        self.leg = np.zeros(n, dtype=np.int64)
        self._idx = np.arange(n)
        self._obs = np.empty((n, 10), dtype=np.float32)
        c = dynasim.VectorSession.column
        self._xyz = [c("x"), c("y"), c("z")]
        self._rest = [c(k) for k in ("roll", "pitch", "u", "v", "q", "r")]
        self._yaw, self._t = c("yaw"), c("t_s")

    def _reset_one(self, i: int, seed: Optional[int]) -> None:
        """Env i's new episode: PathFollowingEnv.reset's draws from env i's generator."""
        rng = self._rng(i, seed)
        depth, self.waypoints[i] = _draw_path(rng)
        legs = _legs(self.waypoints[i])
        self._lengths[i], self._units[i], self._angles[i], self._before[i] = legs
        rng.integers(0, 2**31)  # PathFollowingEnv's scenario seed (nothing random in it)
        self.sim._v.restart(i, _fin_scenario(self, _path_start(depth, self.rpm)))
        self.leg[i] = 0
        self._steps[i] = 0

    def _errors(self):
        s, i, leg = self._states, self._idx, self.leg
        cross, heading_err, along = _leg_errors(
            self.waypoints[i, leg],
            self._units[i, leg],
            self._angles[i, leg],
            s[:, self._xyz[0]],
            s[:, self._xyz[1]],
            s[:, self._yaw],
        )
        return cross, heading_err, along, self._lengths[i, leg]

    def _progress(self) -> np.ndarray:
        _, _, along, length = self._errors()
        return self._before[self._idx, self.leg] + np.minimum(along, length)

    def _observe(self) -> np.ndarray:
        s = self._states
        cross, heading_err, along, length = self._errors()
        obs = self._obs
        obs[:, 0] = cross
        obs[:, 1] = heading_err
        obs[:, 2] = s[:, self._xyz[2]] - self.waypoints[self._idx, self.leg, 2]
        obs[:, 3] = length - along
        obs[:, 4:] = s[:, self._rest]
        return obs

    def reset(self, *, seed: Optional[Any] = None, options: Optional[dict] = None):
        for i, si in enumerate(_vector_seeds(seed, self.num_envs)):
            self._reset_one(i, si)
        self._autoreset[:] = False
        self.sim.states(self._states)
        return self._observe().copy(), {"waypoints_ned_m": self.waypoints.copy()}

    def step(self, actions):
        before = self._progress()
        _, stopped = self._drive(actions)
        resetting = self._autoreset
        # The legs passed, as PathFollowingEnv.step goes on from leg to leg.
        arrived = np.zeros(self.num_envs, dtype=bool)
        for _ in range(3):
            _, _, along, length = self._errors()
            passed = (along >= length) & ~arrived
            last = self.leg + 2 >= 4
            arrived |= passed & last
            self.leg[passed & ~last] += 1
        if resetting.any():
            for i in np.flatnonzero(resetting):
                self._reset_one(int(i), None)
            self.sim.states(self._states)
        obs = self._observe()
        o0 = obs[:, 0].astype(np.float64)
        o2 = obs[:, 2].astype(np.float64)
        rewards = (self._progress() - before) / 10.0 - (_sq(o0 / 10.0) + _sq(o2 / 5.0))
        rewards[arrived] += 10.0
        terminated = arrived | (np.abs(o0) > 50.0)
        t = self._states[:, self._t].copy()
        truncated = ~terminated & (t >= self.max_time_s - 1e-9)
        info: Dict[str, Any] = {"leg": self.leg.copy(), "t_s": t}
        return self._finish(obs, rewards, terminated, truncated, info, stopped, resetting)


class RecoveryEnv(gymnasium.Env):
    """The REMUS 100 recovered into the cage of a moving platform (the recovery study): each
    reset draws the start from the study's start box (by default 100 to 300 m behind the
    recovery point, up to 120 m to the side, +-40 m in depth, +-30 degrees off, the platform at
    1 kn straight, the USBL fixing every 0.1 s) and plans the approach path; the agent steers
    the fins along it while the screw stays on the study's speed controller. Each step is one
    control period of the study (0.1 s).

    Action (2,): rudder and stern planes, fractions of the study's fin limit.
    Observation (15,), float32: the navigation estimate of the bow in the platform's frame
    x, y, z (m; x < 0 before the recovery point), the path errors e_h, e_z (m), xi_h, xi_z
    (rad), e_v (m/s), distance to the nearest plan point (m) (what the study's controllers see),
    then the true roll, pitch, yaw relative to the platform (rad), u (m/s), q, r (rad/s).
    Reward: -0.01 (e_h^2 + e_z^2) - 0.1 (xi_h^2 + xi_z^2) a step; at the end +100 for a
    recovery within the bounds (0.4 m, 10 degrees), 20 - 10 x the position error (m) for an
    arrival outside them, -100 for a forbidden zone, losing the path or the guard.
    Ends: terminated when the run ends (arrival, zone, lost); truncated at the study's time
    limit. `info["outcome"]` holds the study's judgement at the end.
    `study=`: another study file (its cell `cell`).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        study: Optional[str] = None,
        cell: int = 0,
        render_mode: Optional[str] = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise dynasim.InputError(
                f"render_mode: expected None or 'rgb_array', got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.study = study
        self.cell = cell
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_space = _box(
            _M, _M, _M, _M, _M, _RAD, _RAD, _MPS, _M, _RAD, _RAD, _RAD, _MPS, _RADPS, _RADPS
        )
        self.flight: Optional[dynasim._dynasim.RecoveryFlight] = None
        self._track: List[Tuple[float, float, float]] = []

    def _obs(self) -> np.ndarray:
        assert self.flight is not None
        return np.array(self.flight.observation(), dtype=np.float32)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        run_seed = int(self.np_random.integers(0, 2**63))
        self.flight = dynasim._dynasim.RecoveryFlight(
            run_seed, self.study, self.cell, self.render_mode == "rgb_array"
        )
        self._track = [tuple(self.flight.start_m)]
        outcome = self.flight.outcome()
        info: Dict[str, Any] = {"start_m": list(self.flight.start_m)}
        if outcome is not None:
            info["outcome"] = outcome
        return self._obs(), info

    def step(self, action):
        assert self.flight is not None
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        lim = self.flight.fin_limit_rad
        outcome = self.flight.advance(float(a[0]) * lim, float(a[1]) * lim)
        obs = self._obs()
        self._track.append((float(obs[0]), float(obs[1]), float(obs[2])))
        reward = float(_recovery_reward(obs))
        if outcome is None:
            return obs, reward, False, False, {"t_s": self.flight.t_s}
        extra, terminated, truncated = _recovery_end(outcome)
        reward += extra
        return obs, reward, terminated, truncated, {"t_s": self.flight.t_s, "outcome": outcome}

    def render(self) -> Optional[np.ndarray]:
        """The vehicle at the last control step by dynasim's offscreen renderer, (270, 480, 3)
        uint8: from behind and beside it, the plan carried into the world as it was tracked
        (magenta), the flown trail (orange), the cage and the platform's hull above it. Before
        the first step: the plan view (`plan_view`)."""
        if self.render_mode != "rgb_array" or self.flight is None:
            return None
        if len(self._track) < 2:
            return self.plan_view()
        data, w, h = self.flight.render(480, 270)
        return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 4)[:, :, :3].copy()

    def plan_view(self) -> Optional[np.ndarray]:
        """The approach in the platform's frame, x (along the platform's heading) to the right:
        a plan view (y, starboard, down the picture) above a side view (z, depth, down), each
        the whole approach on the left and the last 12 m before the recovery point on the
        right; the plan in grey, the estimated bow's track in orange with its present position
        as a dot, the cage's walls and front (the forbidden zones) in white. Drawn with numpy
        (no graphics adapter needed), (270, 480, 3) uint8."""
        if self.flight is None:
            return None
        w, h = 480, 270
        img = np.empty((h, w, 3), dtype=np.uint8)
        img[:] = (12, 40, 64)
        plan = np.array(self.flight.plan_points() or [self.flight.start_m])
        track = np.array(self._track)
        zones = self.flight.zones()
        half, split = h // 2, 2 * w // 3
        grey, orange, white = (150, 150, 150), (255, 140, 0), (255, 255, 255)

        def panel(left, top, width, height, axis, x_range, v_range):
            (x0, x1), (v0, v1) = x_range, v_range
            # One scale for both axes, so the picture is not stretched; centred.
            scale = min((width - 8) / (x1 - x0), (height - 8) / (v1 - v0))
            cx, cv = 0.5 * (x0 + x1), 0.5 * (v0 + v1)

            def px(points):
                xs = left + width / 2 + (points[:, 0] - cx) * scale
                ys = top + height / 2 + (points[:, axis] - cv) * scale
                return xs.astype(int), ys.astype(int)

            def dots(points, colour, r=1):
                xs, ys = px(points)
                for dx in range(-r + 1, r):
                    for dy in range(-r + 1, r):
                        ok = (xs + dx >= left) & (xs + dx < left + width)
                        ok &= (ys + dy >= top) & (ys + dy < top + height)
                        img[ys[ok] + dy, xs[ok] + dx] = colour

            def line(points, colour):
                if len(points) < 2:
                    dots(points, colour, 2)
                    return
                # Sample each segment at a pixel's spacing.
                seg = []
                for a, b in zip(points[:-1], points[1:]):
                    n = int(np.hypot(*(b - a)[[0, axis]]) * scale) + 2
                    seg.append(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a))
                dots(np.vstack(seg), colour, 2)

            for _, lo, hi in zones:
                lo, hi = np.array(lo), np.array(hi)
                corners = np.array([lo, lo, hi, hi, lo])
                corners[1, axis], corners[3, axis] = hi[axis], lo[axis]
                line(corners, white)
            line(plan, grey)
            line(track, orange)
            dots(track[-1:], orange, 4)

        every = np.vstack([plan, track, [[0.0, 0.0, 0.0]]])
        for axis, top in ((1, 0), (2, half)):
            x_range = (float(every[:, 0].min()) - 2.0, float(every[:, 0].max()) + 2.0)
            v_range = (float(every[:, axis].min()) - 2.0, float(every[:, axis].max()) + 2.0)
            panel(0, top, split, half, axis, x_range, v_range)
            panel(split, top, w - split, half, axis, (-12.0, 3.0), (-4.0, 4.0))
        img[half, :] = (90, 110, 130)
        img[:, split] = (90, 110, 130)
        return img

    def close(self) -> None:
        self.flight = None


def _recovery_reward(obs: np.ndarray) -> np.ndarray:
    """Recovery's reward a step for observations `obs` (float32, one row or many)."""
    o = np.asarray(obs[..., 3:7], dtype=np.float64)
    e_h, e_z, xi_h, xi_z = o[..., 0], o[..., 1], o[..., 2], o[..., 3]
    return -0.01 * (e_h * e_h + e_z * e_z) - 0.1 * (xi_h * xi_h + xi_z * xi_z)


def _recovery_end(outcome: Dict[str, Any]) -> Tuple[float, bool, bool]:
    """What the end of a recovery run adds to the step's reward, and (terminated, truncated)."""
    failure = outcome["failure"]
    truncated = failure == "timeout"
    if outcome["success"]:
        extra = 100.0
    elif failure == "missed":
        err = math.hypot(outcome["position_error_h_m"], outcome["position_error_v_m"])
        extra = 20.0 - 10.0 * err
    elif not truncated:
        extra = -100.0
    else:
        extra = 0.0
    return extra, not truncated, truncated


class RecoveryVectorEnv(VectorEnv):
    """`num_envs` Recovery-v0 environments flown together in Rust (`RecoveryFlights`: the
    physics, navigation and the study's screw controller of every flight across the cores, the
    GIL released). Environment i after `reset(seed=s)` is `Recovery-v0` after
    `reset(seed=s + i)`, bit for bit, under the same actions; autoreset `NEXT_STEP`. A flight's
    end gives `info["outcome"]` (an object array, None where it goes on) as Recovery-v0's
    `info["outcome"]`.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        study: Optional[str] = None,
        cell: int = 0,
        max_episode_steps: Optional[int] = None,
    ):
        if int(num_envs) < 1:
            raise dynasim.InputError(f"num_envs: expected at least 1, got {num_envs}")
        n = self.num_envs = int(num_envs)
        self.study, self.cell = study, cell
        self.max_episode_steps = max_episode_steps
        self.render_mode = None
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.single_observation_space = _box(
            _M, _M, _M, _M, _M, _RAD, _RAD, _MPS, _M, _RAD, _RAD, _RAD, _MPS, _RADPS, _RADPS
        )
        self.action_space = batch_space(self.single_action_space, n)
        self.observation_space = batch_space(self.single_observation_space, n)
        self.flights = dynasim._dynasim.RecoveryFlights(n, study, cell)
        self._limit = self.flights.fin_limit_rad
        self._rngs: List[Optional[np.random.Generator]] = [None] * n
        self._steps = np.zeros(n, dtype=np.int64)
        self._autoreset = np.zeros(n, dtype=bool)

    def _reset_one(self, i: int, seed: Optional[int]) -> None:
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)
        rng = self._rngs[i]
        assert rng is not None
        self.flights.start(i, int(rng.integers(0, 2**63)))
        self._steps[i] = 0

    def _observe(self) -> np.ndarray:
        raw = np.frombuffer(self.flights.observations(), dtype=np.float64)
        return raw.reshape(self.num_envs, 15).astype(np.float32)

    def reset(self, *, seed: Optional[Any] = None, options: Optional[dict] = None):
        for i, si in enumerate(_vector_seeds(seed, self.num_envs)):
            self._reset_one(i, si)
        self._autoreset[:] = False
        return self._observe(), {"start_m": np.array(self.flights.starts())}

    def step(self, actions):
        a = np.clip(np.asarray(actions, dtype=np.float64).reshape(self.num_envs, 2), -1.0, 1.0)
        outcomes = self.flights.advance((a * self._limit).tobytes())
        self._steps += 1
        resetting = self._autoreset
        for i in np.flatnonzero(resetting):
            self._reset_one(int(i), None)
            outcomes[i] = None
        obs = self._observe()
        rewards = _recovery_reward(obs)
        terminated = np.zeros(self.num_envs, dtype=bool)
        truncated = np.zeros(self.num_envs, dtype=bool)
        for i, o in enumerate(outcomes):
            if o is not None:
                extra, terminated[i], truncated[i] = _recovery_end(o)
                rewards[i] += extra
        if self.max_episode_steps is not None:
            truncated |= ~terminated & (self._steps >= self.max_episode_steps)
        rewards[resetting] = 0.0
        self._autoreset = terminated | truncated
        info: Dict[str, Any] = {"t_s": np.array(self.flights.times())}
        if any(o is not None for o in outcomes):
            info["outcome"] = np.array(outcomes, dtype=object)
            info["_outcome"] = np.array([o is not None for o in outcomes])
        return obs, rewards, terminated, truncated, info

    def close_extras(self, **kwargs: Any) -> None:
        self.flights = None  # type: ignore[assignment]


def register() -> None:
    """Registers the environments with Gymnasium (done on import)."""
    ids = {
        "dynasim/DepthHeading-v0": (DepthHeadingEnv, DepthHeadingVectorEnv, 600),
        "dynasim/PathFollowing-v0": (PathFollowingEnv, PathFollowingVectorEnv, 3000),
        "dynasim/Recovery-v0": (RecoveryEnv, RecoveryVectorEnv, None),
    }
    for env_id, (cls, vector_cls, steps) in ids.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id,
                entry_point=f"{__name__}:{cls.__name__}",
                vector_entry_point=(
                    f"{__name__}:{vector_cls.__name__}" if vector_cls is not None else None
                ),
                max_episode_steps=steps,
            )


register()
