//! A recovery study file: the matrix of USBL refresh intervals, platform speeds and radii, the
//! runs per cell, the start area, and the planner's, navigation's and controller's settings.
//!
//! ```toml
//! name = "REMUS 100 recovery: the study's matrix"
//! vehicle = "remus100"
//! seed = 2016
//! runs_per_cell = 30
//! refresh_s = [0.1, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
//! platform_speed_kn = [0.0, 1.0, 2.0]
//! radius_m = [100.0, 500.0, inf]   # inf: a straight line
//!
//! [start]              # in the platform's frame; a number is fixed, [lo, hi] is drawn
//! x_m = [-300.0, -100.0]
//! y_m = [-120.0, 120.0]
//! z_m = [-40.0, 40.0]
//! yaw_deg = [-30.0, 30.0]
//! ```
//!
//! Each run's seed comes from the study's seed, its cell and its index alone, so a run is the
//! same whichever thread, shard or order flies it.

use super::control::ControlGains;
use super::fly::Setup;
use super::plan::PlanParams;
use super::platform::{Cage, Platform, KNOT_MPS};
use crate::catalog;
use crate::environment::Water;
use crate::error::{parse_toml, Fields, InputError};
use crate::navigation::spec::Place;
use crate::navigation::NavigationSpec;
use crate::vehicle::groups;
use crate::VehicleModel;
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A value fixed or drawn uniformly from a range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Draw {
    /// Always this.
    Fixed(f64),
    /// Uniform in `[lo, hi]`.
    Range([f64; 2]),
}

impl Draw {
    fn sample(&self, rng: &mut ChaCha8Rng) -> f64 {
        match *self {
            Draw::Fixed(v) => v,
            Draw::Range([lo, hi]) if hi > lo => rng.random_range(lo..=hi),
            Draw::Range([lo, _]) => lo,
        }
    }

    fn check(&self, f: &Fields, field: &str, limit: f64) -> Result<(), InputError> {
        let vals: Vec<f64> = match *self {
            Draw::Fixed(v) => vec![v],
            Draw::Range([lo, hi]) => {
                if lo.is_nan() || hi.is_nan() || lo > hi {
                    return Err(f.invalid(field, format!("[{lo}, {hi}]: expected lo ≤ hi")));
                }
                vec![lo, hi]
            }
        };
        for v in vals {
            f.in_range(field, v, -limit, limit, "")?;
        }
        Ok(())
    }
}

/// `[start]`: the start area in the platform's frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    /// Along the platform's axis (m; negative behind the recovery point).
    pub x_m: Draw,
    /// Across (m; positive to starboard).
    pub y_m: Draw,
    /// Below the recovery point (m; negative above it).
    pub z_m: Draw,
    /// Heading relative to the platform's (deg).
    #[serde(default = "zero_draw")]
    pub yaw_deg: Draw,
    /// Pitch (deg).
    #[serde(default = "zero_draw")]
    pub pitch_deg: Draw,
}

fn zero_draw() -> Draw {
    Draw::Fixed(0.0)
}

impl Default for StartSpec {
    /// The study's start area (§2.2): 100 to 300 m behind the recovery point, ±120 m across,
    /// ±40 m vertically; headings within ±30° of the platform's (the study does not say).
    fn default() -> StartSpec {
        StartSpec {
            x_m: Draw::Range([-300.0, -100.0]),
            y_m: Draw::Range([-120.0, 120.0]),
            z_m: Draw::Range([-40.0, 40.0]),
            yaw_deg: Draw::Range([-30.0, 30.0]),
            pitch_deg: Draw::Fixed(0.0),
        }
    }
}

/// `[platform]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlatformSpec {
    /// Depth of the recovery point (m).
    pub depth_m: f64,
    /// Cage inside width and height (m).
    pub cage_width_m: f64,
    /// Cage inside height (m).
    pub cage_height_m: f64,
    /// Cage mouth to recovery point (m).
    pub cage_mouth_m: f64,
}

impl Default for PlatformSpec {
    fn default() -> PlatformSpec {
        PlatformSpec {
            depth_m: 50.0,
            cage_width_m: 1.0,
            cage_height_m: 1.0,
            cage_mouth_m: 2.0,
        }
    }
}

/// `[plan]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlanSpec {
    /// Stage 1's arc radius and stage 2's tightest bend (m).
    pub turn_radius_m: f64,
    /// Each clothoid's length (m).
    pub clothoid_m: f64,
    /// Stage 3's length (m).
    pub final_leg_m: f64,
    /// Spacing of stages 1–2 (m).
    pub spacing_m: f64,
    /// Spacing of stage 3 (m).
    pub final_spacing_m: f64,
    /// Relative speed of stages 1–2 (m/s); capped so that the vehicle needs no more than
    /// `speed_margin` of its top speed through the water.
    pub approach_speed_mps: f64,
    /// Relative speed at arrival (m/s; the reference test's 0.5).
    pub arrival_speed_mps: f64,
    /// Slow-down length ending at stage 3 (m).
    pub slowdown_m: f64,
    /// Steepest path slope (deg).
    pub max_slope_deg: f64,
    /// Share of the top speed the approach may ask for.
    pub speed_margin: f64,
    /// The front of the start area (m behind the recovery point, negative; the study's −100):
    /// a start ahead of it first turns back and flies into the area.
    pub start_area_front_m: f64,
}

impl Default for PlanSpec {
    fn default() -> PlanSpec {
        let p = PlanParams::default();
        PlanSpec {
            turn_radius_m: p.turn_radius_m,
            clothoid_m: p.clothoid_m,
            final_leg_m: p.final_leg_m,
            spacing_m: p.spacing_m,
            final_spacing_m: p.final_spacing_m,
            approach_speed_mps: p.approach_speed_mps,
            arrival_speed_mps: p.arrival_speed_mps,
            slowdown_m: p.slowdown_m,
            max_slope_deg: p.max_slope_rad.to_degrees(),
            speed_margin: 0.8,
            start_area_front_m: -100.0,
        }
    }
}

/// A study file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Title.
    pub name: String,
    /// Vehicle (built-in name or file).
    #[serde(default = "remus")]
    pub vehicle: String,
    /// Study seed.
    #[serde(default)]
    pub seed: u64,
    /// Runs per cell.
    pub runs_per_cell: u32,
    /// USBL refresh intervals (s).
    pub refresh_s: Vec<f64>,
    /// Platform speeds (kn).
    pub platform_speed_kn: Vec<f64>,
    /// Platform radii (m; `inf` for straight).
    pub radius_m: Vec<f64>,
    /// Physics step (s).
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// Longest run (s).
    #[serde(default = "default_max_time")]
    pub max_time_s: f64,
    /// Lost beyond this distance from the plan (m).
    #[serde(default = "default_lost")]
    pub lost_m: f64,
    /// Ballast the vehicle to neutral buoyancy (its weight made equal to its buoyancy, the
    /// mass with it), as a vehicle is trimmed for a recovery; on when omitted. Prestero's
    /// REMUS 100 is 7 N light: at the arrival's 0.5 m/s through still water its stern planes
    /// and hull lift cannot hold it down.
    #[serde(default = "yes")]
    pub neutral_buoyancy: bool,
    /// Start area.
    #[serde(default)]
    pub start: StartSpec,
    /// Platform and cage.
    #[serde(default)]
    pub platform: PlatformSpec,
    /// Planner.
    #[serde(default)]
    pub plan: PlanSpec,
    /// The navigation: a scenario's `[navigation]` table, the USBL's refresh from
    /// `refresh_s`, its transceiver on the platform, the fields left out the study's figures
    /// ([`NavigationSpec::recovery_study`]).
    #[serde(
        default = "NavigationSpec::recovery_study",
        deserialize_with = "crate::navigation::spec::study_navigation"
    )]
    pub navigation: NavigationSpec,
    /// Controller gains.
    #[serde(default)]
    pub control: ControlGains,
}

fn remus() -> String {
    "remus100".into()
}
fn default_dt() -> f64 {
    0.01
}
fn default_max_time() -> f64 {
    1500.0
}
fn default_lost() -> f64 {
    30.0
}
fn yes() -> bool {
    true
}

/// One cell of the matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Index in the matrix (refresh outermost, then speed, then radius).
    pub index: usize,
    /// USBL refresh (s).
    pub refresh_s: f64,
    /// Platform speed (kn).
    pub platform_speed_kn: f64,
    /// Platform radius (m; infinite for straight).
    pub radius_m: f64,
}

/// One run of the matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunId {
    /// Global index (cell-major).
    pub index: u64,
    /// Its cell.
    pub cell: Cell,
    /// Index within the cell.
    pub run: u32,
    /// Its seed.
    pub seed: u64,
}

/// A checked study: its spec and its vehicle.
#[derive(Debug, Clone)]
pub struct Study {
    /// Where it was read from.
    pub path: PathBuf,
    /// The text as read (shards compare it).
    pub text: String,
    /// The file.
    pub spec: StudySpec,
    /// The vehicle.
    pub model: VehicleModel,
}

/// The slowest the vehicle is asked to go through the water on a leg back into the start area
/// (m/s): slower, a REMUS 100 could not turn about against a 2 kn platform (tried: 0.5 m/s
/// lost 9 runs of 10 at 2 kn, 0.8 m/s none).
pub const MIN_WATER_SPEED_MPS: f64 = 0.8;

/// Share of the vehicle's top speed any point of a plan may ask for through the water.
pub const TOP_SPEED_SHARE: f64 = 0.98;

/// Most runs a study may hold.
pub const MAX_RUNS: u64 = 1_000_000;

/// SplitMix64's finaliser.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Study {
    /// Reads and checks a study file.
    pub fn read(path: &Path) -> Result<Study, InputError> {
        let text = crate::files::read_toml_text(path).map_err(|source| InputError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Study::from_toml(path, &text)
    }

    /// Checks a study's text.
    pub fn from_toml(path: &Path, text: &str) -> Result<Study, InputError> {
        let spec: StudySpec = parse_toml(path, text)?;
        let f = Fields::new(path);
        crate::error::check_title(&spec.name).map_err(|m| f.invalid("name", m))?;
        if spec.runs_per_cell == 0 {
            return Err(f.invalid("runs_per_cell", "expected at least 1 run per cell"));
        }
        for (name, list) in [
            ("refresh_s", &spec.refresh_s),
            ("platform_speed_kn", &spec.platform_speed_kn),
            ("radius_m", &spec.radius_m),
        ] {
            if list.is_empty() {
                return Err(f.invalid(name, "expected at least one value"));
            }
        }
        for (i, &r) in spec.refresh_s.iter().enumerate() {
            f.in_range(&format!("refresh_s[{i}]"), r, spec.dt_s, 60.0, "s")?;
        }
        for (i, &v) in spec.platform_speed_kn.iter().enumerate() {
            f.in_range(&format!("platform_speed_kn[{i}]"), v, 0.0, 10.0, "kn")?;
        }
        for (i, &r) in spec.radius_m.iter().enumerate() {
            if !(r == f64::INFINITY || (r.is_finite() && (20.0..=1e6).contains(&r))) {
                return Err(f.invalid(
                    &format!("radius_m[{i}]"),
                    format!("{r}: expected 20 m to 1000 km, or inf for a straight line"),
                ));
            }
        }
        f.in_range("dt_s", spec.dt_s, 1e-4, 0.05, "s")?;
        f.in_range("max_time_s", spec.max_time_s, 1.0, 36_000.0, "s")?;
        f.positive("lost_m", spec.lost_m)?;
        let runs = spec.refresh_s.len() as u64
            * spec.platform_speed_kn.len() as u64
            * spec.radius_m.len() as u64
            * u64::from(spec.runs_per_cell);
        if runs > MAX_RUNS {
            return Err(f.invalid(
                "runs_per_cell",
                format!("the matrix holds {runs} runs, more than the limit of {MAX_RUNS}"),
            ));
        }
        let s = f.table("start");
        spec.start.x_m.check(&s, "x_m", 10_000.0)?;
        spec.start.y_m.check(&s, "y_m", 10_000.0)?;
        spec.start.z_m.check(&s, "z_m", 10_000.0)?;
        spec.start.yaw_deg.check(&s, "yaw_deg", 180.0)?;
        spec.start.pitch_deg.check(&s, "pitch_deg", 45.0)?;
        let pf = f.table("platform");
        f.in_range("platform.depth_m", spec.platform.depth_m, 1.0, 6000.0, "m")?;
        pf.positive("cage_width_m", spec.platform.cage_width_m)?;
        pf.positive("cage_height_m", spec.platform.cage_height_m)?;
        pf.positive("cage_mouth_m", spec.platform.cage_mouth_m)?;
        // The shallowest start must be under water.
        let shallowest = match spec.start.z_m {
            Draw::Fixed(z) => z,
            Draw::Range([lo, _]) => lo,
        };
        if spec.platform.depth_m + shallowest < 1.0 {
            return Err(f.invalid(
                "start.z_m",
                format!(
                    "{shallowest} m puts the start above the water with the platform at {} m",
                    spec.platform.depth_m
                ),
            ));
        }
        check_plan(&f.table("plan"), &spec.plan)?;
        spec.navigation
            .check(&f.table("navigation"), Place::Study)?;
        check_control(&f.table("control"), &spec.control, spec.dt_s)?;
        let (mut model, _) = catalog::resolve(path, &spec.vehicle, Water::default())?;
        if spec.neutral_buoyancy {
            model = ballasted(path, &model)?;
        }
        if model.kinematic.is_none() {
            return Err(f.invalid(
                "vehicle",
                format!(
                    "{}: the recovery controller needs the vehicle's [kinematic] speed_mps_per_rpm",
                    spec.vehicle
                ),
            ));
        }
        let study = Study {
            path: path.to_path_buf(),
            text: text.to_string(),
            spec,
            model,
        };
        probe_plan(path, "plan", &study.plan_params(0.0, 0.0))?;
        Ok(study)
    }

    /// The cells, refresh outermost, then platform speed, then radius.
    pub fn cells(&self) -> Vec<Cell> {
        let s = &self.spec;
        let mut out = Vec::new();
        for &refresh_s in &s.refresh_s {
            for &platform_speed_kn in &s.platform_speed_kn {
                for &radius_m in &s.radius_m {
                    out.push(Cell {
                        index: out.len(),
                        refresh_s,
                        platform_speed_kn,
                        radius_m,
                    });
                }
            }
        }
        out
    }

    /// Every run, cell-major.
    pub fn runs(&self) -> Vec<RunId> {
        let n = self.spec.runs_per_cell;
        let mut out = Vec::new();
        for cell in self.cells() {
            for run in 0..n {
                out.push(RunId {
                    index: out.len() as u64,
                    cell,
                    run,
                    seed: self.run_seed(cell.index, run),
                });
            }
        }
        out
    }

    /// The seed of run `run` of cell `cell`: the study's seed, the cell and the index mixed.
    pub fn run_seed(&self, cell: usize, run: u32) -> u64 {
        mix(mix(self.spec.seed) ^ mix(((cell as u64) << 32) | u64::from(run)))
    }

    /// The planner's parameters for a platform at `speed_mps` ([`plan_params`]).
    pub fn plan_params(&self, speed_mps: f64, yaw_rate_radps: f64) -> PlanParams {
        plan_params(&self.spec.plan, &self.model, speed_mps, yaw_rate_radps)
    }

    /// Top speed through the water (m/s) ([`top_speed_mps`]).
    pub fn top_speed_mps(&self) -> f64 {
        top_speed_mps(&self.model)
    }

    /// The vehicle's turning radius (m): its `[kinematic]` full-rudder radius.
    pub fn vehicle_radius_m(&self) -> f64 {
        vehicle_radius_m(&self.model)
    }

    /// The setup of one run: its cell's platform and refresh, its start drawn from its seed.
    pub fn setup(&self, id: &RunId) -> Setup {
        let s = &self.spec;
        let mut rng = ChaCha8Rng::seed_from_u64(id.seed);
        rng.set_stream(1);
        let start_m = DVec3::new(
            s.start.x_m.sample(&mut rng),
            s.start.y_m.sample(&mut rng),
            s.start.z_m.sample(&mut rng),
        );
        let yaw = s.start.yaw_deg.sample(&mut rng).to_radians();
        let pitch = s.start.pitch_deg.sample(&mut rng).to_radians();
        let speed = id.cell.platform_speed_kn * KNOT_MPS;
        let platform = Platform::new(speed, id.cell.radius_m, s.platform.depth_m);
        Setup {
            model: self.model.clone(),
            platform,
            cage: Cage {
                inner_width_m: s.platform.cage_width_m,
                inner_height_m: s.platform.cage_height_m,
                mouth_m: s.platform.cage_mouth_m,
                ..Cage::default()
            },
            plan: self.plan_params(speed, platform.yaw_rate_radps()),
            nav: s.navigation,
            refresh_s: id.cell.refresh_s,
            gains: s.control,
            dt_s: s.dt_s,
            max_time_s: s.max_time_s,
            lost_m: s.lost_m,
            start_m,
            start_yaw_rad: yaw,
            start_pitch_rad: pitch,
        }
    }
}

/// Checks a `[plan]` table (`pl` names it in errors).
pub fn check_plan(pl: &Fields, p: &PlanSpec) -> Result<(), InputError> {
    pl.in_range("speed_margin", p.speed_margin, 0.1, 1.0, "")?;
    // Before the start area, whose range it sets.
    let max = super::plan::MAX_PLAN_LENGTH_M;
    if p.final_leg_m > max {
        return Err(pl.invalid(
            "final_leg_m",
            format!(
                "{} m is more than the planner's limit of {max} m",
                crate::error::number(p.final_leg_m)
            ),
        ));
    }
    pl.in_range(
        "start_area_front_m",
        p.start_area_front_m,
        -10_000.0,
        -(p.final_leg_m + 1.0),
        "m",
    )?;
    Ok(())
}

/// Checks a `[control]` table (`c` names it in errors) for physics steps of `dt_s`.
pub fn check_control(c: &Fields, g: &ControlGains, dt_s: f64) -> Result<(), InputError> {
    c.in_range("period_s", g.period_s, dt_s, 1.0, "s")?;
    for (name, v) in [
        ("fin_limit_deg", g.fin_limit_deg),
        ("rpm_up_per_step", g.rpm_up_per_step),
        ("rpm_down_per_step", g.rpm_down_per_step),
    ] {
        c.positive(name, v)?;
    }
    c.non_negative("derivative_filter_s", g.derivative_filter_s)?;
    c.in_range("schedule_speed_mps", g.schedule_speed_mps, 0.0, 20.0, "m/s")?;
    let [lo, hi] = g.schedule_limits;
    if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi) {
        return Err(c.invalid(
            "schedule_limits",
            format!("[{lo}, {hi}]: expected 0 < lo ≤ hi"),
        ));
    }
    for (name, v) in [("speed.kp", g.speed.kp), ("speed.td_s", g.speed.td_s)] {
        c.finite(name, v)?;
    }
    if g.speed.ti_s != f64::INFINITY {
        c.positive("speed.ti_s", g.speed.ti_s)?;
    }
    for (axis, g) in [("yaw", g.yaw), ("pitch", g.pitch)] {
        let a = c.table(axis);
        for (name, v) in [
            ("alpha", g.alpha),
            ("beta", g.beta),
            ("position.kp", g.position.kp),
            ("position.td_s", g.position.td_s),
            ("orientation.kp", g.orientation.kp),
            ("orientation.td_s", g.orientation.td_s),
        ] {
            a.finite(name, v)?;
        }
        for (name, v) in [
            ("position.ti_s", g.position.ti_s),
            ("orientation.ti_s", g.orientation.ti_s),
        ] {
            // Infinite: no integral term.
            if v != f64::INFINITY {
                a.positive(name, v)?;
            }
        }
    }
    Ok(())
}

/// Every parameter of the planner checked on a start it can plan: an error names the field
/// under `table` (`plan`, `recovery.plan`).
pub fn probe_plan(path: &Path, table: &str, params: &PlanParams) -> Result<(), InputError> {
    super::plan::plan(DVec3::new(-1e3, 0.0, 0.0), 0.0, params).map_err(|e| {
        let msg = e.to_string();
        match msg.split_once(": ") {
            Some((field, rest)) if field.starts_with("plan.") => {
                InputError::invalid(path, format!("{table}{}", &field[4..]), rest)
            }
            _ => InputError::invalid(path, table, msg),
        }
    })?;
    Ok(())
}

/// `model` ballasted to neutral buoyancy: its weight made equal to its buoyancy, the mass
/// with it (as a vehicle is trimmed for a recovery).
pub fn ballasted(path: &Path, model: &VehicleModel) -> Result<VehicleModel, InputError> {
    let mut v = model.spec.clone();
    v.mass.weight_n = Some(v.mass.buoyancy_n);
    v.mass.mass_kg = v.mass.buoyancy_n / model.water.gravity_mps2;
    VehicleModel::compile(path, v, model.water)
}

/// The planner's parameters of `p` for `model` and a platform at `speed_mps` turning at
/// `yaw_rate_radps`: the approach speed capped so the vehicle needs at most `speed_margin` of
/// its top speed.
pub fn plan_params(
    p: &PlanSpec,
    model: &VehicleModel,
    speed_mps: f64,
    yaw_rate_radps: f64,
) -> PlanParams {
    let top = top_speed_mps(model);
    let cap = (p.speed_margin * top - speed_mps).max(p.arrival_speed_mps);
    PlanParams {
        turn_radius_m: p.turn_radius_m,
        vehicle_radius_m: vehicle_radius_m(model),
        clothoid_m: p.clothoid_m,
        final_leg_m: p.final_leg_m,
        spacing_m: p.spacing_m,
        final_spacing_m: p.final_spacing_m,
        approach_speed_mps: p.approach_speed_mps.min(cap),
        arrival_speed_mps: p.arrival_speed_mps,
        slowdown_m: p.slowdown_m,
        max_slope_rad: p.max_slope_deg.to_radians(),
        overrun_m: 3.0,
        platform_speed_mps: speed_mps,
        platform_yaw_rate_radps: yaw_rate_radps,
        top_speed_mps: TOP_SPEED_SHARE * top,
        min_water_speed_mps: MIN_WATER_SPEED_MPS,
        start_area_front_m: Some(p.start_area_front_m),
    }
}

/// Top speed through the water (m/s), from the screws' limit and the speed per rpm.
pub fn top_speed_mps(m: &VehicleModel) -> f64 {
    let max_rpm = m
        .group(groups::MAIN)
        .map(|g| {
            g.iter()
                .map(|&i| m.actuators[i].limit)
                .fold(f64::INFINITY, f64::min)
        })
        .unwrap_or(0.0);
    m.kinematic.map_or(0.0, |k| k.speed_mps_per_rpm * max_rpm)
}

/// The vehicle's turning radius (m): its `[kinematic]` full-rudder radius.
pub fn vehicle_radius_m(m: &VehicleModel) -> f64 {
    m.kinematic
        .map_or(0.0, |k| 1.0 / k.curvature_per_m_at_full_rudder)
}
