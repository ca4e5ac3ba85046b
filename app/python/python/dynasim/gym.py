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

import dynasim

__all__ = ["DepthHeadingEnv", "PathFollowingEnv", "RecoveryEnv", "register"]


#: Generous bounds of the observations: distances (m), angles (rad), speeds (m/s), rates (rad/s).
_M, _RAD, _MPS, _RADPS = 5000.0, math.pi, 50.0, 50.0


def _box(*highs: float) -> spaces.Box:
    high = np.array(highs, dtype=np.float32)
    return spaces.Box(-high, high, dtype=np.float32)


def _wrap(a: float) -> float:
    """An angle wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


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
        self.vehicle = vehicle
        self.rpm = float(rpm)
        self.dt_s = float(dt_s)
        self.steps_per_action = max(1, round(control_period_s / dt_s))
        self.control_period_s = self.steps_per_action * self.dt_s
        self.max_time_s = float(max_time_s)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.sim: Optional[dynasim.Session] = None
        self._fin_limits: Tuple[float, float] = (0.0, 0.0)

    def _start(self, initial: Dict[str, Any], seed: int) -> None:
        scenario = dynasim.Scenario.build(
            vehicle=self.vehicle,
            duration_s=self.max_time_s,
            dt_s=self.dt_s,
            seed=seed,
            initial=initial,
        )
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
        self.observation_space = _box(_M, _RAD, _RAD, _RAD, _MPS, _MPS, _MPS, _RADPS, _RADPS)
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
        self.target_depth_m = float(self.np_random.uniform(5.0, 30.0))
        self.target_heading_rad = float(self.np_random.uniform(-math.pi, math.pi))
        self._start(
            {"z_m": 10.0, "yaw_deg": 0.0, "u_mps": 1.5, "rpm": self.rpm},
            int(self.np_random.integers(0, 2**31)),
        )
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
        reward = -((e_z / 10.0) ** 2) - (e_psi / math.pi) ** 2 - 0.01 * float(np.sum(a * a))
        assert self.sim is not None
        terminated = abs(e_z) > 50.0
        truncated = self.sim.t_s >= self.max_time_s - 1e-9
        return obs, reward, terminated, truncated, {"t_s": self.sim.t_s}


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
        a, b = self.waypoints[self.leg], self.waypoints[self.leg + 1]
        d = b[:2] - a[:2]
        length = float(np.hypot(*d))
        t = d / length
        rel = s.position_ned_m[:2] - a[:2]
        along = float(rel @ t)
        cross = float(t[0] * rel[1] - t[1] * rel[0])
        heading_err = _wrap(float(s.attitude_rad[2]) - math.atan2(t[1], t[0]))
        return cross, heading_err, along, length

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
        depth = float(self.np_random.uniform(5.0, 20.0))
        heading = 0.0
        p = np.array([0.0, 0.0, depth])
        points = [p.copy()]
        for _ in range(3):
            length = float(self.np_random.uniform(40.0, 80.0))
            p = p + length * np.array([math.cos(heading), math.sin(heading), 0.0])
            points.append(p.copy())
            heading += float(self.np_random.uniform(-math.pi / 3, math.pi / 3))
        self.waypoints = np.array(points)
        self.leg = 0
        self._progress = 0.0
        self._start(
            {"x_m": 0.0, "y_m": 0.0, "z_m": depth, "yaw_deg": 0.0, "u_mps": 1.5, "rpm": self.rpm},
            int(self.np_random.integers(0, 2**31)),
        )
        return self._obs(), {"waypoints_ned_m": self.waypoints.copy()}

    def _path_progress(self) -> float:
        _, _, along, length = self._leg_errors()
        done = sum(
            float(np.hypot(*(self.waypoints[i + 1][:2] - self.waypoints[i][:2])))
            for i in range(self.leg)
        )
        return done + min(along, length)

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
        reward -= (float(obs[0]) / 10.0) ** 2 + (float(obs[2]) / 5.0) ** 2
        if arrived:
            reward += 10.0
        assert self.sim is not None
        terminated = arrived or abs(float(obs[0])) > 50.0
        truncated = (not terminated) and self.sim.t_s >= self.max_time_s - 1e-9
        return obs, reward, terminated, truncated, {"leg": self.leg, "t_s": self.sim.t_s}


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
        e_h, e_z, xi_h, xi_z = (float(x) for x in obs[3:7])
        reward = -0.01 * (e_h * e_h + e_z * e_z) - 0.1 * (xi_h * xi_h + xi_z * xi_z)
        if outcome is None:
            return obs, reward, False, False, {"t_s": self.flight.t_s}
        failure = outcome["failure"]
        truncated = failure == "timeout"
        if outcome["success"]:
            reward += 100.0
        elif failure == "missed":
            err = math.hypot(outcome["position_error_h_m"], outcome["position_error_v_m"])
            reward += 20.0 - 10.0 * err
        elif not truncated:
            reward -= 100.0
        return obs, reward, not truncated, truncated, {"t_s": self.flight.t_s, "outcome": outcome}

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


def register() -> None:
    """Registers the environments with Gymnasium (done on import)."""
    ids = {
        "dynasim/DepthHeading-v0": (DepthHeadingEnv, 600),
        "dynasim/PathFollowing-v0": (PathFollowingEnv, 3000),
        "dynasim/Recovery-v0": (RecoveryEnv, None),
    }
    for env_id, (cls, steps) in ids.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id,
                entry_point=f"{__name__}:{cls.__name__}",
                max_episode_steps=steps,
            )


register()
