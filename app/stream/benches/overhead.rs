//! What streaming to rerun costs: the one-hour scenario (`assets/scenarios/one-hour.toml`,
//! 360 000 steps) and the pool box mission run in their worlds without a stream, then saving
//! a new `.rrd` at 30 frames per simulated second, alternately, seven times each. Prints the
//! fastest wall times, the extra fraction, the main thread's CPU time and wait, and what opening
//! and closing a stream costs alone. Run with `cargo bench -p dynasim-stream --bench overhead`
//! (`-- one-hour` for that case only).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::Scenario;
use dynasim_stream::{RerunStream, Sink};
use dynasim_world::{prepare, WorldRun};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// The size of the last recording saved (bytes).
static SIZE: AtomicU64 = AtomicU64::new(0);

/// This thread's time on a CPU and waiting for one (s), from Linux's schedstat (zero elsewhere).
fn sched_s() -> (f64, f64) {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
    let mut f = text
        .split_whitespace()
        .map(|x| x.parse::<f64>().unwrap_or(0.0) * 1e-9);
    (f.next().unwrap_or(0.0), f.next().unwrap_or(0.0))
}

/// One run: wall s, frames streamed, the main thread's CPU s and its wait for a CPU s.
type Run = (f64, u64, f64, f64);

fn run(s: &Scenario, terrain: Option<dynasim_world::Terrain>, rrd: Option<&Path>) -> Run {
    let (cpu0, wait0) = sched_s();
    let t0 = Instant::now();
    let mut w = WorldRun::new(s, terrain);
    let mut st = rrd.map(|p| {
        RerunStream::new(&Sink::Save(p.to_path_buf()), &w, &s.spec.obstacles, 30.0).unwrap()
    });
    loop {
        if let Some(st) = st.as_mut() {
            st.observe(&w).unwrap();
        }
        if w.finished() {
            break;
        }
        w.step().unwrap();
    }
    let frames = st.as_ref().map_or(0, |s| s.frames);
    if let Some(st) = st {
        st.finish().unwrap();
    }
    let wall = t0.elapsed().as_secs_f64();
    let (cpu1, wait1) = sched_s();
    // Not timed: a new recording each time (truncating the last one's pages would be timed
    // in the next run otherwise).
    if let Some(p) = rrd {
        SIZE.store(
            std::fs::metadata(p).map_or(0, |m| m.len()),
            Ordering::Relaxed,
        );
        let _ = std::fs::remove_file(p);
    }
    (wall, frames, cpu1 - cpu0, wait1 - wait0)
}

/// Alternated runs without and with the stream.
const TRIES: usize = 7;

/// `assets/scenarios/NAME.toml` and its terrain.
fn scenario(name: &str) -> (Scenario, Option<dynasim_world::Terrain>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenarios")
        .join(format!("{name}.toml"));
    let mut s = Scenario::load(&path).unwrap();
    let terrain = prepare(&mut s).unwrap();
    (s, terrain)
}

/// The fastest of `TRIES` alternated runs without and with the stream, and the .rrd's bytes.
fn measure(name: &str) -> (Run, Run, u64) {
    let (s, terrain) = scenario(name);
    let rrd = std::env::temp_dir().join(format!("dynasim-bench-{name}.rrd"));
    // Warm up, then alternate to even out the machine's noise.
    run(&s, terrain.clone(), None);
    let fastest = |a: Run, b: Run| if b.0 < a.0 { b } else { a };
    let (mut plain, mut streamed) = ((f64::INFINITY, 0, 0.0, 0.0), (f64::INFINITY, 0, 0.0, 0.0));
    for _ in 0..TRIES {
        plain = fastest(plain, run(&s, terrain.clone(), None));
        streamed = fastest(streamed, run(&s, terrain.clone(), Some(&rrd)));
    }
    (plain, streamed, SIZE.load(Ordering::Relaxed))
}

/// Opening a stream, logging the static meshes and layout, and closing it, without a frame
/// (best of `TRIES`).
fn fixed_s(name: &str) -> f64 {
    let (s, terrain) = scenario(name);
    let rrd = std::env::temp_dir().join(format!("dynasim-bench-{name}-empty.rrd"));
    let w = WorldRun::new(&s, terrain);
    let mut best = f64::INFINITY;
    for _ in 0..TRIES {
        let t0 = Instant::now();
        let st = RerunStream::new(&Sink::Save(rrd.clone()), &w, &s.spec.obstacles, 30.0).unwrap();
        st.finish().unwrap();
        best = best.min(t0.elapsed().as_secs_f64());
    }
    let _ = std::fs::remove_file(&rrd);
    best
}

fn main() {
    // The figure: one hour of open-loop weaving, then a guided run in the pool whose
    // fins move at every frame and whose sonars see walls (little is held there).
    for (name, what) in [
        ("one-hour", "one hour simulated (open water)"),
        ("pool-box", "pool box mission, 300 s (guided, sonar echoes)"),
    ] {
        // `cargo bench ... -- one-hour` runs that case only.
        let only: Vec<String> = std::env::args()
            .skip(1)
            .filter(|a| !a.starts_with('-'))
            .collect();
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let (plain, streamed, size) = measure(name);
        let (a, b, frames) = (plain.0, streamed.0, streamed.1);
        println!(
            "{what}: {a:.3} s without a stream, {b:.3} s saving {frames} frames at 30 Hz \
             to .rrd ({:.1} MB): +{:.1} % (fastest of {TRIES} each)",
            size as f64 / 1e6,
            100.0 * (b / a - 1.0)
        );
        println!(
            "  main thread: {:.3} s -> {:.3} s on a CPU, {:.3} s -> {:.3} s waiting for one",
            plain.2, streamed.2, plain.3, streamed.3
        );
        println!(
            "  of which opening, static meshes and closing: {:.3} s",
            fixed_s(name)
        );
    }
}
