//! The whole hull against every kind of surface, not only its centre: the NPS AUV III at full
//! power (both main screws commanded to their full 1000 rpm, starting at u = 5 m/s) driven
//! into the NPS pool's walls, its flat floor and its slope, up through the water surface, down
//! onto the harbor and bay grids and along them into their shoals, and into box, cylinder and
//! sphere obstacles: 168 runs of 3 s from as many headings and pitches, each run a
//! [`WorldRun`] stepped as `dynasim run` steps it.
//!
//! After every physics step (every 0.01 s):
//! - **Depth.** No point of the hull ends more than 2 cm inside any surface. The hull is the
//!   box the collision world uses (`length_m` × `beam_m` × `height_m` about the body origin),
//!   sampled at 670 points over its six faces (corners, edges and a grid over each face), each
//!   measured against the surfaces themselves, not the colliders: the pool's walls, floor and
//!   slope from its dimensions (Magrino 1991 §III.C.2.a), the water surface at z = 0, a grid's
//!   floor by its own height at that point (`ElevationGrid::depth_at_ned`, measured
//!   vertically), and the obstacles from their shapes.
//! - **Speed into a surface.** No hull point within 0.1 mm of a surface moves into it faster
//!   than 5 cm/s (it struck at up to 5 m/s): the contact stops the hull, not only moves it back.
//! - **Energy.** In a step that ends in a contact the kinetic energy `½ νᵀ (M_RB + M_A) ν`
//!   gains at most what the screws and the weight and buoyancy can add in one step:
//!   `dt · (T |v| + |W − B| |v| + |W r_G − B r_B| |ω|)`, with `T` the two screws' static thrust at
//!   full rpm (5.5e-6 N/rpm² · 1000² each, no advance loss) and `v`, `ω` the larger of the
//!   speeds before and after. And the contact response on its own (the same step flown again
//!   without it) gains nothing: at most 1e-9 of the energy, rounding.
//!
//! Each run must also strike the surface it was aimed at, at more than 0.5 m/s, so that a run
//! that misses cannot pass.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::math::Mat6;
use dynasim_sim::mission::{POOL_LENGTH_M, POOL_SHALLOW_M, POOL_WIDTH_M};
use dynasim_sim::obstacle::ObstacleSpec;
use dynasim_sim::{Scenario, VehicleModel, VehicleState};
use dynasim_world::collision::Surface;
use dynasim_world::pool::POOL_DEEP_M;
use dynasim_world::{prepare, Terrain, WorldRun};
use glam::DVec3;
use std::path::Path;

/// Deepest a hull point may end inside a surface (m).
const MAX_DEPTH_M: f64 = 0.02;
/// Fastest a hull point on a surface may move into it after the step (m/s).
const MAX_INTO_MPS: f64 = 0.05;
/// A hull point this close to a surface is on it (m).
const ON_SURFACE_M: f64 = 1e-4;
/// Slowest strike that counts as hitting the surface aimed at (m/s); a level run into a
/// shoal meets a rise of a few percent, such as the harbor's, at 0.1 to 0.2 m/s.
const MIN_STRIKE_MPS: f64 = 0.5;
const MIN_SHOAL_STRIKE_MPS: f64 = 0.1;
/// Each run (s).
const RUN_S: f64 = 3.0;

/// Points over the six faces of the hull's box (body frame): a 25 × 7 × 5 lattice's surface.
fn hull_points(half: DVec3) -> Vec<DVec3> {
    let lin = |n: usize, h: f64| -> Vec<f64> {
        (0..n)
            .map(|i| -h + 2.0 * h * i as f64 / (n - 1) as f64)
            .collect()
    };
    let (xs, ys, zs) = (lin(25, half.x), lin(7, half.y), lin(5, half.z));
    let mut out = Vec::new();
    for s in [-1.0, 1.0] {
        for &y in &ys {
            for &z in &zs {
                out.push(DVec3::new(s * half.x, y, z));
            }
        }
        for &x in &xs {
            for &z in &zs {
                out.push(DVec3::new(x, s * half.y, z));
            }
            for &y in &ys {
                out.push(DVec3::new(x, y, s * half.z));
            }
        }
    }
    out
}

/// How deep a point is inside a surface (m, negative: clear of it), the surface's outward
/// normal there (NED, towards the water) and what it is: the deepest of them.
fn deepest_surface(
    terrain: Option<&Terrain>,
    obstacles: &[ObstacleSpec],
    p: DVec3,
) -> (f64, DVec3, Surface) {
    let mut best = (f64::NEG_INFINITY, DVec3::ZERO, Surface::Wall);
    let mut note = |d: f64, n: DVec3, s: Surface| {
        if d > best.0 {
            best = (d, n, s);
        }
    };
    match terrain {
        Some(Terrain::Pool(pool)) => {
            note(-p.x, DVec3::X, Surface::Wall);
            note(p.x - POOL_WIDTH_M, -DVec3::X, Surface::Wall);
            note(-p.y, DVec3::Y, Surface::Wall);
            note(p.y - POOL_LENGTH_M, -DVec3::Y, Surface::Wall);
            note(-p.z, DVec3::Z, Surface::WaterSurface);
            let half = 0.5 * POOL_LENGTH_M;
            let floor_n = if p.y > half {
                DVec3::new(0.0, -(POOL_DEEP_M - POOL_SHALLOW_M) / half, -1.0).normalize()
            } else {
                -DVec3::Z
            };
            note(p.z - pool.floor_depth_m(p.x, p.y), floor_n, Surface::Floor);
        }
        Some(Terrain::Grid(g)) => {
            note(-p.z, DVec3::Z, Surface::WaterSurface);
            let (_, (dh_de, dh_dn)) = g.surface_at(p.y, p.x);
            let n = -DVec3::new(dh_dn, dh_de, 1.0).normalize();
            note(p.z - g.depth_at_ned(p.x, p.y), n, Surface::Terrain);
        }
        None => {}
    }
    for (i, o) in obstacles.iter().enumerate() {
        let d = p - DVec3::from_array(o.centre_ned_m());
        let (depth, n) = match *o {
            ObstacleSpec::Box {
                size_m, yaw_deg, ..
            } => {
                let (s, c) = yaw_deg.to_radians().sin_cos();
                let local = DVec3::new(c * d.x + s * d.y, -s * d.x + c * d.y, d.z);
                let h = 0.5 * DVec3::from_array(size_m);
                let gaps = [
                    h.x - local.x.abs(),
                    h.y - local.y.abs(),
                    h.z - local.z.abs(),
                ];
                let k = (0..3).min_by(|&a, &b| gaps[a].total_cmp(&gaps[b])).unwrap();
                let mut axis = DVec3::ZERO;
                axis[k] = local[k].signum();
                let n = DVec3::new(c * axis.x - s * axis.y, s * axis.x + c * axis.y, axis.z);
                (gaps[k], n)
            }
            ObstacleSpec::Cylinder {
                radius_m, height_m, ..
            } => {
                let radial = radius_m - d.x.hypot(d.y);
                let axial = 0.5 * height_m - d.z.abs();
                if radial < axial {
                    (radial, DVec3::new(d.x, d.y, 0.0).normalize_or_zero())
                } else {
                    (axial, DVec3::new(0.0, 0.0, d.z.signum()))
                }
            }
            ObstacleSpec::Sphere { radius_m, .. } => (radius_m - d.length(), d.normalize_or_zero()),
        };
        note(depth, n, Surface::Obstacle(i));
    }
    best
}

fn mass_matrix(model: &VehicleModel) -> Mat6 {
    let mut m = model.m_rb;
    for (row, added) in m.iter_mut().zip(&model.m_a) {
        for (x, a) in row.iter_mut().zip(added) {
            *x += a;
        }
    }
    m
}

fn kinetic_energy_j(m: &Mat6, nu: &[f64; 6]) -> f64 {
    let mut e = 0.0;
    for i in 0..6 {
        for j in 0..6 {
            e += nu[i] * m[i][j] * nu[j];
        }
    }
    0.5 * e
}

/// What the screws and the weight and buoyancy can add to the kinetic energy in one step at
/// most (J), for linear speed `v_mps` and turn rate `w_radps`.
fn one_step_work_bound_j(model: &VehicleModel, dt_s: f64, v_mps: f64, w_radps: f64) -> f64 {
    let n_fins = model.fin_count();
    let thrust_n: f64 = model
        .group("main")
        .unwrap()
        .iter()
        .map(|&i| {
            let p = &model.propellers[i - n_fins];
            p.thrust_n_per_rpm2 * model.actuators[i].limit.powi(2)
        })
        .sum();
    let net_n = (model.weight_n - model.buoyancy_n).abs();
    let couple_nm = (model.cg_m * model.weight_n - model.cb_m * model.buoyancy_n).length();
    dt_s * (thrust_n * v_mps + net_n * v_mps + couple_nm * w_radps)
}

fn speeds(nu: &[f64; 6]) -> (f64, f64) {
    (
        DVec3::new(nu[0], nu[1], nu[2]).length(),
        DVec3::new(nu[3], nu[4], nu[5]).length(),
    )
}

/// One run: a start pose and what it must strike.
struct Case {
    name: String,
    terrain: Option<&'static str>,
    obstacles: String,
    start_ned_m: DVec3,
    yaw_deg: f64,
    pitch_deg: f64,
    target: Surface,
    /// Slowest strike of the target that shows the run reached it (m/s).
    min_strike_mps: f64,
}

/// What a run found.
#[derive(Debug, Default)]
struct Flight {
    steps: u64,
    contact_steps: u64,
    deepest_m: f64,
    deepest_at: String,
    fastest_into_mps: f64,
    /// Largest gain over a contact step, less the one-step bound (J; ≤ 0 passes).
    worst_step_gain_over_bound_j: f64,
    /// Largest gain of the contact response alone, relative to the energy.
    worst_response_gain: f64,
    /// Fastest strike of the target surface (m/s).
    strike_mps: f64,
}

fn scenario_text(c: &Case) -> String {
    let terrain = c
        .terrain
        .map_or(String::new(), |t| format!("terrain = \"{t}\"\n"));
    let p = c.start_ned_m;
    format!(
        "vehicle = \"nps-auv-iii\"\n{terrain}duration_s = {RUN_S}\n\
         [initial]\nx_m = {}\ny_m = {}\nz_m = {}\nyaw_deg = {}\npitch_deg = {}\n\
         u_mps = 5.0\nrpm = 1000.0\n[sensors]\nsonar = []\n{}",
        p.x, p.y, p.z, c.yaw_deg, c.pitch_deg, c.obstacles
    )
}

fn fly(c: &Case) -> Flight {
    let mut s = Scenario::from_toml(Path::new("hull.toml"), &scenario_text(c)).unwrap();
    let terrain = prepare(&mut s).unwrap();
    let mut w = WorldRun::new(&s, terrain);
    let m = mass_matrix(&w.run.sim.model);
    let points = hull_points(w.hull_half_m);
    let obstacles = s.spec.obstacles.clone();
    let mut f = Flight {
        worst_step_gain_over_bound_j: f64::NEG_INFINITY,
        worst_response_gain: f64::NEG_INFINITY,
        ..Flight::default()
    };
    let measure = |w: &WorldRun, f: &mut Flight, check_speed: bool| {
        let st = &w.run.sim.state;
        let (v, om) = (
            DVec3::new(st.nu[0], st.nu[1], st.nu[2]),
            DVec3::new(st.nu[3], st.nu[4], st.nu[5]),
        );
        for b in &points {
            let p = st.position_ned_m + st.world_from_body * *b;
            let (depth, n, surface) = deepest_surface(w.terrain.as_ref(), &obstacles, p);
            if depth > f.deepest_m {
                f.deepest_m = depth;
                f.deepest_at = format!(
                    "{surface} at t = {:.2} s, hull point {b} at {p} m NED",
                    w.run.sim.time_s()
                );
            }
            if check_speed && depth > -ON_SURFACE_M {
                // The hull is a body of revolution: rolling slides its surface along itself
                // and moves no point of it into a surface, so the roll rate is left out of
                // the point's speed, as the contact response leaves it out of the push
                // (`Touch::jacobian`). The depth above is of the box's own points, roll
                // included.
                let om = DVec3::new(0.0, om.y, om.z);
                let into = -(st.world_from_body * (v + om.cross(*b))).dot(n);
                f.fastest_into_mps = f.fastest_into_mps.max(into);
            }
        }
    };
    measure(&w, &mut f, false);
    assert!(
        f.deepest_m <= 0.0,
        "{}: the start is not clear: {}",
        c.name,
        f.deepest_at
    );
    let dt = s.spec.dt_s;
    while !w.finished() {
        let before = w.run.sim.state;
        let (ke0, contacts0) = (kinetic_energy_j(&m, &before.nu), w.contact_steps);
        // The same step without the contact response, to weigh the response on its own.
        let mut free = w.run.sim.clone();
        free.step().unwrap();
        w.step().unwrap();
        f.steps += 1;
        measure(&w, &mut f, true);
        if w.contact_steps == contacts0 {
            assert_eq!(
                free.state, w.run.sim.state,
                "{}: the step flown again is the step flown",
                c.name
            );
        } else {
            let after: VehicleState = w.run.sim.state;
            let (ke_free, ke1) = (
                kinetic_energy_j(&m, &free.state.nu),
                kinetic_energy_j(&m, &after.nu),
            );
            let (v0, w0) = speeds(&before.nu);
            let (v1, w1) = speeds(&after.nu);
            let bound = one_step_work_bound_j(&w.run.sim.model, dt, v0.max(v1), w0.max(w1));
            f.worst_step_gain_over_bound_j = f.worst_step_gain_over_bound_j.max(ke1 - ke0 - bound);
            f.worst_response_gain = f
                .worst_response_gain
                .max((ke1 - ke_free) / ke_free.max(1e-9));
        }
    }
    f.contact_steps = w.contact_steps;
    f.strike_mps = w
        .contacts()
        .filter(|e| e.contact.surface == c.target)
        .fold(0.0, |m: f64, e| m.max(e.contact.normal_speed_mps));
    f
}

/// Flies every case and checks each; prints the figures.
fn check(family: &str, cases: &[Case]) {
    let (mut steps, mut contact_steps, mut deepest, mut fastest) = (0, 0, 0.0_f64, 0.0_f64);
    let (mut gain, mut response) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for c in cases {
        let f = fly(c);
        assert!(
            f.deepest_m <= MAX_DEPTH_M,
            "{}: {:.4} m deep: {}",
            c.name,
            f.deepest_m,
            f.deepest_at
        );
        assert!(
            f.fastest_into_mps <= MAX_INTO_MPS,
            "{}: a hull point on a surface moves into it at {:.3} m/s",
            c.name,
            f.fastest_into_mps
        );
        assert!(
            f.worst_step_gain_over_bound_j <= 0.0,
            "{}: a contact step gained {:.4} J more than thrust and buoyancy can add",
            c.name,
            f.worst_step_gain_over_bound_j
        );
        assert!(
            f.worst_response_gain <= 1e-9,
            "{}: the contact response added {:.3e} of the kinetic energy",
            c.name,
            f.worst_response_gain
        );
        assert!(
            f.strike_mps > c.min_strike_mps,
            "{}: struck {} at only {:.3} m/s ({} contact steps)",
            c.name,
            c.target,
            f.strike_mps,
            f.contact_steps
        );
        steps += f.steps;
        contact_steps += f.contact_steps;
        deepest = deepest.max(f.deepest_m);
        fastest = fastest.max(f.fastest_into_mps);
        gain = gain.max(f.worst_step_gain_over_bound_j);
        response = response.max(f.worst_response_gain);
    }
    println!(
        "{family}: {} runs, {steps} steps ({contact_steps} in contact): deepest hull point {:.2e} m, \
         fastest into a surface {:.2e} m/s, largest contact-step gain less its bound {:.3} J, \
         largest gain of the response alone {:.1e} of the energy",
        cases.len(),
        deepest,
        fastest,
        gain,
        response
    );
}

fn pool_case(name: String, start: DVec3, yaw_deg: f64, pitch_deg: f64, target: Surface) -> Case {
    Case {
        name,
        terrain: Some("pool"),
        obstacles: String::new(),
        start_ned_m: start,
        yaw_deg,
        pitch_deg,
        target,
        min_strike_mps: MIN_STRIKE_MPS,
    }
}

#[test]
fn the_hull_stays_out_of_the_pool_walls_from_36_headings() {
    let centre = DVec3::new(0.5 * POOL_WIDTH_M, 0.5 * POOL_LENGTH_M, 0.7);
    let cases: Vec<Case> = (0..36)
        .map(|k| {
            let yaw = 10.0 * f64::from(k);
            let (s, c) = f64::to_radians(yaw).sin_cos();
            let dir = DVec3::new(c, s, 0.0);
            // Where the heading from the centre meets a wall; start 4 m short of it.
            let to_wall = [
                (POOL_WIDTH_M - centre.x) / c,
                -centre.x / c,
                (POOL_LENGTH_M - centre.y) / s,
                -centre.y / s,
            ]
            .into_iter()
            .filter(|t| *t > 0.0)
            .fold(f64::INFINITY, f64::min);
            let start = centre + dir * (to_wall - 4.0).max(0.0);
            pool_case(
                format!("wall, heading {yaw}°"),
                start,
                yaw,
                0.0,
                Surface::Wall,
            )
        })
        .collect();
    check("pool walls", &cases);
}

#[test]
fn the_hull_stays_out_of_the_pool_floor_and_its_slope() {
    let mut cases = Vec::new();
    for pitch in [-10.0, -20.0, -30.0, -40.0, -50.0, -60.0] {
        for yaw in [0.0, 135.0, 250.0] {
            cases.push(pool_case(
                format!("deep floor, heading {yaw}°, pitch {pitch}°"),
                DVec3::new(9.2, 9.0, 0.5 * POOL_DEEP_M),
                yaw,
                pitch,
                Surface::Floor,
            ));
        }
    }
    // The slope rises from 2.29 m at y = 17.92 m to 1.07 m at the far wall.
    for pitch in [-5.0, -15.0, -25.0, -35.0] {
        for yaw in [90.0, 60.0, 120.0] {
            cases.push(pool_case(
                format!("slope, heading {yaw}°, pitch {pitch}°"),
                DVec3::new(9.2, 24.0, 0.9),
                yaw,
                pitch,
                Surface::Floor,
            ));
        }
    }
    check("pool floor and slope", &cases);
}

#[test]
fn the_hull_stays_under_the_water_surface() {
    let mut cases = Vec::new();
    for pitch in [10.0, 20.0, 30.0, 40.0, 50.0, 60.0] {
        for yaw in [45.0, 200.0, 300.0] {
            cases.push(pool_case(
                format!("surface, heading {yaw}°, pitch {pitch}°"),
                DVec3::new(9.2, 12.0, 0.5 * POOL_DEEP_M),
                yaw,
                pitch,
                Surface::WaterSurface,
            ));
        }
    }
    check("water surface", &cases);
}

/// Dives onto a grid from 3 m above its floor at the terrain's default start, on headings
/// across its slope there or up it (down it, the floor of the bay falls away faster than the
/// hull dives); and level runs into its shoals: from 6 m short of where, along the heading, the
/// floor rises to the hull's depth.
fn grid_cases(name: &'static str) -> Vec<Case> {
    let terrain = Terrain::load(name).unwrap();
    let Terrain::Grid(g) = &terrain else {
        panic!("a grid")
    };
    let start = terrain.default_start().position_ned_m;
    let (_, (dh_de, dh_dn)) = g.surface_at(start.y, start.x);
    let up_slope_deg = dh_de.atan2(dh_dn).to_degrees();
    let mut cases = Vec::new();
    for (k, pitch) in [-20.0, -30.0, -45.0, -60.0].into_iter().enumerate() {
        for (j, off) in [-80.0, -30.0, 30.0, 80.0].into_iter().enumerate() {
            let yaw = (up_slope_deg + off + 5.0 * (k + j) as f64).round();
            let floor = terrain.depth_at_ned(start.x, start.y);
            cases.push(Case {
                name: format!("{name} floor, heading {yaw}°, pitch {pitch}°"),
                terrain: Some(name),
                obstacles: String::new(),
                start_ned_m: DVec3::new(start.x, start.y, floor - 3.0),
                yaw_deg: yaw,
                pitch_deg: pitch,
                target: Surface::Terrain,
                min_strike_mps: MIN_STRIKE_MPS,
            });
        }
    }
    let mut shoals = 0;
    for k in 0..24 {
        let yaw = 15.0 * f64::from(k);
        let (s, c) = f64::to_radians(yaw).sin_cos();
        let dir = DVec3::new(c, s, 0.0);
        let depth = 0.5 * terrain.depth_at_ned(start.x, start.y);
        let inside = |p: DVec3| {
            (g.y0_m + g.cell_m..g.y0_m + g.height_m() - g.cell_m).contains(&p.x)
                && (g.x0_m + g.cell_m..g.x0_m + g.width_m() - g.cell_m).contains(&p.y)
        };
        let mut p = DVec3::new(start.x, start.y, depth);
        while inside(p) && terrain.depth_at_ned(p.x, p.y) > depth {
            p += dir;
        }
        if !inside(p) || shoals >= 8 {
            continue;
        }
        shoals += 1;
        cases.push(Case {
            name: format!("{name} shoal, heading {yaw}°"),
            terrain: Some(name),
            obstacles: String::new(),
            start_ned_m: p - dir * 6.0,
            yaw_deg: yaw,
            pitch_deg: 0.0,
            target: Surface::Terrain,
            min_strike_mps: MIN_SHOAL_STRIKE_MPS,
        });
    }
    assert_eq!(shoals, 8, "{name}: eight headings reach a shoal");
    cases
}

#[test]
fn the_hull_stays_out_of_the_harbor_floor_and_shoals() {
    check("harbor", &grid_cases("harbor"));
}

#[test]
fn the_hull_stays_out_of_the_bay_floor_and_shoals() {
    check("bay", &grid_cases("bay"));
}

#[test]
fn the_hull_stays_out_of_box_cylinder_and_sphere_obstacles() {
    // In open water, 20 m down; each obstacle in a run of its own.
    let centre = DVec3::new(0.0, 0.0, 20.0);
    let shapes = [
        (
            "box",
            "shape = \"box\"\nsize_m = [2.0, 3.0, 2.0]\nyaw_deg = 30.0",
            1.8,
        ),
        (
            "cylinder",
            "shape = \"cylinder\"\nradius_m = 1.0\nheight_m = 3.0",
            1.0,
        ),
        ("sphere", "shape = \"sphere\"\nradius_m = 1.5", 1.5),
    ];
    let mut cases = Vec::new();
    for (shape, table, reach_m) in shapes {
        let obstacles = format!(
            "[[obstacles]]\ncentre_ned_m = [{}, {}, {}]\n{table}\n",
            centre.x, centre.y, centre.z
        );
        for k in 0..12 {
            let yaw = 30.0 * f64::from(k) + 7.0;
            let pitch = [-10.0, 0.0, 10.0][k as usize % 3];
            // Aimed at the centre, or half the obstacle's size to one side (a glancing blow).
            let offset = if k % 2 == 0 { 0.0 } else { 0.5 * reach_m };
            let (s, c) = f64::to_radians(yaw).sin_cos();
            let side = DVec3::new(-s, c, 0.0);
            let (sp, cp) = f64::to_radians(pitch).sin_cos();
            let along = DVec3::new(c * cp, s * cp, -sp);
            cases.push(Case {
                name: format!("{shape}, heading {yaw}°, pitch {pitch}°, offset {offset} m"),
                terrain: None,
                obstacles: obstacles.clone(),
                start_ned_m: centre + side * offset - along * (reach_m + 4.5),
                yaw_deg: yaw,
                pitch_deg: pitch,
                target: Surface::Obstacle(0),
                min_strike_mps: MIN_STRIKE_MPS,
            });
        }
    }
    check("obstacles", &cases);
}
