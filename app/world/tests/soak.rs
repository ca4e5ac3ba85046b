//! The soak: random scenarios (any built-in vehicle, open-loop commands, holds, hover, mode
//! switches, missions of every kind flown by every law, casualties, currents, obstacles, a
//! moving recovery platform with its cage and the recovery study's approach into it, the
//! avoider, in open water, the NPS pool, Monterey Harbor or the bay), each written as a
//! scenario file, read, prepared and run in its world to its end, twice. Every run must end
//! without a panic and without the step guard stopping it, with no NaN or infinity in any CSV
//! cell or event, and the second run must write the same CSV bytes as the first.
//!
//! Each case is generated from its own seed (ChaCha8 seeded with the case's index), so a
//! failure names the case that reproduces it. `cargo test` runs 200 cases;
//! `DYNASIM_SOAK_RUNS=10000 cargo test -p dynasim-world --test soak -- --nocapture` runs the
//! long mode and prints runs, simulated hours and wall time (`DYNASIM_SOAK_FROM` starts at
//! another case index).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::csv_log::CsvLog;
use dynasim_sim::Scenario;
use dynasim_world::{prepare, Terrain, WorldRun};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::time::Instant;

/// What the generator knows of a built-in vehicle.
struct Vehicle {
    name: &'static str,
    fins: &'static [&'static str],
    props: &'static [&'static str],
    /// Command fields for its groups: (`rudder_deg`, ...) with a value range.
    settings: &'static [(&'static str, f64, f64)],
    rpm_max: f64,
    hover: bool,
}

const VEHICLES: [Vehicle; 3] = [
    Vehicle {
        name: "nps-auv-iii",
        fins: &[
            "rudder_bow_top",
            "rudder_bow_bottom",
            "rudder_stern_top",
            "rudder_stern_bottom",
            "bow_plane_port",
            "bow_plane_stbd",
            "stern_plane_port",
            "stern_plane_stbd",
        ],
        props: &[
            "screw_port",
            "screw_stbd",
            "thruster_lateral_fwd",
            "thruster_lateral_aft",
            "thruster_vertical_fwd",
            "thruster_vertical_aft",
        ],
        settings: &[
            ("rudder_deg", -30.0, 30.0),
            ("stern_plane_deg", -30.0, 30.0),
            ("bow_plane_deg", -30.0, 30.0),
            ("rpm", -300.0, 1000.0),
            ("lateral_rpm", -1000.0, 1000.0),
            ("vertical_rpm", -1000.0, 1000.0),
        ],
        rpm_max: 1000.0,
        hover: true,
    },
    Vehicle {
        name: "nps-auv",
        fins: &["rudder", "stern_plane", "bow_plane_port", "bow_plane_stbd"],
        props: &["screw"],
        settings: &[
            ("rudder_deg", -25.0, 25.0),
            ("stern_plane_deg", -25.0, 25.0),
            ("bow_plane_deg", -25.0, 25.0),
            ("rpm", -300.0, 1500.0),
        ],
        rpm_max: 1500.0,
        hover: false,
    },
    Vehicle {
        name: "remus100",
        fins: &[
            "rudder_top",
            "rudder_bottom",
            "stern_plane_port",
            "stern_plane_stbd",
        ],
        props: &["screw"],
        settings: &[
            ("rudder_deg", -20.0, 20.0),
            ("stern_plane_deg", -20.0, 20.0),
            ("rpm", -300.0, 1525.0),
        ],
        rpm_max: 1525.0,
        hover: false,
    },
];

const LAWS: [&str; 6] = [
    "los",
    "ilos",
    "ilos-borhaug",
    "course-los",
    "spatial-tracking",
    "cross-track",
];

const PATHS: [&str; 7] = [
    "straight",
    "dubins",
    "clothoid",
    "chsi",
    "monotone-chsi",
    "natural-spline",
    "b-spline",
];

/// The terrains the generator places things in (loaded once; each run prepares its own).
struct Terrains {
    pool: Terrain,
    harbor: Terrain,
    bay: Terrain,
}

impl Terrains {
    fn get(&self, name: &str) -> &Terrain {
        match name {
            "pool" => &self.pool,
            "harbor" => &self.harbor,
            _ => &self.bay,
        }
    }
}

/// A case's random source, with the helpers the generator uses.
struct Gen(ChaCha8Rng);

impl Gen {
    fn f(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.random_range(lo..hi)
    }
    fn p(&mut self, p: f64) -> bool {
        self.0.random_bool(p)
    }
    fn n(&mut self, lo: usize, hi_incl: usize) -> usize {
        self.0.random_range(lo..=hi_incl)
    }
    fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.0.random_range(0..xs.len())]
    }
}

/// Where things may go: the water around a point.
#[derive(Clone, Copy)]
enum Place<'a> {
    Open,
    Pool,
    Grid(&'a Terrain),
}

impl Place<'_> {
    /// A point within `reach_m` of (n, e), at a depth the water there allows.
    fn near(&self, g: &mut Gen, (n, e): (f64, f64), reach_m: f64) -> (f64, f64, f64) {
        let reach_m = reach_m.max(0.01);
        match self {
            Place::Open => (
                n + g.f(-reach_m, reach_m),
                e + g.f(-reach_m, reach_m),
                g.f(0.5, 30.0),
            ),
            Place::Pool => (
                (n + g.f(-reach_m, reach_m)).clamp(1.0, 17.4),
                (e + g.f(-reach_m, reach_m)).clamp(1.0, 34.8),
                g.f(0.4, 0.9),
            ),
            Place::Grid(t) => {
                let (n, e) = (n + g.f(-reach_m, reach_m), e + g.f(-reach_m, reach_m));
                let floor = t.depth_at_ned(n, e);
                let z = if floor > 1.5 {
                    g.f(0.5, (floor - 0.5).min(15.0))
                } else {
                    1.0
                };
                (n, e, z)
            }
        }
    }
}

fn v3((x, y, z): (f64, f64, f64)) -> String {
    format!("x_m = {x:.3}\ny_m = {y:.3}\nz_m = {z:.3}\n")
}

/// A `[<table>]` mission (a `[mission]` or a command's `mission_start`) flown from near
/// `start`.
fn mission(g: &mut Gen, out: &mut String, table: &str, place: Place, start: (f64, f64, f64)) {
    let kind = *g.pick(&[
        "waypoints",
        "waypoints",
        "waypoints",
        "box",
        "snake",
        "figure8",
        "rays",
    ]);
    let law = *g.pick(&LAWS);
    let _ = writeln!(out, "[{table}]\nkind = \"{kind}\"\nlaw = \"{law}\"");
    let _ = writeln!(out, "speed_mps = {:.3}", g.f(0.3, 1.5));
    if g.p(0.3) {
        let _ = writeln!(out, "rate_hz = {:.1}", g.f(2.0, 25.0));
    }
    let pattern = matches!(kind, "box" | "snake" | "figure8");
    if pattern {
        let _ = writeln!(out, "depth_m = {:.3}", g.f(0.4, 1.0));
        if !matches!(place, Place::Pool) && g.p(0.5) {
            let _ = writeln!(out, "pattern_scale = {:.3}", g.f(1.0, 4.0));
        }
    }
    match law {
        "spatial-tracking" => {
            let _ = writeln!(out, "s0_m = {:.3}", g.f(1.5, 6.0));
            if g.p(0.3) {
                let _ = writeln!(out, "curvature_limit_per_m = {:.3}", g.f(0.05, 0.5));
            }
            if g.p(0.15) {
                let _ = writeln!(out, "limiters = false");
            }
        }
        "cross-track" => {
            if g.p(0.3) {
                let _ = writeln!(
                    out,
                    "cross_track_gains = [{:.3}, {:.3}, {:.3}]",
                    g.f(0.5, 2.0),
                    g.f(2.0, 8.0),
                    g.f(0.3, 1.5)
                );
            }
            if g.p(0.3) {
                let _ = writeln!(out, "cross_track_min_speed_mps = {:.3}", g.f(0.0, 0.3));
            }
        }
        _ => {
            if g.p(0.25) {
                let min = g.f(0.8, 3.0);
                let _ = writeln!(
                    out,
                    "lookahead_min_m = {min:.3}\nlookahead_max_m = {:.3}\nlookahead_gamma_per_m2 = {:.3}",
                    min + g.f(0.5, 5.0),
                    g.f(0.02, 0.5)
                );
            } else if kind == "waypoints" || g.p(0.5) {
                let _ = writeln!(out, "lookahead_m = {:.3}", g.f(1.0, 6.0));
            }
            if g.p(0.2) {
                let _ = writeln!(
                    out,
                    "vertical = \"los\"\nvertical_lookahead_m = {:.3}",
                    g.f(1.0, 6.0)
                );
                if g.p(0.5) {
                    let _ = writeln!(out, "aoa_compensation = {}", g.p(0.5));
                }
            }
            match law {
                "los" if g.p(0.3) => {
                    let _ = writeln!(out, "sideslip_compensation = {}", g.p(0.5));
                }
                "ilos" if g.p(0.5) => {
                    let _ = writeln!(
                        out,
                        "ilos_ki = {:.4}\nilos_limit = {:.3}",
                        g.f(0.005, 0.08),
                        g.f(0.2, 1.0)
                    );
                }
                "ilos-borhaug" if g.p(0.5) => {
                    let _ = writeln!(out, "borhaug_kappa = {:.3}", g.f(0.05, 0.8));
                }
                _ => {}
            }
        }
    }
    if g.p(0.2) {
        let _ = writeln!(out, "switching = \"turn-after\"");
    } else if g.p(0.2) {
        let _ = writeln!(out, "switch_radius_m = {:.3}", g.f(1.0, 6.0));
    }
    if g.p(0.15) {
        let _ = writeln!(out, "depth_control = \"sliding-mode\"");
    }
    match kind {
        "waypoints" => {
            let generated = g.p(0.35);
            let repeat = !generated && g.p(0.2);
            if repeat {
                let _ = writeln!(out, "repeat = true");
            } else if g.p(0.2) {
                let _ = writeln!(
                    out,
                    "loiter_radius_m = {:.3}\nloiter_clockwise = {}",
                    g.f(3.0, 15.0),
                    g.p(0.5)
                );
            }
            if g.p(0.2) {
                let _ = writeln!(out, "leg_from_start = false");
            }
            let reach = match place {
                Place::Pool => 10.0,
                Place::Grid(_) => 60.0,
                Place::Open => 100.0,
            };
            let n = g.n(2, 5);
            let mut points = Vec::new();
            let mut at = (start.0, start.1);
            for _ in 0..n {
                let p = place.near(g, at, reach);
                at = (p.0, p.1);
                points.push(p);
            }
            if generated {
                let method = *g.pick(&PATHS);
                let _ = writeln!(out, "[{table}.path]\nmethod = \"{method}\"");
                if g.p(0.5) {
                    let _ = writeln!(out, "spacing_m = {:.3}", g.f(0.1, 2.0));
                }
                if matches!(method, "dubins" | "clothoid") {
                    // Their legs are horizontal: one depth for every waypoint.
                    let z = points[0].2;
                    for p in &mut points {
                        p.2 = z;
                    }
                }
            }
            for p in points {
                let _ = writeln!(out, "[[{table}.waypoints]]");
                out.push_str(&v3(p));
                if g.p(0.2) {
                    let _ = writeln!(out, "speed_mps = {:.3}", g.f(0.3, 1.5));
                }
            }
        }
        "rays" => {
            for _ in 0..g.n(1, 3) {
                let p = place.near(g, (start.0, start.1), 20.0);
                let _ = writeln!(out, "[[{table}.rays]]");
                match g.n(0, 2) {
                    0 => {
                        let _ = writeln!(
                            out,
                            "kind = \"half-line\"\n{}course_deg = {:.3}\nlength_m = {:.3}",
                            v3(p),
                            g.f(0.0, 360.0),
                            g.f(5.0, 60.0)
                        );
                    }
                    1 => {
                        let _ = writeln!(
                            out,
                            "kind = \"line\"\n{}course_deg = {:.3}",
                            v3(p),
                            g.f(0.0, 360.0)
                        );
                    }
                    _ => {
                        let r = g.f(3.0, 20.0) * if g.p(0.5) { 1.0 } else { -1.0 };
                        let _ = writeln!(out, "kind = \"circle\"\n{}radius_m = {r:.3}", v3(p));
                    }
                }
            }
        }
        _ => {}
    }
}

/// One case: the scenario file's text.
fn scenario_text(index: u64, terrains: &Terrains) -> String {
    let mut g = Gen(ChaCha8Rng::seed_from_u64(index));
    let v = g.pick(&VEHICLES);
    let terrain = *g.pick(&[None, Some("pool"), Some("harbor"), Some("bay")]);
    let duration = 2.0 * 30f64.powf(g.f(0.0, 1.0));
    let dt = *g.pick(&[0.01, 0.01, 0.01, 0.01, 0.02, 0.005]);
    let mut out = format!(
        "vehicle = \"{}\"\nduration_s = {duration:.3}\ndt_s = {dt}\nseed = {}\n",
        v.name,
        g.0.random::<u32>()
    );
    if g.p(0.1) {
        out.push_str("mode = \"kinematic\"\n");
    }
    if let Some(t) = terrain {
        let _ = writeln!(out, "terrain = \"{t}\"");
    }
    // Where it starts: a terrain's default start, or near it, or anywhere in open water.
    let place = match terrain {
        None => Place::Open,
        Some("pool") => Place::Pool,
        Some(t) => Place::Grid(terrains.get(t)),
    };
    out.push_str("[initial]\n");
    let start = match terrain {
        None => {
            let p = (g.f(-100.0, 100.0), g.f(-100.0, 100.0), g.f(0.0, 40.0));
            out.push_str(&v3(p));
            p
        }
        Some(t) => {
            let d = terrains.get(t).default_start().position_ned_m;
            if g.p(0.3) {
                let p = place.near(&mut g, (d.x, d.y), 8.0);
                out.push_str(&v3(p));
                p
            } else {
                (d.x, d.y, d.z)
            }
        }
    };
    if g.p(0.6) {
        let _ = writeln!(out, "yaw_deg = {:.3}", g.f(0.0, 360.0));
    }
    if g.p(0.3) {
        let _ = writeln!(
            out,
            "pitch_deg = {:.3}\nroll_deg = {:.3}",
            g.f(-20.0, 20.0),
            g.f(-10.0, 10.0)
        );
    }
    let _ = writeln!(
        out,
        "u_mps = {:.3}\nrpm = {:.3}",
        g.f(0.0, 2.0),
        g.f(0.0, v.rpm_max)
    );
    if g.p(0.2) {
        let _ = writeln!(
            out,
            "v_mps = {:.3}\nw_mps = {:.3}\nr_degps = {:.3}",
            g.f(-0.3, 0.3),
            g.f(-0.3, 0.3),
            g.f(-10.0, 10.0)
        );
    }
    if g.p(0.5) {
        let _ = writeln!(
            out,
            "[current]\nspeed_mps = {:.3}\ndirection_deg = {:.3}",
            g.f(0.0, 0.8),
            g.f(0.0, 360.0)
        );
        if g.p(0.3) {
            let _ = writeln!(
                out,
                "speed_sigma_mps = {:.3}\ndirection_sigma_deg = {:.3}\ntime_constant_s = {:.3}",
                g.f(0.0, 0.1),
                g.f(0.0, 20.0),
                g.f(2.0, 60.0)
            );
        }
    }
    let has_mission = g.p(0.4);
    let mut times: Vec<f64> = (0..g.n(0, 5)).map(|_| g.f(0.0, duration)).collect();
    times.sort_by(f64::total_cmp);
    for at in times {
        let _ = writeln!(out, "[[commands]]\nat_s = {:.3}", at.min(duration));
        match g.n(0, 9) {
            0..=2 => {
                for &(name, lo, hi) in v.settings {
                    if g.p(0.5) {
                        let _ = writeln!(out, "{name} = {:.3}", g.f(lo, hi));
                    }
                }
                if g.p(0.2) {
                    let fin = g.pick(v.fins);
                    let _ = writeln!(out, "fins_deg = {{ {fin} = {:.3} }}", g.f(-20.0, 20.0));
                }
            }
            3 => match g.n(0, 2) {
                0 => {
                    let _ = writeln!(
                        out,
                        "auto_depth = {}\nauto_course = {}\nauto_speed = {}",
                        g.p(0.7),
                        g.p(0.7),
                        g.p(0.7)
                    );
                }
                1 => {
                    let z = place.near(&mut g, (start.0, start.1), 0.0).2;
                    let _ = writeln!(
                        out,
                        "depth_m = {z:.3}\nheading_deg = {:.3}\nspeed_mps = {:.3}",
                        g.f(0.0, 360.0),
                        g.f(0.2, 1.5)
                    );
                }
                _ => {
                    let _ = writeln!(out, "heading_deg = {:.3}", g.f(0.0, 360.0));
                }
            },
            4 if v.hover => {
                let _ = writeln!(out, "hover = {}", g.p(0.7));
            }
            4 => out.push_str("neutral = true\n"),
            5 => {
                let _ = writeln!(out, "mode = \"{}\"", g.pick(&["dynamic", "kinematic"]));
            }
            6 => mission(&mut g, &mut out, "commands.mission_start", place, start),
            7 => out.push_str(if has_mission {
                "mission_stop = true\n"
            } else {
                "neutral = true\n"
            }),
            8 => {
                let _ = writeln!(out, "sonars = {{ \"{}\" = {} }}", g.n(1, 5), g.p(0.5));
            }
            _ if v.name == "nps-auv-iii" => {
                let _ = writeln!(
                    out,
                    "coefficients = {{ 'hydro.N.\"u*r\"' = {:.5} }}",
                    g.f(-0.012, -0.003)
                );
            }
            _ => out.push_str("neutral = true\n"),
        }
    }
    if g.p(0.3) {
        for _ in 0..g.n(1, 2) {
            let _ = writeln!(
                out,
                "[[casualties]]\nat_s = {:.3}\nactuator = \"{}\"",
                g.f(0.0, duration),
                if g.p(0.5) {
                    g.pick(v.fins)
                } else {
                    g.pick(v.props)
                }
            );
            match g.n(0, 3) {
                0 => {
                    let _ = writeln!(
                        out,
                        "kind = \"jammed\"\nangle_deg = {:.3}\nrpm = {:.3}",
                        g.f(-10.0, 10.0),
                        g.f(0.0, 500.0)
                    );
                }
                1 => {
                    let _ = writeln!(
                        out,
                        "kind = \"hardover\"\nside = {}",
                        g.pick(&["1.0", "-1.0"])
                    );
                }
                2 => {
                    let _ = writeln!(
                        out,
                        "kind = \"reduced\"\neffectiveness = {:.3}",
                        g.f(0.0, 1.0)
                    );
                }
                _ => out.push_str("kind = \"failed\"\n"),
            }
        }
    }
    if has_mission {
        mission(&mut g, &mut out, "mission", place, start);
        if g.p(0.3) {
            out.push_str("[avoider]\n");
        }
    }
    if g.p(0.3) {
        for _ in 0..g.n(1, 3) {
            let (x, y, z) = place.near(&mut g, (start.0, start.1), 15.0);
            let _ = writeln!(out, "[[obstacles]]");
            match g.n(0, 2) {
                0 => {
                    let _ = writeln!(
                        out,
                        "shape = \"box\"\ncentre_ned_m = [{x:.3}, {y:.3}, {z:.3}]\nsize_m = [{:.3}, {:.3}, {:.3}]\nyaw_deg = {:.3}",
                        g.f(0.5, 3.0),
                        g.f(0.5, 3.0),
                        g.f(0.5, 3.0),
                        g.f(0.0, 90.0)
                    );
                }
                1 => {
                    let _ = writeln!(
                        out,
                        "shape = \"cylinder\"\ncentre_ned_m = [{x:.3}, {y:.3}, {z:.3}]\nradius_m = {:.3}\nheight_m = {:.3}",
                        g.f(0.2, 1.5),
                        g.f(1.0, 5.0)
                    );
                }
                _ => {
                    let _ = writeln!(
                        out,
                        "shape = \"sphere\"\ncentre_ned_m = [{x:.3}, {y:.3}, {z:.3}]\nradius_m = {:.3}",
                        g.f(0.3, 2.0)
                    );
                }
            }
        }
    }
    if g.p(0.15) {
        // A recovery platform moving past the start, its cage at the vehicle's depth.
        let (x, y, z) = place.near(&mut g, (start.0, start.1), 20.0);
        let _ = writeln!(
            out,
            "[platform]\nspeed_kn = {:.3}\ndepth_m = {:.3}\nheading_deg = {:.3}\nnorth_m = {x:.3}\neast_m = {y:.3}",
            g.f(0.0, 2.0),
            z.max(1.0),
            g.f(-180.0, 180.0)
        );
        if g.p(0.5) {
            let _ = writeln!(out, "radius_m = {:.3}", g.f(20.0, 500.0));
        }
        if g.p(0.5) {
            // The recovery study's approach into its cage, from wherever the vehicle is then.
            let _ = writeln!(out, "[recovery]\nat_s = {:.3}", g.f(0.0, duration));
        }
    }
    out
}

/// What one run of a case did.
#[derive(Debug, PartialEq)]
struct Outcome {
    /// FNV-1a hash of the CSV bytes.
    csv_hash: u64,
    csv_bytes: usize,
    steps: u64,
    sim_s: f64,
    contacts: usize,
    events: Vec<String>,
    /// The step guard's error, if it stopped the run.
    fault: Option<String>,
    /// A CSV cell or event that is NaN or infinite.
    non_finite: Option<String>,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Reads, prepares and runs a case to its end, logging every column at 10 Hz; `Err` is the
/// one-line message of a file the scenario reader or `prepare` refused.
fn run(name: &str, text: &str) -> Result<Outcome, String> {
    let mut s = Scenario::from_toml(Path::new(name), text).map_err(|e| e.to_string())?;
    let terrain = prepare(&mut s).map_err(|e| e.to_string())?;
    let mut w = WorldRun::new(&s, terrain);
    let every = dynasim_sim::steps::period_steps(0.1, s.spec.dt_s);
    let mut csv = CsvLog::with_columns(Vec::new(), &w.run, &w.csv_columns()).unwrap();
    let mut fault = None;
    loop {
        if w.run.sim.step_index() % every == 0 {
            let cells = w.csv_cells();
            csv.record_with(&w.run, &cells).unwrap();
        }
        if w.finished() {
            break;
        }
        if let Err(e) = w.step() {
            fault = Some(e.to_string());
            break;
        }
    }
    let events: Vec<String> = w.events.iter().map(ToString::to_string).collect();
    let bytes = csv.into_inner();
    let text = String::from_utf8(bytes.clone()).unwrap();
    let mut non_finite = None;
    'rows: for (row, line) in text.lines().enumerate().skip(1) {
        for (col, cell) in line.split(',').enumerate() {
            if cell.parse::<f64>().is_ok_and(|v| !v.is_finite()) {
                non_finite = Some(format!("CSV row {row}, column {col}: {cell}"));
                break 'rows;
            }
        }
    }
    if non_finite.is_none() {
        non_finite = events
            .iter()
            .find(|e| e.contains("NaN") || e.contains("inf"))
            .map(|e| format!("event: {e}"));
    }
    Ok(Outcome {
        csv_hash: fnv1a(&bytes),
        csv_bytes: bytes.len(),
        steps: w.run.sim.step_index(),
        sim_s: w.run.sim.time_s(),
        contacts: w.contacts().count(),
        events,
        fault,
        non_finite,
    })
}

/// What a case came to.
enum Verdict {
    Ran(Outcome),
    Rejected(String),
    Failed(String),
}

fn case(index: u64, terrains: &Terrains) -> Verdict {
    let name = format!("soak-{index}.toml");
    let text = scenario_text(index, terrains);
    let first = catch_unwind(AssertUnwindSafe(|| run(&name, &text)));
    let again = catch_unwind(AssertUnwindSafe(|| run(&name, &text)));
    let fail = |why: String| Verdict::Failed(format!("case {index}: {why}\n--- {name}\n{text}"));
    match (first, again) {
        (Err(_), _) | (_, Err(_)) => fail("panicked".into()),
        (Ok(Err(a)), Ok(Err(b))) => {
            if a != b {
                fail(format!("refused differently: {a} / {b}"))
            } else if a.contains('\n') || !a.starts_with(&name) {
                fail(format!(
                    "refused without a one-line error naming the file: {a}"
                ))
            } else {
                Verdict::Rejected(a)
            }
        }
        (Ok(Ok(a)), Ok(Ok(b))) => {
            if let Some(f) = &a.fault {
                fail(format!("the step guard stopped it: {f}"))
            } else if let Some(n) = &a.non_finite {
                fail(format!("non-finite output: {n}"))
            } else if a != b {
                fail(format!(
                    "not deterministic: CSV hash {:016x} then {:016x}",
                    a.csv_hash, b.csv_hash
                ))
            } else {
                Verdict::Ran(a)
            }
        }
        (Ok(a), Ok(b)) => fail(format!("refused once only: {:?} / {:?}", a.err(), b.err())),
    }
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .map(|v| {
            v.parse()
                .unwrap_or_else(|_| panic!("{name}: expected a count, got {v}"))
        })
        .unwrap_or(default)
}

#[test]
fn random_scenarios_run_to_their_end_without_panic_nan_or_difference() {
    let runs = env_u64("DYNASIM_SOAK_RUNS", 200);
    let from = env_u64("DYNASIM_SOAK_FROM", 0);
    let terrains = Terrains {
        pool: Terrain::load("pool").unwrap(),
        harbor: Terrain::load("harbor").unwrap(),
        bay: Terrain::load("bay").unwrap(),
    };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(8)) as u64;
    let started = Instant::now();
    // Cases are independent and seeded by index: threads share them out and the result does
    // not depend on how.
    let mut verdicts: Vec<(u64, Verdict)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let terrains = &terrains;
                s.spawn(move || {
                    (from + t..from + runs)
                        .step_by(threads as usize)
                        .map(|i| (i, case(i, terrains)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    verdicts.sort_by_key(|v| v.0);
    let wall_s = started.elapsed().as_secs_f64();
    let (mut ran, mut sim_s, mut steps, mut contacts, mut bytes) = (0u64, 0.0, 0u64, 0usize, 0);
    let mut rejected: Vec<String> = Vec::new();
    let mut failed: Vec<&str> = Vec::new();
    let mut digest = 0xcbf2_9ce4_8422_2325u64;
    for (_, v) in &verdicts {
        match v {
            Verdict::Ran(o) => {
                ran += 1;
                sim_s += o.sim_s;
                steps += o.steps;
                contacts += o.contacts;
                bytes += o.csv_bytes;
                digest = fnv1a(&[digest.to_le_bytes(), o.csv_hash.to_le_bytes()].concat());
            }
            Verdict::Rejected(e) => rejected.push(e.clone()),
            Verdict::Failed(f) => failed.push(f),
        }
    }
    println!(
        "soak: {runs} cases from {from}: {ran} ran to their end twice with identical CSVs, {} \
         refused on reading, {} failed",
        rejected.len(),
        failed.len()
    );
    println!(
        "soak: {:.2} simulated hours ({steps} steps, {contacts} collisions, {:.1} MB of CSV) \
         per pass, two passes, in {wall_s:.1} s wall on {threads} threads; digest {digest:016x}",
        sim_s / 3600.0,
        bytes as f64 / 1e6
    );
    let mut by_field = std::collections::BTreeMap::<String, usize>::new();
    for r in &rejected {
        // `soak-12.toml: commands[3].mission_start.path: ...` counts as
        // `commands[].mission_start.path`.
        let field = r.split(": ").nth(1).unwrap_or("");
        let mut key = String::new();
        let mut in_index = false;
        for c in field.chars() {
            match c {
                '[' => in_index = true,
                ']' => in_index = false,
                _ if in_index => continue,
                _ => {}
            }
            key.push(c);
        }
        *by_field.entry(key).or_default() += 1;
    }
    let fields: Vec<String> = by_field.iter().map(|(k, n)| format!("{k} {n}")).collect();
    println!("soak: refused, by field: {}", fields.join(", "));
    for r in rejected.iter().take(3) {
        println!("soak: refused: {r}");
    }
    for f in failed.iter().take(5) {
        println!("soak: FAILED {f}");
    }
    assert!(
        failed.is_empty(),
        "{} cases failed; first:\n{}",
        failed.len(),
        failed[0]
    );
    // Most cases must run, or the soak tests the reader only.
    assert!(
        rejected.len() as f64 <= 0.1 * runs as f64,
        "{} of {runs} cases refused; first: {}",
        rejected.len(),
        rejected[0]
    );
}
