//! Headless runs: a scenario stepped as fast as it goes (or paced to the wall clock), logged
//! to CSV, summarised.

use anyhow::{Context, Result};
use dynasim_sim::recorder::CsvRecorder;
use dynasim_sim::Scenario;
use dynasim_world::{Terrain, WorldRun};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// CSV output file.
    pub csv: Option<PathBuf>,
    /// CSV rows per simulated second.
    pub log_hz: f64,
    /// Pace to the wall clock.
    pub realtime: bool,
}

/// What a run did.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// Physics steps taken.
    pub steps: u64,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Wall-clock time (s).
    pub wall_s: f64,
    /// CSV rows written.
    pub rows: u64,
    /// Distance through the water column, along the track (m).
    pub distance_m: f64,
    /// Deepest point (m).
    pub max_depth_m: f64,
    /// Final position NED (m).
    pub final_position_m: [f64; 3],
    /// Final roll, pitch, yaw (deg).
    pub final_attitude_deg: [f64; 3],
    /// Final speed through the water (m/s).
    pub final_speed_mps: f64,
    /// Collisions (first steps of contact with a surface).
    pub contacts: usize,
    /// Every world event (contacts, the avoider), as logged.
    pub events: Vec<String>,
}

/// Runs a scenario (prepared by [`dynasim_world::prepare`]) in its terrain to its end,
/// logging each world event to stderr as it happens.
pub fn run(scenario: &Scenario, terrain: Option<Terrain>, opts: &RunOptions) -> Result<RunSummary> {
    run_with(scenario, terrain, opts, &mut |_| Ok(()))
}

/// As [`run`], calling `observe` once before the first step and after every step (the
/// renderer's frame writer hooks in here).
pub fn run_with(
    scenario: &Scenario,
    terrain: Option<Terrain>,
    opts: &RunOptions,
    observe: &mut dyn FnMut(&WorldRun) -> Result<()>,
) -> Result<RunSummary> {
    let mut world = WorldRun::new(scenario, terrain);
    let dt = scenario.spec.dt_s;
    let every = ((1.0 / (opts.log_hz * dt)).round() as u64).max(1);
    let mut recorder = match &opts.csv {
        Some(p) => {
            let f = std::fs::File::create(p)
                .with_context(|| format!("{}: cannot create", p.display()))?;
            Some(
                CsvRecorder::with_columns(f, &world.run, &world.csv_columns())
                    .with_context(|| format!("{}: cannot write", p.display()))?,
            )
        }
        None => None,
    };
    let start = Instant::now();
    let mut distance_m = 0.0;
    let mut max_depth_m = world.run.sim.state.position_ned_m.z;
    let mut last = world.run.sim.state.position_ned_m;
    let mut logged = 0;
    loop {
        for e in &world.events[logged..] {
            eprintln!("{e}");
        }
        logged = world.events.len();
        observe(&world)?;
        if let Some(rec) = recorder.as_mut() {
            if world.run.sim.step_index() % every == 0 {
                let cells = world.csv_cells();
                rec.record_with(&world.run, &cells)
                    .context("writing the CSV log")?;
            }
        }
        if world.finished() {
            break;
        }
        world.step();
        let run = &world.run;
        let p = run.sim.state.position_ned_m;
        distance_m += (p - last).length();
        last = p;
        max_depth_m = max_depth_m.max(p.z);
        if opts.realtime {
            let ahead = run.sim.time_s() - start.elapsed().as_secs_f64();
            if ahead > 0.002 {
                std::thread::sleep(Duration::from_secs_f64(ahead));
            }
        }
    }
    let run = &world.run;
    let (roll, pitch, yaw) = run.sim.euler_rad();
    let s = &run.sim.state;
    Ok(RunSummary {
        steps: run.sim.step_index(),
        sim_time_s: run.sim.time_s(),
        wall_s: start.elapsed().as_secs_f64(),
        rows: recorder.as_ref().map_or(0, CsvRecorder::rows),
        distance_m,
        max_depth_m,
        final_position_m: s.position_ned_m.to_array(),
        final_attitude_deg: [roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()],
        final_speed_mps: (s.nu[0] * s.nu[0] + s.nu[1] * s.nu[1] + s.nu[2] * s.nu[2]).sqrt(),
        contacts: world.contacts().count(),
        events: world.events.iter().map(ToString::to_string).collect(),
    })
}

impl RunSummary {
    /// A short human-readable report.
    pub fn report(&self, scenario: &Scenario, csv: Option<&Path>) -> String {
        let mut o = String::new();
        let m = &scenario.model;
        let _ = writeln!(o, "scenario  {}", scenario.path.display());
        let _ = writeln!(
            o,
            "vehicle   {} ({}) - {}",
            m.spec.name, scenario.vehicle_source, m.spec.description
        );
        let _ = writeln!(
            o,
            "mode      {:?}, dt {} s, {} commands, {} casualties",
            scenario.spec.mode,
            scenario.spec.dt_s,
            scenario.commands.len(),
            scenario.casualties.len()
        );
        let factor = if self.wall_s > 0.0 {
            self.sim_time_s / self.wall_s
        } else {
            f64::INFINITY
        };
        let _ = writeln!(
            o,
            "ran       {} steps, {:.1} s simulated in {:.3} s wall ({:.0}x real time)",
            self.steps, self.sim_time_s, self.wall_s, factor
        );
        let [x, y, z] = self.final_position_m;
        let [r, p, h] = self.final_attitude_deg;
        let _ = writeln!(o, "final     x {x:.2} m, y {y:.2} m, depth {z:.2} m; roll {r:.1}, pitch {p:.1}, heading {:.1} deg", h.rem_euclid(360.0));
        let _ = writeln!(
            o,
            "          speed {:.3} m/s; track {:.1} m; deepest {:.2} m",
            self.final_speed_mps, self.distance_m, self.max_depth_m
        );
        let _ = writeln!(
            o,
            "world     {}; {} collisions, {} events",
            scenario.spec.terrain.as_deref().unwrap_or("open water"),
            self.contacts,
            self.events.len()
        );
        if let Some(p) = csv {
            let _ = writeln!(o, "csv       {} ({} rows)", p.display(), self.rows);
        }
        o
    }
}
