"""Hostile inputs from Python, by class (the README's Reliability section lists the classes and
limits). Each case runs in a child Python under a time and memory bound (`bounded`), so a
regression that hangs, blows up memory or kills the interpreter (SIGSEGV) fails its case
instead of taking the suite with it; each states its outcome: an InputError naming the input
and the limit, a KeyboardInterrupt at once, or a bounded run."""

import resource
import subprocess
import sys
import textwrap

import pytest

MEMORY_BYTES = 4 << 30


def bounded(code, timeout_s=120):
    """Runs `code` in a child Python (dynasim imported, `BASE` a small scenario dict, and
    `interrupt_after(s)` sending the child Ctrl-C) with at most 4 GiB of address space and
    `timeout_s` of wall time; returns (exit status, stdout, stderr)."""
    prelude = textwrap.dedent(
        """
        import os, signal, threading, time
        import dynasim
        BASE = {"vehicle": "remus100", "duration_s": 5.0}
        def interrupt_after(seconds):
            threading.Timer(seconds, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        """
    )

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_BYTES, MEMORY_BYTES))

    try:
        p = subprocess.run(
            [sys.executable, "-c", prelude + textwrap.dedent(code)],
            capture_output=True,
            text=True,
            timeout=timeout_s,
            preexec_fn=limit,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"hung: no end within {timeout_s} s")
    return p.returncode, p.stdout, p.stderr


def refused(code, *expected):
    """`code` raises dynasim.InputError (caught in the child, its text printed) whose message
    holds every one of `expected`; returns the message."""
    status, out, err = bounded(
        "try:\n" + textwrap.indent(textwrap.dedent(code), "    ") + "\n"
        "except dynasim.InputError as e:\n"
        "    print('REFUSED field=%s %s' % (e.field, e))\n"
    )
    assert status == 0, f"status {status}: {err[-2000:]}"
    assert out.startswith("REFUSED "), f"not refused: {out!r} {err[-2000:]}"
    for part in expected:
        assert part in out, f"{part!r} not in {out!r}"
    return out


# Recursion and structure ---------------------------------------------------------------


def test_a_dict_that_contains_itself_is_refused_not_a_crash():
    # Converting it recursed until the stack overflowed (SIGSEGV killed Python).
    refused(
        """
        d = dict(BASE)
        d["initial"] = d
        dynasim.Scenario.from_dict(d)
        """,
        "nested more than 32 deep",
    )


def test_a_list_nested_200000_deep_is_refused():
    refused(
        """
        deep = []
        for _ in range(200_000):
            deep = [deep]
        dynasim.Scenario.from_dict({**BASE, "commands": deep})
        """,
        "nested more than 32 deep",
    )


def test_a_million_waypoints_are_refused_within_bounded_memory():
    refused(
        """
        wps = [{"x_m": float(i), "y_m": 0.0, "z_m": 5.0} for i in range(1_000_000)]
        m = {"kind": "waypoints", "law": "los", "speed_mps": 1.5, "waypoints": wps}
        dynasim.Scenario.from_dict({**BASE, "mission": m})
        """,
        "more than 2000000 values",
    )
    # Within the values' limit, the mission's own limit names the count.
    refused(
        """
        wps = [{"x_m": float(i), "y_m": 0.0, "z_m": 5.0} for i in range(20_000)]
        m = {"kind": "waypoints", "law": "los", "speed_mps": 1.5, "waypoints": wps}
        dynasim.Scenario.from_dict({**BASE, "mission": m})
        """,
        "field=mission.waypoints",
        "20000 waypoints, more than the limit of 10000",
    )


# Names that break formats --------------------------------------------------------------


@pytest.mark.parametrize("name", ["a,b\nc", "=HYPERLINK(1)", "x y", "", "s" * 33, "\x1b[31mred"])
def test_a_sonar_name_that_would_break_the_csv_is_refused(name):
    out = refused(
        f"""
        sonar = {{"name": {name!r}, "bearing_deg": 0.0}}
        dynasim.Scenario.from_dict({{**BASE, "sensors": {{"sonar": [sonar]}}}})
        """,
        "field=sensors.sonar[0].name",
        "expected 1 to 32 letters, digits and `_` `-`",
    )
    # Control characters are shown escaped, never raw: no terminal escape, no broken line.
    assert "\x1b" not in out and out.count("\n") == 1


def test_a_vehicle_name_with_control_characters_is_shown_escaped():
    out = refused(
        """dynasim.Scenario.from_dict({**BASE, "vehicle": "nps\\x1b]0;owned\\x07"})""",
        "\\u{1b}]0;owned\\u{7}",
    )
    assert "\x1b" not in out and "\x07" not in out


# Sessions that cannot end --------------------------------------------------------------


def test_ctrl_c_interrupts_an_endless_session_stepping_for_ever():
    # `step(2**62)` held the GIL-free loop for ever and ignored Ctrl-C.
    status, out, err = bounded(
        """
        sim = dynasim.Session(dynasim.Scenario.build(**BASE), endless=True)
        interrupt_after(0.5)
        try:
            sim.step(2**62)
        except KeyboardInterrupt:
            before = sim.step_index
            # Interrupted at a step boundary: the session goes on from there.
            assert before > 0 and sim.step(10) == 10 and sim.step_index == before + 10
            print("INTERRUPTED")
        """,
        timeout_s=60,
    )
    assert status == 0 and out.strip() == "INTERRUPTED", f"{status} {out!r} {err[-2000:]}"


def test_ctrl_c_interrupts_a_long_run():
    status, out, err = bounded(
        """
        s = dynasim.Scenario.build(vehicle="remus100", duration_s=200_000.0)
        interrupt_after(0.5)
        try:
            dynasim.run(s, log_hz=0.01)
        except KeyboardInterrupt:
            print("INTERRUPTED")
        """,
        timeout_s=60,
    )
    assert status == 0 and out.strip() == "INTERRUPTED", f"{status} {out!r} {err[-2000:]}"


def test_ctrl_c_interrupts_a_sweep_leaving_the_runs_it_finished(tmp_path, repo):
    status, out, err = bounded(
        f"""
        interrupt_after(0.5)
        try:
            dynasim.sweep({str(repo / "assets/studies/recovery-matrix.toml")!r},
                          out={str(tmp_path / "m")!r}, workers=2)
        except KeyboardInterrupt:
            print("INTERRUPTED")
        """,
        timeout_s=60,
    )
    assert status == 0 and out.strip() == "INTERRUPTED", f"{status} {out!r} {err[-2000:]}"
    # runs.csv holds the blocks of runs finished before the interrupt (whole rows, the
    # header first); no summary of a study not flown whole.
    lines = (tmp_path / "m" / "runs.csv").read_text().splitlines()
    assert lines[0].startswith("index,cell,") and len(lines) - 1 < 1890
    assert all(len(l.split(",")) == len(lines[0].split(",")) for l in lines)
    assert not (tmp_path / "m" / "cells.csv").exists()


# Numbers without an upper bound --------------------------------------------------------


def test_a_turn_radius_of_1e308_is_refused_before_any_allocation(tmp_path):
    # The planner integrates its path every centimetre: 1e308 m asked for more memory than any
    # machine has (the process aborted).
    study = tmp_path / "big.toml"
    study.write_text(
        'name = "big"\nvehicle = "remus100"\nseed = 1\nruns_per_cell = 1\nrefresh_s = [0.1]\n'
        "platform_speed_kn = [1.0]\nradius_m = [inf]\n[start]\nx_m = -110.0\ny_m = 20.0\n"
        "z_m = -20.0\n[plan]\nturn_radius_m = 1e308\n"
    )
    refused(
        f"dynasim.sweep({str(study)!r}, out={str(tmp_path / 'out')!r})",
        "field=plan.turn_radius_m",
        "more than the planner's limit of 2000 m",
    )
