//! Fuzzed command lines: argument vectors built from the CLI's own subcommands and flags (read
//! from clap's description of it) with awkward values, parsed as `dynasim` parses them, and
//! the quick commands (`check`, `vehicles`, `path-report`, `linearize` without plots, a capped
//! number of `manoeuvres`)
//! carried out; plus the value parsers (`--size`, `--at`/`--every`/`--exit-after`, `--view`,
//! `--camera`) on any string. Every case ends in a parse, a run or a one-line error; never a
//! panic.
//!
//! `DYNASIM_FUZZ_CASES=1000000 cargo test --test fuzz_cli -- --nocapture` is the long mode.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

#[path = "../app/world/tests/mutate/mod.rs"]
mod mutate;

use clap::{CommandFactory, Parser};
use dynasim::cli::{execute, Cli, Command};
use dynasim::render_cmd::{parse_camera, parse_size, parse_time_s};
use dynasim_scene::camera::{parse_view, ExternalView};
use mutate::{fuzz, AWKWARD};
use proptest::prelude::*;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};

/// How many `manoeuvres` commands a run carries out (each flies three manoeuvres).
const MANOEUVRES_RUNS: u32 = 60;

/// Every long flag of every subcommand, as `--name`.
fn flags() -> Vec<String> {
    let mut out: Vec<String> = Cli::command()
        .get_subcommands()
        .flat_map(|c| {
            c.get_arguments()
                .filter_map(|a| a.get_long())
                .collect::<Vec<_>>()
        })
        .map(|l| format!("--{l}"))
        .collect();
    out.extend(["-h", "--version", "--", "-x", "--no-such-flag"].map(str::to_string));
    out.sort();
    out.dedup();
    out
}

fn values() -> Vec<String> {
    let mut v: Vec<String> = AWKWARD.iter().map(|s| s.to_string()).collect();
    v.extend(
        [
            "1280x720",
            "16x16",
            "0x0",
            "8193x10",
            "100000x100000",
            "axb",
            "x",
            "30s",
            "1.5s",
            "2m",
            "1h",
            "-1s",
            "nan s",
            "1e308s",
            "0s",
            "ms",
            "external",
            "cockpit",
            "follow",
            "incl=30,az=-40,dist=50",
            "incl=nan",
            "dist=-1",
            "aim=1e300",
            "=,=",
            "save",
            "serve",
            "connect",
            "spawn",
            "/dev/null",
            "/",
            "/nonexistent/x.toml",
            "assets/scenarios/pool-box.toml",
            "assets/scenarios/pool-waypoints-dubins.toml",
            "assets/vehicles/remus100.toml",
            "nps-auv",
            "nps-auv-iii",
            "remus100",
            "no-such",
            "hydro.N.\"u*r\"=-0.01",
            "mass.mass_kg=0",
            "added_mass.derivatives.Zwdot=1e9",
            "x=1",
            "=",
            "",
            " ",
            "é",
            "\u{0}",
        ]
        .map(str::to_string),
    );
    v
}

fn argv(flags: Vec<String>, values: Vec<String>) -> impl Strategy<Value = Vec<String>> {
    // The commands carried out come up more often, so that their own checks are reached.
    let subs = vec![
        "window",
        "run",
        "render",
        "check",
        "check",
        "check",
        "vehicles",
        "path-report",
        "path-report",
        "path-report",
        "manoeuvres",
        "manoeuvres",
        "linearize",
        "linearize",
        "compare",
        "identify",
        "figures",
        "help",
        "--help",
        "bogus",
        "",
    ];
    let part = prop_oneof![
        3 => proptest::sample::select(flags.clone()),
        3 => proptest::sample::select(values.clone()),
        1 => "[ -~]{0,12}",
    ];
    (
        proptest::sample::select(subs),
        proptest::collection::vec(part, 0..7),
    )
        .prop_map(|(sub, rest)| {
            let mut v = vec!["dynasim".to_string()];
            if !sub.is_empty() {
                v.push(sub.to_string());
            }
            v.extend(rest);
            v
        })
}

#[test]
fn fuzzed_command_lines_end_in_a_parse_a_run_or_a_one_line_error() {
    // The commands that read files take them relative to the package root.
    std::env::set_current_dir(env!("CARGO_MANIFEST_DIR")).unwrap();
    let strategy = argv(flags(), values());
    let executed = AtomicU64::new(0);
    let manoeuvres = AtomicU32::new(0);
    // accepted: parsed (and, when carried out, ran); refused: parsed, then a one-line error;
    // the rest clap refused with its usage message.
    fuzz("command line", 5, 400, strategy, |_, args, tally| {
        let Ok(cli) = Cli::try_parse_from(&args) else {
            // clap's own messages (usage, help) are several lines by design: they name the
            // flag, and `dynasim` prints them as clap formats them.
            tally.cases += 1;
            return Ok(());
        };
        let quick = match &cli.command {
            Some(Command::Check { .. } | Command::Vehicles | Command::PathReport { .. }) => true,
            // Not with --bode: it would write plots into the package.
            Some(Command::Linearize(a)) => a.bode.is_none(),
            Some(Command::Manoeuvres { .. }) => {
                manoeuvres.fetch_add(1, Ordering::Relaxed) < MANOEUVRES_RUNS
            }
            _ => false,
        };
        let outcome = if quick {
            executed.fetch_add(1, Ordering::Relaxed);
            execute(cli).map_err(|e| format!("{e:#}"))
        } else {
            Ok(())
        };
        if let Err(e) = &outcome {
            prop_assert!(
                !e.contains('\n'),
                "{args:?}: error on more than one line: {e}"
            );
        }
        tally.cases += 1;
        if outcome.is_ok() {
            tally.accepted += 1;
        } else {
            tally.refused += 1;
        }
        Ok(())
    });
    let executed = executed.into_inner();
    println!("fuzz command line: {executed} carried out");
    assert!(executed > 0, "some commands were carried out");
}

#[test]
fn fuzzed_option_values_end_in_a_value_or_a_one_line_error() {
    let awkward: Vec<String> = values();
    let strategy = prop_oneof![
        2 => proptest::sample::select(awkward),
        2 => "[0-9a-z .,=xX+-]{0,16}",
        1 => any::<String>(),
    ];
    fuzz("option values", 6, 2000, strategy, |_, text, tally| {
        let checks: [Result<(), String>; 4] = [
            parse_size(&text)
                .map(|s| {
                    let (w, h) = s.pixels();
                    assert!((16..=8192).contains(&w) && (16..=8192).contains(&h))
                })
                .map_err(|e| format!("{e:#}")),
            parse_time_s(&text)
                .map(|t| assert!(t.is_finite() && t >= 0.0, "{text:?} → {t}"))
                .map_err(|e| format!("{e:#}")),
            parse_view(&text, ExternalView::dynasim(40.0)).map(|v| {
                let finite = [
                    v.inclination_deg,
                    v.azimuth_deg,
                    v.twist_deg,
                    v.near_m,
                    v.far_m,
                    v.aim_body_x_m,
                ]
                .iter()
                .all(|x| x.is_finite());
                assert!(finite, "{text:?} → {v:?}");
            }),
            parse_camera(&text)
                .map(|_| ())
                .map_err(|e| format!("{e:#}")),
        ];
        for c in &checks {
            tally.check(c, "")?;
        }
        Ok(())
    });
}
