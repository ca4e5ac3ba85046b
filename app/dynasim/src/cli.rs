//! The command line: `dynasim` (the window, or the embedded default headless where there is
//! no display), `window`, `run`, `render`, `check`, `vehicles`, `manoeuvres`, `linearize`, `compare`, `identify`, `path-report`,
//! `sweep`, `figures`: each an args struct (clap derive) and one function over `dynasim-ops`.

use crate::headless::{run, run_with, RunOptions};
use crate::render_cmd::{
    parse_camera, parse_size, parse_time_s, picture, render_at, save, scene_renderer, Shot,
};
use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use dynasim_ops::streaming::Streamer;
use dynasim_scene::Tracker;
use dynasim_sim::catalog;
use dynasim_sim::Scenario;
use std::path::{Path, PathBuf};

/// dynasim: a 3-D simulator for autonomous underwater vehicles (NPS AUV III, Healey & Lienard
/// NPS AUV, REMUS 100).
#[derive(Debug, Parser)]
#[command(name = "dynasim", version, about, long_about = None)]
pub struct Cli {
    /// What to do; without one, the window (or, with no display, the embedded default run
    /// headless).
    #[command(subcommand)]
    pub command: Option<Command>,
}

pub use crate::rerun_args::RerunArgs;

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Open the interactive window: the 3-D scene and DYNASIM's console (the default when a
    /// display is present).
    Window(WindowArgs),
    /// Run a scenario headless, as fast as possible, and print a summary.
    Run(RunArgs),
    /// Run a scenario to a moment and render that moment offscreen to a PNG.
    Render(RenderArgs),
    /// Validate scenario or vehicle files without running them.
    Check(CheckArgs),
    /// List the vehicles available to scenarios.
    Vehicles,
    /// A vehicle's standard manoeuvres, from its trim at the rpm (ITTC definitions): the
    /// turning circle (heading change measured from the rudder command at t = 0; advance and
    /// transfer where it has turned 90°, tactical diameter = transfer at 180°, steady diameter
    /// and speed once the turn is steady), the 20/20 zig-zag (the rudder reverses each time the
    /// heading passes ±20° from the start; an overshoot is how far the heading goes beyond
    /// ±20° after a reversal, first reversal first) and the dive (stern planes at 5°: depth
    /// gained and pitch after 60 s).
    Manoeuvres(ManoeuvresArgs),
    /// A vehicle's linear model at straight, level flight at a surge speed: the trim there,
    /// the Jacobians A = ∂ẋ/∂x and B = ∂ẋ/∂u (x = [u v w p q r roll pitch yaw depth], u = every
    /// actuator and group) by central differences, the modes (eigenvalues named by the states
    /// that take part, time constants, damping ratios), the stability derivatives that decide
    /// straight-line and depth stability, and the vehicle's autopilot closed on it: each
    /// loop's (heading, planes, depth, speed) gain and phase crossovers and margins, with Bode
    /// plots on request.
    Linearize(LinearizeArgs),
    /// Replay a measured run on the model and say how far apart they are: the log's initial
    /// state and actuator commands (dynasim's own CSV, or any CSV or Parquet log through a map
    /// file naming its columns, units and frame) flown by the scenario's or the named vehicle,
    /// and per channel (position, attitude, the six velocities) the RMS and the worst
    /// difference, with overlay plots on request.
    Compare(CompareArgs),
    /// Estimate a vehicle's coefficients from measured runs by output error: each log's
    /// commands replayed on the model and the chosen coefficients (with each log's initial
    /// state) moved by Levenberg–Marquardt to fit every logged channel; each estimate with its
    /// standard error and 95 % interval, the correlations (pairs above 0.9 flagged as not
    /// separable), the fit before and after, and the fitted vehicle file on request.
    Identify(IdentifyArgs),
    /// Report on a waypoint mission's path by Lekkas & Fossen's criteria (§3.2): length, G0/G1/G2 at
    /// each joint, curvature against the vehicle's limit, interpolating or approximating,
    /// local or global control.
    PathReport(PathReportArgs),
    /// Run a recovery study's matrix (the REMUS 100 recovery onto a moving platform): every
    /// run on every core, results in DIR/runs.csv (one row per run), DIR/cells.csv (a summary
    /// per cell) and PNG plots; `dynasim sweep merge SHARD_DIR... --out DIR` combines shards.
    Sweep(SweepArgs),
    /// Write the sources' guidance figures as PNG plots.
    Figures(FiguresArgs),
}

/// `dynasim window`'s arguments ([`Command::Window`] says what it does).
#[derive(Debug, clap::Args)]
pub struct WindowArgs {
    /// Scenario file; the embedded session (the NPS AUV III at rest in the NPS pool) when
    /// omitted.
    pub scenario: Option<PathBuf>,
    /// A script: a TOML file of operator actions at simulated times, each pressing,
    /// setting, checking or tuning a control by its label, as a click would (`[[action]]
    /// at_s = 1.0 press = "Box"`; the README's "The window" gives the format).
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// End the session after this much simulated time (30, 30s, 2m).
    #[arg(long)]
    pub exit_after: Option<String>,
    /// Write the last presented frame, console included, to this PNG at the end.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Window size in pixels.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Measure this many frames at 1× (after 30 to warm up), print p50/p95 frame time and
    /// the real-time factor, and end.
    #[arg(long)]
    pub bench_frames: Option<u32>,
    /// Samples per pixel of the 3-D view (1 or 4); by default 4, or 1 on a software
    /// rasterizer.
    #[arg(long, value_parser = parse_msaa)]
    pub msaa: Option<u32>,
    /// The time warp to start at (0.25 to 200).
    #[arg(long, default_value_t = 1.0)]
    pub warp: f64,
    /// After the session ends, keep the window open this many seconds showing its last
    /// frame (for a capture of the screen).
    #[arg(long, default_value_t = 0.0)]
    pub linger_s: f64,
    /// A measured run to read into the session (`dynasim compare`'s log): its track drawn in
    /// magenta beside the trail, its accelerations on the Velocities charts, and in the
    /// Coefficients panel the base and tuned models' fit to it as a slider moves.
    #[arg(long, value_name = "LOG")]
    pub log: Option<PathBuf>,
    /// The map file of a foreign --log.
    #[arg(long, value_name = "MAP.toml", requires = "log")]
    pub log_map: Option<PathBuf>,
    /// Streaming to rerun.
    #[command(flatten)]
    pub rerun: RerunArgs,
}

/// `dynasim run`'s arguments ([`Command::Run`] says what it does).
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scenario file; the embedded default scenario when omitted.
    pub scenario: Option<PathBuf>,
    /// Write the log to this CSV file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// CSV rows per simulated second (default: the scenario's log_hz, else 10).
    #[arg(long)]
    pub log_hz: Option<f64>,
    /// Pace the run to the wall clock.
    #[arg(long)]
    pub realtime: bool,
    /// Write a "measured" log: seeded Gaussian noise (the scenario's seed) on the CSV's state
    /// columns (5 cm of position, 0.2° of attitude, 1 cm/s of velocity, 0.2°/s of rate), for
    /// `dynasim compare` and `dynasim identify` to try; needs --csv.
    #[arg(long, requires = "csv")]
    pub noise: bool,
    /// Write a PNG sequence into this directory (frame_00000.png, ...).
    #[arg(long)]
    pub frames: Option<PathBuf>,
    /// Simulated time between frames (30s, 0.5s, 1m).
    #[arg(long, default_value = "1s")]
    pub every: String,
    /// Camera of the frames: external, cockpit or follow.
    #[arg(long, default_value = "external")]
    pub camera: String,
    /// Dials of the external or follow camera: "incl=17.2,az=-51.6,dist=40,twist=0".
    #[arg(long)]
    pub view: Option<String>,
    /// Frame size.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Streaming to rerun.
    #[command(flatten)]
    pub rerun: RerunArgs,
    /// With `--rerun serve`: stop serving this many seconds after the run (default: serve
    /// until stopped with Ctrl-C).
    #[arg(long)]
    pub rerun_linger_s: Option<f64>,
}

/// `dynasim render`'s arguments ([`Command::Render`] says what it does).
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Scenario file; the embedded default scenario when omitted.
    pub scenario: Option<PathBuf>,
    /// The moment (30s, 1.5s, 2m); the end of the run if later.
    #[arg(long, default_value = "0s")]
    pub at: String,
    /// The PNG to write.
    #[arg(long, default_value = "frame.png")]
    pub out: PathBuf,
    /// Picture size.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// external (still, the whole terrain), cockpit (from the nose) or follow (centred on
    /// the vehicle).
    #[arg(long, default_value = "external")]
    pub camera: String,
    /// Dials of the external or follow camera: "incl=17.2,az=-51.6,dist=40,twist=0".
    #[arg(long)]
    pub view: Option<String>,
}

/// `dynasim check`'s arguments ([`Command::Check`] says what it does).
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Files to check.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

/// `dynasim manoeuvres`'s arguments ([`Command::Manoeuvres`] says what it does).
#[derive(Debug, clap::Args)]
pub struct ManoeuvresArgs {
    /// A vehicle name (`dynasim vehicles`) or a vehicle file.
    pub vehicle: String,
    /// List the vehicle's coefficient keys (with unit and value) instead.
    #[arg(long)]
    pub keys: bool,
    /// Rudder angle of the turning circle and the zig-zag (deg).
    #[arg(long, default_value_t = 20.0)]
    pub rudder_deg: f64,
    /// Main screw speed (rpm); default 1500, or the screws' limit if lower.
    #[arg(long)]
    pub rpm: Option<f64>,
    /// A coefficient changed first, by its key in the vehicle file (repeatable):
    /// `--set 'hydro.N."u*r"=-0.006'`, `--set added_mass.derivatives.Xudot=-0.001`,
    /// `--set mass.mass_kg=180`.
    #[arg(long, value_name = "TABLE.COEF=VALUE")]
    pub set: Vec<String>,
    /// Hold the turning circle's starting depth with the vehicle's depth autopilot (its stern
    /// planes) instead of leaving the planes at the trim's angle.
    #[arg(long)]
    pub hold_depth: bool,
    /// Print one JSON object (turning_circle, zigzag, dive).
    #[arg(long)]
    pub json: bool,
}

/// `dynasim linearize`'s arguments ([`Command::Linearize`] says what it does).
#[derive(Debug, clap::Args)]
pub struct LinearizeArgs {
    /// A vehicle name (`dynasim vehicles`) or a vehicle file.
    pub vehicle: String,
    /// Surge speed of the operating point (m/s).
    #[arg(long)]
    pub speed: f64,
    /// Depth of the operating point (m).
    #[arg(long, default_value_t = 10.0)]
    pub depth: f64,
    /// A coefficient changed first, by its key in the vehicle file (repeatable), as for
    /// `dynasim manoeuvres`: `--set 'hydro.N."u*r"=-0.006'`.
    #[arg(long, value_name = "TABLE.COEF=VALUE")]
    pub set: Vec<String>,
    /// An autopilot gain changed for the loops, by its name in the vehicle's [autopilot]
    /// (repeatable): `--gain heading_kd=2`.
    #[arg(long, value_name = "NAME=VALUE")]
    pub gain: Vec<String>,
    /// Print one JSON object instead (the linear model, the modes, the stability derivatives,
    /// the gains and each loop's response and margins).
    #[arg(long)]
    pub json: bool,
    /// Write a Bode plot of each loop into this directory (bode-heading.png, bode-planes.png,
    /// bode-depth.png, bode-speed.png).
    #[arg(long, value_name = "DIR")]
    pub bode: Option<PathBuf>,
}

/// `dynasim compare`'s arguments ([`Command::Compare`] says what it does).
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// The measured run: a CSV (dynasim's own, or any with a header row) or a Parquet file.
    pub log: PathBuf,
    /// The scenario it was flown in: its vehicle, physics step and water, and for its own log
    /// its exact start (the replay is then the run bit for bit).
    #[arg(conflicts_with = "vehicle")]
    pub scenario: Option<PathBuf>,
    /// Or a vehicle (a name or a file), started from the log's first row.
    #[arg(long)]
    pub vehicle: Option<String>,
    /// A map file for a foreign log: its time column, each quantity's column and unit, the
    /// frame (ned or enu), the command timing, actuators held fixed (README: Comparing with
    /// measured runs).
    #[arg(long, value_name = "MAP.toml")]
    pub map: Option<PathBuf>,
    /// A coefficient changed first (repeatable), as for `dynasim manoeuvres`.
    #[arg(long, value_name = "TABLE.COEF=VALUE")]
    pub set: Vec<String>,
    /// The physics step with --vehicle (s).
    #[arg(long, default_value_t = dynasim_ops::compare::DEFAULT_DT_S)]
    pub dt: f64,
    /// Print one JSON object instead.
    #[arg(long)]
    pub json: bool,
    /// Write overlay plots into this directory (compare-track.png, compare-position.png,
    /// compare-attitude.png, compare-velocity.png, compare-rates.png).
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
}

/// `dynasim identify`'s arguments ([`Command::Identify`] says what it does).
#[derive(Debug, clap::Args)]
pub struct IdentifyArgs {
    /// The measured runs (CSV or Parquet, as for `dynasim compare`).
    #[arg(required = true)]
    pub logs: Vec<PathBuf>,
    /// The vehicle (a name or a file), its logs replayed from their first rows.
    #[arg(long, conflicts_with = "scenario")]
    pub vehicle: Option<String>,
    /// Or the scenario they were flown in (its vehicle and physics step).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// A coefficient to estimate, by its key (repeatable; `dynasim manoeuvres VEHICLE --keys`).
    #[arg(long = "fit", value_name = "KEY", required = true)]
    pub fit: Vec<String>,
    /// A map file for foreign logs (every log through it).
    #[arg(long, value_name = "MAP.toml")]
    pub map: Option<PathBuf>,
    /// A coefficient changed first (repeatable): the fit starts from there.
    #[arg(long, value_name = "TABLE.COEF=VALUE")]
    pub set: Vec<String>,
    /// The physics step with --vehicle (s).
    #[arg(long, default_value_t = dynasim_ops::compare::DEFAULT_DT_S)]
    pub dt: f64,
    /// The estimation method: output error (the replayed trajectories fitted, started from
    /// the equation error's estimates where they replay better), or the equation error alone
    /// (the model's accelerations at the logged states against the logged velocities'
    /// smoothed derivatives; no replay, optimistic standard errors).
    #[arg(long, value_enum, default_value = "output-error")]
    pub method: IdentifyMethod,
    /// Write the fitted vehicle file here (the base file with the estimates written in
    /// place, each with a comment).
    #[arg(long, value_name = "FITTED.toml")]
    pub out: Option<PathBuf>,
    /// Print one JSON object instead.
    #[arg(long)]
    pub json: bool,
}

/// How `dynasim identify` estimates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum IdentifyMethod {
    /// Nonlinear least squares on the simulated trajectory (Levenberg–Marquardt).
    OutputError,
    /// Least squares on the model's accelerations (Gauss–Newton), no replay.
    EquationError,
}

/// `dynasim path-report`'s arguments ([`Command::PathReport`] says what it does).
#[derive(Debug, clap::Args)]
pub struct PathReportArgs {
    /// A scenario with a waypoints mission, or a recovery study (the plan of its first
    /// run).
    pub scenario: PathBuf,
    /// Report every path generator for these waypoints, not just the mission's.
    #[arg(long)]
    pub all: bool,
}

/// `dynasim sweep`'s arguments ([`Command::Sweep`] says what it does).
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    /// Combine shards instead.
    #[command(subcommand)]
    pub merge: Option<SweepCommand>,
    /// The study file (e.g. assets/studies/recovery-matrix.toml).
    pub study: Option<PathBuf>,
    /// Directory to write the results into.
    #[arg(long, default_value = "sweep")]
    pub out: PathBuf,
    /// Run only shard K of N (1-based): the runs whose index is K−1 modulo N.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Worker threads (all cores when omitted).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Also save the study's first run as a rerun recording (the platform's frame with
    /// its cage, zones and plan, the vehicle, its estimate, the trail, the errors).
    #[arg(long, value_name = "FILE.rrd")]
    pub rerun: Option<PathBuf>,
}

/// `dynasim figures`'s arguments ([`Command::Figures`] says what it does).
#[derive(Debug, clap::Args)]
pub struct FiguresArgs {
    /// Directory to write them into.
    #[arg(long, default_value = "figures")]
    pub out: PathBuf,
}

/// `dynasim sweep`'s own commands.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Combine shard directories (each written by `sweep --shard K/N`) into what one unsharded
    /// sweep writes.
    Merge {
        /// The shard directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Directory to write the merged results into.
        #[arg(long, default_value = "sweep")]
        out: PathBuf,
    },
}

/// `--msaa`'s samples per pixel: 1 (no multisampling) or 4; anything else is refused as the
/// command line is parsed, before a window opens (clap's error names the flag and the value).
fn parse_msaa(s: &str) -> std::result::Result<u32, String> {
    match s.parse::<u32>() {
        Ok(n @ (1 | 4)) => Ok(n),
        _ => Err("expected 1 or 4 samples per pixel".to_string()),
    }
}

/// The longest a process may linger after its run (s): a week.
const MAX_LINGER_S: f64 = 7.0 * 24.0 * 3600.0;

/// A linger time `flag` gave, if from 0 s to a week.
fn linger(flag: &str, s: f64) -> Result<f64> {
    if !(0.0..=MAX_LINGER_S).contains(&s) {
        bail!("{flag}: expected 0 to {MAX_LINGER_S} s (a week), got {s}");
    }
    Ok(s)
}

/// Refuses to write an output over one of the run's inputs (the scenario file, the vehicle file
/// it names): `flag` names the output's option.
fn refuse_overwriting_inputs(scenario: &Scenario, outputs: &[(&str, &Path)]) -> Result<()> {
    let vehicle = catalog::source_path(&scenario.vehicle_source, &scenario.model.spec.name);
    for (flag, out) in outputs {
        for (what, input) in [("scenario", scenario.path.as_path()), ("vehicle", &vehicle)] {
            if dynasim_sim::files::same_file(out, input) {
                bail!(
                    "{flag} {}: that is the {what} file this run reads; give another file \
                     (an output never replaces an input)",
                    out.display()
                );
            }
        }
    }
    Ok(())
}

/// The scenario at `path`, or the embedded default.
fn load_scenario(path: Option<&Path>) -> Result<Scenario> {
    Ok(match path {
        Some(p) => Scenario::load(p)?,
        None => Scenario::from_toml(
            Path::new("<embedded default scenario>"),
            crate::DEFAULT_SCENARIO,
        )?,
    })
}

/// Runs a parsed command line.
pub fn execute(cli: Cli) -> Result<()> {
    let Some(command) = cli.command else {
        return crate::session::default();
    };
    match command {
        Command::Window(a) => window(a),
        Command::Run(a) => run_command(a),
        Command::Render(a) => render(a),
        Command::Check(a) => a.files.iter().try_for_each(|f| check_file(f)),
        Command::Vehicles => {
            vehicles();
            Ok(())
        }
        Command::Manoeuvres(a) => match a.keys {
            true => crate::manoeuvres::keys(&a.vehicle),
            false => crate::manoeuvres::print(
                &a.vehicle,
                a.rudder_deg,
                a.rpm,
                &a.set,
                a.hold_depth,
                a.json,
            ),
        },
        Command::Linearize(a) => crate::linearize::print(
            &a.vehicle,
            a.speed,
            a.depth,
            &a.set,
            &a.gain,
            a.json,
            a.bode.as_deref(),
        ),
        Command::Compare(a) => {
            let model = dynasim_ops::compare::Model::choose(a.scenario, a.vehicle, a.dt)
                .context("compare")?;
            crate::compare::print(
                &a.log,
                a.map.as_deref(),
                &model,
                &a.set,
                a.json,
                a.plots.as_deref(),
            )
        }
        Command::Identify(a) => {
            let model = dynasim_ops::compare::Model::choose(a.scenario, a.vehicle, a.dt)
                .context("identify")?;
            let method = match a.method {
                IdentifyMethod::OutputError => crate::identify::Method::OutputError,
                IdentifyMethod::EquationError => crate::identify::Method::EquationError,
            };
            crate::identify::print(
                &a.logs,
                &model,
                a.map.as_deref(),
                &a.fit,
                &a.set,
                a.out.as_deref(),
                method,
                a.json,
            )
        }
        Command::PathReport(a) => crate::path_report::print(&a.scenario, a.all),
        Command::Sweep(a) => sweep(a),
        Command::Figures(a) => {
            for f in crate::figures::write_all(&a.out)? {
                println!("{}: {}", f.path.display(), f.note);
            }
            Ok(())
        }
    }
}

/// `dynasim window`.
fn window(a: WindowArgs) -> Result<()> {
    let opts = crate::session::SessionOptions {
        scenario: a.scenario,
        script: a.script,
        exit_after_s: a.exit_after.as_deref().map(parse_time_s).transpose()?,
        warp: a.warp,
        stream: a.rerun.options()?,
        log: a.log.map(|l| (l, a.log_map)),
        window: crate::window::WindowOptions {
            size: parse_size(&a.size)?,
            screenshot: a.screenshot,
            bench_frames: a.bench_frames,
            msaa: a.msaa,
            linger_s: linger("--linger-s", a.linger_s)?,
        },
    };
    crate::session::open(opts)
}

/// `dynasim render`.
fn render(a: RenderArgs) -> Result<()> {
    let mut scenario = load_scenario(a.scenario.as_deref())?;
    let shot = Shot {
        camera: parse_camera(&a.camera)?,
        view: a.view,
        size: parse_size(&a.size)?,
    };
    let at_s = parse_time_s(&a.at)?;
    refuse_overwriting_inputs(&scenario, &[("--out", &a.out)])?;
    let terrain = dynasim_world::prepare(&mut scenario)?;
    let picture = render_at(&scenario, terrain, at_s, &shot)?;
    save(&picture, &a.out)?;
    println!(
        "{}: {} at {} s",
        a.out.display(),
        shot.size,
        at_s.min(scenario.spec.duration_s)
    );
    Ok(())
}

/// `dynasim run`: the run, its CSV log, its frames and its stream.
fn run_command(a: RunArgs) -> Result<()> {
    if let Some(s) = a.rerun_linger_s {
        linger("--rerun-linger-s", s)?;
    }
    let mut scenario = load_scenario(a.scenario.as_deref())?;
    let options = a.rerun.options()?;
    let rerun_hz = options.rate_hz();
    let hz = crate::headless::log_hz(a.log_hz, &scenario, "--log-hz")?;
    let terrain = dynasim_world::prepare(&mut scenario)?;
    let mut outputs: Vec<(&str, &Path)> = Vec::new();
    if let Some(c) = &a.csv {
        outputs.push(("--csv", c));
    }
    if let Some(file) = options.save_file() {
        outputs.push(("--rerun save", file));
    }
    refuse_overwriting_inputs(&scenario, &outputs)?;
    options.check_size(&scenario)?;
    let opts = RunOptions {
        csv: a.csv.clone(),
        log_hz: hz,
        realtime: a.realtime,
        log_events: true,
        noise_seed: a.noise.then_some(scenario.spec.seed),
    };
    let streaming = options.sink().is_some();
    let mut streamer = Streamer::new(options, &scenario.spec.obstacles);
    let mut observe_stream = |w: &mut dynasim_world::WorldRun| -> Result<()> {
        if let Some(url) = streamer.observe(w)? {
            println!("rerun     open {url}");
        }
        Ok(())
    };
    let result = match &a.frames {
        None if streaming => run_with(&scenario, terrain, &opts, &mut observe_stream),
        None => run(&scenario, terrain, &opts),
        Some(dir) => (|| {
            let shot = Shot {
                camera: parse_camera(&a.camera)?,
                view: a.view.clone(),
                size: parse_size(&a.size)?,
            };
            let every_s = parse_time_s(&a.every)?;
            crate::render_cmd::frame_count(scenario.spec.duration_s, every_s, &a.every)?;
            std::fs::create_dir_all(dir)
                .with_context(|| format!("{}: cannot create", dir.display()))?;
            let mut r = scene_renderer(&scenario, terrain.as_ref())?;
            let mut tracker = Tracker::new(0.2);
            let (mut next_s, mut k) = (0.0, 0u32);
            let summary = run_with(&scenario, terrain, &opts, &mut |w| {
                observe_stream(w)?;
                tracker.observe(w);
                if w.run.sim.time_s() + 0.5 * w.run.sim.dt_s >= next_s {
                    let p = picture(&mut r, w, &tracker, &shot)?;
                    save(&p, &dir.join(format!("frame_{k:05}.png")))?;
                    k += 1;
                    next_s += every_s;
                }
                Ok(())
            })?;
            println!("frames    {} PNGs in {}", k, dir.display());
            Ok(summary)
        })(),
    };
    let summary = match result {
        Ok(s) => s,
        Err(e) => {
            // What was streamed up to the failure is sent and the file closed.
            if streamer.is_open() {
                println!(
                    "rerun     {} frames at {rerun_hz} Hz, up to the failure",
                    streamer.frames()
                );
                if let Err(fe) = streamer.finish() {
                    eprintln!("rerun     {fe:#}");
                }
            }
            return Err(e);
        }
    };
    print!("{}", summary.report(&scenario, a.csv.as_deref()));
    if streamer.is_open() {
        println!("rerun     {} frames at {rerun_hz} Hz", streamer.frames());
        let serving = streamer.url().map(str::to_string);
        let web = streamer.finish()?;
        if let Some(url) = serving {
            match a.rerun_linger_s {
                Some(s) => {
                    println!("rerun     serving {url} for {s} s");
                    std::thread::sleep(std::time::Duration::from_secs_f64(s.max(0.0)));
                }
                None => {
                    println!("rerun     serving {url} until stopped (Ctrl-C)");
                    loop {
                        std::thread::sleep(std::time::Duration::from_secs(3600));
                    }
                }
            }
        }
        drop(web);
    }
    Ok(())
}

/// `dynasim sweep` and `dynasim sweep merge`.
fn sweep(a: SweepArgs) -> Result<()> {
    match (a.merge, a.study) {
        (Some(SweepCommand::Merge { dirs, out }), _) => crate::sweep::merge(&dirs, &out),
        (None, Some(study)) => {
            let shard = a
                .shard
                .as_deref()
                .map(crate::sweep::parse_shard)
                .transpose()?;
            crate::sweep::sweep(&study, &a.out, shard, a.threads)?;
            match a.rerun {
                Some(rrd) => crate::sweep::save_first_run(&study, &rrd),
                None => Ok(()),
            }
        }
        (None, None) => {
            bail!("sweep: give a study file (e.g. assets/studies/recovery-matrix.toml) or `merge`")
        }
    }
}

/// `dynasim vehicles`: the catalog, and where user vehicles are looked for.
fn vehicles() {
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
        let source = if e.source == "built-in" {
            "built-in"
        } else {
            "user"
        };
        println!("{:<14} {source:<10} {d}{shadow}", e.name);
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
}

/// Checks one file and prints its line (`dynasim_ops::check::check_file`).
pub fn check_file(path: &Path) -> Result<()> {
    println!("{}", crate::check::check_file(path)?);
    Ok(())
}
