//! Screenshot regression tests: scenes rendered offscreen (wgpu on Mesa's software
//! rasterizer here) against golden PNGs in `tests/golden/`, with the tolerance of
//! [`common::SCENE`]: a pixel differs when a channel is off by more than 24/255, and a picture
//! fails when more than 0.2 % of its pixels differ. On failure the actual picture and a diff
//! image are written next to the golden (`NAME.actual.png`, `NAME.diff.png`).
//!
//! To update a golden on purpose (an intended change to the scene), run
//! `DYNASIM_UPDATE_GOLDENS=1 cargo test --test render`, look at every changed PNG, and say
//! why in the commit message. Without an adapter the tests skip on a developer box but fail
//! on CI (`CI=true`).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{check_golden, differs_beyond, SCENE};
use dynasim::render_cmd::{picture, Shot};
use dynasim_render::SceneRenderer;
use dynasim_scene::{overlay, CameraKind, Tracker};
use dynasim_sim::Scenario;
use dynasim_world::{prepare, WorldRun};
use std::path::Path;

const SIZE: (u32, u32) = (800, 450);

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

/// The renderer, or `None` (skip) on a developer box without an adapter; on CI a missing
/// adapter fails.
fn renderer(s: &Scenario, t: Option<&dynasim_world::Terrain>) -> Option<SceneRenderer> {
    match SceneRenderer::new(t, s.initial_state.position_ned_m) {
        Ok(mut r) => {
            r.scenery.obstacles = s.spec.obstacles.clone();
            Some(r)
        }
        Err(e) if std::env::var("CI").is_ok_and(|v| v == "true") => {
            panic!("CI=true and no adapter: {e}")
        }
        Err(e) => {
            eprintln!("skipped: {e}");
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
        size: SIZE,
    }
}

#[test]
fn pool_with_the_box_mission_underway_external_view() {
    let Some((mut r, w, t)) = run_to("assets/scenarios/pool-box.toml", 40.0) else {
        return;
    };
    let p = picture(&mut r, &w, &t, &shot(CameraKind::External, None)).unwrap();
    check_golden("pool-box-external", &p, SCENE);
}

#[test]
fn cockpit_view_in_the_pool() {
    let Some((mut r, w, t)) = run_to("assets/scenarios/pool-box.toml", 30.0) else {
        return;
    };
    let p = picture(&mut r, &w, &t, &shot(CameraKind::Cockpit, None)).unwrap();
    check_golden("pool-cockpit", &p, SCENE);
}

#[test]
fn avoider_round_the_pillar_follow_view() {
    let Some((mut r, w, t)) = run_to("assets/scenarios/pool-obstacle.toml", 16.0) else {
        return;
    };
    let v = Some("incl=35,az=-150,dist=9");
    let p = picture(&mut r, &w, &t, &shot(CameraKind::Follow, v)).unwrap();
    check_golden("pool-obstacle-follow", &p, SCENE);
}

const OVERVIEW: &str = "vehicle = \"nps-auv-iii\"\nduration_s = 5.0\nterrain = \"TERRAIN\"\n[initial]\nu_mps = 1.0\nrpm = 800.0\n";

#[test]
fn harbor_overview() {
    let Some((mut r, w, t)) = run_to(&OVERVIEW.replace("TERRAIN", "harbor"), 0.0) else {
        return;
    };
    let p = picture(&mut r, &w, &t, &shot(CameraKind::External, None)).unwrap();
    check_golden("harbor-overview", &p, SCENE);
}

#[test]
fn bay_overview() {
    let Some((mut r, w, t)) = run_to(&OVERVIEW.replace("TERRAIN", "bay"), 0.0) else {
        return;
    };
    let v = Some("incl=35,az=-60");
    let p = picture(&mut r, &w, &t, &shot(CameraKind::External, v)).unwrap();
    check_golden("bay-overview", &p, SCENE);
}

const HARD_OVER: &str = "vehicle = \"nps-auv-iii\"\nduration_s = 3.0\nterrain = \"pool\"\n[initial]\nu_mps = 0.3\nrpm = 300.0\n[[commands]]\nat_s = 0.0\nrudder_deg = 40.0\nstern_plane_deg = 40.0\nbow_plane_deg = -40.0\n";
const CLOSE_UP: &str = "incl=30,az=50,dist=0.9,aim=-0.85";

#[test]
fn close_up_with_fins_hard_over() {
    let Some((mut r, w, t)) = run_to(HARD_OVER, 1.5) else {
        return;
    };
    // Every fin has reached its 40° stop (they traverse ±40° in about a second).
    for a in &w.run.sim.actuators.actuators {
        if a.spec.kind == dynasim_sim::vehicle::ActuatorKind::Fin {
            assert!((a.actual.abs() - 40f64.to_radians()).abs() < 1e-6);
        }
    }
    let p = picture(&mut r, &w, &t, &shot(CameraKind::Follow, Some(CLOSE_UP))).unwrap();
    check_golden("fins-hard-over", &p, SCENE);
}

/// The tolerance is tight enough to catch one small change: every fin at 10° instead of 0°
/// (and loose enough that the same scene drawn twice passes).
#[test]
fn a_fin_at_ten_degrees_instead_of_zero_fails_the_comparison() {
    let Some((mut r, w, t)) = run_to(HARD_OVER, 0.0) else {
        return;
    };
    let mut draw = |fin_deg: f64| {
        let mut o = overlay(&w, &t);
        if let Some(v) = o.vehicle.as_mut() {
            v.fin_rad.iter_mut().for_each(|f| *f = fin_deg.to_radians());
        }
        let view =
            dynasim_scene::camera::parse_view(CLOSE_UP, r.default_view(CameraKind::Follow, 2.36))
                .unwrap();
        let cam = r.camera(CameraKind::Follow, view, &o);
        r.render(&o, &cam, SIZE.0, SIZE.1).unwrap()
    };
    let (zero, again, ten) = (draw(0.0), draw(0.0), draw(10.0));
    assert!(
        !differs_beyond(&zero, &again, SCENE),
        "same scene, same picture"
    );
    assert!(
        differs_beyond(&zero, &ten, SCENE),
        "a 10° fin must be caught"
    );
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
