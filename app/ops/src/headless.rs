//! Headless runs: a scenario stepped as fast as it goes (or paced to the wall clock), logged
//! to CSV, summarised.

use anyhow::{bail, Context, Result};
use dynasim_sim::csv_log::CsvLog;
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
    /// Print each world event (contacts, the avoider) to stderr as it happens.
    pub log_events: bool,
    /// Seeded sensor noise on the CSV's state columns (a "measured" log), by this seed.
    pub noise_seed: Option<u64>,
}

/// The CSV log's rate: `flag` (`--log-hz`, or the Python module's `log_hz`), else the
/// scenario's `log_hz`, else 10 rows a simulated second. `flag_name` names the flag in the
/// error for a rate that is not above 0.
pub fn log_hz(flag: Option<f64>, scenario: &Scenario, flag_name: &str) -> Result<f64> {
    let hz = flag.or(scenario.spec.log_hz).unwrap_or(10.0);
    if !(hz.is_finite() && hz > 0.0) {
        bail!("{flag_name}: expected a rate > 0, got {hz}");
    }
    Ok(hz)
}

/// The log's row interval in steps for `log_hz` rows a second at step `dt_s`: a row at every
/// step whose index is a multiple of it (at least every step).
pub fn log_every_steps(log_hz: f64, dt_s: f64) -> u64 {
    ((1.0 / (log_hz * dt_s)).round() as u64).max(1)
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

/// The largest CSV log a run may write (bytes, estimated before it starts: [`csv_estimate`]).
pub const CSV_LIMIT_BYTES: f64 = 2e9;

/// Bytes a CSV cell takes in the estimate: a full-precision number (up to 17 significant
/// digits, sign and point, as `{}` writes an f64) and its comma. The logs of the example
/// scenarios average 8 (open water) to 13 (the pool, with sensors and a mission) bytes a cell:
/// many cells are short (zeros, empty sensor cells), so the estimate is high.
pub const CSV_CELL_BYTES: f64 = 20.0;

/// The largest `.rrd` file a `--rerun save` run may write (bytes, estimated before it
/// starts: [`rrd_estimate`]).
pub const RRD_LIMIT_BYTES: f64 = dynasim_stream::MAX_RRD_BYTES as f64;

/// Bytes a frame of the rerun stream takes in the estimate: the example scenarios' recordings
/// take 190 (open water) to 750 (the pool, with sonars, a path and guidance) bytes a frame.
pub const RRD_FRAME_BYTES: f64 = 1000.0;

/// The frames (one at time 0, then `rerun_hz` a simulated second, at most one a step) and
/// estimated bytes of a run's `.rrd` recording.
pub fn rrd_estimate(duration_s: f64, dt_s: f64, rerun_hz: f64) -> (u64, f64) {
    let frames = (duration_s * rerun_hz.min(1.0 / dt_s)).floor() as u64 + 1;
    (frames, frames as f64 * RRD_FRAME_BYTES)
}

/// An error if `--rerun save` of `scenario` at `rerun_hz` would write more than
/// [`RRD_LIMIT_BYTES`].
pub fn check_rrd_size(scenario: &Scenario, rerun_hz: f64, file: &Path) -> Result<()> {
    let (frames, bytes) = rrd_estimate(scenario.spec.duration_s, scenario.spec.dt_s, rerun_hz);
    if bytes > RRD_LIMIT_BYTES {
        bail!(
            "{}: the rerun recording would be about {:.1} GB ({frames} frames at about \
             {RRD_FRAME_BYTES} bytes a frame: duration_s = {} at {rerun_hz} Hz), above the limit \
             of {:.0} GB; lower --rerun-hz or duration_s",
            file.display(),
            bytes / 1e9,
            scenario.spec.duration_s,
            RRD_LIMIT_BYTES / 1e9
        );
    }
    Ok(())
}

/// The rows (one at time 0, then one every `every_steps`) and estimated bytes of the CSV log
/// of a run of `total_steps` with `columns` columns.
pub fn csv_estimate(total_steps: u64, every_steps: u64, columns: usize) -> (u64, f64) {
    let rows = total_steps / every_steps.max(1) + 1;
    (rows, rows as f64 * columns as f64 * CSV_CELL_BYTES)
}

/// Runs a scenario (prepared by [`dynasim_world::prepare`]) in its terrain to its end,
/// logging each world event to stderr as it happens. A step the guard refuses (a non-finite
/// or impossible value: [`dynasim_sim::guard`]) ends the run with an error naming it; the CSV
/// then ends, with whole lines, at its last row before that step.
pub fn run(scenario: &Scenario, terrain: Option<Terrain>, opts: &RunOptions) -> Result<RunSummary> {
    run_with(scenario, terrain, opts, &mut |_| Ok(()))
}

/// As [`run`], calling `observe` once before the first step and after every step (the
/// renderer's frame writer and the Python module's column log hook in here).
pub fn run_with(
    scenario: &Scenario,
    terrain: Option<Terrain>,
    opts: &RunOptions,
    observe: &mut dyn FnMut(&mut WorldRun) -> Result<()>,
) -> Result<RunSummary> {
    let mut world = WorldRun::new(scenario, terrain);
    let dt = scenario.spec.dt_s;
    let every = log_every_steps(opts.log_hz, dt);
    let mut recorder = match &opts.csv {
        Some(p) => {
            let columns =
                dynasim_sim::csv_log::columns(&world.run).len() + world.csv_columns().len();
            let (rows, bytes) = csv_estimate(world.run.total_steps, every, columns);
            if bytes > CSV_LIMIT_BYTES {
                bail!(
                    "{}: the CSV log would be about {:.1} GB ({rows} rows of {columns} columns at \
                     about {CSV_CELL_BYTES} bytes a cell: duration_s = {} at {} rows a second), \
                     above the limit of {:.0} GB; lower --log-hz or duration_s",
                    p.display(),
                    bytes / 1e9,
                    scenario.spec.duration_s,
                    1.0 / (every as f64 * dt),
                    CSV_LIMIT_BYTES / 1e9
                );
            }
            let f = std::fs::File::create(p)
                .with_context(|| format!("{}: cannot create", p.display()))?;
            Some({
                let log = CsvLog::with_columns(f, &world.run, &world.csv_columns())
                    .with_context(|| format!("{}: cannot write", p.display()))?
                    .with_limit(CSV_LIMIT_BYTES as u64);
                match opts.noise_seed {
                    Some(seed) => log.with_noise(seed),
                    None => log,
                }
            })
        }
        None => None,
    };
    let start = Instant::now();
    let mut distance_m = 0.0;
    let mut max_depth_m = world.run.sim.state.position_ned_m.z;
    let mut last = world.run.sim.state.position_ned_m;
    let mut logged = 0;
    loop {
        if opts.log_events {
            for e in &world.events[logged..] {
                eprintln!("{}", dynasim_sim::error::one_line(&e.to_string()));
            }
        }
        logged = world.events.len();
        observe(&mut world)?;
        if let Some(rec) = recorder.as_mut() {
            if world.run.sim.step_index() % every == 0 {
                let cells = world.csv_cells();
                if let Err(e) = rec.record_with(&world.run, &cells) {
                    // A write that failed part way through a row (a full disk, a file-size
                    // limit) is cut back: the file ends at its last complete row.
                    let complete = rec.bytes();
                    let cut = match rec.get_mut().set_len(complete) {
                        Ok(()) => String::new(),
                        Err(c) => format!(" (and cutting it back to {complete} bytes failed: {c})"),
                    };
                    let path = opts.csv.as_deref().unwrap_or(Path::new("the CSV log"));
                    bail!(
                        "{}: cannot write: {e}; it ends at its last complete row ({} rows, {complete} bytes){cut}",
                        path.display(),
                        rec.rows()
                    );
                }
            }
        }
        if world.finished() {
            break;
        }
        if let Err(e) = world.step() {
            if opts.log_events {
                for e in &world.events[logged..] {
                    eprintln!("{}", dynasim_sim::error::one_line(&e.to_string()));
                }
            }
            match (&opts.csv, recorder.as_ref()) {
                (Some(p), Some(rec)) => bail!(
                    "{e}; {} ends at its last row before it ({} rows, the last at t = {:.2} s)",
                    p.display(),
                    rec.rows(),
                    rec.rows().saturating_sub(1) as f64 * every as f64 * dt
                ),
                // The error itself (its type kept: the Python module raises SimulationError).
                _ => return Err(e.into()),
            }
        }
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
        rows: recorder.as_ref().map_or(0, CsvLog::rows),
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
