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
