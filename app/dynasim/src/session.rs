//! `dynasim window` and `dynasim` with no arguments: an interactive session in the window, or,
//! where there is no display, the embedded default run headless with a picture of its end.

use crate::headless::{run, RunOptions};
use crate::render_cmd::{render_at, save, Shot};
use crate::window::{self, WindowOptions};
use anyhow::{anyhow, Result};
use dynasim_ops::render_cmd::Size;
use dynasim_ops::streaming::StreamOptions;
use dynasim_scene::CameraKind;
use dynasim_sim::mission::MissionKind;
use dynasim_sim::obstacle::ObstacleSpec;
use dynasim_sim::scenario::CommandSpec;
use dynasim_sim::Scenario;
use dynasim_stream::RerunStream;
use dynasim_ui::{App, Observer, Script, Start};
use dynasim_world::WorldRun;
use std::path::{Path, PathBuf};

/// The embedded session the window opens without a scenario.
pub const SESSION_SCENARIO: &str = include_str!("../../../assets/scenarios/session.toml");

/// What `dynasim window` was asked.
#[derive(Debug, Clone)]
pub struct SessionOptions {
    /// Scenario file, or the embedded session.
    pub scenario: Option<PathBuf>,
    /// Operator script.
    pub script: Option<PathBuf>,
    /// End after this much simulated time (s).
    pub exit_after_s: Option<f64>,
    /// Starting time warp.
    pub warp: f64,
    /// Streaming to rerun.
    pub stream: StreamOptions,
    /// The window.
    pub window: WindowOptions,
    /// A measured run to read into the session, and the map for a foreign one.
    pub log: Option<(PathBuf, Option<PathBuf>)>,
}

/// `dynasim` with no arguments: the window on the embedded session, or where there is no
/// display, the same session headless with DYNASIM's box flown from the start (its summary,
/// and a PNG of its last frame with the path and the trail).
pub fn default() -> Result<()> {
    let Some(why) = window::no_display() else {
        return open(SessionOptions {
            scenario: None,
            script: None,
            exit_after_s: None,
            warp: 1.0,
            stream: StreamOptions::default(),
            log: None,
            window: WindowOptions {
                size: Size::HD,
                ..WindowOptions::default()
            },
        });
    };
    println!("{why}: running the window's session headless instead, with Box pressed at 0 s (`dynasim window` opens the window where there is a display)");
    let (scenario, terrain) = fallback_scenario()?;
    let opts = RunOptions {
        csv: None,
        log_hz: 10.0,
        realtime: false,
        log_events: true,
        noise_seed: None,
    };
    let summary = run(&scenario, terrain.clone(), &opts)?;
    print!("{}", summary.report(&scenario, None));
    let png = std::env::temp_dir().join("dynasim-default-last-frame.png");
    // DYNASIM's external view of the whole pool: the box's path, the trail, the vehicle.
    let shot = Shot {
        camera: CameraKind::External,
        view: None,
        size: Size::HD,
    };
    match render_at(&scenario, terrain, scenario.spec.duration_s, &shot)
        .and_then(|p| save(&p, &png))
    {
        Ok(()) => println!("picture   {} (the last frame)", png.display()),
        Err(e) => println!("picture   none: {e:#}"),
    }
    Ok(())
}

/// How long the headless fallback flies the box (s): one lap around the pool at the speed a
/// box started at rest flies, and the start of the next.
pub const FALLBACK_S: f64 = 150.0;

/// The session the window opens without a scenario, with DYNASIM's Box pressed at 0 s as the
/// Control Panel presses it (from where the vehicle is, at its depth and speed, clear of the
/// floor: [`dynasim_world::patterns::pattern_here`]), run for [`FALLBACK_S`]: what `dynasim` runs headless
/// where there is no display.
pub fn fallback_scenario() -> Result<(Scenario, Option<dynasim_world::Terrain>)> {
    let path = Path::new("<embedded session, Box pressed at 0 s>");
    let mut session = Scenario::from_toml(path, SESSION_SCENARIO)?;
    let terrain = dynasim_world::prepare(&mut session)?;
    let at_start = dynasim_world::WorldRun::new(&session, terrain);
    let mut spec = session.spec.clone();
    spec.duration_s = FALLBACK_S;
    spec.commands.push(CommandSpec {
        mission_start: Some(dynasim_world::patterns::pattern_here(
            &at_start,
            MissionKind::Box,
        )),
        ..CommandSpec::at(0.0)
    });
    let mut scenario = Scenario::from_spec(path, spec)?;
    let terrain = dynasim_world::prepare(&mut scenario)?;
    Ok((scenario, terrain))
}

/// The Coefficients panel's Fit to log: `dynasim identify`'s output error on the session's log.
struct IdentifyFitter;

impl dynasim_ui::reference::Fitter for IdentifyFitter {
    fn fit(
        &self,
        base: &dynasim_sim::tuning::Tuning,
        log: &dynasim_sim::compare::log::Log,
        keys: &[String],
        dt_s: f64,
    ) -> Result<Vec<dynasim_ui::reference::Estimate>, String> {
        crate::identify::identify(base, std::slice::from_ref(log), keys, dt_s)
            .map(|id| {
                id.estimates
                    .iter()
                    .map(|e| (e.key.clone(), e.value, e.standard_error))
                    .collect()
            })
            .map_err(|e| format!("{e:#}"))
    }
}

/// Opens the window on the session `opts` asks for and runs it until it ends.
pub fn open(opts: SessionOptions) -> Result<()> {
    let scenario = match &opts.scenario {
        Some(p) => Scenario::load(p)?,
        None => Scenario::from_toml(Path::new("<embedded session>"), SESSION_SCENARIO)?,
    };
    let session = Start::prepare(scenario).map_err(|e| anyhow!(e))?;
    let mut app = App::new(session);
    if let Some((log, map)) = &opts.log {
        let data = crate::compare::read_log(log, &app.world.run.sim.model, map.as_deref())?;
        app.fitter = Some(std::sync::Arc::new(IdentifyFitter));
        app.set_reference(log.clone(), data);
    }
    if let Some(p) = &opts.script {
        app.script = Some(Script::load(p).map_err(|e| anyhow!(e))?);
    }
    if let Some(t) = opts.exit_after_s {
        if !(t.is_finite() && t > 0.0) {
            anyhow::bail!("--exit-after: expected a time above 0, got {t}");
        }
        app.exit_after_s = Some(t);
    }
    if !(opts.warp.is_finite() && opts.warp > 0.0) {
        anyhow::bail!("--warp: expected a warp above 0, got {}", opts.warp);
    }
    app.clock.set_warp(opts.warp);
    if let Some(sink) = opts.stream.sink() {
        let stream = RerunStream::new(
            sink,
            &app.world,
            &app.start.scenario.spec.obstacles,
            opts.stream.rate_hz(),
        )?;
        if let Some(url) = &stream.url {
            println!("rerun     open {url}");
        }
        app.set_observer(Box::new(Streamed {
            stream: Some(stream),
        }));
    }
    let report = window::run(app, opts.window.clone())?;
    if let Some(r) = report {
        println!("{r}");
    }
    if let Some(p) = &opts.window.screenshot {
        println!("screenshot {}", p.display());
    }
    Ok(())
}

/// The rerun stream following a live session.
struct Streamed {
    stream: Option<RerunStream>,
}

impl Observer for Streamed {
    fn observe(&mut self, w: &WorldRun) -> Result<(), String> {
        match self.stream.as_mut() {
            Some(s) => s.observe(w).map_err(|e| e.to_string()),
            None => Ok(()),
        }
    }

    fn restart(&mut self, w: &WorldRun, obstacles: &[ObstacleSpec]) -> Result<(), String> {
        match self.stream.as_mut() {
            Some(s) => s.restart(w, obstacles).map_err(|e| e.to_string()),
            None => Ok(()),
        }
    }

    fn finish(&mut self) -> Result<(), String> {
        match self.stream.take() {
            Some(s) => s.finish().map(|_| ()).map_err(|e| e.to_string()),
            None => Ok(()),
        }
    }
}
