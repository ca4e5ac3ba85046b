#!/usr/bin/env python3
"""The Python module's figures (README, "dynasim from Python"):

1. the overhead of `Session.step(1)` from Python: time a call minus the Rust step it takes
   (the step's own time from one `step(n)` call of many steps), open water;
2. `dynasim.run` of assets/scenarios/one-hour.toml against `dynasim run ... --csv` (the CLI
   writes the CSV, Python gathers the same columns), fastest of `--repeat` each;
3. the same REMUS 100 straight run (fins at zero, the screw at 1525 rpm from rest, 0.02 s
   steps) in dynasim and in PythonVehicleSimulator's `remus100` (Fossen; a checkout given by
   `--pvs DIR`, e.g. `git clone https://github.com/cybergalactic/PythonVehicleSimulator`; it
   imports matplotlib), its loop written without the demo's per-step `np.vstack`;
4. Gymnasium: DepthHeading-v0 env steps a second with a random policy, one env and the native
   vector env (`make_vec(..., vectorization_mode="vector_entry_point")`, `--num-envs`), and
   what a reset costs (`--rl-only` runs only this part).

The first line says which cargo profile built the module (`maturin develop` builds dev, as
tests/python.sh does; `--release` builds release): the figures are that profile's.

Build both sides with the same profile: `maturin develop --release` (or `pip install
./app/python`) and `cargo build --release`, then

    python app/python/bench/bench.py --cli target/release/dynasim --pvs ../PythonVehicleSimulator
"""

from __future__ import annotations

import argparse
import importlib
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import dynasim

REPO = Path(__file__).resolve().parents[3]


def fastest(fn, repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def step_overhead(calls: int) -> None:
    s = dynasim.Scenario.build(vehicle="remus100", duration_s=1e6, z_m=10.0, u_mps=1.5, rpm=1500)
    one = dynasim.Session(s, endless=True)
    many = dynasim.Session(s, endless=True)
    one.step(1000)
    many.step(1000)
    step = one._s.step  # the native method, as a tight loop would hold it
    t_calls = fastest(lambda: [step(1) for _ in range(calls)], 3) / calls
    t_rust = fastest(lambda: many.step(calls), 3) / calls
    print(f"step(1) from Python        {t_calls * 1e6:8.3f} us a call")
    print(f"the step itself (Rust)     {t_rust * 1e6:8.3f} us a step (step({calls}))")
    print(f"overhead of a call         {(t_calls - t_rust) * 1e6:8.3f} us (target < 3 us)")
    w = dynasim.Session(s, endless=True)
    wrapped = fastest(lambda: [w.step(1) for _ in range(calls)], 3) / calls
    print(f"through dynasim.Session    {(wrapped - t_rust) * 1e6:8.3f} us overhead a call")


def one_hour(cli: str, repeat: int) -> None:
    path = REPO / "assets" / "scenarios" / "one-hour.toml"
    scenario = dynasim.Scenario.from_file(str(path))
    with tempfile.TemporaryDirectory() as d:
        csv = Path(d) / "one-hour.csv"
        t_cli = fastest(
            lambda: subprocess.run(
                [cli, "run", str(path), "--csv", str(csv)], check=True, capture_output=True
            ),
            repeat,
        )
    t_py = fastest(lambda: dynasim.run(scenario), repeat)
    print(f"one-hour.toml, CLI --csv   {t_cli:8.3f} s (process start included)")
    print(f"one-hour.toml, dynasim.run {t_py:8.3f} s")
    print(f"Python / CLI               {t_py / t_cli:8.3f} (target within 10 %)")
    # Runs in threads: the GIL is released while each steps.
    import os
    import threading

    n = os.cpu_count() or 1

    def threaded():
        ts = [threading.Thread(target=dynasim.run, args=(scenario,)) for _ in range(n)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    t_threads = fastest(threaded, max(1, repeat // 2))
    print(f"{n} at once in {n} threads    {t_threads:8.3f} s ({n * t_py / t_threads:.2f}x the throughput of one)")


def pvs_straight_run(pvs: Path, duration_s: float, dt_s: float):
    sys.path.insert(0, str(pvs / "src"))
    gnc = importlib.import_module("python_vehicle_simulator.lib.gnc")
    remus = importlib.import_module("python_vehicle_simulator.vehicles.remus100")
    vehicle = remus.remus100()
    n = int(round(duration_s / dt_s))
    eta = np.zeros(6)
    nu = vehicle.nu.copy()
    u_actual = vehicle.u_actual.copy()
    u_control = np.array([0.0, 0.0, 1525.0])
    out = np.empty((n + 1, 12))
    t = time.perf_counter()
    for i in range(n + 1):
        out[i, :6] = eta
        out[i, 6:] = nu
        nu, u_actual = vehicle.dynamics(eta, nu, u_actual, u_control, dt_s)
        eta = gnc.attitudeEuler(eta, nu, dt_s)
    wall = time.perf_counter() - t
    return wall, n, out[-1]


def straight_run(pvs: Path, duration_s: float, dt_s: float, repeat: int) -> None:
    scenario = dynasim.Scenario.build(
        vehicle="remus100",
        duration_s=duration_s,
        dt_s=dt_s,
        z_m=10.0,
        commands=[{"at_s": 0.0, "rpm": 1525.0}],
    )
    t_dyn = fastest(lambda: dynasim.run(scenario, log_hz=1.0 / dt_s), repeat)
    run = dynasim.run(scenario, log_hz=1.0 / dt_s)
    steps = run.summary["steps"]
    print(f"REMUS 100 straight run, {duration_s:.0f} s at dt {dt_s} s ({steps} steps, every step logged)")
    t_1hz = fastest(lambda: dynasim.run(scenario, log_hz=1.0), repeat)
    print(f"  dynasim.run              {t_dyn:10.4f} s  {steps / t_dyn:12.0f} steps/s")
    print(f"  dynasim.run, rows at 1 Hz{t_1hz:10.4f} s  {steps / t_1hz:12.0f} steps/s")
    if pvs is None:
        print("  PythonVehicleSimulator   (give --pvs DIR to compare)")
        return
    wall, n, last = min(
        (pvs_straight_run(pvs, duration_s, dt_s) for _ in range(max(1, repeat // 3))),
        key=lambda r: r[0],
    )
    print(f"  PythonVehicleSimulator   {wall:10.4f} s  {n / wall:12.0f} steps/s")
    print(f"  ratio                    {wall / t_dyn:10.0f} x faster in dynasim (every step logged in both)")
    print(
        f"  end, dynasim: x {run['x_m'][-1]:.1f} m, depth {run['z_m'][-1]:.1f} m, "
        f"u {run['u_mps'][-1]:.2f} m/s; PVS: x {last[0]:.1f} m, depth {last[2] + 10.0:.1f} m, "
        f"u {last[6]:.2f} m/s (different REMUS 100 models: Prestero's coefficients here, "
        "Fossen's there; RK4 here, Euler there)"
    )


def module_profile() -> str:
    """The cargo profile the native module was built with (`maturin develop` builds dev,
    `--release` release)."""
    return dynasim._dynasim.build_profile


def rl(num_envs: int, seconds: float) -> None:
    import gymnasium

    import dynasim.gym  # noqa: F401

    env = gymnasium.make("dynasim/DepthHeading-v0")
    env.reset(seed=0)
    env.action_space.seed(0)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        steps += 1
        if term or trunc:
            env.reset()
    single = steps / (time.perf_counter() - start)
    t_reset = fastest(lambda: env.reset(), 50)
    print(f"DepthHeading-v0, 1 env     {single:10.0f} env steps/s; reset {t_reset * 1e6:8.1f} us")
    venv = gymnasium.make_vec(
        "dynasim/DepthHeading-v0", num_envs=num_envs, vectorization_mode="vector_entry_point"
    )
    venv.reset(seed=0)
    actions = [venv.action_space.sample() for _ in range(16)]
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        venv.step(actions[steps % 16])
        steps += 1
    vector = steps * num_envs / (time.perf_counter() - start)
    inner = venv.unwrapped
    t_vreset = fastest(lambda: inner._reset_one(0, None), 200)
    print(
        f"DepthHeading-v0, {num_envs} envs   {vector:10.0f} env steps/s (native vector env); "
        f"reset of one {t_vreset * 1e6:8.1f} us (target >= 200 000, <= 50 us)"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", default=str(REPO / "target" / "release" / "dynasim"))
    ap.add_argument("--pvs", type=Path, default=None, help="a PythonVehicleSimulator checkout")
    ap.add_argument("--calls", type=int, default=200_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--straight-s", type=float, default=600.0)
    ap.add_argument("--num-envs", type=int, default=64)
    ap.add_argument("--rl-seconds", type=float, default=5.0)
    ap.add_argument("--rl-only", action="store_true")
    args = ap.parse_args()
    print(
        f"dynasim {dynasim.__version__} ({module_profile()} profile), Python "
        f"{sys.version.split()[0]}, numpy {np.__version__}"
    )
    if args.rl_only:
        rl(args.num_envs, args.rl_seconds)
        return
    step_overhead(args.calls)
    one_hour(args.cli, args.repeat)
    straight_run(args.pvs, args.straight_s, 0.02, args.repeat)
    rl(args.num_envs, args.rl_seconds)


if __name__ == "__main__":
    main()
