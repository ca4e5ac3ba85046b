//! The command line: `dynasim run`, `dynasim check`, `dynasim vehicles`.

use crate::headless::{run, RunOptions};
use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use dynasim_sim::catalog;
use dynasim_sim::environment::Water;
use dynasim_sim::{Scenario, VehicleModel};
use std::path::{Path, PathBuf};

/// dynasim: a 3-D simulator for autonomous underwater vehicles (NPS AUV III, Healey & Lienard
/// NPS AUV, REMUS 100).
#[derive(Debug, Parser)]
#[command(name = "dynasim", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario headless, as fast as possible, and print a summary.
    Run {
        /// Scenario file; the embedded default scenario when omitted.
        scenario: Option<PathBuf>,
        /// Write the log to this CSV file.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// CSV rows per simulated second (default: the scenario's log_hz, else 10).
        #[arg(long)]
        log_hz: Option<f64>,
        /// Pace the run to the wall clock.
        #[arg(long)]
        realtime: bool,
    },
    /// Validate scenario or vehicle files without running them.
    Check {
        /// Files to check.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// List the vehicles available to scenarios.
    Vehicles,
    /// Report on a waypoint mission's path by seed 002 §3.2's criteria: length, G0/G1/G2 at
    /// each joint, curvature against the vehicle's limit, interpolating or approximating,
    /// local or global control.
    PathReport {
        /// A scenario with a waypoints mission.
        scenario: PathBuf,
        /// Report every path generator for these waypoints, not just the mission's.
        #[arg(long)]
        all: bool,
    },
    /// Write the seeds' guidance figures as PNG plots.
    Figures {
        /// Directory to write them into.
        #[arg(long, default_value = "figures")]
        out: PathBuf,
    },
}

/// Runs a parsed command line.
pub fn execute(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            scenario,
            csv,
            log_hz,
            realtime,
        } => {
            let mut scenario = match &scenario {
                Some(p) => Scenario::load(p)?,
                None => Scenario::from_toml(
                    Path::new("<embedded default scenario>"),
                    crate::DEFAULT_SCENARIO,
                )?,
            };
            let hz = log_hz.or(scenario.spec.log_hz).unwrap_or(10.0);
            if !(hz.is_finite() && hz > 0.0) {
                bail!("--log-hz: expected a rate > 0, got {hz}");
            }
            let terrain = dynasim_world::prepare(&mut scenario)?;
            let summary = run(
                &scenario,
                terrain,
                &RunOptions {
                    csv: csv.clone(),
                    log_hz: hz,
                    realtime,
                },
            )?;
            print!("{}", summary.report(&scenario, csv.as_deref()));
            Ok(())
        }
        Command::PathReport { scenario, all } => crate::path_report::print(&scenario, all),
        Command::Figures { out } => {
            for f in crate::figures::write_all(&out)? {
                println!("{}: {}", f.path.display(), f.note);
            }
            Ok(())
        }
        Command::Check { files } => {
            for f in &files {
                check_file(f)?;
            }
            Ok(())
        }
        Command::Vehicles => {
            println!("{:<14} {:<10} description", "name", "source");
            for e in catalog::list() {
                let d = match &e.description {
                    Ok(d) => d.clone(),
                    Err(err) => format!("INVALID: {err}"),
                };
                let shadow = if e.shadows_builtin {
                    " (hides the built-in)"
                } else {
                    ""
                };
                println!(
                    "{:<14} {:<10} {d}{shadow}",
                    e.name,
                    if e.source == "built-in" {
                        "built-in"
                    } else {
                        "user"
                    }
                );
                if e.source != "built-in" {
                    println!("{:<14} {}", "", e.source);
                }
            }
            let dirs: Vec<String> = catalog::user_dirs()
                .iter()
                .map(|d| d.display().to_string())
                .collect();
            println!(
                "\nuser vehicle directories searched, in order: {}",
                dirs.join(", ")
            );
            Ok(())
        }
    }
}

/// Checks one file: a scenario (it names a `vehicle`) or a vehicle file (it has `[mass]`).
pub fn check_file(path: &Path) -> Result<()> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let table: toml::Table = dynasim_sim::error::parse_toml(path, &text)?;
    if table.contains_key("vehicle") {
        let mut s = Scenario::from_toml(path, &text)?;
        let terrain = dynasim_world::prepare(&mut s)?;
        let world = match (&s.spec.terrain, terrain) {
            (Some(name), Some(_)) => format!(", terrain {name}"),
            _ => String::new(),
        };
        let mission = s.spec.mission.as_ref().map_or(String::new(), |m| {
            format!(", mission {:?} flown by {:?}", m.kind, m.law)
        });
        println!(
            "{}: ok: scenario, vehicle {} ({}), {} s at dt {} s, {} command steps, {} casualties{mission}{world}",
            path.display(),
            s.model.spec.name,
            s.vehicle_source,
            s.spec.duration_s,
            s.spec.dt_s,
            s.commands.len(),
            s.casualties.len()
        );
    } else if table.contains_key("mass") {
        let v = VehicleModel::from_toml(path, &text, Water::default())?;
        println!(
            "{}: ok: vehicle {}, {} actuators, {} hydrodynamic terms, {} cross-flow strips",
            path.display(),
            v.spec.name,
            v.actuators.len(),
            v.terms.len(),
            v.strips.len()
        );
    } else {
        bail!(
            "{}: neither a scenario (no `vehicle` field) nor a vehicle file (no [mass] table)",
            path.display()
        );
    }
    Ok(())
}
