//! The command line: `dynasim` (the window, or the embedded default headless where there is
//! no display), `window`, `run`, `render`, `check`, `vehicles`, `path-report`, `figures`.

use crate::headless::{run, run_with, RunOptions};
use crate::render_cmd::{
    parse_camera, parse_size, parse_time_s, picture, render_at, save, scene_renderer, Shot,
};
use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use dynasim_scene::Tracker;
use dynasim_sim::catalog;
use dynasim_sim::environment::Water;
use dynasim_sim::{Scenario, VehicleModel};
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
    Window {
        /// Scenario file; the embedded session (the NPS AUV III at rest in the NPS pool) when
        /// omitted.
        scenario: Option<PathBuf>,
        /// A script: a TOML file of operator actions at simulated times, each pressing,
        /// setting, checking or tuning a control by its label, as a click would (`[[action]]
        /// at_s = 1.0 press = "Box"`; the README's "The window" gives the format).
        #[arg(long)]
        script: Option<PathBuf>,
        /// End the session after this much simulated time (30, 30s, 2m).
        #[arg(long)]
        exit_after: Option<String>,
        /// Write the last presented frame, console included, to this PNG at the end.
        #[arg(long)]
        screenshot: Option<PathBuf>,
        /// Window size in pixels.
        #[arg(long, default_value = "1280x720")]
        size: String,
        /// Measure this many frames at 1× (after 30 to warm up), print p50/p95 frame time and
        /// the real-time factor, and end.
        #[arg(long)]
        bench_frames: Option<u32>,
        /// Samples per pixel of the 3-D view (1 or 4); by default 4, or 1 on a software
        /// rasterizer.
        #[arg(long, value_parser = parse_msaa)]
        msaa: Option<u32>,
        /// The time warp to start at (0.25 to 200).
        #[arg(long, default_value_t = 1.0)]
        warp: f64,
        /// After the session ends, keep the window open this many seconds showing its last
        /// frame (for a capture of the screen).
        #[arg(long, default_value_t = 0.0)]
        linger_s: f64,
        /// Streaming to rerun.
        #[command(flatten)]
        rerun: RerunArgs,
    },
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
        /// Write a PNG sequence into this directory (frame_00000.png, ...).
        #[arg(long)]
        frames: Option<PathBuf>,
        /// Simulated time between frames (30s, 0.5s, 1m).
        #[arg(long, default_value = "1s")]
        every: String,
        /// Camera of the frames: external, cockpit or follow.
        #[arg(long, default_value = "external")]
        camera: String,
        /// Dials of the external or follow camera: "incl=17.2,az=-51.6,dist=40,twist=0".
        #[arg(long)]
        view: Option<String>,
        /// Frame size.
        #[arg(long, default_value = "1280x720")]
        size: String,
        /// Streaming to rerun.
        #[command(flatten)]
        rerun: RerunArgs,
        /// With `--rerun serve`: stop serving this many seconds after the run (default: serve
        /// until stopped with Ctrl-C).
        #[arg(long)]
        rerun_linger_s: Option<f64>,
    },
    /// Run a scenario to a moment and render that moment offscreen to a PNG.
    Render {
        /// Scenario file; the embedded default scenario when omitted.
        scenario: Option<PathBuf>,
        /// The moment (30s, 1.5s, 2m); the end of the run if later.
        #[arg(long, default_value = "0s")]
        at: String,
        /// The PNG to write.
        #[arg(long, default_value = "frame.png")]
        out: PathBuf,
        /// Picture size.
        #[arg(long, default_value = "1280x720")]
        size: String,
        /// external (still, the whole terrain), cockpit (from the nose) or follow (centred on
        /// the vehicle).
        #[arg(long, default_value = "external")]
        camera: String,
        /// Dials of the external or follow camera: "incl=17.2,az=-51.6,dist=40,twist=0".
        #[arg(long)]
        view: Option<String>,
    },
    /// Validate scenario or vehicle files without running them.
    Check {
        /// Files to check.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// List the vehicles available to scenarios.
    Vehicles,
    /// A vehicle's standard manoeuvres, from its trim at the rpm (ITTC definitions): the
    /// turning circle (heading change measured from the rudder command at t = 0; advance and
    /// transfer where it has turned 90°, tactical diameter = transfer at 180°, steady diameter
    /// and speed once the turn is steady), the 20/20 zig-zag (the rudder reverses each time the
    /// heading passes ±20° from the start; an overshoot is how far the heading goes beyond
    /// ±20° after a reversal, first reversal first) and the dive (stern planes at 5°: depth
    /// gained and pitch after 60 s).
    Manoeuvres {
        /// A vehicle name (`dynasim vehicles`) or a vehicle file.
        vehicle: String,
        /// List the vehicle's coefficient keys (with unit and value) instead.
        #[arg(long)]
        keys: bool,
        /// Rudder angle of the turning circle and the zig-zag (deg).
        #[arg(long, default_value_t = 20.0)]
        rudder_deg: f64,
        /// Main screw speed (rpm); default 1500, or the screws' limit if lower.
        #[arg(long)]
        rpm: Option<f64>,
        /// A coefficient changed first, by its key in the vehicle file (repeatable):
        /// `--set 'hydro.N."u*r"=-0.006'`, `--set added_mass.derivatives.Xudot=-0.001`,
        /// `--set mass.mass_kg=180`.
        #[arg(long, value_name = "TABLE.COEF=VALUE")]
        set: Vec<String>,
        /// Print one JSON object (turning_circle, zigzag, dive).
        #[arg(long)]
        json: bool,
    },
    /// Report on a waypoint mission's path by Lekkas & Fossen's criteria (§3.2): length, G0/G1/G2 at
    /// each joint, curvature against the vehicle's limit, interpolating or approximating,
    /// local or global control.
    PathReport {
        /// A scenario with a waypoints mission, or a recovery study (the plan of its first
        /// run).
        scenario: PathBuf,
        /// Report every path generator for these waypoints, not just the mission's.
        #[arg(long)]
        all: bool,
    },
    /// Run a recovery study's matrix (the REMUS 100 recovery onto a moving platform): every
    /// run on every core, results in DIR/runs.csv (one row per run), DIR/cells.csv (a summary
    /// per cell) and PNG plots; `dynasim sweep merge SHARD_DIR... --out DIR` combines shards.
    #[command(args_conflicts_with_subcommands = true)]
    Sweep {
        /// Combine shards instead.
        #[command(subcommand)]
        merge: Option<SweepCommand>,
        /// The study file (e.g. assets/studies/recovery-matrix.toml).
        study: Option<PathBuf>,
        /// Directory to write the results into.
        #[arg(long, default_value = "sweep")]
        out: PathBuf,
        /// Run only shard K of N (1-based): the runs whose index is K−1 modulo N.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Worker threads (all cores when omitted).
        #[arg(long)]
        threads: Option<usize>,
        /// Also save the study's first run as a rerun recording (the platform's frame with
        /// its cage, zones and plan, the vehicle, its estimate, the trail, the errors).
        #[arg(long, value_name = "FILE.rrd")]
        rerun: Option<PathBuf>,
    },
    /// Write the sources' guidance figures as PNG plots.
    Figures {
        /// Directory to write them into.
        #[arg(long, default_value = "figures")]
        out: PathBuf,
    },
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
        Command::Window {
            scenario,
            script,
            exit_after,
            screenshot,
            size,
            bench_frames,
            msaa,
            warp,
            linger_s,
            rerun,
        } => {
            let opts = crate::session::SessionOptions {
                scenario,
                script,
                exit_after_s: exit_after.as_deref().map(parse_time_s).transpose()?,
                warp,
                rerun,
                window: crate::window::WindowOptions {
                    size: parse_size(&size)?,
                    screenshot,
                    bench_frames,
                    msaa,
                    linger_s: linger("--linger-s", linger_s)?,
                },
            };
            crate::session::open(opts)
        }
        Command::Render {
            scenario,
            at,
            out,
            size,
            camera,
            view,
        } => {
            let mut scenario = load_scenario(scenario.as_deref())?;
            let shot = Shot {
                camera: parse_camera(&camera)?,
                view,
                size: parse_size(&size)?,
            };
            let at_s = parse_time_s(&at)?;
            refuse_overwriting_inputs(&scenario, &[("--out", &out)])?;
            let terrain = dynasim_world::prepare(&mut scenario)?;
            let picture = render_at(&scenario, terrain, at_s, &shot)?;
            save(&picture, &out)?;
            println!(
                "{}: {}x{} at {} s",
                out.display(),
                shot.size.0,
                shot.size.1,
                at_s.min(scenario.spec.duration_s)
            );
            Ok(())
        }
        Command::Run {
            scenario,
            csv,
            log_hz,
            realtime,
            frames,
            every,
            camera,
            view,
            size,
            rerun,
            rerun_linger_s,
        } => {
            if let Some(s) = rerun_linger_s {
                linger("--rerun-linger-s", s)?;
            }
            let mut scenario = load_scenario(scenario.as_deref())?;
            let sink = rerun.sink()?;
            let rerun_hz = rerun.rerun_hz;
            let hz = crate::headless::log_hz(log_hz, &scenario, "--log-hz")?;
            let terrain = dynasim_world::prepare(&mut scenario)?;
            let mut outputs: Vec<(&str, &Path)> = Vec::new();
            if let Some(c) = &csv {
                outputs.push(("--csv", c));
            }
            if let Some(dynasim_stream::Sink::Save(file)) = &sink {
                outputs.push(("--rerun save", file));
            }
            refuse_overwriting_inputs(&scenario, &outputs)?;
            if let Some(dynasim_stream::Sink::Save(file)) = &sink {
                crate::headless::check_rrd_size(&scenario, rerun_hz, file)?;
            }
            let opts = RunOptions {
                csv: csv.clone(),
                log_hz: hz,
                realtime,
                log_events: true,
            };
            // Opened on the first look at the run (time 0), from the run itself.
            let mut stream: Option<dynasim_stream::RerunStream> = None;
            let mut observe_stream = |w: &mut dynasim_world::WorldRun| -> Result<()> {
                let Some(sink) = &sink else { return Ok(()) };
                let st = match stream.as_mut() {
                    Some(st) => st,
                    None => {
                        let st = dynasim_stream::RerunStream::new(
                            sink,
                            w,
                            &scenario.spec.obstacles,
                            rerun_hz,
                        )?;
                        if let Some(url) = &st.url {
                            println!("rerun     open {url}");
                        }
                        stream.insert(st)
                    }
                };
                st.observe(w)?;
                Ok(())
            };
            let result = match &frames {
                None if sink.is_some() => run_with(&scenario, terrain, &opts, &mut observe_stream),
                None => run(&scenario, terrain, &opts),
                Some(dir) => (|| {
                    let shot = Shot {
                        camera: parse_camera(&camera)?,
                        view,
                        size: parse_size(&size)?,
                    };
                    let every_s = parse_time_s(&every)?;
                    if every_s <= 0.0 {
                        bail!("--every: expected a time above 0, got {every}");
                    }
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
                    if let Some(st) = stream {
                        println!(
                            "rerun     {} frames at {rerun_hz} Hz, up to the failure",
                            st.frames
                        );
                        if let Err(fe) = st.finish() {
                            eprintln!("rerun     {fe:#}");
                        }
                    }
                    return Err(e);
                }
            };
            print!("{}", summary.report(&scenario, csv.as_deref()));
            if let Some(st) = stream {
                println!("rerun     {} frames at {rerun_hz} Hz", st.frames);
                let serving = st.url.clone();
                let web = st.finish()?;
                if let Some(url) = serving {
                    match rerun_linger_s {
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
        Command::PathReport { scenario, all } => crate::path_report::print(&scenario, all),
        Command::Sweep {
            merge,
            study,
            out,
            shard,
            threads,
            rerun,
        } => match (merge, study) {
            (Some(SweepCommand::Merge { dirs, out }), _) => crate::sweep::merge(&dirs, &out),
            (None, Some(study)) => {
                let shard = shard
                    .as_deref()
                    .map(crate::sweep::parse_shard)
                    .transpose()?;
                crate::sweep::sweep(&study, &out, shard, threads)?;
                match rerun {
                    Some(rrd) => crate::sweep::save_first_run(&study, &rrd),
                    None => Ok(()),
                }
            }
            (None, None) => bail!(
                "sweep: give a study file (e.g. assets/studies/recovery-matrix.toml) or `merge`"
            ),
        },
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
        Command::Manoeuvres {
            vehicle,
            keys,
            rudder_deg,
            rpm,
            set,
            json,
        } => match keys {
            true => crate::manoeuvres::keys(&vehicle),
            false => crate::manoeuvres::print(&vehicle, rudder_deg, rpm, &set, json),
        },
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
    let text = dynasim_sim::files::read_toml_text(path)
        .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
    let table: toml::Table = dynasim_sim::error::parse_toml(path, &text)?;
    if table.contains_key("runs_per_cell") {
        let study = dynasim_sim::recovery::Study::from_toml(path, &text)?;
        let runs = study.runs();
        // Planning every start is cheap for a study of thousands of runs; past that, the first.
        const PLAN_CHECKED: usize = 10_000;
        let planned = runs
            .iter()
            .take(PLAN_CHECKED)
            .filter(|id| {
                let s = study.setup(id);
                dynasim_sim::recovery::plan::plan(s.start_m, s.start_yaw_rad, &s.plan).is_ok()
            })
            .count();
        let of = if runs.len() > PLAN_CHECKED {
            format!("{planned} of the first {PLAN_CHECKED}")
        } else {
            format!("{planned} of them")
        };
        println!(
            "{}: ok: recovery study \"{}\", vehicle {}, {} cells x {} runs = {} runs, {of} plannable from their starts",
            path.display(),
            study.spec.name,
            study.model.spec.name,
            study.cells().len(),
            study.spec.runs_per_cell,
            runs.len(),
        );
    } else if table.contains_key("vehicle") {
        let mut s = Scenario::from_toml(path, &text)?;
        let terrain = dynasim_world::prepare(&mut s)?;
        println!(
            "{}",
            crate::check::scenario_check_line(&s, terrain.as_ref())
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
            "{}: neither a scenario (no `vehicle` field), a vehicle file (no [mass] table) nor a recovery study (no `runs_per_cell`)",
            path.display()
        );
    }
    Ok(())
}
