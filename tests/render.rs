//! Screenshot regression tests: scenes rendered offscreen (wgpu on Mesa's software
//! rasterizer here) against golden PNGs in `tests/golden/`, each with the tolerance of its
//! [`Golden`]: a pixel differs when a channel is off by more than 24/255, and a picture fails
//! when more than a fraction of its pixels differ (0.2 % for most; 0.02 % for the fins'
//! close-up). Where the vehicle is small in the picture (the pool's external view, the
//! overviews) the box round the vehicle is compared as well, with its own allowance, so that
//! the picture sees its vehicle. On failure the actual picture and a diff image are written
//! next to the golden (`NAME.actual.png`, `NAME.diff.png`).
//!
//! Each tolerance is held to what its picture is for by a negative test against the stored
//! golden: the vehicle moved one hull length (or gone) in the external views, one fin turned
//! 10° in the close-up, must fail; the same scene unchanged must pass. The figures (pixels
//! off for each change, and the allowance) are printed by
//! `cargo test --test render -- --nocapture fails_its_golden`.
//!
//! To update a golden on purpose (an intended change to the scene), run
//! `DYNASIM_UPDATE_GOLDENS=1 cargo test --test render`, look at every changed PNG, and say
//! why in the commit message. Without an adapter the tests skip (a `SKIPPED:` line, counted by
//! `.ci/run`, which fails on any skip; see `tests/common/skip.rs`) and fail on CI (`CI=true`).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{
    check_golden, check_golden_region, compare, differs_beyond, differs_beyond_in, golden_dir,
    Picture, Region, Tolerance, SCENE,
};
use dynasim::render_cmd::{picture, Shot, Size};
use dynasim_render::SceneRenderer;
use dynasim_scene::camera::parse_view;
use dynasim_scene::scene::Overlay;
use dynasim_scene::{overlay, Camera, CameraKind, Tracker};
use dynasim_sim::Scenario;
use dynasim_world::{prepare, WorldRun};
use glam::DVec3;
use std::path::Path;

const SIZE: (u32, u32) = (800, 450);

/// How a golden is compared: the whole picture within `whole`, and, where the vehicle is small
/// in the picture, the box round it ([`vehicle_box`]) within `vehicle` (its fraction is of the
/// box's pixels).
#[derive(Debug, Clone, Copy)]
struct Golden {
    name: &'static str,
    whole: Tolerance,
    vehicle: Option<Tolerance>,
}

/// A fraction `f` of the pixels (of the picture, or of the box round the vehicle) may be off
/// by more than 24/255.
const fn within(max_diff_fraction: f64) -> Tolerance {
    Tolerance {
        pixel_threshold: 24,
        max_diff_fraction,
    }
}

/// The pool from DYNASIM's external view at 40 s of the box mission: the pool, the path, the
/// trail (the whole picture at 0.2 %, 720 px) and the vehicle on it. The vehicle covers about
/// 525 px, fewer than the whole picture's allowance: a hull length away it changes 530–680
/// px, which the whole picture lets through; so the box round it (158 × 161 px) allows 0.4 %
/// (102 px). Between lavapipe (Vulkan) and llvmpipe (GL) 0 px of the picture differ.
const POOL_EXTERNAL: Golden = Golden {
    name: "pool-box-external",
    whole: SCENE,
    vehicle: Some(within(0.004)),
};
/// From the nose at 30 s: a hull length further on changes 72 500 px; 0.2 % (720).
const POOL_COCKPIT: Golden = Golden {
    name: "pool-cockpit",
    whole: SCENE,
    vehicle: None,
};
/// The avoider round the pillar, vehicle-centred camera: the vehicle is big (a hull length
/// away changes 4 500–6 600 px); 0.2 % (720). lavapipe against llvmpipe: 4 px.
const POOL_OBSTACLE_FOLLOW: Golden = Golden {
    name: "pool-obstacle-follow",
    whole: SCENE,
    vehicle: None,
};
/// The harbor from above: the terrain (0.2 %), and the vehicle as its beacon (93 px; a hull
/// length away changes 64 px): the box round it (21 × 19 px) allows 5 % (20 px).
/// lavapipe against llvmpipe: 5 px of the picture, none in the box.
const HARBOR_OVERVIEW: Golden = Golden {
    name: "harbor-overview",
    whole: SCENE,
    vehicle: Some(within(0.05)),
};
/// The bay from above: the terrain (0.2 %; lavapipe against llvmpipe differ in 450 px along
/// the shore, so no tighter), and the vehicle as its beacon (76 px). Here a pixel at the
/// vehicle is some 13 hull lengths: a hull length away changes no pixel by more than 24/255,
/// and no tolerance could see it. The box round the beacon (18 × 20 px) allows 5 % (18 px):
/// the vehicle gone (76 px) or 100 hull lengths away (48 px) fails.
const BAY_OVERVIEW: Golden = Golden {
    name: "bay-overview",
    whole: SCENE,
    vehicle: Some(within(0.05)),
};
/// The stern close-up with every fin at its 40° stop: the fins are the picture, so 0.02 %
/// (72 px): one stern fin at 30° changes 193–1 615 px, the bow's top rudder 119 and starboard
/// plane 230. lavapipe against llvmpipe: 16 px. (The bow's port plane, edge-on at the far end,
/// changes 41 px, and its bottom rudder is behind the hull: those two are not seen.)
const FINS_HARD_OVER: Golden = Golden {
    name: "fins-hard-over",
    whole: within(0.0002),
    vehicle: None,
};

/// A scenario (a file under assets/scenarios or inline TOML) prepared in its world.
fn scenario(source: &str) -> (Scenario, Option<dynasim_world::Terrain>) {
    let mut s = if source.ends_with(".toml") {
        Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(source)).unwrap()
    } else {
        Scenario::from_toml(Path::new("inline.toml"), source).unwrap()
    };
    let t = prepare(&mut s).unwrap();
    (s, t)
}

/// The renderer, or `None` on a machine without an adapter: a skip, logged and counted
/// ([`common::skip`]); on CI a failure.
fn renderer(s: &Scenario, t: Option<&dynasim_world::Terrain>) -> Option<SceneRenderer> {
    match SceneRenderer::new(t, s.initial_state.position_ned_m) {
        Ok(mut r) => {
            r.scenery.obstacles = s.spec.obstacles.clone();
            Some(r)
        }
        Err(e) => {
            common::skip(&e.to_string());
            None
        }
    }
}

/// Runs to `at_s`; returns the renderer, run and tracker there.
fn run_to(source: &str, at_s: f64) -> Option<(SceneRenderer, WorldRun, Tracker)> {
    let (s, t) = scenario(source);
    let r = renderer(&s, t.as_ref())?;
    let mut w = WorldRun::new(&s, t);
    let mut tracker = Tracker::new(0.2);
    tracker.observe(&w);
    while w.run.sim.time_s() + 1e-9 < at_s {
        w.step().unwrap();
        tracker.observe(&w);
    }
    Some((r, w, tracker))
}

fn shot(camera: CameraKind, view: Option<&str>) -> Shot {
    Shot {
        camera,
        view: view.map(str::to_string),
        size: Size::new(SIZE.0, SIZE.1).unwrap(),
    }
}

/// A change made to what a golden's scene draws.
type Change = fn(&mut Overlay, &Camera);

/// The vehicle a hull length across the view, a hull length ahead, or gone.
const MOVED_OR_GONE: [(&str, Change); 3] = [
    ("vehicle one hull length across", one_hull_length_across),
    ("vehicle one hull length ahead", one_hull_length_ahead),
    ("no vehicle", no_vehicle),
];

/// A golden's scene, ready to draw as it is or changed.
struct Drawn {
    r: SceneRenderer,
    w: WorldRun,
    t: Tracker,
    shot: Shot,
    /// What the scene draws, and the camera it is drawn from.
    overlay: Overlay,
    camera: Camera,
    /// The box round the vehicle.
    vehicle_box: Region,
}

impl Drawn {
    /// `source` run to `at_s`, to be seen as `shot` says; `None` without an adapter (a skip).
    fn new(source: &str, at_s: f64, shot: Shot) -> Option<Drawn> {
        let (r, w, t) = run_to(source, at_s)?;
        let overlay = overlay(&w, &t);
        let camera = r.camera(shot.camera, view_of(&r, &w, &shot), &overlay);
        let vehicle_box = vehicle_box(&r, &overlay, &camera);
        Some(Drawn {
            r,
            w,
            t,
            shot,
            overlay,
            camera,
            vehicle_box,
        })
    }

    /// The picture as `dynasim render` takes it.
    fn picture(&mut self) -> Picture {
        picture(&mut self.r, &self.w, &self.t, &self.shot).unwrap()
    }

    /// The picture with `change` made to what is drawn; the camera stays where it was unless
    /// `camera_moves` (the cockpit's rides the vehicle).
    fn changed(
        &mut self,
        camera_moves: bool,
        change: impl FnOnce(&mut Overlay, &Camera),
    ) -> Picture {
        let mut o = self.overlay.clone();
        change(&mut o, &self.camera);
        let camera = if camera_moves {
            self.r
                .camera(self.shot.camera, view_of(&self.r, &self.w, &self.shot), &o)
        } else {
            self.camera
        };
        self.r.render(&o, &camera, SIZE.0, SIZE.1).unwrap()
    }

    /// Checks `p` against the golden `g` as its test does.
    fn check(&self, g: Golden, p: &Picture) {
        check_golden(g.name, p, g.whole);
        if let Some(tol) = g.vehicle {
            check_golden_region(g.name, p, self.vehicle_box, tol);
        }
    }

    /// Whether `p` fails against the stored golden `g` (without writing anything).
    fn fails(&self, g: Golden, p: &Picture) -> bool {
        let stored = golden(g.name);
        differs_beyond(&stored, p, g.whole)
            || g.vehicle
                .is_some_and(|tol| differs_beyond_in(&stored, p, self.vehicle_box, tol))
    }

    /// [`Drawn::assert_caught`] for each of `changes` (the camera staying where it was).
    fn assert_each_caught(&mut self, g: Golden, changes: &[(&str, Change)]) {
        for &(what, change) in changes {
            let p = self.changed(false, change);
            self.assert_caught(g, what, &p);
        }
    }

    /// Asserts that the scene unchanged passes the golden `g` and that `changed` (the scene
    /// with `what` changed) fails it; prints the pixels off, in the whole picture and in the
    /// box round the vehicle, with the allowances.
    fn assert_caught(&mut self, g: Golden, what: &str, changed: &Picture) {
        let unchanged = self.picture();
        let stored = golden(g.name);
        let off = |p: &Picture, region: Option<Region>, tol: Tolerance| {
            let (n, total) = match region {
                None => (
                    compare(&stored, p, tol.pixel_threshold).0,
                    stored.width() * stored.height(),
                ),
                Some(b) => (
                    compare(&b.crop(&stored), &b.crop(p), tol.pixel_threshold).0,
                    b.pixels(),
                ),
            };
            format!(
                "{n} px (allowed {:.0})",
                tol.max_diff_fraction * f64::from(total)
            )
        };
        let mut figures = format!("whole picture {}", off(changed, None, g.whole));
        if let Some(tol) = g.vehicle {
            figures += &format!(
                ", box round the vehicle {}",
                off(changed, Some(self.vehicle_box), tol)
            );
        }
        eprintln!("{}: {what}: {figures}", g.name);
        assert!(
            !self.fails(g, &unchanged),
            "{}: the unchanged scene must pass: whole picture {}",
            g.name,
            off(&unchanged, None, g.whole)
        );
        assert!(
            self.fails(g, changed),
            "{}: {what} must fail: {figures}",
            g.name
        );
    }
}

/// The view `shot` asks for.
fn view_of(r: &SceneRenderer, w: &WorldRun, shot: &Shot) -> dynasim_scene::ExternalView {
    let view = r.default_view(shot.camera, w.run.sim.model.spec.length_m);
    shot.view
        .as_ref()
        .map_or(view, |v| parse_view(v, view).unwrap())
}

/// The golden `name` as stored.
fn golden(name: &str) -> Picture {
    image::open(golden_dir().join(format!("{name}.png")))
        .unwrap()
        .to_rgba8()
}

/// The box round the vehicle in a picture of [`SIZE`] from `cam`: a cube round the vehicle's
/// origin of half-size one hull length (the hull in any attitude) or the radius of the beacon
/// drawn round a vehicle too small to see, whichever is bigger, projected, and 2 px more each
/// side.
fn vehicle_box(r: &SceneRenderer, o: &Overlay, cam: &Camera) -> Region {
    let v = o.vehicle.as_ref().unwrap();
    let beacon_m = 4.0 * r.scenery.frame(o, cam).style.line_radius_m;
    let h = v.spec.length_m.max(beacon_m);
    let (w, ht) = (f64::from(SIZE.0), f64::from(SIZE.1));
    let vp = cam.view_proj(w / ht);
    let (mut lo, mut hi) = ((w, ht), (0.0f64, 0.0f64));
    for k in 0..8 {
        let corner = |bit: i32| if k & bit == 0 { -h } else { h };
        let p = v.position_ned_m + DVec3::new(corner(1), corner(2), corner(4));
        let c = vp * p.extend(1.0);
        let (x, y) = ((c.x / c.w + 1.0) * 0.5 * w, (1.0 - c.y / c.w) * 0.5 * ht);
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    let clamp = |x: f64, max: f64| x.clamp(0.0, max) as u32;
    Region {
        x0: clamp(lo.0 - 2.0, w),
        y0: clamp(lo.1 - 2.0, ht),
        x1: clamp(hi.0 + 3.0, w),
        y1: clamp(hi.1 + 3.0, ht),
    }
}

/// The vehicle alone (its sonar beams and trail stay) moved one hull length across the line
/// of sight, level: at the same distance from `cam`'s eye to first order, so the width of the
/// lines, which follows that distance, stays as it was.
fn one_hull_length_across(o: &mut Overlay, cam: &Camera) {
    let v = o.vehicle.as_mut().unwrap();
    let sight = v.position_ned_m - cam.eye;
    let across = DVec3::new(-sight.y, sight.x, 0.0).normalize();
    v.position_ned_m += v.spec.length_m * across;
}

/// The vehicle alone moved `n` hull lengths ahead along its own axis.
fn hull_lengths_ahead(o: &mut Overlay, n: f64) {
    let v = o.vehicle.as_mut().unwrap();
    v.position_ned_m += n * v.spec.length_m * (v.world_from_body * DVec3::X);
}

fn one_hull_length_ahead(o: &mut Overlay, _: &Camera) {
    hull_lengths_ahead(o, 1.0);
}

fn no_vehicle(o: &mut Overlay, _: &Camera) {
    o.vehicle = None;
}

const POOL_BOX: &str = "assets/scenarios/pool-box.toml";
const POOL_OBSTACLE: &str = "assets/scenarios/pool-obstacle.toml";
const FOLLOW_VIEW: &str = "incl=35,az=-150,dist=9";
const OVERVIEW: &str = "vehicle = \"nps-auv-iii\"\nduration_s = 5.0\nterrain = \"TERRAIN\"\n[initial]\nu_mps = 1.0\nrpm = 800.0\n";
const BAY_VIEW: &str = "incl=35,az=-60";
const HARD_OVER: &str = "vehicle = \"nps-auv-iii\"\nduration_s = 3.0\nterrain = \"pool\"\n[initial]\nu_mps = 0.3\nrpm = 300.0\n[[commands]]\nat_s = 0.0\nrudder_deg = 40.0\nstern_plane_deg = 40.0\nbow_plane_deg = -40.0\n";
const CLOSE_UP: &str = "incl=30,az=50,dist=0.9,aim=-0.85";

fn pool_external() -> Option<Drawn> {
    Drawn::new(POOL_BOX, 40.0, shot(CameraKind::External, None))
}
fn pool_cockpit() -> Option<Drawn> {
    Drawn::new(POOL_BOX, 30.0, shot(CameraKind::Cockpit, None))
}
fn pool_obstacle_follow() -> Option<Drawn> {
    Drawn::new(
        POOL_OBSTACLE,
        16.0,
        shot(CameraKind::Follow, Some(FOLLOW_VIEW)),
    )
}
fn harbor_overview() -> Option<Drawn> {
    Drawn::new(
        &OVERVIEW.replace("TERRAIN", "harbor"),
        0.0,
        shot(CameraKind::External, None),
    )
}
fn bay_overview() -> Option<Drawn> {
    Drawn::new(
        &OVERVIEW.replace("TERRAIN", "bay"),
        0.0,
        shot(CameraKind::External, Some(BAY_VIEW)),
    )
}
fn fins_hard_over() -> Option<Drawn> {
    Drawn::new(HARD_OVER, 1.5, shot(CameraKind::Follow, Some(CLOSE_UP)))
}

#[test]
fn pool_with_the_box_mission_underway_external_view() {
    let Some(mut d) = pool_external() else {
        return;
    };
    let p = d.picture();
    d.check(POOL_EXTERNAL, &p);
}

#[test]
fn cockpit_view_in_the_pool() {
    let Some(mut d) = pool_cockpit() else {
        return;
    };
    let p = d.picture();
    d.check(POOL_COCKPIT, &p);
}

#[test]
fn avoider_round_the_pillar_follow_view() {
    let Some(mut d) = pool_obstacle_follow() else {
        return;
    };
    let p = d.picture();
    d.check(POOL_OBSTACLE_FOLLOW, &p);
}

#[test]
fn harbor_overview_from_above() {
    let Some(mut d) = harbor_overview() else {
        return;
    };
    let p = d.picture();
    d.check(HARBOR_OVERVIEW, &p);
}

#[test]
fn bay_overview_from_above() {
    let Some(mut d) = bay_overview() else {
        return;
    };
    let p = d.picture();
    d.check(BAY_OVERVIEW, &p);
}

#[test]
fn close_up_with_fins_hard_over() {
    let Some(mut d) = fins_hard_over() else {
        return;
    };
    // Every fin has reached its 40° stop (they traverse ±40° in about a second).
    for a in &d.w.run.sim.actuators.actuators {
        if a.spec.kind == dynasim_sim::vehicle::ActuatorKind::Fin {
            assert!((a.actual.abs() - 40f64.to_radians()).abs() < 1e-6);
        }
    }
    let p = d.picture();
    d.check(FINS_HARD_OVER, &p);
}

/// The pool's external view sees its vehicle: the vehicle alone (its beams and trail where
/// they were) a hull length across the view, a hull length ahead, or gone, fails the golden.
#[test]
fn pool_external_vehicle_moved_or_gone_fails_its_golden() {
    let Some(mut d) = pool_external() else {
        return;
    };
    d.assert_each_caught(POOL_EXTERNAL, &MOVED_OR_GONE);
}

#[test]
fn follow_view_vehicle_moved_fails_its_golden() {
    let Some(mut d) = pool_obstacle_follow() else {
        return;
    };
    d.assert_each_caught(POOL_OBSTACLE_FOLLOW, &MOVED_OR_GONE[..2]);
}

#[test]
fn cockpit_one_hull_length_ahead_fails_its_golden() {
    let Some(mut d) = pool_cockpit() else {
        return;
    };
    let p = d.changed(true, one_hull_length_ahead);
    d.assert_caught(POOL_COCKPIT, "vehicle one hull length ahead", &p);
}

#[test]
fn harbor_overview_vehicle_moved_or_gone_fails_its_golden() {
    let Some(mut d) = harbor_overview() else {
        return;
    };
    d.assert_each_caught(HARBOR_OVERVIEW, &MOVED_OR_GONE);
}

/// In the bay overview a hull length is a fraction of a pixel (no pixel changes by more than
/// 24/255 — printed, not asserted); the beacon gone, or 100 hull lengths away, fails.
#[test]
fn bay_overview_vehicle_gone_or_far_fails_its_golden() {
    let Some(mut d) = bay_overview() else {
        return;
    };
    let near = d.changed(false, one_hull_length_ahead);
    let stored = golden(BAY_OVERVIEW.name);
    let b = d.vehicle_box;
    eprintln!(
        "bay-overview: vehicle one hull length ahead: {} px of the box round it differ (too small to see here)",
        compare(&b.crop(&stored), &b.crop(&near), 24).0
    );
    let p = d.changed(false, no_vehicle);
    d.assert_caught(BAY_OVERVIEW, "no vehicle", &p);
    let p = d.changed(false, |o, _| hull_lengths_ahead(o, 100.0));
    d.assert_caught(BAY_OVERVIEW, "vehicle 100 hull lengths ahead", &p);
}

/// The close-up is for the fins: each fin seen in it turned 10° back from its stop fails the
/// golden (the bow's bottom rudder is behind the hull, its port plane edge-on at the far end:
/// their figures are printed, not asserted).
#[test]
fn close_up_one_fin_ten_degrees_off_fails_its_golden() {
    let Some(mut d) = fins_hard_over() else {
        return;
    };
    let names: Vec<String> =
        d.w.run
            .sim
            .model
            .spec
            .fins
            .iter()
            .map(|f| f.name.clone())
            .collect();
    let unseen = ["rudder_bow_bottom", "bow_plane_port"];
    for (k, name) in names.iter().enumerate() {
        let p = d.changed(false, |o, _| {
            let fin = &mut o.vehicle.as_mut().unwrap().fin_rad[k];
            // Back from the stop (±40°) towards zero.
            *fin -= fin.signum() * 10f64.to_radians();
        });
        let what = format!("fin {name} at 30° instead of 40°");
        if unseen.contains(&name.as_str()) {
            let stored = golden(FINS_HARD_OVER.name);
            eprintln!(
                "{}: {what}: {} px (not asserted: hardly seen from here)",
                FINS_HARD_OVER.name,
                compare(&stored, &p, 24).0
            );
        } else {
            d.assert_caught(FINS_HARD_OVER, &what, &p);
        }
    }
}

/// A skip shows and is counted: this test binary run again for one golden with Vulkan's
/// drivers hidden (`WGPU_BACKEND=vulkan`, no driver file), off CI, passes as libtest counts
/// it, but prints its `SKIPPED:` line through the harness's capture and logs it to
/// `DYNASIM_SKIP_LOG`, where `.ci/run` counts it.
#[test]
fn a_golden_without_an_adapter_is_a_skip_that_shows_and_is_counted() {
    let log = std::env::temp_dir().join(format!("dynasim-skips-{}.log", std::process::id()));
    let _ = std::fs::remove_file(&log);
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "harbor_overview_from_above", "--test-threads=1"])
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", "/nonexistent/dynasim-no-driver.json")
        .env("VK_DRIVER_FILES", "/nonexistent/dynasim-no-driver.json")
        .env("DYNASIM_SKIP_LOG", &log)
        .env_remove("CI")
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let line = "SKIPPED: render::harbor_overview_from_above: no graphics adapter";
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("1 passed"),
        "libtest counts a skip as passed: {text}"
    );
    assert!(text.contains(line), "the skip shows in the output: {text}");
    let logged = std::fs::read_to_string(&log).unwrap();
    let _ = std::fs::remove_file(&log);
    assert_eq!(logged.lines().count(), 1, "{logged}");
    assert!(logged.starts_with(line), "{logged}");
}

/// The tuner's ghost (the base vehicle flying beside the tuned one) is see-through: the
/// vehicle behind it shows in the ghost's pixels, where an opaque ghost would hide it.
#[test]
fn the_ghost_is_drawn_see_through() {
    let Some((mut r, w, t)) = run_to(HARD_OVER, 0.0) else {
        return;
    };
    let o = overlay(&w, &t);
    let vehicle = o.vehicle.clone().unwrap();
    let view = dynasim_scene::camera::parse_view("incl=20,az=30,dist=6", {
        r.default_view(CameraKind::Follow, 2.36)
    })
    .unwrap();
    let cam = r.camera(CameraKind::Follow, view, &o);
    // The ghost between the eye and the vehicle, on the line of sight to the vehicle's middle.
    let p = vehicle.position_ned_m;
    let mut ghost = vehicle.clone();
    ghost.position_ned_m = p + 0.4 * (cam.eye - p);
    let mut scene = |with_vehicle: bool, with_ghost: bool| {
        let mut s = o.clone();
        if !with_vehicle {
            s.vehicle = None;
        }
        s.ghost = with_ghost.then(|| (ghost.clone(), Vec::new()));
        r.render(&s, &cam, SIZE.0, SIZE.1).unwrap()
    };
    let (ghost_over_floor, ghost_over_vehicle, vehicle_alone) =
        (scene(false, true), scene(true, true), scene(true, false));
    let clip =
        cam.view_proj(f64::from(SIZE.0) / f64::from(SIZE.1)) * ghost.position_ned_m.extend(1.0);
    let (x, y) = (
        ((clip.x / clip.w + 1.0) * 0.5 * f64::from(SIZE.0)) as u32,
        ((1.0 - clip.y / clip.w) * 0.5 * f64::from(SIZE.1)) as u32,
    );
    let at = |p: &image::RgbaImage| p.get_pixel(x, y).0;
    let far = |a: [u8; 4], b: [u8; 4]| a.iter().zip(b).any(|(a, b)| a.abs_diff(b) > 12);
    assert!(
        far(at(&ghost_over_vehicle), at(&vehicle_alone)),
        "the ghost is drawn in front of the vehicle ({:?} vs {:?})",
        at(&ghost_over_vehicle),
        at(&vehicle_alone)
    );
    assert!(
        far(at(&ghost_over_vehicle), at(&ghost_over_floor)),
        "what is behind the ghost shows through it ({:?} over the vehicle, {:?} over the floor)",
        at(&ghost_over_vehicle),
        at(&ghost_over_floor)
    );
}

/// A run on navigation draws where the vehicle thinks it is: the vehicle again at the
/// estimate, see-through in violet, with the horizontal 3σ ellipse about it. Dead reckoning
/// in the bay (IMU and DVL, no fixes) for 300 s: the picture of the run has violet pixels near
/// the vehicle that the same picture without the estimate has not; and the follow camera 12 m
/// behind in the bay shows the scene, not the inside of a path tube (the terrain's size once
/// made every line 10 m thick).
#[test]
fn a_run_on_navigation_draws_the_estimate_and_its_ellipse() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/nav-survey.toml"),
    )
    .unwrap();
    let start = text.find("[navigation.usbl]").unwrap();
    let end = text.find("[navigation.depth]").unwrap();
    let dead_reckoning = format!("{}{}", &text[..start], &text[end..]);
    let Some((mut r, w, t)) = run_to(&dead_reckoning, 300.0) else {
        return;
    };
    let o = overlay(&w, &t);
    let (_, ellipse) = o.estimate.clone().expect("the estimate is in the overlay");
    assert!(ellipse.len() > 40);
    let view = dynasim_scene::camera::parse_view("dist=12,incl=35", {
        r.default_view(CameraKind::Follow, 1.33)
    })
    .unwrap();
    let cam = r.camera(CameraKind::Follow, view, &o);
    let with = r.render(&o, &cam, SIZE.0, SIZE.1).unwrap();
    let mut bare = o.clone();
    bare.estimate = None;
    let without = r.render(&bare, &cam, SIZE.0, SIZE.1).unwrap();
    let violet = |p: &image::Rgba<u8>| p.0[2] > 200 && p.0[0] > 120 && p.0[1] < 140;
    let count = |img: &image::RgbaImage| img.pixels().filter(|p| violet(p)).count();
    let (n_with, n_without) = (count(&with), count(&without));
    assert!(
        n_with > 300 && n_without < n_with / 10,
        "violet pixels: {n_with} with the estimate, {n_without} without"
    );
    // Not one flat colour: the lines are thin at 12 m.
    let path_pink = |p: &image::Rgba<u8>| p.0[0] > 200 && p.0[1] < 80 && p.0[2] > 130;
    let pink = without.pixels().filter(|p| path_pink(p)).count();
    assert!(
        pink < (SIZE.0 * SIZE.1) as usize / 20,
        "{pink} pixels of path colour: the camera sits inside a path tube"
    );
}
