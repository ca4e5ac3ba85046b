//! What is drawn, as plain data, and its meshes: the terrain (static: built once), and each
//! frame the vehicle (hull, every fin deflected, screws turned, thruster ducts), the reference
//! path and its waypoints, the travelled trail, obstacles, collision markers and sonar beams.

use crate::mesh::{depth_color, hull, srgb, Material, Mesh};
use dynasim_sim::guidance::path::Segment;
use dynasim_sim::obstacle::ObstacleSpec;
use dynasim_sim::vehicle::spec::VehicleSpec;
use dynasim_world::pool::POOL_DEEP_M;
use dynasim_world::{ElevationGrid, Terrain};
use glam::{DQuat, DVec3};

/// Pool outline (m): the thesis's frame, x across, y along.
const POOL_W: f64 = dynasim_sim::mission::POOL_WIDTH_M;
const POOL_L: f64 = dynasim_sim::mission::POOL_LENGTH_M;
const POOL_SHALLOW: f64 = dynasim_sim::mission::POOL_SHALLOW_M;
/// Height of the pool deck above the water (m).
const DECK_M: f64 = 0.3;

/// The vehicle as drawn: its file's geometry and this moment's state.
#[derive(Debug, Clone)]
pub struct VehicleView {
    /// The vehicle file (length, beam, height, fins, screws).
    pub spec: VehicleSpec,
    /// Position (m, NED).
    pub position_ned_m: DVec3,
    /// Attitude.
    pub world_from_body: DQuat,
    /// Each fin's deflection (rad), in the file's order.
    pub fin_rad: Vec<f64>,
    /// Each propeller's shaft angle (rad), in the file's order.
    pub shaft_rad: Vec<f64>,
}

/// Everything in one frame but the terrain.
#[derive(Debug, Clone, Default)]
pub struct Overlay {
    /// The vehicle, if drawn.
    pub vehicle: Option<VehicleView>,
    /// The reference path.
    pub path: Vec<Segment>,
    /// A planned trajectory drawn like the path but without waypoint markers (the recovery
    /// approach's closely spaced points) (m, NED).
    pub planned: Vec<DVec3>,
    /// The travelled trail (m, NED).
    pub trail: Vec<DVec3>,
    /// Obstacles.
    pub obstacles: Vec<ObstacleSpec>,
    /// Where collisions happened (m, NED).
    pub contacts: Vec<DVec3>,
    /// Sonar beams: from, to (m, NED); to the echo or to the maximum range.
    pub sonar_beams: Vec<(DVec3, DVec3, bool)>,
    /// Emergency waypoints of the avoider, if flying them.
    pub emergency: Vec<DVec3>,
    /// Leave out line parts within this distance (m) of this point (the cockpit's eye).
    pub hide_near: Option<(DVec3, f64)>,
    /// The ghost: the vehicle with its base coefficients flying the same commands beside a
    /// tuned one (drawn translucent), and its trail.
    pub ghost: Option<(VehicleView, Vec<DVec3>)>,
    /// Where the vehicle's navigation thinks it is (a `[navigation]`): the vehicle drawn
    /// there, see-through in violet, and the horizontal 3σ ellipse of its position about it.
    pub estimate: Option<(VehicleView, Vec<DVec3>)>,
    /// A measured run read into the session (`dynasim window --log`): its whole track
    /// (m, NED), drawn in magenta beside the vehicle's trail.
    pub reference_trail: Vec<DVec3>,
}

/// The colour of a measured run's track.
pub const REFERENCE_RGB: (u8, u8, u8) = (235, 60, 200);

/// The colour of the navigation estimate and its ellipse.
pub const ESTIMATE_RGB: (u8, u8, u8) = (170, 90, 255);

/// The closed loop (m, NED) of the 3σ ellipse of a horizontal position covariance
/// `[[nn, ne], [ne, ee]]` (m²) about `centre`, at its depth, in `n` points.
pub fn ellipse_3sigma(centre: DVec3, nn: f64, ne: f64, ee: f64, n: usize) -> Vec<DVec3> {
    // The principal axes of the symmetric 2 × 2 matrix.
    let mean = 0.5 * (nn + ee);
    let d = (0.25 * (nn - ee).powi(2) + ne * ne).sqrt();
    let (l1, l2) = ((mean + d).max(0.0), (mean - d).max(0.0));
    let angle = 0.5 * (2.0 * ne).atan2(nn - ee);
    let (a, b) = (3.0 * l1.sqrt(), 3.0 * l2.sqrt());
    let (s, c) = angle.sin_cos();
    (0..=n)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / n as f64;
            let (x, y) = (a * t.cos(), b * t.sin());
            centre + DVec3::new(c * x - s * y, s * x + c * y, 0.0)
        })
        .collect()
}

/// Splits `pts` into runs that keep clear of `hide` (centre, radius).
fn clear_runs(pts: &[DVec3], hide: Option<(DVec3, f64)>) -> Vec<Vec<DVec3>> {
    let Some((c, r)) = hide else {
        return vec![pts.to_vec()];
    };
    let mut runs = vec![Vec::new()];
    for &p in pts {
        if p.distance(c) < r {
            if runs.last().is_some_and(|l| !l.is_empty()) {
                runs.push(Vec::new());
            }
        } else if let Some(l) = runs.last_mut() {
            l.push(p);
        }
    }
    runs
}

/// How big lines and markers are, and how the water looks, for a scene of a given size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Radius of path and trail tubes (m).
    pub line_radius_m: f64,
    /// Underwater attenuation (1/m).
    pub attenuation_per_m: f64,
    /// Spacing of terrain contour lines (m of depth); 0 for none.
    pub contour_m: f64,
}

impl Style {
    /// Lines readable at `view_distance_m` (about 0.25 % of it), water clearer in a bigger
    /// scene so that its floor still shows from the overview.
    pub fn for_view(view_distance_m: f64, scene_size_m: f64, contour_m: f64) -> Style {
        Style {
            line_radius_m: (view_distance_m * 0.0022).max(0.004),
            attenuation_per_m: 2.0 / scene_size_m.max(1.0),
            contour_m,
        }
    }
}

/// The terrain's static mesh, the water surface's extent (north min/max, east min/max), a
/// contour spacing and the scene's size.
pub struct TerrainMesh {
    /// Floor, walls, deck or heightfield.
    pub mesh: Mesh,
    /// Water surface rectangle: (north0, north1, east0, east1) (m).
    pub water: (f64, f64, f64, f64),
    /// The sides of the water column at a grid's edges (drawn translucent, with the surface).
    pub water_sides: Mesh,
    /// Contour spacing (m).
    pub contour_m: f64,
    /// Diagonal of the terrain (m).
    pub size_m: f64,
    /// Its middle at mid-depth (m, NED).
    pub centre: DVec3,
    /// Open water: a surface patch round the start and no floor (its centre frames nothing).
    pub open_water: bool,
}

/// The mesh of a terrain, or of open water (a surface of `open_size_m` round `around`);
/// `surroundings` adds the land round the pool out to the horizon (for pictures; a viewer that
/// frames the whole scene wants the pool alone).
pub fn terrain_mesh(
    terrain: Option<&Terrain>,
    around: DVec3,
    open_size_m: f64,
    surroundings: bool,
) -> TerrainMesh {
    match terrain {
        Some(Terrain::Pool(_)) => pool_mesh(surroundings),
        Some(Terrain::Grid(g)) => grid_mesh(g),
        None => {
            let h = 0.5 * open_size_m;
            TerrainMesh {
                mesh: Mesh::default(),
                water: (around.x - h, around.x + h, around.y - h, around.y + h),
                water_sides: Mesh::default(),
                contour_m: 0.0,
                size_m: open_size_m,
                centre: DVec3::new(around.x, around.y, around.z.max(0.0)),
                open_water: true,
            }
        }
    }
}

fn pool_mesh(surroundings: bool) -> TerrainMesh {
    let mut m = Mesh::default();
    let tiles = srgb(235, 240, 242);
    let t = Material::Tiles;
    let half = 0.5 * POOL_L;
    let deep = POOL_DEEP_M;
    let p = DVec3::new;
    // Floor: the flat deep half, then the slope.
    m.quad(
        [
            p(0.0, 0.0, deep),
            p(0.0, half, deep),
            p(POOL_W, half, deep),
            p(POOL_W, 0.0, deep),
        ],
        tiles,
        t,
    );
    m.quad(
        [
            p(0.0, half, deep),
            p(0.0, POOL_L, POOL_SHALLOW),
            p(POOL_W, POOL_L, POOL_SHALLOW),
            p(POOL_W, half, deep),
        ],
        tiles,
        t,
    );
    // Walls from the floor up to the deck.
    let floor_at = |y: f64| dynasim_world::pool::Pool.floor_depth_m(1.0, y);
    let top = -DECK_M;
    // x = 0 and x = W: along y, in two pieces (flat, slope) so the bottom edge follows the floor.
    for &x in &[0.0, POOL_W] {
        for (y0, y1) in [(0.0, half), (half, POOL_L)] {
            m.quad(
                [
                    p(x, y0, top),
                    p(x, y1, top),
                    p(x, y1, floor_at(y1)),
                    p(x, y0, floor_at(y0)),
                ],
                tiles,
                t,
            );
        }
    }
    m.quad(
        [
            p(0.0, 0.0, top),
            p(POOL_W, 0.0, top),
            p(POOL_W, 0.0, deep),
            p(0.0, 0.0, deep),
        ],
        tiles,
        t,
    );
    m.quad(
        [
            p(0.0, POOL_L, top),
            p(POOL_W, POOL_L, top),
            p(POOL_W, POOL_L, POOL_SHALLOW),
            p(0.0, POOL_L, POOL_SHALLOW),
        ],
        tiles,
        t,
    );
    // The deck round the pool, 4 m wide.
    let deck = srgb(180, 176, 168);
    let d = 4.0;
    let lit = Material::Lit;
    for q in [
        [
            p(-d, -d, top),
            p(-d, POOL_L + d, top),
            p(0.0, POOL_L + d, top),
            p(0.0, -d, top),
        ],
        [
            p(POOL_W, -d, top),
            p(POOL_W, POOL_L + d, top),
            p(POOL_W + d, POOL_L + d, top),
            p(POOL_W + d, -d, top),
        ],
        [
            p(0.0, -d, top),
            p(0.0, 0.0, top),
            p(POOL_W, 0.0, top),
            p(POOL_W, -d, top),
        ],
        [
            p(0.0, POOL_L, top),
            p(0.0, POOL_L + d, top),
            p(POOL_W, POOL_L + d, top),
            p(POOL_W, POOL_L, top),
        ],
    ] {
        m.quad(q, deck, lit);
    }
    // Grass beyond the deck, out to the horizon.
    let (g, far) = (srgb(95, 135, 70), if surroundings { 400.0 } else { d });
    for q in [
        [
            p(-far, -far, top),
            p(-far, POOL_L + far, top),
            p(-d, POOL_L + far, top),
            p(-d, -far, top),
        ],
        [
            p(POOL_W + d, -far, top),
            p(POOL_W + d, POOL_L + far, top),
            p(POOL_W + far, POOL_L + far, top),
            p(POOL_W + far, -far, top),
        ],
        [
            p(-d, -far, top),
            p(-d, -d, top),
            p(POOL_W + d, -d, top),
            p(POOL_W + d, -far, top),
        ],
        [
            p(-d, POOL_L + d, top),
            p(-d, POOL_L + far, top),
            p(POOL_W + d, POOL_L + far, top),
            p(POOL_W + d, POOL_L + d, top),
        ],
    ] {
        if surroundings {
            m.quad(q, g, lit);
        }
    }
    TerrainMesh {
        mesh: m,
        water: (0.0, POOL_W, 0.0, POOL_L),
        water_sides: Mesh::default(),
        contour_m: 0.0,
        size_m: (POOL_W * POOL_W + POOL_L * POOL_L).sqrt(),
        centre: p(0.5 * POOL_W, 0.5 * POOL_L, 0.5 * deep),
        open_water: false,
    }
}

/// The most grid points a terrain mesh takes: a larger grid is drawn from every k-th row and
/// column (its edges kept), so that its vertices (48 bytes each) stay within about 50 MB, far
/// under every GPU's 256 MiB buffer limit, and within what a picture can show. A 2400 × 2400
/// grid drawn whole passed the limit (wgpu's validation then panicked).
pub const MAX_MESH_POINTS: usize = 1_000_000;

/// The stride (1, 2, …) that brings an `ncols` × `nrows` grid within [`MAX_MESH_POINTS`].
pub fn grid_stride(ncols: usize, nrows: usize) -> usize {
    let mut k = 1;
    while ncols.div_ceil(k).max(2) * nrows.div_ceil(k).max(2) > MAX_MESH_POINTS {
        k += 1;
    }
    k
}

/// Indices 0, k, 2k, … of `n` points, and the last.
fn strided(n: usize, k: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..n).step_by(k).collect();
    if v.last() != Some(&(n - 1)) {
        v.push(n - 1);
    }
    v
}

fn grid_mesh(g: &ElevationGrid) -> TerrainMesh {
    let mut m = Mesh::default();
    let (lo, hi) = g.range_m();
    let deepest = (-lo).max(1e-6);
    let highest = hi.max(1e-6);
    let at = |col: usize, row: usize| {
        DVec3::new(
            g.y0_m + (row as f64 + 0.5) * g.cell_m,
            g.x0_m + (col as f64 + 0.5) * g.cell_m,
            -g.cell(col, row),
        )
    };
    let k = grid_stride(g.ncols, g.nrows);
    let (cols, rows) = (strided(g.ncols, k), strided(g.nrows, k));
    let base = m.vertices.len() as u32;
    for (ri, &row) in rows.iter().enumerate() {
        for (ci, &col) in cols.iter().enumerate() {
            let p = at(col, row);
            // Central differences of depth along north (rows) and east (columns), over the
            // points drawn.
            let (r0, r1) = (
                rows[ri.saturating_sub(1)],
                rows[(ri + 1).min(rows.len() - 1)],
            );
            let (c0, c1) = (
                cols[ci.saturating_sub(1)],
                cols[(ci + 1).min(cols.len() - 1)],
            );
            let dz_dn = (at(col, r1).z - at(col, r0).z) / ((r1 - r0).max(1) as f64 * g.cell_m);
            let dz_de = (at(c1, row).z - at(c0, row).z) / ((c1 - c0).max(1) as f64 * g.cell_m);
            // The surface z = f(n, e) has upward (−z) normal (dz/dn, dz/de, −1).
            let n = DVec3::new(dz_dn, dz_de, -1.0);
            let depth = p.z;
            let t = if depth >= 0.0 {
                (depth / deepest).sqrt()
            } else {
                depth / highest
            };
            m.vertex(p, n, depth_color(t), Material::Terrain);
        }
    }
    let idx = |ci: usize, ri: usize| base + (ri * cols.len() + ci) as u32;
    for ri in 0..rows.len() - 1 {
        for ci in 0..cols.len() - 1 {
            let (a, b, c, d) = (
                idx(ci, ri),
                idx(ci + 1, ri),
                idx(ci + 1, ri + 1),
                idx(ci, ri + 1),
            );
            m.triangle(a, b, c);
            m.triangle(a, c, d);
        }
    }
    // Skirts down the four edges to below the deepest cell, so that the grid reads as a block.
    let bottom = deepest * 1.05 + 1.0;
    let skirt = srgb(90, 80, 70);
    let mut water_sides = Mesh::default();
    let mut edge = |m: &mut Mesh, cells: Vec<(usize, usize)>| {
        for w in cells.windows(2) {
            let (a, b) = (at(w[0].0, w[0].1), at(w[1].0, w[1].1));
            let down = |p: DVec3, z: f64| DVec3::new(p.x, p.y, z);
            m.quad(
                [a, b, down(b, bottom), down(a, bottom)],
                skirt,
                Material::Lit,
            );
            // The water column above the floor at the edge, drawn with the water surface.
            if a.z > 0.0 || b.z > 0.0 {
                water_sides.quad(
                    [
                        down(a, 0.0),
                        down(b, 0.0),
                        down(b, b.z.max(0.0)),
                        down(a, a.z.max(0.0)),
                    ],
                    srgb(40, 120, 150),
                    Material::Lit,
                );
            }
        }
    };
    let (nc, nr) = (g.ncols, g.nrows);
    edge(&mut m, cols.iter().map(|&c| (c, 0)).collect());
    edge(&mut m, cols.iter().map(|&c| (c, nr - 1)).collect());
    edge(&mut m, rows.iter().map(|&r| (0, r)).collect());
    edge(&mut m, rows.iter().map(|&r| (nc - 1, r)).collect());
    // Contours every "round" step giving about 12 lines over the depth range.
    let step = nice_step(deepest / 12.0);
    let (first, last) = (at(0, 0), at(nc - 1, nr - 1));
    let (n0, e0) = (g.y0_m, g.x0_m);
    TerrainMesh {
        mesh: m,
        water: (first.x, last.x, first.y, last.y),
        water_sides,
        contour_m: step,
        size_m: (g.width_m().powi(2) + g.height_m().powi(2)).sqrt(),
        centre: DVec3::new(
            n0 + 0.5 * g.height_m(),
            e0 + 0.5 * g.width_m(),
            0.25 * deepest,
        ),
        open_water: false,
    }
}

/// 1, 2 or 5 times a power of ten, at least `x`.
fn nice_step(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|k| k * p)
        .find(|&s| s >= x)
        .unwrap_or(10.0 * p)
}

/// Points along a segment, about `step_m` apart (circles: once round).
pub fn sample_segment(seg: &Segment, step_m: f64) -> Vec<DVec3> {
    let len = seg.length_m();
    let len = if len.is_finite() {
        len
    } else {
        match seg {
            Segment::Circle { radius_m, .. } => std::f64::consts::TAU * radius_m,
            _ => 0.0,
        }
    };
    let n = ((len / step_m).ceil() as usize).clamp(1, 2000);
    (0..=n)
        .map(|i| seg.point_at(len * i as f64 / n as f64))
        .collect()
}

/// The frame's meshes (opaque), built with `style`.
pub fn overlay_mesh(o: &Overlay, style: &Style) -> Mesh {
    let mut m = Mesh::default();
    let r = style.line_radius_m;
    let unlit = Material::Unlit;
    let path_color = srgb(230, 40, 160);
    for seg in &o.path {
        let pts = sample_segment(seg, (r * 8.0).max(0.05));
        for run in clear_runs(&pts, o.hide_near) {
            m.tube(&run, r, path_color, unlit);
        }
    }
    for run in clear_runs(&o.planned, o.hide_near) {
        m.tube(&run, r, path_color, unlit);
    }
    // Waypoints: the joints of the path.
    for seg in &o.path {
        if let Segment::Line { from, .. } = seg {
            m.sphere(*from, 2.2 * r, srgb(255, 255, 255), unlit);
        }
    }
    m.tube(&o.trail, 0.8 * r, srgb(255, 200, 30), unlit);
    if let Some((_, trail)) = &o.ghost {
        m.tube(trail, 0.8 * r, srgb(80, 220, 255), unlit);
    }
    let (cr, cg, cb) = REFERENCE_RGB;
    m.tube(&o.reference_trail, 0.8 * r, srgb(cr, cg, cb), unlit);
    if let Some((_, ellipse)) = &o.estimate {
        let (cr, cg, cb) = ESTIMATE_RGB;
        m.tube(ellipse, 0.6 * r, srgb(cr, cg, cb), unlit);
    }
    if o.emergency.len() > 1 {
        m.tube(&o.emergency, 0.8 * r, srgb(60, 230, 90), unlit);
        for &w in &o.emergency[1..] {
            m.sphere(w, 2.0 * r, srgb(60, 230, 90), unlit);
        }
    }
    for &(a, b, echo) in &o.sonar_beams {
        let c = if echo {
            srgb(120, 255, 120)
        } else {
            srgb(120, 160, 120)
        };
        m.tube(&[a, b], 0.35 * r, c, unlit);
    }
    for &c in &o.contacts {
        m.sphere(c, 3.0 * r, srgb(255, 30, 30), unlit);
    }
    obstacles_mesh(&mut m, &o.obstacles);
    if let Some(v) = &o.vehicle {
        vehicle_mesh(&mut m, v);
        // Too small to see at this distance: a beacon round it.
        if v.spec.length_m < 10.0 * r {
            m.sphere(v.position_ned_m, 4.0 * r, srgb(255, 120, 0), unlit);
        }
    }
    m
}

/// The translucent part of a frame: the ghost vehicle, pale and see-through (its trail, in
/// cyan, is drawn with the opaque lines).
pub fn translucent_mesh(o: &Overlay) -> Mesh {
    let mut m = Mesh::default();
    if let Some((v, _)) = &o.ghost {
        vehicle_mesh(&mut m, v);
        for vert in &mut m.vertices {
            let c = vert.color;
            let grey = 0.3 * c[0] + 0.6 * c[1] + 0.1 * c[2];
            vert.color = [0.55 + 0.3 * grey, 0.8 + 0.15 * grey, 0.95, GHOST_ALPHA];
        }
    }
    if let Some((v, _)) = &o.estimate {
        let from = m.vertices.len();
        vehicle_mesh(&mut m, v);
        let c = srgb(ESTIMATE_RGB.0, ESTIMATE_RGB.1, ESTIMATE_RGB.2);
        for vert in &mut m.vertices[from..] {
            vert.color = [c[0], c[1], c[2], GHOST_ALPHA];
        }
    }
    m
}

/// How opaque the ghost is.
pub const GHOST_ALPHA: f32 = 0.4;

/// The obstacles' solids, added to `m`.
pub fn obstacles_mesh(m: &mut Mesh, obstacles: &[ObstacleSpec]) {
    let obstacle = srgb(200, 90, 40);
    for ob in obstacles {
        let c = DVec3::from_array(ob.centre_ned_m());
        match *ob {
            ObstacleSpec::Box {
                size_m, yaw_deg, ..
            } => m.cuboid(
                c,
                0.5 * DVec3::from_array(size_m),
                DQuat::from_rotation_z(yaw_deg.to_radians()),
                obstacle,
                Material::Lit,
            ),
            ObstacleSpec::Cylinder {
                radius_m, height_m, ..
            } => m.cylinder(
                c - DVec3::Z * (0.5 * height_m),
                c + DVec3::Z * (0.5 * height_m),
                radius_m,
                24,
                obstacle,
                Material::Lit,
            ),
            ObstacleSpec::Sphere { radius_m, .. } => m.sphere(c, radius_m, obstacle, Material::Lit),
        }
    }
}

/// Fin `i` of `s` as a plate at deflection `delta` (rad), placed by `q` at `p`: chord along
/// body x, span along its axis from the hull's skin (where its root is) out to its tip, turned
/// about the span axis through its position. Nothing for a fin without a span axis.
pub fn fin_plate(m: &mut Mesh, s: &VehicleSpec, i: usize, delta: f64, p: DVec3, q: DQuat) {
    let Some(f) = s.fins.get(i) else { return };
    let span = DVec3::from_array(f.span_axis).normalize_or_zero();
    if span == DVec3::ZERO {
        return;
    }
    let turn = DQuat::from_axis_angle(span, delta);
    let chord_dir = turn * DVec3::X;
    let thick_dir = chord_dir.cross(span).normalize_or_zero();
    let rot = DQuat::from_mat3(&glam::DMat3::from_cols(chord_dir, span, thick_dir));
    let at = DVec3::from_array(f.position_m);
    let out = at.dot(span);
    let tip = out + 0.5 * f.span_m;
    let (a, b) = (0.5 * s.beam_m, 0.5 * s.height_m);
    let skin = crate::mesh::hull_profile(0.5 - at.x / s.length_m)
        / ((span.y / a).powi(2) + (span.z / b).powi(2))
            .sqrt()
            .max(1e-9);
    let root = (out - 0.5 * f.span_m).min(0.9 * skin).max(0.0);
    let centre = at - span * out + span * (0.5 * (root + tip));
    let half = DVec3::new(
        0.5 * f.chord_m,
        0.5 * (tip - root),
        (0.06 * f.chord_m).max(0.004),
    );
    m.cuboid(
        p + q * centre,
        half,
        q * rot,
        srgb(40, 60, 90),
        Material::Lit,
    );
}

/// The vehicle: hull, fins at their deflections, screws at their shaft angles, ducts.
pub fn vehicle_mesh(m: &mut Mesh, v: &VehicleView) {
    let s = &v.spec;
    let (p, q) = (v.position_ned_m, v.world_from_body);
    hull(
        m,
        s.length_m,
        s.beam_m,
        s.height_m,
        p,
        q,
        srgb(250, 200, 20),
    );
    for i in 0..s.fins.len() {
        let delta = v.fin_rad.get(i).copied().unwrap_or(0.0);
        fin_plate(m, s, i, delta, p, q);
    }
    let brass = srgb(200, 150, 60);
    for (i, pr) in s.propellers.iter().enumerate() {
        let axis = DVec3::from_array(pr.axis).normalize_or_zero();
        if axis == DVec3::ZERO {
            continue;
        }
        let at = DVec3::from_array(pr.position_m);
        let r = 0.5 * pr.diameter_m;
        let main = axis.x.abs() > 0.9;
        let theta = v.shaft_rad.get(i).copied().unwrap_or(0.0);
        if main {
            // A hub behind the station, three blades.
            let hub_a = p + q * (at + axis * 0.15 * r);
            let hub_b = p + q * (at - axis * 0.35 * r);
            m.cylinder(hub_a, hub_b, 0.22 * r, 12, brass, Material::Lit);
        } else {
            // A tunnel thruster: a dark duct through the hull.
            let half_len = match axis.y.abs() > axis.z.abs() {
                true => 0.5 * s.beam_m,
                false => 0.5 * s.height_m,
            };
            m.ring(
                p + q * (at - axis * half_len * 1.02),
                p + q * (at + axis * half_len * 1.02),
                r * 1.1,
                0.1 * r,
                srgb(30, 30, 30),
            );
        }
        let (u, w) = dynasim_sim::math::across(axis);
        for k in 0..3 {
            let a = theta + std::f64::consts::TAU * f64::from(k) / 3.0;
            let radial = u * a.cos() + w * a.sin();
            let tangent = axis.cross(radial);
            // Blades pitched 30° to the disc.
            let pitch = DQuat::from_axis_angle(radial, 30f64.to_radians());
            let rot = DQuat::from_mat3(&glam::DMat3::from_cols(
                radial,
                pitch * tangent,
                pitch * axis,
            ));
            m.cuboid(
                p + q * (at + radial * 0.55 * r),
                DVec3::new(0.45 * r, 0.18 * r, 0.02 * r.max(0.05)),
                q * rot,
                brass,
                Material::Lit,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contour_steps_are_round() {
        assert_eq!(nice_step(0.7), 1.0);
        assert_eq!(nice_step(1.2), 2.0);
        assert_eq!(nice_step(190.0), 200.0);
        assert_eq!(nice_step(3.3), 5.0);
    }

    #[test]
    fn the_pool_mesh_spans_the_pool() {
        let t = pool_mesh(true);
        let (lo, hi) = t.mesh.bounds().unwrap();
        assert!(
            (hi.z - POOL_DEEP_M as f32).abs() < 1e-5,
            "floor at full depth"
        );
        assert!(
            lo.x < -100.0 && hi.y > POOL_L as f32 + 100.0,
            "deck and grass round the pool"
        );
    }

    #[test]
    fn a_fin_turns_about_its_span() {
        let spec = VehicleSpec::clone(
            &dynasim_sim::VehicleModel::from_toml(
                std::path::Path::new("nps-auv-iii"),
                dynasim_sim::catalog::builtin_text("nps-auv-iii").unwrap(),
                dynasim_sim::environment::Water::default(),
            )
            .unwrap()
            .spec,
        );
        let n = spec.fins.len();
        let view = |d: f64| VehicleView {
            spec: spec.clone(),
            position_ned_m: DVec3::ZERO,
            world_from_body: DQuat::IDENTITY,
            fin_rad: vec![d; n],
            shaft_rad: vec![0.0; spec.propellers.len()],
        };
        let (mut a, mut b) = (Mesh::default(), Mesh::default());
        vehicle_mesh(&mut a, &view(0.0));
        vehicle_mesh(&mut b, &view(0.3));
        assert_eq!(a.vertices.len(), b.vertices.len());
        let moved = a
            .vertices
            .iter()
            .zip(&b.vertices)
            .filter(|(x, y)| x.position != y.position)
            .count();
        assert_eq!(moved, n * 24, "only the fins' vertices move");
    }
}
