"""dynasim from Python: the 3-D AUV simulator (NPS AUV III, Healey & Lienard NPS AUV, REMUS 100)
as a module, numpy in and out.

    import dynasim
    scenario = dynasim.Scenario.build(vehicle="remus100", duration_s=60.0,
                                      initial={"u_mps": 1.5, "rpm": 1500})
    run = dynasim.run(scenario)
    run["x_m"], run["yaw_rad"]          # numpy arrays, the CLI's CSV columns bit for bit

    sim = dynasim.Session(scenario)
    sim.command(rudder_deg=10.0)
    sim.step(100)                       # the GIL released while it steps
    sim.state.position_ned_m

Units and frames are in the names: NED world frame (x north, y east, z down), body velocities,
SI units, angles in radians unless a name says `_deg`. Errors are Python exceptions:
`InputError` (a ValueError: the file, field and message the CLI prints), `SimulationError` (a
RuntimeError: a step the guard refused), `DynasimError` (anything else). The Gymnasium
environments are in `dynasim.gym`.
"""

from __future__ import annotations

import csv as _csv
import json as _json
import logging as _logging
import math as _math
import os as _os
import tempfile as _tempfile
import warnings as _warnings
from dataclasses import dataclass as _dataclass
from pathlib import Path as _Path
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _dynasim
from ._dynasim import DynasimError, InputError, Scenario, SimulationError, __version__

#: The cargo profile that built the native module: "dev" (`maturin develop`, as
#: tests/python.sh builds it) or "release". Benchmarks print it.
build_profile: str = _dynasim.build_profile

class MissionOverrideWarning(UserWarning):
    """A manual command given while a mission flies: the mission takes the fins and screws
    back at its next update (`Session.stop_mission()` first to fly them by hand)."""


__all__ = [
    "DynasimError",
    "MissionOverrideWarning",
    "InputError",
    "SimulationError",
    "Scenario",
    "Run",
    "Session",
    "State",
    "VectorSession",
    "examples",
    "trim",
    "build_profile",
    "Table",
    "SweepResult",
    "run",
    "vehicles",
    "manoeuvres",
    "linearize",
    "compare",
    "identify",
    "sweep",
    "__version__",
]


def _build(
    vehicle: str = "nps-auv-iii",
    duration_s: float = 60.0,
    *,
    dt_s: Optional[float] = None,
    mode: Optional[str] = None,
    seed: Optional[int] = None,
    log_hz: Optional[float] = None,
    terrain: Optional[str] = None,
    initial: Optional[Dict[str, Any]] = None,
    current: Optional[Dict[str, Any]] = None,
    water: Optional[Dict[str, Any]] = None,
    mission: Optional[Dict[str, Any]] = None,
    commands: Optional[Sequence[Dict[str, Any]]] = None,
    casualties: Optional[Sequence[Dict[str, Any]]] = None,
    obstacles: Optional[Sequence[Dict[str, Any]]] = None,
    sensors: Optional[Dict[str, Any]] = None,
    avoider: Optional[Dict[str, Any]] = None,
    platform: Optional[Dict[str, Any]] = None,
    recovery: Optional[Dict[str, Any]] = None,
    name: Optional[str] = None,
    **initial_fields: Any,
) -> Scenario:
    """A scenario from keyword arguments: the scenario file's fields and tables, each as the
    file writes it (`initial={"u_mps": 1.5}`, `mission={"kind": "box", ...}`). Initial-state
    fields may also be given directly (`x_m=`, `z_m=`, `yaw_deg=`, `u_mps=`, `rpm=`)."""
    # Fields left at None are left out (from_dict drops them).
    spec: Dict[str, Any] = {
        "vehicle": vehicle,
        "duration_s": float(duration_s),
        "dt_s": dt_s,
        "mode": mode,
        "seed": seed,
        "log_hz": log_hz,
        "terrain": terrain,
        "initial": {**(initial or {}), **initial_fields} or None,
        "current": current,
        "water": water,
        "mission": mission,
        "commands": commands,
        "casualties": casualties,
        "obstacles": obstacles,
        "sensors": sensors,
        "avoider": avoider,
        "platform": platform,
        "recovery": recovery,
    }
    return Scenario.from_dict(spec, name)


Scenario.build = staticmethod(_build)  # type: ignore[attr-defined]


def _as_scenario(scenario: Any) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, _os.PathLike)):
        return Scenario.from_file(_os.fspath(scenario))
    if isinstance(scenario, dict):
        return Scenario.from_dict(scenario)
    raise TypeError(
        f"expected a dynasim.Scenario, a scenario file or a dict, got {type(scenario).__name__}"
    )


class Run:
    """A finished run's log: every column of `dynasim run --csv` as a numpy array (float64, NaN
    where the CSV's cell is empty; `contact_surface` as an object array of str or None), the
    summary and the world events."""

    def __init__(self, raw: Dict[str, Any]):
        self.columns: List[str] = list(raw["columns"])
        self._surface_index: int = raw["surface_index"]
        self._data: Dict[str, np.ndarray] = {}
        numeric = iter(raw["numeric"])
        for i, name in enumerate(self.columns):
            if i == self._surface_index:
                self._data[name] = np.array(raw["surface"], dtype=object)
            else:
                self._data[name] = np.frombuffer(next(numeric), dtype="<f8")
        #: Steps, simulated and wall time, distance, deepest point, final pose, contacts.
        self.summary: Dict[str, Any] = dict(raw["summary"])
        #: Every world event (contacts, the avoider), as the CLI logs them.
        self.events: List[str] = list(raw["events"])

    def __getitem__(self, column: str) -> np.ndarray:
        try:
            return self._data[column]
        except KeyError:
            raise KeyError(
                f"no column {column!r}; the run has {', '.join(self.columns)}"
            ) from None

    def __contains__(self, column: str) -> bool:
        return column in self._data

    def __iter__(self) -> Iterator[str]:
        return iter(self.columns)

    def __len__(self) -> int:
        return len(self._data[self.columns[0]])

    def keys(self) -> List[str]:
        """The column names, in the CSV's order."""
        return list(self.columns)

    def to_numpy(self) -> np.ndarray:
        """The numeric columns as one (rows, columns) float64 array, in `numeric_columns`
        order."""
        return np.column_stack([self._data[c] for c in self.numeric_columns])

    @property
    def numeric_columns(self) -> List[str]:
        """The columns other than the text column `contact_surface`, in order."""
        return [c for i, c in enumerate(self.columns) if i != self._surface_index]

    def to_pandas(self, index: Optional[str] = "t_s"):
        """A pandas DataFrame of every column (needs pandas), indexed by `index` (the time,
        `t_s`, by default; None for a plain range index, `t_s` then a column)."""
        import pandas as pd

        df = pd.DataFrame({c: self._data[c] for c in self.columns})
        return df.set_index(index) if index is not None else df

    def to_arrow(self):
        """A pyarrow Table of every column (needs pyarrow); empty cells are nulls."""
        import pyarrow as pa

        arrays = []
        for i, c in enumerate(self.columns):
            v = self._data[c]
            if i == self._surface_index:
                arrays.append(pa.array(list(v), type=pa.string()))
            else:
                arrays.append(pa.array(v, mask=np.isnan(v)))
        return pa.table(arrays, names=self.columns)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"Run({len(self)} rows x {len(self.columns)} columns, {s['sim_time_s']:.1f} s "
            f"simulated in {s['wall_s']:.3f} s, {s['contacts']} collisions)"
        )


def run(
    scenario: Any,
    log_hz: Optional[float] = None,
    rerun: Any = None,
    rerun_hz: float = 30.0,
) -> Run:
    """Runs `scenario` (a Scenario, a file or a dict) to its end as `dynasim run --csv` does
    (rows at `log_hz`, default the scenario's `log_hz`, else 10 a second), the GIL
    released. `rerun`: also save it for rerun's viewer to this `.rrd` file, `rerun_hz` frames
    a simulated second (`dynasim run --rerun save FILE`)."""
    return Run(_dynasim.run_columns(_as_scenario(scenario), log_hz, rerun, rerun_hz))


@_dataclass(frozen=True)
class State:
    """The vehicle's state at one moment (NED world frame, body velocities, SI units)."""

    t_s: float
    position_ned_m: np.ndarray
    attitude_rad: np.ndarray  # roll, pitch, yaw
    quaternion_wxyz: np.ndarray  # world from body
    velocity_body_mps: np.ndarray  # u, v, w
    rates_body_radps: np.ndarray  # p, q, r
    actuators: Dict[str, float]  # actual angle (rad) or shaft speed (rpm)
    commands: Dict[str, float]  # as commanded, within the limits

    @property
    def nu(self) -> np.ndarray:
        """The six body velocities u, v, w, p, q, r."""
        return np.concatenate([self.velocity_body_mps, self.rates_body_radps])

    @property
    def depth_m(self) -> float:
        """Depth of the body origin (m, positive down): z of position_ned_m."""
        return float(self.position_ned_m[2])


#: Keyword commands of `Session.command`: keyword -> (actuator group, factor to rad or rpm):
#: the scenario's command keys (`rudder_deg`, `rpm`, …), each `_deg` one with a `_rad` twin.
_GROUP_KEYWORDS: Dict[str, Tuple[str, float]] = {}
for _key, _group in _dynasim.group_keys():
    if _key.endswith("_deg"):
        _GROUP_KEYWORDS[_key] = (_group, _math.pi / 180.0)
        _GROUP_KEYWORDS[_key[: -len("_deg")] + "_rad"] = (_group, 1.0)
    else:
        _GROUP_KEYWORDS[_key] = (_group, 1.0)


#: Hold keywords of `Session.command`: keyword -> (hold, factor to m, rad or m/s).
_HOLD_KEYWORDS: Dict[str, Tuple[str, float]] = {
    "depth_m": ("depth", 1.0),
    "heading_deg": ("course", _math.pi / 180.0),
    "heading_rad": ("course", 1.0),
    "speed_mps": ("speed", 1.0),
}


class Session:
    """A scenario stepped from Python. `endless=True` steps past the scenario's duration (an
    interactive session, an environment). `rerun`: save the session for rerun's viewer to this
    `.rrd` file as it steps, `rerun_hz` frames a simulated second (closed by `close_rerun()`,
    or when the session is collected). `record=True`: keep the CSV's rows (at `log_hz`) as it
    steps, for `to_run()`."""

    def __init__(
        self,
        scenario: Any,
        endless: bool = False,
        rerun: Any = None,
        rerun_hz: float = 30.0,
        record: bool = False,
        log_hz: Optional[float] = None,
    ):
        self.scenario = _as_scenario(scenario)
        self._s = _dynasim.Session(self.scenario, endless, rerun, rerun_hz, record, log_hz)
        acts = self._s.actuators()
        self.actuator_names: List[str] = [a[0] for a in acts]
        #: name -> ("fin" or "propeller", limit in rad or rpm)
        self.actuator_limits: Dict[str, Tuple[str, float]] = {a[0]: (a[1], a[2]) for a in acts}
        #: group name -> actuator names
        self.groups: Dict[str, List[str]] = dict(self._s.groups())
        #: The CSV's columns (fixed for the run) and where the one text column stands.
        self.columns: List[str] = self._s.columns()
        self._surface_index: int = self._s.surface_index()

    def close_rerun(self) -> Optional[int]:
        """Writes and closes the rerun recording; returns its frames (None without one)."""
        return self._s.close_rerun()

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc: Any) -> None:
        """Leaving a `with Session(...) as sim:` block writes and closes its rerun recording."""
        self.close_rerun()

    def step(self, n: int = 1) -> int:
        """Takes up to `n` steps (fewer at the end of a scenario that is not endless); returns
        how many. Raises SimulationError if the guard refuses a step, InputError for `n` < 0,
        DynasimError when another thread is stepping the same session."""
        if not isinstance(n, (int, np.integer)) or isinstance(n, bool):
            raise InputError(f"step: n: expected a whole number of steps, got {n!r}")
        if n < 0:
            raise InputError(f"step: n: expected a number of steps >= 0, got {n}")
        try:
            return self._s.step(int(n))
        except RuntimeError as e:
            if "borrow" in str(e).lower():
                raise DynasimError(
                    "step: this Session is being used by another thread at the same time; a "
                    "Session is one run: give each thread its own (or a VectorSession)"
                ) from e
            raise

    @property
    def t_s(self) -> float:
        """Simulated time (s)."""
        return self._s.t_s

    @property
    def dt_s(self) -> float:
        """The physics step (s)."""
        return self._s.dt_s

    @property
    def step_index(self) -> int:
        """Steps taken so far."""
        return self._s.step_index

    @property
    def finished(self) -> bool:
        """Whether the scenario's duration has been run (never, for an endless session)."""
        return self._s.finished

    @property
    def state(self) -> State:
        """The vehicle's state now (a State: position, attitude, velocities, actuators)."""
        v = self._s.state_vector()
        a = v[17:]
        names = self.actuator_names
        return State(
            t_s=v[0],
            position_ned_m=np.array(v[1:4]),
            attitude_rad=np.array(v[4:7]),
            quaternion_wxyz=np.array(v[7:11]),
            velocity_body_mps=np.array(v[11:14]),
            rates_body_radps=np.array(v[14:17]),
            actuators={n: a[2 * i] for i, n in enumerate(names)},
            commands={n: a[2 * i + 1] for i, n in enumerate(names)},
        )

    def state_vector(self) -> np.ndarray:
        """The state as one float64 array: t_s, x, y, z, roll, pitch, yaw, qw, qx, qy, qz, u, v,
        w, p, q, r, then each actuator's actual value and command."""
        return np.array(self._s.state_vector())

    def command(self, **commands: float) -> None:
        """Commands actuator groups and actuators: `rudder_deg`/`rudder_rad`,
        `stern_plane_deg`/`_rad`, `bow_plane_deg`/`_rad`, `rpm` (the main screws),
        `lateral_rpm`, `vertical_rpm`, or any actuator by its name in the vehicle file (rad or
        rpm); and DYNASIM's holds (the vehicle's autopilot, its file's `[autopilot]`):
        `depth_m`, `heading_deg` (or `heading_rad`), `speed_mps`, each a number to hold,
        "current" to hold what the vehicle has now, or "off" (None) to stop; a hold flies the
        fins or screws it needs over the manual commands (`holds` says which are on). A
        mission in flight takes fins and screws back at its next update, so a command given
        while one flies warns (`MissionOverrideWarning`); `stop_mission()` first."""
        if commands and self.mission_active:
            _warnings.warn(
                f"command({', '.join(commands)}): a mission is flying and takes the fins and "
                "screws back at its next update; call stop_mission() first to fly them by hand",
                MissionOverrideWarning,
                stacklevel=2,
            )
        for key, value in commands.items():
            if key in _HOLD_KEYWORDS:
                kind, factor = _HOLD_KEYWORDS[key]
                if value is None or value == "off":
                    self._s.hold(kind)
                elif value == "current":
                    self._s.hold(kind, current=True)
                elif isinstance(value, str):
                    raise InputError(
                        f"command: {key}: expected a number, 'current' or 'off', got {value!r}"
                    )
                else:
                    self._s.hold(kind, float(value) * factor)
            elif key in _GROUP_KEYWORDS:
                group, factor = _GROUP_KEYWORDS[key]
                self._s.command_group(group, float(value) * factor)
            elif key in self.actuator_limits:
                self._s.command_actuator(key, float(value))
            elif key in self.groups:
                self._s.command_group(key, float(value))
            else:
                raise InputError(
                    f"command: no `{key}`: expected one of {', '.join(_GROUP_KEYWORDS)}, a group "
                    f"({', '.join(self.groups)}) or an actuator ({', '.join(self.actuator_names)})"
                )

    def to_run(self) -> Run:
        """What the session has stepped, as `dynasim.run` gives a whole run (the CSV's columns
        at its rows, the summary, the events): needs `record=True` (rows at `log_hz`, the
        scenario's by default). Stepped to its end, it is `dynasim.run(scenario)` bit for bit
        (but for `summary["wall_s"]`)."""
        return Run(self._s.to_run())

    def get_state(self) -> "_dynasim.SessionState":
        """The run as it is now, every part of it (vehicle, actuators, current, schedule,
        mission, holds, navigation, sensors, contacts, events): `set_state` puts the session
        back to it and it steps on exactly as it did. `state.t_s` is its time."""
        return self._s.get_state()

    def set_state(self, state: "_dynasim.SessionState") -> None:
        """Puts the session back to `state` (from `get_state()` of a session of the same
        scenario). InputError for another scenario's state or while a rerun recording is
        open; the trail `render` draws is not rewound."""
        self._s.set_state(state)

    @property
    def holds(self) -> Dict[str, Optional[float]]:
        """The holds that are on: depth_m, heading_rad, speed_mps (None where off)."""
        d, c, v = self._s.holds()
        return {"depth_m": d, "heading_rad": c, "speed_mps": v}

    def start_mission(self, mission: Optional[Dict[str, Any]] = None, **fields: Any) -> None:
        """Starts flying a mission from where the vehicle is (the `[mission]` table as a dict,
        or its fields as keywords: `start_mission(kind="box", law="los", ...)`)."""
        spec = dict(mission or {})
        spec.update(fields)
        self._s.start_mission(spec)

    def stop_mission(self) -> None:
        """Stops the mission; the actuators keep their last commands."""
        self._s.stop_mission()

    @property
    def mission_active(self) -> bool:
        """Whether a mission is being flown."""
        return self._s.mission_active

    @property
    def guidance(self) -> Optional[Dict[str, Any]]:
        """The mission's last guidance output (errors, commands), None without a mission."""
        return self._s.guidance()

    @property
    def sensors(self) -> Dict[str, Any]:
        """Sonar ranges by name, altitude, measured depth, floor depth (m; None: no echo)."""
        return self._s.sensors()

    @property
    def estimate(self) -> Optional[Dict[str, Any]]:
        """Where the vehicle's navigation thinks it is, for a scenario with `[navigation]`
        (None without): `position_ned_m`, `velocity_ned_mps`, `attitude_rad` (roll, pitch,
        yaw), `sigma_ned_m` (1σ of position), `error_m` (its distance from the truth). Guidance
        flies on this; `state` is the truth."""
        e = self._s.estimate()
        if e is None:
            return None
        return {k: (np.array(v) if isinstance(v, list) else v) for k, v in e.items()}

    @property
    def contacts(self) -> List[Dict[str, Any]]:
        """Every collision so far."""
        return [
            {
                "t_s": t,
                "surface": s,
                "position_ned_m": np.array(p),
                "normal_ned": np.array(n),
                "normal_speed_mps": v,
            }
            for t, s, p, n, v in self._s.contacts()
        ]

    @property
    def events(self) -> List[str]:
        """Every world event so far (contacts, the avoider, refused commands), as the CLI logs them."""
        return self._s.events()

    def row(self) -> Dict[str, Any]:
        """The CSV's row for now, by column (NaN where the cell is empty). Takes the strongest
        contact since the last row, as the CSV does."""
        values, surface = self._s.row()
        cells: List[Any] = list(values)
        cells.insert(self._surface_index, surface)
        return dict(zip(self.columns, cells))

    def render(
        self,
        width: int = 640,
        height: int = 360,
        camera: str = "follow",
        view: Optional[str] = None,
    ) -> np.ndarray:
        """A picture of now from the offscreen renderer, (height, width, 3) uint8. `camera`:
        external, cockpit or follow; `view`: dials such as "incl=17.2,az=-51.6,dist=40"."""
        data, w, h = self._s.render(width, height, camera, view)
        return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 4)[:, :, :3].copy()

    def __repr__(self) -> str:
        return f"Session({self.scenario!r}, t = {self.t_s:.2f} s)"


class VectorSession:
    """N scenarios stepped together: one run each, stepped across the cores with the GIL
    released for the whole batch. Each run is the run a `Session` of its scenario would be, bit
    for bit. A run the guard stops keeps its message (`errors()`) and takes no more steps until
    `restart(i)`; the others go on. `endless=True` steps past the scenarios' duration.

        vs = dynasim.VectorSession([dynasim.Scenario.build("remus100", z_m=10.0, u_mps=1.5,
                                                           rpm=1500.0)] * 64, endless=True)
        vs.command(rudder_deg=np.linspace(-10, 10, 64))
        vs.step(100)
        z = vs.states()[:, vs.column("z")]
    """

    #: The columns of `states()`, in order.
    STATE_COLUMNS: Tuple[str, ...] = (
        "t_s", "x", "y", "z", "roll", "pitch", "yaw", "qw", "qx", "qy", "qz",
        "u", "v", "w", "p", "q", "r",
    )

    def __init__(self, scenarios: Sequence[Any], endless: bool = False, threads: Optional[int] = None):
        self.scenarios: List[Scenario] = [_as_scenario(s) for s in scenarios]
        self._v = _dynasim.VectorSession(self.scenarios, endless, threads)
        #: Worker threads stepping the batch (one per core unless `threads` says).
        self.threads: int = self._v.threads
        self._n = len(self.scenarios)
        self._states = np.empty((self._n, _dynasim.VectorSession.state_width))
        #: group name -> actuator indices, for each run
        self.groups: List[Dict[str, List[int]]] = [dict(self._v.groups(i)) for i in range(self._n)]
        #: (name, "fin" or "propeller", limit in rad or rpm) of each actuator, for each run
        self.actuators: List[List[Tuple[str, str, float]]] = [
            self._v.actuators(i) for i in range(self._n)
        ]

    def __len__(self) -> int:
        return self._n

    @classmethod
    def column(cls, name: str) -> int:
        """Where `name` stands among `states()`' columns."""
        return cls.STATE_COLUMNS.index(name)

    def step(self, n: int = 1) -> np.ndarray:
        """Up to `n` steps of every run; returns the steps each took (int64 array)."""
        if n < 0:
            raise InputError(f"step: n: expected a number of steps >= 0, got {n}")
        return np.array(self._v.step(int(n)), dtype=np.int64)

    def command(self, **commands: Any) -> None:
        """Commands actuator groups of every run, as `Session.command` does (`rudder_deg`,
        `rudder_rad`, `stern_plane_deg`, `rpm`, ... or a group's name): each value one number
        for all runs or one per run. As `Session.command`, it warns
        (`MissionOverrideWarning`) where runs fly a mission, which takes the fins and screws
        back at its next update."""
        flying = sum(self._v.missions_active())
        if commands and flying:
            _warnings.warn(
                f"command({', '.join(commands)}): {flying} of the {self._n} runs fly a mission, "
                "which takes the fins and screws back at its next update",
                MissionOverrideWarning,
                stacklevel=2,
            )
        for key, value in commands.items():
            if key in _GROUP_KEYWORDS:
                group, factor = _GROUP_KEYWORDS[key]
            elif key in self.groups[0]:
                group, factor = key, 1.0
            else:
                raise InputError(
                    f"command: no `{key}`: expected one of {', '.join(_GROUP_KEYWORDS)} or a "
                    f"group ({', '.join(self.groups[0])})"
                )
            values = np.broadcast_to(np.asarray(value, dtype=np.float64) * factor, (self._n,))
            self._v.command_group(group, values.tolist())

    def states(self, out: Optional[np.ndarray] = None) -> np.ndarray:
        """Every run's state, (N, 17) float64, columns `STATE_COLUMNS`: t_s, x, y, z (m, NED),
        roll, pitch, yaw (rad), the quaternion w, x, y, z, u, v, w (m/s), p, q, r (rad/s). Into
        `out` when given (an (N, 17) float64 array), else into an array the session keeps and
        overwrites at the next call."""
        raw = np.frombuffer(self._v.states(), dtype=np.float64).reshape(self._n, -1)
        target = self._states if out is None else out
        np.copyto(target, raw)
        return target

    def errors(self) -> List[Optional[str]]:
        """Why each run stopped: the guard's message, or None for one that goes on."""
        return self._v.errors()

    def restart(self, index: int, scenario: Any = None) -> None:
        """Sets run `index` up again at time 0, from `scenario` when given (else its own)."""
        if scenario is not None:
            scenario = _as_scenario(scenario)
            self.scenarios[index] = scenario
        self._v.restart(int(index), scenario)
        self.groups[index] = dict(self._v.groups(int(index)))
        self.actuators[index] = self._v.actuators(int(index))

    def __repr__(self) -> str:
        return f"<dynasim.VectorSession of {self._n} runs>"


def trim(vehicle: str, rpm: float, u_guess_mps: float = 1.5) -> Dict[str, Any]:
    """`vehicle` trimmed for straight and level flight at `rpm` (main screws): its body
    velocities `velocity_body_mps` (u, v, w), `roll_rad`, `pitch_rad`, the rudder and stern
    plane angles that hold it (`rudder_rad`, `stern_plane_rad`) and the largest residual
    acceleration left (`residual`). Newton's method from surge `u_guess_mps`; InputError where
    it does not trim (no convergence, or fins past their limits)."""
    d = dict(_dynasim.trim(vehicle, float(rpm), float(u_guess_mps)))
    d["velocity_body_mps"] = np.array(d["velocity_body_mps"])
    return d


class _Examples:
    """The example scenarios shipped with the module (the repository's assets/scenarios):
    `dynasim.examples.names()`, `dynasim.examples.scenario("pool-box")`,
    `dynasim.examples.text("pool-box")`."""

    def __init__(self) -> None:
        self._texts: Dict[str, str] = dict(_dynasim.example_scenarios())

    def names(self) -> List[str]:
        """Every example's name."""
        return sorted(self._texts)

    def text(self, name: str) -> str:
        """The example's TOML text."""
        try:
            return self._texts[name]
        except KeyError:
            raise InputError(
                f"no example scenario {name!r}: expected one of {', '.join(self.names())}"
            ) from None

    def scenario(self, name: str) -> Scenario:
        """The example as a Scenario."""
        return Scenario.from_toml(self.text(name), f"<example {name}>")

    def __repr__(self) -> str:
        return f"<dynasim.examples: {', '.join(self.names())}>"


#: The example scenarios shipped with the module.
examples = _Examples()


def vehicles() -> List[Dict[str, Any]]:
    """The vehicles scenarios can name (built-in and the user's vehicle directories)."""
    return [
        {
            "name": n,
            "source": s,
            "description": d if ok else None,
            "error": None if ok else d,
            "shadows_builtin": shadow,
        }
        for n, s, d, ok, shadow in _dynasim.vehicles()
    ]


def manoeuvres(
    vehicle: str,
    rudder_deg: float = 20.0,
    rpm: Optional[float] = None,
    set: Optional[Dict[str, float]] = None,  # noqa: A002 - the CLI's flag
    hold_depth: bool = False,
) -> Dict[str, Any]:
    """`dynasim manoeuvres VEHICLE --json`: the turning circle, the 20/20 zig-zag and the dive
    from the vehicle's trim (ITTC definitions), after the coefficient changes in `set`
    (`{'hydro.N."u*r"': -0.006}`); `hold_depth`: the depth autopilot holds the turning
    circle's depth (`--hold-depth`). The dict the CLI's JSON holds, plus `text` (its report)."""
    changes = [f"{k}={v!r}" for k, v in (set or {}).items()]
    js, text = _dynasim.manoeuvres_json(vehicle, float(rudder_deg), rpm, changes, bool(hold_depth))
    out = _json.loads(js)
    out["text"] = text
    return out


def linearize(
    vehicle: str,
    speed_mps: float,
    depth_m: float = 10.0,
    set: Optional[Dict[str, float]] = None,  # noqa: A002 - the CLI's flag
    gains: Optional[Dict[str, float]] = None,
) -> Dict[str, Any]:
    """`dynasim linearize VEHICLE --speed U --json`: the vehicle's linear model at straight,
    level flight at `speed_mps` (the trim there), after the coefficient changes in `set`, with
    its autopilot closed with the gain changes in `gains` (`{"heading_kd": 2.0}`).

    The dict the CLI's JSON holds (`linear`, `gains`, `closed_loop`), plus numpy arrays: `A`
    (10 x 10, `dx/dt = A x + B u` about the trim), `B` (10 x inputs), `states` and `inputs`
    (their names: `u v w p q r roll pitch yaw depth`; every actuator, then `group:NAME`), and
    `text` (the CLI's report). Each loop in `closed_loop["loops"]` has `frequency_radps`,
    `magnitude_db` and `phase_deg` as numpy arrays too."""
    changes = [f"{k}={v!r}" for k, v in (set or {}).items()]
    gain_changes = [f"{k}={float(v)!r}" for k, v in (gains or {}).items()]
    js, text = _dynasim.linearize_json(
        vehicle, float(speed_mps), float(depth_m), changes, gain_changes
    )
    out = _json.loads(js)
    lin = out["linear"]
    out["A"] = np.array(lin["a"], dtype=np.float64)
    out["B"] = np.array(lin["b"], dtype=np.float64)
    out["states"] = list(lin["states"])
    out["inputs"] = [i["name"] for i in lin["inputs"]]
    for loop in (out["closed_loop"] or {}).get("loops", []):
        for k in ("frequency_radps", "magnitude_db", "phase_deg"):
            loop[k] = np.array(loop[k], dtype=np.float64)
    out["text"] = text
    return out


def compare(
    log: Union[str, _Path],
    scenario: Optional[Union[str, _Path]] = None,
    vehicle: Optional[str] = None,
    map: Optional[Union[str, _Path]] = None,  # noqa: A002 - the CLI's flag
    set: Optional[Dict[str, float]] = None,  # noqa: A002 - the CLI's flag
    dt_s: float = 0.01,
) -> Dict[str, Any]:
    """`dynasim compare LOG [SCENARIO | --vehicle V] --json`: the log's initial state and
    commands replayed on the model (the scenario's, from its exact start for its own log, or
    `vehicle`'s from the log's first row at `dt_s`), after the coefficient changes in `set`;
    `map` reads a foreign log (README: Comparing with measured runs).

    The dict the CLI's JSON holds (`comparison` with per-channel `rms`, `max_abs`,
    `max_at_s`, `measured_spread`), plus numpy arrays: `t_s` (each compared row's time),
    `measured` and `simulated` (channel name -> array; `measured` only for the channels the log
    has), and `text` (the CLI's report)."""
    changes = [f"{k}={v!r}" for k, v in (set or {}).items()]
    js, text, t, columns = _dynasim.compare_json(
        str(log),
        None if scenario is None else str(scenario),
        vehicle,
        None if map is None else str(map),
        changes,
        float(dt_s),
    )
    out = _json.loads(js)
    out["t_s"] = np.frombuffer(t, dtype="<f8").copy()
    out["measured"] = {n: np.frombuffer(m, dtype="<f8").copy() for n, m, _ in columns if m is not None}
    out["simulated"] = {n: np.frombuffer(s, dtype="<f8").copy() for n, _, s in columns}
    out["text"] = text
    return out


def identify(
    logs: Sequence[Union[str, _Path]],
    fit: Sequence[str],
    vehicle: Optional[str] = None,
    scenario: Optional[Union[str, _Path]] = None,
    map: Optional[Union[str, _Path]] = None,  # noqa: A002 - the CLI's flag
    set: Optional[Dict[str, float]] = None,  # noqa: A002 - the CLI's flag
    dt_s: float = 0.01,
    out: Optional[Union[str, _Path]] = None,
    method: str = "output-error",
) -> Dict[str, Any]:
    """`dynasim identify LOG... --fit KEY... --json`: the coefficients `fit` estimated from
    the logs by output error (Levenberg-Marquardt on the replayed trajectories, each log's
    initial state estimated beside them), starting from `vehicle`'s (or the `scenario`'s
    vehicle's) values after `set`; `method="equation-error"` for the equation error alone. The
    dict the CLI's JSON holds (`estimates` with `value`,
    `standard_error`, `interval_95`; `correlation`; `inseparable`; `before` and `after` fits;
    `noise`), plus `text` (the CLI's report); `out` writes the fitted vehicle file."""
    changes = [f"{k}={v!r}" for k, v in (set or {}).items()]
    js, text = _dynasim.identify_json(
        [str(p) for p in logs],
        list(fit),
        vehicle,
        None if scenario is None else str(scenario),
        None if map is None else str(map),
        changes,
        float(dt_s),
        None if out is None else str(out),
        str(method),
    )
    out_dict = _json.loads(js)
    out_dict["text"] = text
    return out_dict


#: The dtype of each column the sweep writes (runs.csv and cells.csv), so that a column has
#: the same dtype whatever its values happen to be (a float column whose values are whole
#: stays float64): counts and indices int64, seeds uint64 (64-bit), `success` bool, labels
#: str; every other column float64 (NaN where empty).
_TABLE_DTYPES: Dict[str, str] = {
    "index": "int64", "cell": "int64", "run": "int64", "steps": "int64", "runs": "int64",
    "successes": "int64", "arrived": "int64", "seed": "uint64", "success": "bool",
    "failure": "str", "failures": "str",
}


class Table:
    """A CSV table the sweep wrote, column by column, each with a fixed dtype: counts and
    indices int64, seeds uint64, `success` bool, labels (`failure`, `failures`) object arrays
    of str, every other column float64 (NaN where empty)."""

    def __init__(self, path: _Path):
        self.path = path
        with open(path, newline="") as f:
            rows = list(_csv.reader(f))
        self.columns: List[str] = rows[0]
        body = rows[1:]
        self._data: Dict[str, np.ndarray] = {}
        for j, c in enumerate(self.columns):
            self._data[c] = self._column(c, [r[j] for r in body], path)

    @staticmethod
    def _column(name: str, cells: List[str], path: Any = "") -> np.ndarray:
        kind = _TABLE_DTYPES.get(name, "float64")
        try:
            if kind in ("int64", "uint64"):
                return np.array([int(x) for x in cells], dtype=kind)
            if kind == "bool":
                known = {"true": True, "false": False}
                return np.array([known[x] for x in cells], dtype=bool)
            if kind == "str":
                return np.array(cells, dtype=object)
            return np.array([float(x) if x != "" else np.nan for x in cells], dtype=np.float64)
        except (KeyError, ValueError, OverflowError) as e:
            raise InputError(f"{path}: column {name}: expected {kind} cells: {e}") from None

    def __getitem__(self, column: str) -> np.ndarray:
        return self._data[column]

    def __len__(self) -> int:
        return len(next(iter(self._data.values()))) if self._data else 0

    def keys(self) -> List[str]:
        """The column names, in the table's order."""
        return list(self.columns)

    def to_pandas(self):
        """A pandas DataFrame of the columns, their dtypes kept (needs pandas)."""
        import pandas as pd

        return pd.DataFrame({c: self._data[c] for c in self.columns})


@_dataclass
class SweepResult:
    """What `dynasim sweep` wrote: runs (one row per run), cells (a summary per cell), the
    directory and its PNG plots."""

    out: _Path
    runs: Table
    cells: Table
    plots: List[_Path]


def sweep(
    study: Any,
    out: Any = None,
    workers: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
    verbose: bool = False,
) -> SweepResult:
    """`dynasim sweep STUDY --out OUT`: every run of a recovery study on `workers` threads (all
    cores when None), the GIL released; `shard=(k, n)` runs shard k of n (1-based). Writes
    what the CLI writes into `out` (a new temporary directory when None) and reads its tables
    back. Nothing is printed: the lines the CLI prints (runs a second, results, the files
    written) go to the `logging` logger "dynasim.sweep" at INFO, and are printed as well with
    `verbose=True`."""
    out_dir = _Path(out) if out is not None else _Path(_tempfile.mkdtemp(prefix="dynasim-sweep-"))
    lines = _dynasim.sweep_to(_os.fspath(study), _os.fspath(out_dir), shard, workers)
    log = _logging.getLogger("dynasim.sweep")
    for line in lines:
        log.info(line)
        if verbose:
            print(line)
    return SweepResult(
        out=out_dir,
        runs=Table(out_dir / "runs.csv"),
        cells=Table(out_dir / "cells.csv"),
        plots=sorted(out_dir.glob("*.png")),
    )
