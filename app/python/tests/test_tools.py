"""dynasim.manoeuvres, dynasim.linearize and dynasim.sweep give the CLI's figures and tables; RecoveryFlight left to
the study's controllers flies the sweep's run."""

import json
import subprocess

import numpy as np
import pytest

import dynasim


def test_vehicles_lists_the_built_ins():
    names = {v["name"] for v in dynasim.vehicles()}
    assert {"nps-auv-iii", "nps-auv", "remus100"} <= names


def test_manoeuvres_are_the_cli_json(dynasim_bin):
    args = ["remus100", "--rudder-deg", "15", "--set", 'hydro.N."u*r"=-3.5', "--json"]
    cli = json.loads(
        subprocess.run([dynasim_bin, "manoeuvres", *args], check=True, capture_output=True, text=True).stdout
    )
    got = dynasim.manoeuvres("remus100", rudder_deg=15.0, set={'hydro.N."u*r"': -3.5})
    text = got.pop("text")
    assert got == cli
    assert "turning" in text and "zig-zag" in text


def test_manoeuvres_hold_depth_is_the_cli_flag(dynasim_bin):
    cli = json.loads(
        subprocess.run(
            [dynasim_bin, "manoeuvres", "remus100", "--hold-depth", "--json"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    )
    got = dynasim.manoeuvres("remus100", hold_depth=True)
    text = got.pop("text")
    assert got == cli
    tc = got["turning_circle"]
    assert tc["depth_held"] and abs(tc["depth_change_m"]) < 1.0
    assert "level: depth" in text and "NOT LEVEL" not in text
    fixed = dynasim.manoeuvres("remus100")["turning_circle"]
    assert not fixed["depth_held"] and fixed["depth_change_m"] > 5.0


def test_linearize_is_the_cli_json_with_numpy_matrices(dynasim_bin):
    args = ["nps-auv", "--speed", "1.5", "--set", 'hydro.N."u*r"=-0.02', "--gain", "heading_kd=0.8", "--json"]
    cli = json.loads(
        subprocess.run([dynasim_bin, "linearize", *args], check=True, capture_output=True, text=True).stdout
    )
    got = dynasim.linearize("nps-auv", 1.5, set={'hydro.N."u*r"': -0.02}, gains={"heading_kd": 0.8})
    A, B = got.pop("A"), got.pop("B")
    assert A.shape == (10, 10) and A.dtype == np.float64
    assert B.shape == (10, len(got["inputs"]))
    # The arrays are the CLI's numbers bit for bit.
    assert np.array_equal(A, np.array(cli["linear"]["a"]))
    assert np.array_equal(B, np.array(cli["linear"]["b"]))
    assert got.pop("states") == ["u", "v", "w", "p", "q", "r", "roll", "pitch", "yaw", "depth"]
    assert got.pop("inputs") == [i["name"] for i in cli["linear"]["inputs"]]
    text = got.pop("text")
    assert "gain margin" in text and "heading_kd=0.8" in text
    for loop in got["closed_loop"]["loops"]:
        for k in ("frequency_radps", "magnitude_db", "phase_deg"):
            assert isinstance(loop[k], np.ndarray)
            loop[k] = loop[k].tolist()
    assert got == cli
    # The eigenvalues of A's dynamic block are the modes the report names.
    eig = np.linalg.eigvals(A[:8, :8])
    for m in got["linear"]["modes"]:
        if not m["name"].endswith("(integrator)"):
            assert np.min(np.abs(eig - complex(m["re"], m["im"]))) < 1e-9 * max(1.0, abs(m["re"]))
    with pytest.raises(dynasim.InputError, match="does not trim"):
        dynasim.linearize("nps-auv", 40.0)
    with pytest.raises(dynasim.InputError, match="not an autopilot gain"):
        dynasim.linearize("nps-auv", 1.5, gains={"rudder_kp": 1.0})


def test_sweep_writes_the_cli_tables(repo, dynasim_bin, tmp_path):
    study = repo / "assets" / "studies" / "recovery-reference.toml"
    subprocess.run(
        [dynasim_bin, "sweep", str(study), "--out", str(tmp_path / "cli")], check=True, capture_output=True
    )
    res = dynasim.sweep(study, out=tmp_path / "py", workers=2)
    for name in ("runs.csv", "cells.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    assert len(res.runs) == 30 and res.cells["success_rate"][0] == 1.0
    assert res.plots, "the sweep's PNG plots"


def test_sweep_tables_have_fixed_dtypes(repo):
    res = dynasim.sweep(repo / "assets" / "studies" / "recovery-reference.toml", workers=2)
    runs, cells = res.runs, res.cells
    assert runs["success"].dtype == bool
    assert runs["seed"].dtype == np.uint64 and runs["index"].dtype == np.int64
    assert runs["failure"].dtype == object
    # Float columns stay float even where every value is whole (the platform's speed, 1 kn).
    for c in ("platform_speed_kn", "radius_m", "refresh_s", "position_error_m", "arrival_time_s"):
        assert runs[c].dtype == np.float64, c
    assert cells["runs"].dtype == np.int64 and cells["success_rate"].dtype == np.float64
    df = runs.to_pandas()
    assert df["success"].dtype == bool and df["seed"].dtype == np.uint64


def test_a_flight_left_to_the_controllers_is_the_sweeps_run(repo):
    study = repo / "assets" / "studies" / "recovery-reference.toml"
    res = dynasim.sweep(study, workers=2)
    for i in (0, 7):
        seed = int(res.runs["seed"][i])
        f = dynasim._dynasim.RecoveryFlight(seed, str(study), 0)
        outcome = None
        while outcome is None:
            outcome = f.advance()
        assert outcome["success"] == res.runs["success"][i]
        assert outcome["steps"] == res.runs["steps"][i]
        assert outcome["position_error_h_m"] == res.runs["position_error_h_m"][i]
        assert outcome["bearing_error_yaw_deg"] == res.runs["bearing_error_yaw_deg"][i]


def test_compare_is_the_cli_json_with_numpy_traces(repo, dynasim_bin, tmp_path):
    scenario = repo / "assets" / "scenarios" / "turning-circle-nps-auv.toml"
    log = tmp_path / "turn.csv"
    subprocess.run(
        [dynasim_bin, "run", str(scenario), "--csv", str(log), "--log-hz", "100"], check=True, capture_output=True
    )
    cli = json.loads(
        subprocess.run(
            [dynasim_bin, "compare", str(log), str(scenario), "--json"], check=True, capture_output=True, text=True
        ).stdout
    )
    got = dynasim.compare(log, scenario)
    t, measured, simulated, text = got.pop("t_s"), got.pop("measured"), got.pop("simulated"), got.pop("text")
    assert got == cli
    assert "identical" in text
    # Its own log from its scenario: the replay is the run bit for bit.
    assert len(t) == cli["comparison"]["rows"] == len(measured["x_m"])
    for name, sim in simulated.items():
        assert np.array_equal(sim, measured[name]), name
    # The vehicle alone with its yaw damping halved: the turn differs, and the figures are
    # the arrays' own.
    tuned = dynasim.compare(log, vehicle="nps-auv", set={'hydro.N."u*r"': -0.008})
    yaw = next(c for c in tuned["comparison"]["channels"] if c["name"] == "yaw_rad")
    d = np.angle(np.exp(1j * (tuned["simulated"]["yaw_rad"] - tuned["measured"]["yaw_rad"])))
    assert yaw["rms"] == pytest.approx(np.sqrt(np.mean(d * d)), rel=1e-12)
    assert yaw["rms"] > 0.05
    with pytest.raises(dynasim.InputError, match="no such column"):
        dynasim.compare(log, vehicle="remus100")
    with pytest.raises(ValueError, match="not both"):
        dynasim.compare(log, scenario, vehicle="nps-auv")


def test_identify_is_the_cli_json(dynasim_bin, tmp_path):
    scenario = tmp_path / "truth.toml"
    scenario.write_text(
        'vehicle = "nps-auv"\nduration_s = 40.0\ndt_s = 0.02\n[initial]\nz_m = 10.0\nu_mps = 1.5\n'
        "rpm = 1200.0\n[[commands]]\nat_s = 0.0\ncoefficients = { 'hydro.N.\"u*r\"' = -0.008 }\n"
        "[[commands]]\nat_s = 5.0\nrudder_deg = 10.0\n"
    )
    log = tmp_path / "turn.csv"
    subprocess.run([dynasim_bin, "run", str(scenario), "--csv", str(log), "--log-hz", "10"], check=True, capture_output=True)
    key = 'hydro.N."u*r"'
    cli = json.loads(
        subprocess.run(
            [dynasim_bin, "identify", str(log), "--vehicle", "nps-auv", "--dt", "0.02", "--fit", key, "--json"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    )
    fitted = tmp_path / "fitted.toml"
    got = dynasim.identify([log], [key], vehicle="nps-auv", dt_s=0.02, out=fitted)
    text = got.pop("text")
    assert got == cli
    assert got["estimates"][0]["value"] == pytest.approx(-0.008, rel=1e-9)
    assert "fitted by dynasim identify" in fitted.read_text()
    assert key in text
    ee = dynasim.identify([log], [key], vehicle="nps-auv", dt_s=0.02, method="equation-error")
    assert ee["method"] == "equation-error"
    assert ee["estimates"][0]["value"] == pytest.approx(-0.008, rel=0.02)
    with pytest.raises(dynasim.InputError, match="no such coefficient"):
        dynasim.identify([log], ["hydro.N.zz"], vehicle="nps-auv")
    with pytest.raises(ValueError, match="no method"):
        dynasim.identify([log], [key], vehicle="nps-auv", method="guess")


def test_trim_holds_the_vehicle_level(repo):
    t = dynasim.trim("remus100", 1500.0)
    assert t["velocity_body_mps"].shape == (3,) and 1.0 < t["velocity_body_mps"][0] < 2.5
    assert abs(t["residual"]) < 1e-6
    # Started in the trim with its fins there, the vehicle flies on level and straight (its
    # pitch is open-loop unstable, so only for a while: 2 s).
    u, v, w = (float(x) for x in t["velocity_body_mps"])
    s = dynasim.Scenario.build(
        "remus100", 2.0, z_m=10.0, u_mps=u, v_mps=v, w_mps=w, rpm=1500.0,
        pitch_deg=float(np.degrees(t["pitch_rad"])), roll_deg=float(np.degrees(t["roll_rad"])),
    )
    sim = dynasim.Session(s)
    sim.command(rudder_rad=t["rudder_rad"], stern_plane_rad=t["stern_plane_rad"])
    sim.step(200)
    st = sim.state
    assert abs(st.velocity_body_mps[0] - u) < 0.01
    assert abs(st.attitude_rad[1] - t["pitch_rad"]) < np.radians(1.0)
    with pytest.raises(dynasim.InputError, match="unknown vehicle|no vehicle|expected one of"):
        dynasim.trim("no-such-vehicle", 1500.0)
    with pytest.raises(dynasim.InputError, match="finite"):
        dynasim.trim("remus100", float("nan"))


def test_the_examples_are_the_repositorys_scenarios(repo):
    files = sorted(p.stem for p in (repo / "assets" / "scenarios").glob("*.toml"))
    assert dynasim.examples.names() == files
    for name in files:
        assert dynasim.examples.text(name) == (repo / "assets" / "scenarios" / f"{name}.toml").read_text()
    s = dynasim.examples.scenario("pool-box")
    assert s.has_mission and s.terrain == "pool"
    with pytest.raises(dynasim.InputError, match="no example"):
        dynasim.examples.scenario("nope")


def test_holds_from_session_command():
    s = dynasim.Scenario.build("remus100", 120.0, z_m=5.0, u_mps=1.5, rpm=1500.0)
    sim = dynasim.Session(s)
    sim.command(depth_m=12.0, heading_deg=90.0)
    assert sim.holds["depth_m"] == 12.0 and sim.holds["heading_rad"] == pytest.approx(np.pi / 2)
    sim.step(9000)
    st = sim.state
    assert abs(st.depth_m - 12.0) < 0.5
    assert abs(st.attitude_rad[2] - np.pi / 2) < 0.05
    sim.command(depth_m="off", heading_deg=None)
    assert sim.holds == {"depth_m": None, "heading_rad": None, "speed_mps": None}
    sim.command(speed_mps="current")
    assert sim.holds["speed_mps"] == pytest.approx(st.velocity_body_mps[0], abs=0.2)
    with pytest.raises(dynasim.InputError, match="'current' or 'off'"):
        sim.command(depth_m="deep")


def test_the_sweep_prints_nothing_and_logs_its_lines(repo, capfd, caplog):
    import logging

    with caplog.at_level(logging.INFO, logger="dynasim.sweep"):
        dynasim.sweep(repo / "assets" / "studies" / "recovery-reference.toml", workers=2)
    out, err = capfd.readouterr()
    assert out == "" and err == ""
    messages = [r.getMessage() for r in caplog.records if r.name == "dynasim.sweep"]
    assert any(m.startswith("sweep ") and "runs/s" in m for m in messages)
    assert any(m.startswith("results ") for m in messages)
    dynasim.sweep(repo / "assets" / "studies" / "recovery-reference.toml", workers=2, verbose=True)
    assert "results " in capfd.readouterr().out
