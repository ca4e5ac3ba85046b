//! What streaming to rerun costs: the one-hour scenario (`assets/scenarios/one-hour.toml`,
//! 360 000 steps) run in its world without a stream, then saving to `.rrd` at 30 frames per
//! simulated second. Prints both wall times and the extra fraction. Run with
//! `cargo bench -p dynasim-stream --bench overhead`.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::Scenario;
use dynasim_stream::{RerunStream, Sink};
use dynasim_world::{prepare, WorldRun};
use std::path::Path;
use std::time::Instant;

fn run(s: &Scenario, terrain: Option<dynasim_world::Terrain>, rrd: Option<&Path>) -> (f64, u64) {
    let t0 = Instant::now();
    let mut w = WorldRun::new(s, terrain);
    let mut st =
        rrd.map(|p| RerunStream::new(&Sink::Save(p.to_path_buf()), &w, &[], 30.0).unwrap());
    loop {
        if let Some(st) = st.as_mut() {
            st.observe(&w).unwrap();
        }
        if w.finished() {
            break;
        }
        w.step();
    }
    let frames = st.as_ref().map_or(0, |s| s.frames);
    if let Some(st) = st {
        st.finish().unwrap();
    }
    (t0.elapsed().as_secs_f64(), frames)
}

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/one-hour.toml");
    let mut s = Scenario::load(&path).unwrap();
    let terrain = prepare(&mut s).unwrap();
    let rrd = std::env::temp_dir().join("dynasim-bench-one-hour.rrd");
    // Warm up, then alternate to even out the machine's noise.
    run(&s, terrain.clone(), None);
    let (mut plain, mut streamed, mut frames) = (Vec::new(), Vec::new(), 0);
    for _ in 0..3 {
        plain.push(run(&s, terrain.clone(), None).0);
        let (t, f) = run(&s, terrain.clone(), Some(&rrd));
        streamed.push(t);
        frames = f;
    }
    let size = std::fs::metadata(&rrd).map_or(0, |m| m.len());
    let _ = std::fs::remove_file(&rrd);
    let best = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let (a, b) = (best(&plain), best(&streamed));
    println!(
        "one hour simulated: {a:.3} s without a stream, {b:.3} s saving {frames} frames at 30 Hz \
         to .rrd ({:.1} MB): +{:.1} % (best of 3 each)",
        size as f64 / 1e6,
        100.0 * (b / a - 1.0)
    );
}
