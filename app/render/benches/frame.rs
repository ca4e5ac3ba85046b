//! Milliseconds per offscreen 1280×720 frame (4× MSAA, read back to the CPU) for the pool
//! with the box mission underway and for the bay overview, on whatever adapter wgpu finds
//! (Mesa's llvmpipe or lavapipe on a machine without a GPU). Run with
//! `cargo bench -p dynasim-render --bench frame`.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_render::SceneRenderer;
use dynasim_scene::{overlay, CameraKind, Tracker};
use dynasim_sim::Scenario;
use dynasim_world::{prepare, WorldRun};
use std::path::Path;
use std::time::Instant;

fn measure(name: &str, text: &str, at_s: f64) {
    let mut s = Scenario::from_toml(Path::new(name), text).unwrap();
    let t = prepare(&mut s).unwrap();
    let mut r = match SceneRenderer::new(t.as_ref(), s.initial_state.position_ned_m) {
        Ok(r) => r,
        Err(e) => {
            println!("{name}: no adapter: {e}");
            return;
        }
    };
    let mut w = WorldRun::new(&s, t);
    let mut tracker = Tracker::new(0.2);
    tracker.observe(&w);
    while w.run.sim.time_s() < at_s {
        w.step().unwrap();
        tracker.observe(&w);
    }
    let o = overlay(&w, &tracker);
    let view = r.default_view(CameraKind::External, s.model.spec.length_m);
    let cam = r.camera(CameraKind::External, view, &o);
    // One frame to warm up (shader compilation), then the timed ones.
    r.render(&o, &cam, 1280, 720).unwrap();
    let mut ms: Vec<f64> = (0..10)
        .map(|_| {
            let t0 = Instant::now();
            r.render(&o, &cam, 1280, 720).unwrap();
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    println!(
        "{name:<6} 1280x720: median {:.1} ms per frame (min {:.1}, max {:.1}) on {}",
        ms[5],
        ms[0],
        ms[9],
        r.adapter_name()
    );
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let pool = std::fs::read_to_string(root.join("assets/scenarios/pool-box.toml")).unwrap();
    measure("pool", &pool, 40.0);
    let bay = "vehicle = \"nps-auv-iii\"\nduration_s = 5.0\nterrain = \"bay\"\n[initial]\nu_mps = 1.0\nrpm = 800.0\n";
    measure("bay", bay, 1.0);
}
