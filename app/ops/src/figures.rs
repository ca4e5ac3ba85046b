//! `dynasim figures`: the guidance figures of Magrino 1991 (Figs 5-4 … 6-5) and of Lekkas &
//! Fossen (Figs 9, 10), reproduced with the same parameters where the sources give them. Each
//! figure notes where a parameter had to be chosen because the OCR lost it.
//!
//! Frames: the thesis plots in a z-up frame with y to the left; these runs are in NED, the
//! mirror image. Tracks are plotted x horizontal and y vertical, so a start at y = +1
//! converging to the x axis looks as it does in the thesis; heights are plotted as −z.

use crate::plot::{draw, Plot, Series};
use anyhow::{Context, Result};
use dynasim_sim::guidance::cross_track::{point_mass_run as cross_track_run, CrossTrackGains};
use dynasim_sim::guidance::path::Segment;
use dynasim_sim::guidance::point_mass::{fly, Sample, Start};
use dynasim_sim::guidance::spatial::{Limiter, SpatialTracking};
use dynasim_sim::guidance::{PathFollower, Switching};
use dynasim_sim::{Scenario, ScenarioRun};
use glam::DVec3;
use std::path::{Path, PathBuf};

/// One written figure: its file and what it shows.
#[derive(Debug, Clone)]
pub struct Figure {
    /// The PNG.
    pub path: PathBuf,
    /// One line: what it reproduces and with which parameters.
    pub note: String,
}

const W: u32 = 1000;
const H: u32 = 700;

/// A straight path along +x through the origin.
fn x_axis() -> PathFollower {
    PathFollower::new(
        vec![Segment::Line {
            from: DVec3::ZERO,
            to: DVec3::new(1e4, 0.0, 0.0),
        }],
        vec![1.0],
        Switching::TurnAfter,
    )
}

fn spatial_run(
    s0: f64,
    limiter: Option<Limiter>,
    start: Start,
    speed: f64,
    ticks: usize,
) -> Vec<Sample> {
    let mut law = SpatialTracking::new(s0, limiter, limiter);
    fly(&mut law, &mut x_axis(), start, speed, 0.1, ticks)
}

fn xy(run: &[Sample]) -> Vec<(f64, f64)> {
    run.iter()
        .map(|s| (s.position_ned_m.x, s.position_ned_m.y))
        .collect()
}

fn xz(run: &[Sample]) -> Vec<(f64, f64)> {
    run.iter()
        .map(|s| (s.position_ned_m.x, -s.position_ned_m.z))
        .collect()
}

/// Curvature against x.
fn curvature(run: &[Sample]) -> Vec<(f64, f64)> {
    run.iter()
        .map(|s| (s.position_ned_m.x, s.curvature_per_m.unwrap_or(0.0)))
        .collect()
}

/// Curvature against x, from zero at the origin (the run before its first tick).
fn curvature_from_rest(run: &[Sample]) -> Vec<(f64, f64)> {
    std::iter::once((0.0, 0.0)).chain(curvature(run)).collect()
}

/// The figures written so far, and the folder they go into.
struct Figures<'a> {
    dir: &'a Path,
    written: Vec<Figure>,
}

impl Figures<'_> {
    /// Draws `plot` into `name` in the folder and records it with its note.
    fn save(&mut self, name: &str, plot: Plot, note: &str) -> Result<()> {
        let path = self.dir.join(name);
        draw(&path, &plot, W, H)?;
        self.written.push(Figure {
            path,
            note: note.to_string(),
        });
        Ok(())
    }
}

/// Writes every figure into `dir`.
pub fn write_all(dir: &Path) -> Result<Vec<Figure>> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    let mut figs = Figures {
        dir,
        written: Vec::new(),
    };
    let cross_track_text = cross_track(&mut figs)?;
    spatial_convergence(&mut figs)?;
    any_heading(&mut figs)?;
    effect_of_s0(&mut figs)?;
    cross_versus_spatial(&mut figs, &cross_track_text)?;
    limiters(&mut figs)?;
    path_switching(&mut figs)?;
    reversing(&mut figs)?;
    pool_box(&mut figs)?;
    integral_los(&mut figs)?;
    Ok(figs.written)
}

/// Magrino 1991's start Pc = (0, 1, −1, 0, 0, 0) in its z-up frame: 1 to the side, 1 below.
const THESIS_START: Start = Start {
    position_ned_m: DVec3::new(0.0, 1.0, 1.0),
    yaw_rad: 0.0,
    pitch_rad: 0.0,
};

/// The thesis start at the path's depth: 1 to the side only.
const SIDE_START: Start = Start {
    position_ned_m: DVec3::new(0.0, 1.0, 0.0),
    ..THESIS_START
};

/// The reference path of the convergence figures, the x axis from 0 to 30.
fn x_axis_outline() -> Vec<Vec<(f64, f64)>> {
    vec![vec![(0.0, 0.0), (30.0, 0.0)]]
}

/// One point-mass cross-track run: position, pitch, yaw per tick.
type CrossTrackRun = [(DVec3, f64, f64)];

fn cross_track_xy(run: &CrossTrackRun) -> Vec<(f64, f64)> {
    run.iter().map(|p| (p.0.x, p.0.y)).collect()
}

fn cross_track_xz(run: &CrossTrackRun) -> Vec<(f64, f64)> {
    run.iter().map(|p| (p.0.x, -p.0.z)).collect()
}

/// Figs 5-4, 5-5: cross-track guidance at the text's and App. A's speeds. Returns the text's
/// run, which Fig 5-16 sets against spatial tracking.
fn cross_track(figs: &mut Figures) -> Result<Vec<(DVec3, f64, f64)>> {
    let g = CrossTrackGains::default();
    let p0 = THESIS_START.position_ned_m;
    let text = cross_track_run(&g, p0, 0.0, 0.0, 0.1, 0.1, 3000);
    let code = cross_track_run(&g, p0, 0.0, 0.0, 0.5, 0.1, 600);
    let both = |of: fn(&CrossTrackRun) -> Vec<(f64, f64)>| {
        vec![
            Series::new("u_r = 0.1 (text)", of(&text), 0),
            Series::new("u_r = 0.5 (App. A code)", of(&code), 1),
        ]
    };
    figs.save(
        "fig5-4_cross_track_xy.png",
        Plot {
            title: "Fig 5-4: cross-track guidance, x versus y",
            x_label: "x",
            y_label: "y",
            series: both(cross_track_xy),
            equal_aspect: false,
            outlines: x_axis_outline(),
            x_ticks: Vec::new(),
        },
        "cross-track from Pc = (0, 1, -1, 0, 0, 0), App. A gains Kx 1.0, K2 5.07, K3 0.75, dt 0.1 s",
    )?;
    figs.save(
        "fig5-5_cross_track_xz.png",
        Plot {
            title: "Fig 5-5: cross-track guidance, x versus z",
            x_label: "x",
            y_label: "z (up)",
            series: both(cross_track_xz),
            equal_aspect: false,
            outlines: x_axis_outline(),
            x_ticks: Vec::new(),
        },
        "same run; the vertical plane converges slowly (K2 = 5.07 gives ~100 s at 0.5)",
    )?;
    Ok(text)
}

/// Figs 5-11, 5-12: spatial tracking from the cross-track start.
fn spatial_convergence(figs: &mut Figures) -> Result<()> {
    let run = spatial_run(4.0, None, THESIS_START, 2.0, 150);
    figs.save(
        "fig5-11_spatial_xy.png",
        Plot {
            title: "Fig 5-11: spatial tracking convergence, x versus y",
            x_label: "x",
            y_label: "y",
            series: vec![Series::new("s0 = 4, speed 2, dt 0.1 s", xy(&run), 0)],
            equal_aspect: false,
            outlines: x_axis_outline(),
            x_ticks: Vec::new(),
        },
        "spatial tracking from Pc = (0, 1, -1, 0, 0, 0); s0 4 and speed 2 from App. B's header (the text gives none); no limiters (ch. V)",
    )?;
    figs.save(
        "fig5-12_spatial_xz.png",
        Plot {
            title: "Fig 5-12: spatial tracking convergence, x versus z",
            x_label: "x",
            y_label: "z (up)",
            series: vec![Series::new("s0 = 4", xz(&run), 0)],
            equal_aspect: false,
            outlines: x_axis_outline(),
            x_ticks: Vec::new(),
        },
        "same run, the x-z plane (Gamma)",
    )
}

/// Fig 5-13: convergence from any initial heading, every 45°.
fn any_heading(figs: &mut Figures) -> Result<()> {
    let series = (0..8)
        .map(|k| {
            let start = Start {
                yaw_rad: k as f64 * std::f64::consts::FRAC_PI_4,
                ..THESIS_START
            };
            let run = spatial_run(4.0, None, start, 2.0, 200);
            Series::new(format!("psi0 = {} deg", k * 45), xy(&run), k)
        })
        .collect();
    figs.save(
        "fig5-13_any_heading.png",
        Plot {
            title: "Fig 5-13: convergence from any initial heading",
            x_label: "x",
            y_label: "y",
            series,
            equal_aspect: true,
            outlines: vec![vec![(-10.0, 0.0), (40.0, 0.0)]],
            x_ticks: Vec::new(),
        },
        "from (0, 1), headings every 45 deg (the OCR lost the thesis's step), s0 4",
    )
}

/// Figs 5-14, 5-15: the effect of s0 on the convergence distance and on the curvature.
fn effect_of_s0(figs: &mut Figures) -> Result<()> {
    let runs: Vec<_> = [1.0, 2.0, 4.0, 8.0]
        .iter()
        .map(|&s0| (s0, spatial_run(s0, None, SIDE_START, 2.0, 150)))
        .collect();
    let per_s0 = |of: fn(&[Sample]) -> Vec<(f64, f64)>| -> Vec<Series> {
        runs.iter()
            .enumerate()
            .map(|(i, (s0, r))| Series::new(format!("s0 = {s0}"), of(r), i))
            .collect()
    };
    figs.save(
        "fig5-14_s0_paths.png",
        Plot {
            title: "Fig 5-14: effect of s0 on the convergence distance",
            x_label: "x",
            y_label: "y",
            series: per_s0(xy),
            equal_aspect: false,
            outlines: x_axis_outline(),
            x_ticks: Vec::new(),
        },
        "convergence distance grows in proportion to s0 (2.6 s0 to |y| < 0.01)",
    )?;
    figs.save(
        "fig5-15_s0_curvature.png",
        Plot {
            title: "Fig 5-15: effect of s0 on the curvature",
            x_label: "x",
            y_label: "kappa (positive to starboard)",
            series: per_s0(curvature),
            equal_aspect: false,
            outlines: vec![],
            x_ticks: Vec::new(),
        },
        "peak curvature -2/(s0^2 + 1) falls as s0 grows: the trade-off of space against curvature",
    )
}

/// Fig 5-16: cross-track against spatial tracking, from the same start at the same speed.
fn cross_versus_spatial(figs: &mut Figures, cross_track_text: &CrossTrackRun) -> Result<()> {
    let spatial = spatial_run(4.0, None, THESIS_START, 0.1, 3000);
    figs.save(
        "fig5-16_cross_vs_spatial.png",
        Plot {
            title: "Fig 5-16: cross-track versus spatial tracking",
            x_label: "x",
            y_label: "y",
            series: vec![
                Series::new("cross-track (u_r = 0.1)", cross_track_xy(cross_track_text), 0),
                Series::new("spatial tracking (s0 = 4, speed 0.1)", xy(&spatial), 1),
            ],
            equal_aspect: false,
            outlines: x_axis_outline(),
            x_ticks: Vec::new(),
        },
        "from (0, 1, -1) at the same speed: spatial tracking regains the path in 10 m, cross-track in 25 m",
    )
}

/// Fig 6-1: the curvature of the correction with and without limiters.
fn limiters(figs: &mut Figures) -> Result<()> {
    let limit = Limiter {
        max_per_m: 0.1,
        max_rate_per_m_s: 0.2,
    };
    let limited = spatial_run(1.0, Some(limit), SIDE_START, 2.0, 40);
    let unlimited = spatial_run(1.0, None, SIDE_START, 2.0, 40);
    figs.save(
        "fig6-1_limiters.png",
        Plot {
            title: "Fig 6-1: correction to a reference path with and without limiters",
            x_label: "x",
            y_label: "kappa",
            series: vec![
                Series::new("unlimited", curvature_from_rest(&unlimited), 1),
                Series::new("limited", curvature_from_rest(&limited), 0),
            ],
            equal_aspect: false,
            outlines: vec![],
            x_ticks: Vec::new(),
        },
        "s0 1 (inferred: the unlimited jump to -1.0 = -2/(s0^2+1)), |kappa| <= 0.1, rate 0.02 per 0.1 s tick (the text's; App. B's code has 0.01)",
    )
}

/// The NPS AUV III's limits as a curvature limiter: |κ| ≤ 1/(10 ft), the full range in 1 s.
fn nps_auv_iii_limiter() -> Option<Limiter> {
    Some(Limiter {
        max_per_m: 1.0 / 3.048,
        max_rate_per_m_s: 2.0 / 3.048,
    })
}

/// Straight legs through `pts`, each at 0.6 m/s.
fn legs(pts: &[DVec3], switching: Switching) -> PathFollower {
    let segs = pts
        .windows(2)
        .map(|w| Segment::Line {
            from: w[0],
            to: w[1],
        })
        .collect::<Vec<_>>();
    let n = segs.len();
    PathFollower::new(segs, vec![0.6; n], switching)
}

/// Spatial tracking (s0 4 m, NPS AUV III limiters) along the legs through `pts` at 0.6 m/s,
/// from 2 m short of the first waypoint, heading along the first leg.
fn fly_legs(pts: &[DVec3], switching: Switching, ticks: usize) -> Vec<Sample> {
    let lim = nps_auv_iii_limiter();
    let mut law = SpatialTracking::new(4.0, lim, lim);
    let d = pts[1] - pts[0];
    let start = Start {
        position_ned_m: pts[0] - d.normalize() * 2.0,
        yaw_rad: d.y.atan2(d.x),
        pitch_rad: 0.0,
    };
    fly(&mut law, &mut legs(pts, switching), start, 0.6, 0.1, ticks)
}

/// Fig 6-2: a right-angled corner flown with turn-before and turn-after switching.
fn path_switching(figs: &mut Figures) -> Result<()> {
    let corner = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(20.0, 0.0, 0.0),
        DVec3::new(20.0, 20.0, 0.0),
    ];
    let before = fly_legs(&corner, Switching::TurnBefore { radius_m: 4.0 }, 900);
    let after = fly_legs(&corner, Switching::TurnAfter, 900);
    figs.save(
        "fig6-2_switching.png",
        Plot {
            title: "Fig 6-2: reference path switching",
            x_label: "x (m)",
            y_label: "y (m)",
            series: vec![
                Series::new("turn before (A crosses the next path)", xy(&before), 0),
                Series::new("turn after (H reaches the waypoint)", xy(&after), 1),
            ],
            equal_aspect: true,
            outlines: vec![corner.iter().map(|p| (p.x, p.y)).collect()],
            x_ticks: Vec::new(),
        },
        "NPS AUV III limits (kappa 1/10 ft, full range in 1 s), s0 4 m, 0.6 m/s: turning before cuts the corner, turning after overshoots it",
    )
}

/// Fig 6-3: three waypoints flown both ways with turn-after switching.
fn reversing(figs: &mut Figures) -> Result<()> {
    let three = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(20.0, 0.0, 0.0),
        DVec3::new(30.0, 12.0, 0.0),
    ];
    let reversed = [three[2], three[1], three[0]];
    let forward = fly_legs(&three, Switching::TurnAfter, 800);
    let backward = fly_legs(&reversed, Switching::TurnAfter, 800);
    figs.save(
        "fig6-3_reversing.png",
        Plot {
            title: "Fig 6-3: turning after the waypoint is not symmetric on reversing",
            x_label: "x (m)",
            y_label: "y (m)",
            series: vec![
                Series::new("waypoint 1 to 3", xy(&forward), 0),
                Series::new("waypoint 3 to 1", xy(&backward), 1),
            ],
            equal_aspect: true,
            outlines: vec![three.iter().map(|p| (p.x, p.y)).collect()],
            x_ticks: Vec::new(),
        },
        "the same three waypoints flown both ways with turn-after switching: the two tracks differ",
    )
}

const INCH_M: f64 = 0.0254;

/// A point of the thesis's pool box, given in inches (as App. B gives it), at 1 m depth.
fn pool_inches(x: f64, y: f64) -> DVec3 {
    DVec3::new(x * INCH_M, y * INCH_M, 1.0)
}

/// App. B's pool box W1 … W4, closed by W1 again.
fn pool_box_waypoints() -> [DVec3; 5] {
    [
        pool_inches(150.0, 200.0),
        pool_inches(150.0, 800.0),
        pool_inches(600.0, 800.0),
        pool_inches(600.0, 200.0),
        pool_inches(150.0, 200.0),
    ]
}

/// The NPS pool's walls, (x, y) in metres.
fn pool_walls() -> Vec<(f64, f64)> {
    vec![
        (0.0, 0.0),
        (18.40, 0.0),
        (18.40, 35.84),
        (0.0, 35.84),
        (0.0, 0.0),
    ]
}

/// The pool box flown by the point-mass model: from (200, 200) in heading +y onto W1, then
/// round the box and again, NPS AUV III limiters, 24 in/s, turning `s0` before each waypoint.
fn kinematic_box(waypoints: &[DVec3; 5], s0: f64) -> Vec<Sample> {
    let start = Start {
        position_ned_m: pool_inches(200.0, 200.0),
        yaw_rad: std::f64::consts::FRAC_PI_2,
        pitch_rad: 0.0,
    };
    let lim = nps_auv_iii_limiter();
    let mut law = SpatialTracking::new(s0, lim, lim);
    let mut follower = PathFollower::new(
        std::iter::once(Segment::Line {
            from: start.position_ned_m,
            to: waypoints[0],
        })
        .chain(waypoints.windows(2).map(|p| Segment::Line {
            from: p[0],
            to: p[1],
        }))
        .collect(),
        vec![0.61; 5],
        Switching::TurnBefore { radius_m: s0 },
    );
    follower.loop_to = Some(1);
    fly(&mut law, &mut follower, start, 24.0 * INCH_M, 0.1, 1500)
}

/// Figs 6-4, 6-5: the thesis's pool box, in metres, flown kinematically and dynamically.
fn pool_box(figs: &mut Figures) -> Result<()> {
    let waypoints = pool_box_waypoints();
    let s0 = 150.0 * INCH_M;
    let box_outline: Vec<(f64, f64)> = waypoints.iter().map(|p| (p.x, p.y)).collect();
    let kinematic = kinematic_box(&waypoints, s0);
    figs.save(
        "fig6-4_kinematic_pool_box.png",
        Plot {
            title: "Fig 6-4: kinematic pool test (spatial tracking)",
            x_label: "pool x (m)",
            y_label: "pool y (m)",
            series: vec![Series::new("travelled path", xy(&kinematic), 0)],
            equal_aspect: true,
            outlines: vec![pool_walls(), box_outline.clone()],
            x_ticks: Vec::new(),
        },
        "App. B's box W1 (150, 200) W2 (150, 800) W3 (600, 800) W4 (600, 200) in, s0 150 in, start (200, 200) heading +y (the OCR lost the yaw), 24 in/s, NPS AUV III limiters",
    )?;
    let dynamic = dynamic_box(&waypoints, s0)?;
    figs.save(
        "fig6-5_dynamic_pool_box.png",
        Plot {
            title: "Fig 6-5: dynamic pool test (NPS AUV III, spatial tracking)",
            x_label: "pool x (m)",
            y_label: "pool y (m)",
            series: vec![Series::new("travelled path", dynamic, 0)],
            equal_aspect: true,
            outlines: vec![pool_walls(), box_outline],
            x_ticks: Vec::new(),
        },
        "the same box flown by the dynamic NPS AUV III model through its autopilot, 600 rpm",
    )
}

/// Lekkas & Fossen Figs 9, 10: integral LOS laws and course control under a current.
fn integral_los(figs: &mut Figures) -> Result<()> {
    let mut errors: Vec<(&str, Vec<(f64, f64)>)> = Vec::new();
    for law in ["ilos", "ilos-borhaug", "course-los", "los"] {
        errors.push((law, current_run(law)?));
    }
    let pick = |names: &[&str]| -> Vec<Series> {
        names
            .iter()
            .enumerate()
            .filter_map(|(i, n)| {
                errors
                    .iter()
                    .find(|(l, _)| l == n)
                    .map(|(l, pts)| Series::new(label(l), pts.clone(), i))
            })
            .collect()
    };
    figs.save(
        "lekkas_fossen_fig9_ilos_vs_borhaug.png",
        Plot {
            title: "Lekkas & Fossen Fig 9: conventional integral LOS versus Borhaug et al.",
            x_label: "t (s)",
            y_label: "cross-track error (m)",
            series: pick(&["ilos", "ilos-borhaug", "los"]),
            equal_aspect: false,
            outlines: vec![],
            x_ticks: Vec::new(),
        },
        "NPS AUV III dynamic, 0.6 m/s, 0.2 m/s current across a northbound line, start 5 m off, lookahead 3 m, Ki 0.02, kappa 0.3 (Lekkas & Fossen give no numbers)",
    )?;
    figs.save(
        "lekkas_fossen_fig10_course_vs_borhaug.png",
        Plot {
            title: "Lekkas & Fossen Fig 10: course control versus Borhaug et al.",
            x_label: "t (s)",
            y_label: "cross-track error (m)",
            series: pick(&["course-los", "ilos-borhaug"]),
            equal_aspect: false,
            outlines: vec![],
            x_ticks: Vec::new(),
        },
        "same run: course control needs no integrator",
    )
}

fn label(law: &str) -> String {
    match law {
        "ilos" => "conventional integral LOS".into(),
        "ilos-borhaug" => "integral LOS, Borhaug et al.".into(),
        "course-los" => "course control LOS".into(),
        "los" => "plain LOS (keeps an offset)".into(),
        other => other.into(),
    }
}

fn run_scenario(text: &str, every_steps: u64, mut sample: impl FnMut(&ScenarioRun)) -> Result<()> {
    let scenario = Scenario::from_toml(Path::new("<figure scenario>"), text)?;
    let mut run = ScenarioRun::new(&scenario);
    while !run.finished() {
        run.step()?;
        if run.sim.step_index() % every_steps == 0 {
            sample(&run);
        }
    }
    Ok(())
}

fn dynamic_box(pts: &[DVec3], s0: f64) -> Result<Vec<(f64, f64)>> {
    let mut text = format!(
        "vehicle = \"nps-auv-iii\"\nduration_s = 150.0\n[initial]\nx_m = {}\ny_m = {}\nz_m = 1.0\nyaw_deg = 90.0\nu_mps = 0.6\nrpm = 600.0\n[mission]\nkind = \"waypoints\"\nlaw = \"spatial-tracking\"\nspeed_mps = 0.6\ns0_m = {s0}\nrepeat = true\n",
        200.0 * 0.0254,
        200.0 * 0.0254
    );
    // The loop closes itself: leave out the repeated first waypoint.
    for p in &pts[..pts.len() - 1] {
        text.push_str(&format!(
            "[[mission.waypoints]]\nx_m = {}\ny_m = {}\nz_m = {}\n",
            p.x, p.y, p.z
        ));
    }
    let mut track = Vec::new();
    run_scenario(&text, 10, |r| {
        track.push((r.sim.state.position_ned_m.x, r.sim.state.position_ned_m.y))
    })?;
    Ok(track)
}

fn current_run(law: &str) -> Result<Vec<(f64, f64)>> {
    // Sideslip compensation is plain LOS's (eq. 29); the other laws take no such field.
    let sideslip = if law == "los" {
        "sideslip_compensation = false\n"
    } else {
        ""
    };
    let text = format!(
        "vehicle = \"nps-auv-iii\"\nduration_s = 300.0\n[initial]\ny_m = -5.0\nz_m = 1.0\nu_mps = 0.6\nrpm = 600.0\n[current]\nspeed_mps = 0.2\ndirection_deg = 90.0\n[mission]\nkind = \"waypoints\"\nlaw = \"{law}\"\nspeed_mps = 0.6\nlookahead_m = 3.0\n{sideslip}leg_from_start = false\n[[mission.waypoints]]\nx_m = -100.0\ny_m = 0.0\nz_m = 1.0\n[[mission.waypoints]]\nx_m = 400.0\ny_m = 0.0\nz_m = 1.0\n"
    );
    let mut e = Vec::new();
    run_scenario(&text, 10, |r| {
        if let Some(g) = r.mission.as_ref().and_then(|m| m.last) {
            e.push((r.sim.time_s(), g.errors.cross_m));
        }
    })?;
    Ok(e)
}
