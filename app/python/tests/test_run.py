"""dynasim.run and dynasim.Session against the CLI: the same numbers, bit for bit."""

import csv
import subprocess
import threading

import numpy as np
import pytest

import dynasim

# Open water, a pool with sonars and a mission, an obstacle, a moving platform with contacts,
# a recovery into it, a casualty, a current: every kind of column the CSV has.
SCENARIOS = [
    "default.toml",
    "pool-box.toml",
    "pool-obstacle.toml",
    "platform-cage.toml",
    "platform-recovery.toml",
    "casualty-hardover.toml",
    "drift-in-current.toml",
]


def cli_csv(dynasim_bin, scenario_path, tmp_path, log_hz=None):
    out = tmp_path / "cli.csv"
    cmd = [dynasim_bin, "run", str(scenario_path), "--csv", str(out)]
    if log_hz is not None:
        cmd += ["--log-hz", str(log_hz)]
    subprocess.run(cmd, check=True, capture_output=True)
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def assert_same_as_csv(run, header, body):
    assert run.columns == header
    assert len(run) == len(body)
    for j, name in enumerate(header):
        cells = [r[j] for r in body]
        got = run[name]
        if name == "contact_surface":
            assert list(got) == [c if c != "" else None for c in cells]
            continue
        want = np.array([float(c) if c != "" else np.nan for c in cells])
        # Bit for bit: the same f64s, NaN exactly where the CSV's cell is empty.
        assert np.array_equal(np.isnan(got), np.isnan(want)), name
        assert np.array_equal(
            got[~np.isnan(got)].view(np.uint64), want[~np.isnan(want)].view(np.uint64)
        ), name


@pytest.mark.parametrize("name", SCENARIOS)
def test_run_equals_the_cli_csv_bit_for_bit(name, repo, dynasim_bin, tmp_path):
    path = repo / "assets" / "scenarios" / name
    header, body = cli_csv(dynasim_bin, path, tmp_path)
    run = dynasim.run(dynasim.Scenario.from_file(str(path)))
    assert_same_as_csv(run, header, body)
    assert run.summary["rows"] == len(body)


def test_a_built_scenario_equals_its_toml_through_the_cli(dynasim_bin, tmp_path):
    s = dynasim.Scenario.build(
        vehicle="remus100",
        duration_s=30.0,
        initial={"z_m": 5.0, "u_mps": 1.5, "rpm": 1500},
        commands=[{"at_s": 5.0, "rudder_deg": 10.0}],
    )
    f = tmp_path / "built.toml"
    f.write_text(s.to_toml())
    header, body = cli_csv(dynasim_bin, f, tmp_path, log_hz=20)
    assert_same_as_csv(dynasim.run(s, log_hz=20), header, body)


def test_stepping_one_step_at_a_time_equals_one_long_run(repo):
    s = dynasim.Scenario.from_file(str(repo / "assets" / "scenarios" / "pool-box.toml"))
    run = dynasim.run(s, log_hz=100)  # a row every step
    sim = dynasim.Session(s)
    rows = [sim.row()]
    while sim.step(1):
        rows.append(sim.row())
    assert sim.finished and len(rows) == len(run)
    for name in run.numeric_columns:
        got = np.array([r[name] for r in rows])
        assert np.array_equal(got, run[name], equal_nan=True), name
    # Steps taken in blocks give the same end.
    blocks = dynasim.Session(s)
    while blocks.step(37):
        pass
    assert np.array_equal(blocks.state_vector(), sim.state_vector())


def test_session_commands_move_the_fins_and_the_vehicle():
    s = dynasim.Scenario.build(vehicle="remus100", duration_s=20.0, z_m=5.0, u_mps=1.5, rpm=1500)
    sim = dynasim.Session(s)
    sim.command(rudder_deg=10.0)
    sim.step(500)
    st = sim.state
    assert st.t_s == pytest.approx(5.0)
    assert st.commands["rudder_top"] == pytest.approx(np.radians(10.0))
    straight = dynasim.Session(s)
    straight.step(500)
    # A rudder command turns it away from the uncommanded vehicle's heading.
    assert abs(st.attitude_rad[2] - straight.state.attitude_rad[2]) > 0.1
    assert sim.step(10_000) == 1500 and sim.finished and sim.step() == 0


def test_a_manual_command_while_a_mission_flies_warns_and_after_stop_mission_does_not():
    import warnings

    s = dynasim.Scenario.build(vehicle="remus100", duration_s=60.0, z_m=5.0, u_mps=1.5, rpm=1500)
    sim = dynasim.Session(s)
    sim.start_mission(kind="waypoints", law="los", speed_mps=1.5, lookahead_m=8.0,
                      waypoints=[{"x_m": 0.0, "y_m": 0.0, "z_m": 5.0},
                                 {"x_m": 80.0, "y_m": 0.0, "z_m": 5.0}])
    sim.step(10)
    with pytest.warns(dynasim.MissionOverrideWarning, match="stop_mission"):
        sim.command(rudder_deg=10.0)
    sim.stop_mission()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sim.command(rudder_deg=10.0)
    sim.step(1)
    assert sim.state.commands["rudder_top"] == pytest.approx(np.radians(10.0))


def test_a_mission_started_from_python_is_flown():
    s = dynasim.Scenario.build(vehicle="remus100", duration_s=120.0, z_m=5.0, u_mps=1.5, rpm=1500)
    sim = dynasim.Session(s)
    sim.step(100)
    sim.start_mission(
        kind="waypoints",
        law="los",
        speed_mps=1.5,
        lookahead_m=8.0,
        waypoints=[{"x_m": 60.0, "y_m": 30.0, "z_m": 10.0}, {"x_m": 120.0, "y_m": 30.0, "z_m": 10.0}],
    )
    assert sim.mission_active
    sim.step(8000)
    g = sim.guidance
    assert g is not None and abs(g["cross_track_m"]) < 2.0
    assert abs(sim.state.position_ned_m[2] - 10.0) < 1.0


def test_sensors_and_contacts_of_a_pool_run(repo):
    sim = dynasim.Session(str(repo / "assets" / "scenarios" / "platform-cage.toml"))
    sim.step(10_000)
    assert sim.contacts, "the REMUS strikes the cage's front"
    assert sim.contacts[0]["surface"].startswith("platform-")
    assert any("contact with platform" in e for e in sim.events)
    r = sim.sensors
    assert r["depth_m"] == pytest.approx(sim.state.depth_m, abs=1.0)


def test_run_to_pandas_and_arrow(repo):
    run = dynasim.run(str(repo / "assets" / "scenarios" / "platform-cage.toml"))
    df = run.to_pandas()
    assert df.index.name == "t_s" and np.array_equal(df.index.to_numpy(), run["t_s"])
    assert list(df.columns) == [c for c in run.columns if c != "t_s"] and len(df) == len(run)
    assert list(run.to_pandas(index=None).columns) == run.columns
    table = run.to_arrow()
    assert table.num_rows == len(run)
    assert table.column("contact_surface").null_count < len(run)
    cross = table.column("cross_track_m")
    assert cross.null_count == np.isnan(run["cross_track_m"]).sum() > 0
    assert np.array_equal(cross.to_numpy(zero_copy_only=False), run["cross_track_m"], equal_nan=True)


def test_threads_give_the_results_of_sequential_runs(repo):
    names = SCENARIOS[:4]
    scenarios = [dynasim.Scenario.from_file(str(repo / "assets" / "scenarios" / n)) for n in names]
    sequential = [dynasim.run(s).to_numpy() for s in scenarios]
    threaded = [None] * len(scenarios)

    def work(i):
        threaded[i] = dynasim.run(scenarios[i]).to_numpy()

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(scenarios))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(sequential, threaded):
        assert np.array_equal(a, b, equal_nan=True)

    # Sessions stepped in threads too.
    ends = [None] * len(scenarios)

    def step(i):
        sim = dynasim.Session(scenarios[i])
        while sim.step(250):
            pass
        ends[i] = sim.state_vector()

    threads = [threading.Thread(target=step, args=(i,)) for i in range(len(scenarios))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for s, e in zip(scenarios, ends):
        alone = dynasim.Session(s)
        while alone.step(1000):
            pass
        assert np.array_equal(alone.state_vector(), e)


def test_the_offscreen_renderer_draws_a_session(repo):
    sim = dynasim.Session(str(repo / "assets" / "scenarios" / "pool-box.toml"))
    sim.step(300)
    img = sim.render(320, 180, "external")
    assert img.shape == (180, 320, 3) and img.dtype == np.uint8
    # A picture, not a blank: many distinct colours.
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50


def test_the_readme_example_runs(repo, monkeypatch):
    text = (repo / "README.md").read_text()
    start = text.index("```python\nimport dynasim")
    code = text[start + len("```python\n") : text.index("```", start + 10)]
    monkeypatch.chdir(repo)
    exec(compile(code, "README.md", "exec"), {})


def test_a_run_and_a_session_save_rerun_recordings_like_the_cli(repo, dynasim_bin, tmp_path):
    path = repo / "assets" / "scenarios" / "pool-box.toml"
    cli = tmp_path / "cli.rrd"
    subprocess.run([dynasim_bin, "run", str(path), "--rerun", "save", str(cli)], check=True, capture_output=True)
    from_run = tmp_path / "run.rrd"
    run = dynasim.run(str(path), rerun=from_run)
    assert len(run) > 0
    sim = dynasim.Session(str(path), rerun=tmp_path / "session.rrd")
    while sim.step(500):
        pass
    frames = sim.close_rerun()
    assert frames is not None and frames > 1000 and sim.close_rerun() is None
    size = cli.stat().st_size
    for f in (from_run, tmp_path / "session.rrd"):
        data = f.read_bytes()
        # rerun's file header, and about the CLI's bytes (ids and timestamps differ).
        assert data[:4] == cli.read_bytes()[:4]
        assert 0.8 * size < len(data) < 1.25 * size, (f, len(data), size)
    with pytest.raises(dynasim.InputError):
        dynasim.run(str(path), rerun=tmp_path / "x.rrd", rerun_hz=0.0)


def test_a_session_on_navigation_gives_its_estimate(repo):
    # nav-survey: the estimate is where guidance flies, near the truth, and the CSV's nav
    # columns are the same numbers.
    s = dynasim.Scenario.from_file(str(repo / "assets/scenarios/nav-survey.toml"))
    sim = dynasim.Session(s)
    sim.step(2000)
    e = sim.estimate
    assert e is not None and set(e) >= {"position_ned_m", "sigma_ned_m", "error_m"}
    truth = sim.state.position_ned_m
    assert abs(np.linalg.norm(truth - e["position_ned_m"]) - e["error_m"]) < 1e-9
    assert e["error_m"] < 1.0 and (e["sigma_ned_m"] > 0).all()
    row = sim.row()
    assert row["nav_x_m"] == e["position_ned_m"][0]
    assert dynasim.Session(dynasim.Scenario.build(vehicle="remus100", duration_s=5.0)).estimate is None


def test_a_session_is_a_context_manager_that_closes_its_recording(tmp_path):
    rrd = tmp_path / "s.rrd"
    with dynasim.Session(dynasim.Scenario.build("remus100", 1.0), rerun=rrd) as sim:
        sim.step(20)
    assert rrd.stat().st_size > 0
    assert sim.close_rerun() is None  # already closed by the block


def test_bad_step_counts_are_input_errors():
    sim = dynasim.Session(dynasim.Scenario.build("remus100", 1.0))
    for bad in (-1, 1.5, "3", True):
        with pytest.raises(dynasim.InputError, match="step: n"):
            sim.step(bad)
    assert sim.step(np.int64(3)) == 3


def test_one_session_stepped_from_two_threads_is_the_modules_error():
    sim = dynasim.Session(dynasim.Scenario.build("remus100", 600.0), endless=True)
    errors = []
    started = threading.Event()

    def long_step():
        started.set()
        sim.step(3_000_000)

    t = threading.Thread(target=long_step)
    t.start()
    started.wait()
    import time

    time.sleep(0.05)
    try:
        sim.step(1)
    except dynasim.DynasimError as e:
        errors.append(str(e))
    t.join()
    assert errors and "another thread" in errors[0]


def test_a_restored_state_steps_on_exactly_as_the_first_time():
    # A mission, a varying current and noisy sensors: every part of the run's state matters.
    s = dynasim.Scenario.from_toml(
        dynasim.examples.text("pool-box")
        + "\n[current]\nspeed_mps = 0.1\ndirection_deg = 30.0\nspeed_sigma_mps = 0.05\n"
        "time_constant_s = 10.0\n[sensors.depth]\nnoise_sigma_m = 0.05\n"
    )
    sim = dynasim.Session(s)
    sim.step(300)
    snap = sim.get_state()
    assert snap.t_s == pytest.approx(sim.t_s)
    sim.step(700)
    first = (sim.state_vector(), repr(sim.row()), sim.sensors)
    sim.set_state(snap)
    assert sim.t_s == snap.t_s
    sim.step(700)
    again = (sim.state_vector(), repr(sim.row()), sim.sensors)
    assert np.array_equal(first[0], again[0])
    assert first[1] == again[1]  # every CSV column, to the last bit (repr is exact)
    assert first[2] == again[2]
    other = dynasim.Session(dynasim.Scenario.build("remus100", 5.0))
    with pytest.raises(dynasim.InputError, match="another scenario"):
        other.set_state(snap)


def test_scenarios_pickle_through_their_text():
    import pickle

    s = dynasim.examples.scenario("pool-box")
    back = pickle.loads(pickle.dumps(s))
    assert back.to_toml() == s.to_toml() and back.path == s.path
    a = dynasim.run(s, log_hz=1.0)
    b = dynasim.run(back, log_hz=1.0)
    assert np.array_equal(a.to_numpy(), b.to_numpy(), equal_nan=True)


def test_a_recording_session_stepped_to_its_end_is_dynasim_run(repo):
    for name in ("pool-box.toml", "platform-cage.toml"):
        s = dynasim.Scenario.from_file(repo / "assets" / "scenarios" / name)
        whole = dynasim.run(s, log_hz=5.0)
        sim = dynasim.Session(s, record=True, log_hz=5.0)
        while not sim.finished:
            sim.step(997)  # blocks that do not line up with the rows
        run = sim.to_run()
        assert run.columns == whole.columns and len(run) == len(whole)
        assert np.array_equal(run.to_numpy(), whole.to_numpy(), equal_nan=True), name
        assert list(run["contact_surface"]) == list(whole["contact_surface"])
        for k in ("steps", "rows", "distance_m", "max_depth_m", "final_position_ned_m", "contacts"):
            assert run.summary[k] == whole.summary[k], (name, k)
        assert run.events == whole.events
    with pytest.raises(dynasim.InputError, match="record=True"):
        dynasim.Session(s).to_run()
    with pytest.raises(dynasim.InputError, match="endless"):
        dynasim.Session(s, endless=True, record=True)
