"""Bad input raises dynasim.InputError with the file, field and message the CLI prints."""

import subprocess

import pytest

import dynasim


def test_a_bad_field_names_the_file_and_the_field(tmp_path, dynasim_bin):
    f = tmp_path / "bad.toml"
    f.write_text('vehicle = "remus100"\nduration_s = 10.0\n[initial]\nz_m = -1e400\n')
    with pytest.raises(dynasim.InputError) as e:
        dynasim.Scenario.from_file(str(f))
    cli = subprocess.run([dynasim_bin, "check", str(f)], capture_output=True, text=True)
    assert cli.returncode != 0
    assert str(e.value) in cli.stderr
    assert e.value.file == str(f)


def test_a_syntax_error_has_its_line_and_column():
    with pytest.raises(dynasim.InputError) as e:
        dynasim.Scenario.from_toml('vehicle = "remus100"\nduration_s = = 3\n', name="s.toml")
    assert e.value.file == "s.toml" and e.value.line == 2 and e.value.column is not None


def test_an_unknown_vehicle_lists_the_known():
    with pytest.raises(dynasim.InputError) as e:
        dynasim.Scenario.build(vehicle="nautilus", duration_s=5.0)
    assert "remus100" in str(e.value) and e.value.field == "vehicle"


def test_an_unknown_field_and_a_bad_value_from_a_dict():
    with pytest.raises(dynasim.InputError) as e:
        dynasim.Scenario.from_dict({"vehicle": "remus100", "duration_s": 5.0, "speed": 3})
    assert "speed" in str(e.value)
    with pytest.raises(dynasim.InputError) as e:
        dynasim.Scenario.build(vehicle="remus100", duration_s=-5.0)
    assert e.value.field == "duration_s" and "> 0" in str(e.value)
    with pytest.raises(dynasim.InputError):
        dynasim.Scenario.from_dict({"vehicle": "remus100", "duration_s": object()})


def test_a_missing_file():
    with pytest.raises(dynasim.InputError) as e:
        dynasim.Scenario.from_file("/nonexistent/scenario.toml")
    assert "cannot read" in str(e.value)


def test_a_start_outside_the_terrain_is_an_input_error():
    s = dynasim.Scenario.build(vehicle="nps-auv-iii", duration_s=5.0, terrain="pool", x_m=500.0, y_m=0.0, z_m=1.0)
    with pytest.raises(dynasim.InputError):
        s.check()
    with pytest.raises(dynasim.InputError):
        dynasim.run(s)


def test_session_commands_and_missions_are_checked():
    sim = dynasim.Session(dynasim.Scenario.build(vehicle="remus100", duration_s=5.0))
    with pytest.raises(dynasim.InputError, match="bow_plane"):
        sim.command(bow_plane_deg=5.0)  # the REMUS 100 has none
    with pytest.raises(dynasim.InputError):
        sim.command(flaps=1.0)
    with pytest.raises(dynasim.InputError):
        sim.command(rudder_deg=float("nan"))
    with pytest.raises(dynasim.InputError):
        sim.start_mission(kind="figure-9")
    with pytest.raises(dynasim.InputError):
        sim.start_mission(kind="waypoints", law="los", waypoints=[])
    with pytest.raises(dynasim.InputError):
        dynasim.run(dynasim.Scenario.build(vehicle="remus100", duration_s=5.0), log_hz=0.0)


def test_no_panic_crosses_into_python():
    # Hostile values everywhere a scenario takes a number: each is an InputError, never a
    # PanicException (a BaseException, not an Exception).
    for field, value in [
        ("duration_s", float("inf")),
        ("duration_s", 1e300),
        ("dt_s", 0.0),
        ("dt_s", float("nan")),
        ("seed", -1),
        ("log_hz", -3.0),
    ]:
        with pytest.raises(dynasim.InputError):
            dynasim.Scenario.from_dict({"vehicle": "remus100", "duration_s": 5.0, field: value})
    with pytest.raises(dynasim.InputError):
        dynasim.manoeuvres("remus100", rudder_deg=-1.0)
    with pytest.raises(dynasim.InputError):
        dynasim.manoeuvres("remus100", set={"hydro.N.nonsense": 1.0})


def test_a_run_too_big_for_memory_is_refused_before_it_starts():
    s = dynasim.Scenario.build(vehicle="remus100", duration_s=3.0e6)
    with pytest.raises(dynasim.InputError, match="GB") as e:
        dynasim.run(s, log_hz=100.0)
    assert e.value.field == "log_hz"


def test_a_refused_step_raises_simulation_error_every_time_after():
    # Surge drag tuned to push instead of resist: the speed runs away until the guard refuses
    # the step, then every later one; dynasim.run says the same.
    text = (
        'vehicle = "nps-auv-iii"\nduration_s = 30.0\n[initial]\nz_m = 2.0\nu_mps = 1.0\n'
        "[[commands]]\nat_s = 0.0\ncoefficients = { 'hydro.X.\"u*|u|\"' = 0.05 }\n"
    )
    s = dynasim.Scenario.from_toml(text, name="diverge.toml")
    sim = dynasim.Session(s)
    with pytest.raises(dynasim.SimulationError, match="step guard") as e:
        sim.step(3000)
    assert 0.0 < e.value.t_s < 30.0
    t = sim.t_s
    with pytest.raises(dynasim.SimulationError):
        sim.step()
    assert sim.t_s == t
    with pytest.raises(dynasim.SimulationError, match="step guard"):
        dynasim.run(s)


def test_random_scenario_dicts_raise_only_input_error():
    # A seeded stream of hostile scenario dicts: wrong types, out-of-range numbers, unknown
    # fields, nested garbage. Each either builds or raises InputError; nothing else escapes.
    import random

    rng = random.Random(16)
    values = [0, -1, 1, 2**63, -(2**63), 1e300, -1e300, float("nan"), float("inf"), 0.5,
              "", "remus100", "pool", "bay", "x" * 300, True, [], [1, "a"], {}, {"a": 1}, None]
    fields = ["vehicle", "duration_s", "dt_s", "mode", "seed", "log_hz", "terrain", "initial",
              "current", "water", "mission", "commands", "casualties", "obstacles", "sensors",
              "avoider", "platform", "bogus"]
    subfields = ["x_m", "y_m", "z_m", "u_mps", "rpm", "kind", "law", "speed_mps", "at_s",
                 "rudder_deg", "waypoints", "speed_kn", "depth_m", "name", "max_range_m"]
    built = 0
    for _ in range(3000):
        d = {"vehicle": "remus100", "duration_s": 5.0}
        for _ in range(rng.randint(1, 4)):
            f = rng.choice(fields)
            if f in ("initial", "current", "water", "mission", "sensors", "avoider", "platform"):
                d[f] = {rng.choice(subfields): rng.choice(values) for _ in range(rng.randint(0, 3))}
            elif f in ("commands", "casualties", "obstacles"):
                d[f] = [{rng.choice(subfields): rng.choice(values)} for _ in range(rng.randint(0, 2))]
            else:
                d[f] = rng.choice(values)
        try:
            s = dynasim.Scenario.from_dict(d)
            s.check()
            built += 1
        except dynasim.InputError:
            pass
    assert built > 0


def test_typed_options_refuse_bad_shards_sizes_and_rates(tmp_path, repo):
    # The library's Shard, Size and StreamOptions check what Python hands them: each error names
    # the argument and what was expected (no text built for the CLI's parsers to read back).
    study = repo / "assets/studies/recovery-matrix.toml"
    for k, n in [(3, 2), (0, 4), (1, 0)]:
        with pytest.raises(dynasim.InputError, match="1 ≤ K ≤ N") as e:
            dynasim.sweep(study, out=tmp_path / "s", shard=(k, n))
        assert e.value.field == "shard"
    sim = dynasim.Session(dynasim.Scenario.build(vehicle="remus100", duration_s=5.0))
    for w, h, field in [(8, 100, "width"), (100, 9000, "height")]:
        with pytest.raises(dynasim.InputError, match="16..=8192 pixels") as e:
            sim.render(width=w, height=h)
        assert e.value.field == field
    for hz in [0.0, -2.0, float("nan")]:
        with pytest.raises(dynasim.InputError, match="expected a rate > 0") as e:
            dynasim.run(
                dynasim.Scenario.build(vehicle="remus100", duration_s=5.0),
                rerun=tmp_path / "r.rrd",
                rerun_hz=hz,
            )
        assert e.value.field == "rerun_hz"
