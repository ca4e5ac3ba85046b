//! A short run saved to `.rrd` and read back with rerun's own decoder (its chunks): the
//! entity paths are there, the pose has one row a frame, a fin's series draws the fin's actual
//! and commanded angles at each frame, and a held rpm is not repeated.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::Scenario;
use dynasim_stream::rerun::{self, log::Chunk, log::LogMsg, StoreKind};
use dynasim_stream::{RerunStream, Sink};
use dynasim_world::{prepare, WorldRun};
use re_log_encoding::DecoderApp;
use std::path::Path;

fn pool_box() -> Scenario {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/pool-box.toml"),
    )
    .unwrap()
    .replace("duration_s = 300.0", "duration_s = 10.0");
    Scenario::from_toml(Path::new("pool-box.toml"), &text).unwrap()
}

#[test]
fn a_saved_run_reads_back_with_its_entities_poses_and_fin_values() {
    let mut s = pool_box();
    let terrain = prepare(&mut s).unwrap();
    let file = std::env::temp_dir().join(format!("dynasim-test-{}.rrd", std::process::id()));
    let mut w = WorldRun::new(&s, terrain.clone());
    let mut st = RerunStream::new(&Sink::Save(file.clone()), &w, &s.spec.obstacles, 30.0).unwrap();
    // What the stream should hold: the stern top rudder at each frame, from the run itself.
    let fin = "rudder_stern_top";
    let k = w
        .run
        .sim
        .model
        .actuators
        .iter()
        .position(|a| a.name == fin)
        .unwrap();
    let mut expected = Vec::new();
    let mut next = 0.0;
    loop {
        st.observe(&w).unwrap();
        if w.run.sim.time_s() + 0.005 >= next {
            let a = &w.run.sim.actuators.actuators[k];
            let cmd = a.command.clamp(-a.spec.limit, a.spec.limit);
            expected.push((
                w.run.sim.step_index() as i64,
                a.actual.to_degrees(),
                cmd.to_degrees(),
            ));
            next += 1.0 / 30.0;
        }
        if w.finished() {
            break;
        }
        w.step().unwrap();
    }
    assert_eq!(st.frames, 301, "10 s at 30 Hz, both ends");
    st.finish().unwrap();

    let store = read_back(&file);
    let mut entities: Vec<String> = store.iter().map(|c| c.entity_path().to_string()).collect();
    entities.sort();
    entities.dedup();
    for e in [
        "/world/vehicle",
        "/world/vehicle/fins/rudder_stern_top",
        "/world/terrain",
        "/world/path",
        "/world/waypoints",
        "/world/trail/0000",
        "/world/vehicle/sonar",
        "/world/guidance/image_point",
        "/plots/fins/rudder_stern_top",
        "/plots/rpm/screw_port",
        "/plots/velocity",
        "/plots/acceleration",
        "/plots/errors",
    ] {
        assert!(
            entities.iter().any(|x| x == e),
            "{e} missing from {entities:?}"
        );
    }

    // One pose row per frame.
    let pose_rows = pose_rows(&store);
    assert_eq!(pose_rows, 301);

    // The fin series: [actual, command] in degrees; every frame's value is on the line the
    // plot draws through the rows sent (a held value is sent at the first and last frame it
    // holds).
    let got = series(&store, "/plots/fins/rudder_stern_top");
    assert_draws_every_frame(&got, &expected);
    // The box mission leaves the tunnel thrusters off: a few rows (the first frame, the last
    // of each batch), not one a frame, and the same line.
    let rpm = series(&store, "/plots/rpm/thruster_lateral_fwd");
    assert!(
        rpm.len() < 20,
        "a held rpm is not repeated at every frame: {} rows",
        rpm.len()
    );
    let held: Vec<(i64, f64, f64)> = expected.iter().map(|e| (e.0, 0.0, 0.0)).collect();
    assert_draws_every_frame(&rpm, &held);
    // The box turns: the rudder moves.
    assert!(got.iter().any(|g| g.1.abs() > 1.0), "the rudder deflects");
}

/// An entity's scalar rows `(tick, first, second)`, in tick order.
fn series(store: &[Chunk], entity: &str) -> Vec<(i64, f64, f64)> {
    let scalars = rerun::Scalars::descriptor_scalars().component;
    let mut got = Vec::new();
    for c in store
        .iter()
        .filter(|c| c.entity_path().to_string() == entity && !c.is_static())
    {
        let ticks = c
            .timelines()
            .get(&"tick".into())
            .unwrap()
            .times_raw()
            .to_vec();
        for (tick, v) in ticks.into_iter().zip(c.iter_slices::<f64>(scalars)) {
            got.push((tick, v[0], v[1]));
        }
    }
    got.sort_by_key(|g| g.0);
    got
}

/// Every expected frame is either a row sent, or lies inside a hold: between two rows sent
/// with its own value (so straight lines through the rows draw every frame).
fn assert_draws_every_frame(got: &[(i64, f64, f64)], expected: &[(i64, f64, f64)]) {
    assert_eq!(got.first().map(|g| g.0), expected.first().map(|e| e.0));
    assert_eq!(got.last().map(|g| g.0), expected.last().map(|e| e.0));
    for e in expected {
        let after = got.partition_point(|g| g.0 < e.0);
        let g = got[after];
        if g.0 == e.0 {
            assert_eq!(g, *e, "the row sent at tick {} is the frame's", e.0);
        } else {
            let before = got[after - 1];
            assert!(
                (before.1, before.2) == (e.1, e.2) && (g.1, g.2) == (e.1, e.2),
                "frame {e:?} lies between rows {before:?} and {g:?}"
            );
        }
    }
    for g in got {
        assert!(expected.contains(g), "{g:?} is not a frame of the run");
    }
}

/// A run that stops on an error drops its stream without `finish`: the recording still holds
/// every frame up to then.
#[test]
fn a_stream_dropped_without_finish_keeps_its_frames() {
    let mut s = pool_box();
    let terrain = prepare(&mut s).unwrap();
    let file = std::env::temp_dir().join(format!("dynasim-test-drop-{}.rrd", std::process::id()));
    let mut w = WorldRun::new(&s, terrain);
    let mut st = RerunStream::new(&Sink::Save(file.clone()), &w, &s.spec.obstacles, 30.0).unwrap();
    for _ in 0..200 {
        st.observe(&w).unwrap();
        w.step().unwrap();
    }
    let frames = st.frames;
    assert_eq!(frames, 60, "2 s at 30 Hz");
    drop(st);

    let store = read_back(&file);
    let pose_rows = pose_rows(&store);
    assert_eq!(pose_rows as u64, frames);
}

/// A run the step guard stops (a model tuned to diverge: hull drag `X u|u|` positive) reads
/// back with one pose a frame up to its last good step, every pose finite.
#[test]
fn a_run_stopped_by_the_step_guard_reads_back_to_its_last_good_frame() {
    let text = "vehicle = \"nps-auv-iii\"\nduration_s = 30.0\n[initial]\nz_m = 2.0\nu_mps = 1.0\n\
                [[commands]]\nat_s = 0.0\ncoefficients = { 'hydro.X.\"u*|u|\"' = 0.05 }\n";
    let s = Scenario::from_toml(Path::new("diverging.toml"), text).unwrap();
    let file = std::env::temp_dir().join(format!("dynasim-test-guard-{}.rrd", std::process::id()));
    let mut w = WorldRun::new(&s, None);
    let mut st = RerunStream::new(&Sink::Save(file.clone()), &w, &[], 30.0).unwrap();
    let e = loop {
        st.observe(&w).unwrap();
        if let Err(e) = w.step() {
            break e;
        }
    };
    assert_eq!(e.step, 134, "{e}");
    let frames = st.frames;
    assert_eq!(frames, 41, "1.33 s at 30 Hz, both ends");
    st.finish().unwrap();

    let store = read_back(&file);
    assert_eq!(pose_rows(&store) as u64, frames);
    let translation = rerun::Transform3D::descriptor_translation().component;
    for c in store
        .iter()
        .filter(|c| c.entity_path().to_string() == "/world/vehicle" && !c.is_static())
    {
        for p in c.iter_slices::<[f32; 3]>(translation) {
            assert!(p.iter().flatten().all(|x| x.is_finite()), "{p:?}");
        }
    }
}

/// The chunks of the recording saved in `file` (then removed), read with rerun's own decoder.
fn read_back(file: &Path) -> Vec<Chunk> {
    let reader = std::io::BufReader::new(std::fs::File::open(file).unwrap());
    let mut chunks = Vec::new();
    for msg in DecoderApp::decode_lazy(reader) {
        if let LogMsg::ArrowMsg(store, arrow) = msg.unwrap() {
            if store.kind() == StoreKind::Recording {
                chunks.push(Chunk::from_arrow_msg(&arrow).unwrap());
            }
        }
    }
    let _ = std::fs::remove_file(file);
    assert!(!chunks.is_empty(), "a recording");
    chunks
}

/// Rows of the vehicle's pose.
fn pose_rows(store: &[Chunk]) -> usize {
    let translation = rerun::Transform3D::descriptor_translation().component;
    store
        .iter()
        .filter(|c| c.entity_path().to_string() == "/world/vehicle" && !c.is_static())
        .map(|c| c.iter_slices::<[f32; 3]>(translation).count())
        .sum()
}

/// A live session: a mission started mid-run gets its guidance plots, and a restarted session
/// (the window's Reset) goes on along the timelines instead of writing over the first one.
#[test]
fn a_live_session_gets_plots_for_a_late_mission_and_restarts_along_the_timelines() {
    let text = "vehicle = \"nps-auv-iii\"\nterrain = \"pool\"\nduration_s = 60.0\n\
                [initial]\nu_mps = 0.5\nrpm = 500.0\n";
    let mut s = Scenario::from_toml(Path::new("live.toml"), text).unwrap();
    let terrain = prepare(&mut s).unwrap();
    let file = std::env::temp_dir().join(format!("dynasim-test-live-{}.rrd", std::process::id()));
    let mut w = WorldRun::new(&s, terrain.clone());
    let mut st = RerunStream::new(&Sink::Save(file.clone()), &w, &[], 30.0).unwrap();
    let steps = |w: &mut WorldRun, st: &mut RerunStream, n: usize| {
        for _ in 0..n {
            w.step().unwrap();
            st.observe(w).unwrap();
        }
    };
    steps(&mut w, &mut st, 100);
    let spec = dynasim_sim::mission::MissionSpec::pattern(
        dynasim_sim::mission::MissionKind::Box,
        0.5,
        1.0,
    );
    w.run.start_mission(&spec, Path::new("test")).unwrap();
    steps(&mut w, &mut st, 100);
    let mut again = WorldRun::new(&s, terrain);
    st.restart(&again, &[]).unwrap();
    steps(&mut again, &mut st, 100);
    let frames = st.frames;
    st.finish().unwrap();

    let store = read_back(&file);
    assert!(
        store
            .iter()
            .any(|c| c.entity_path().to_string() == "/plots/errors" && !c.is_static()),
        "the mission started mid-run is plotted"
    );
    let translation = rerun::Transform3D::descriptor_translation().component;
    let mut times: Vec<i64> = Vec::new();
    for c in store
        .iter()
        .filter(|c| c.entity_path().to_string() == "/world/vehicle" && !c.is_static())
    {
        let t = c.timelines().get(&"sim_time".into()).unwrap().times_raw();
        let n = c.iter_slices::<[f32; 3]>(translation).count();
        assert_eq!(n, t.len());
        times.extend_from_slice(t);
    }
    assert_eq!(times.len() as u64, frames, "a pose row a frame");
    times.sort_unstable();
    let unique = {
        let mut u = times.clone();
        u.dedup();
        u.len()
    };
    assert_eq!(
        unique,
        times.len(),
        "the restarted session does not overwrite the first"
    );
    // 2 s, then one more second of gap, then the new session's first second.
    let last_s = *times.last().unwrap() as f64 * 1e-9;
    assert!((last_s - 4.0).abs() < 0.05, "{last_s}");
}

#[test]
fn a_recovery_scenario_sends_its_platform_and_the_approach_plan_in_the_platform_frame() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/platform-recovery.toml"),
    )
    .unwrap()
    .replace("duration_s = 400.0", "duration_s = 5.0");
    let mut s = Scenario::from_toml(Path::new("platform-recovery.toml"), &text).unwrap();
    let terrain = prepare(&mut s).unwrap();
    let file = std::env::temp_dir().join(format!("dynasim-test-rec-{}.rrd", std::process::id()));
    let mut w = WorldRun::new(&s, terrain);
    let mut st = RerunStream::new(&Sink::Save(file.clone()), &w, &s.spec.obstacles, 30.0).unwrap();
    loop {
        st.observe(&w).unwrap();
        if w.finished() {
            break;
        }
        w.step().unwrap();
    }
    st.finish().unwrap();
    let store = read_back(&file);
    let _ = std::fs::remove_file(&file);
    let mut entities: Vec<String> = store.iter().map(|c| c.entity_path().to_string()).collect();
    entities.sort();
    entities.dedup();
    for e in [
        "/world/platform",
        "/world/platform/zones",
        "/world/platform/plan",
    ] {
        assert!(entities.iter().any(|x| x == e), "{e} missing: {entities:?}");
    }
    // Sent once, when planned.
    let plans = store
        .iter()
        .filter(|c| c.entity_path().to_string() == "/world/platform/plan")
        .count();
    assert_eq!(plans, 1);
}

/// A session restarted into a scenario with a moving platform (the window's Recorder → Play
/// of another file, or a switch): the platform's pose is sent every frame after the restart,
/// as it is for a stream opened on that scenario (the layout is taken whole from the new run,
/// its platform included).
#[test]
fn a_session_restarted_into_a_platform_scenario_sends_the_platform_every_frame() {
    let text = "vehicle = \"remus100\"\nduration_s = 60.0\n[initial]\nu_mps = 1.0\nrpm = 1000.0\n";
    let mut first = Scenario::from_toml(Path::new("open.toml"), text).unwrap();
    let terrain = prepare(&mut first).unwrap();
    let recovery = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/platform-recovery.toml"),
    )
    .unwrap();
    let mut second = Scenario::from_toml(Path::new("platform-recovery.toml"), &recovery).unwrap();
    let second_terrain = prepare(&mut second).unwrap();
    let file = std::env::temp_dir().join(format!(
        "dynasim-test-restart-platform-{}.rrd",
        std::process::id()
    ));
    let mut w = WorldRun::new(&first, terrain);
    let mut st = RerunStream::new(&Sink::Save(file.clone()), &w, &[], 30.0).unwrap();
    for _ in 0..100 {
        w.step().unwrap();
        st.observe(&w).unwrap();
    }
    let before = st.frames;
    let mut again = WorldRun::new(&second, second_terrain);
    assert!(again.platform.is_some());
    st.restart(&again, &second.spec.obstacles).unwrap();
    for _ in 0..200 {
        again.step().unwrap();
        st.observe(&again).unwrap();
    }
    let after = st.frames - before;
    st.finish().unwrap();
    let store = read_back(&file);
    let translation = rerun::Transform3D::descriptor_translation().component;
    let platform_rows: usize = store
        .iter()
        .filter(|c| c.entity_path().to_string() == "/world/platform" && !c.is_static())
        .map(|c| c.iter_slices::<[f32; 3]>(translation).count())
        .sum();
    assert!(after > 0);
    assert_eq!(
        platform_rows as u64, after,
        "a platform pose a frame after the restart"
    );
    assert_eq!(
        pose_rows(&store) as u64,
        before + after,
        "a vehicle pose a frame"
    );
}

/// A recording whose writes fail part way (the reader of the pipe it is written to goes
/// away after the first bytes, as a full disk or a dead peer would) is an error, from a
/// frame or from `finish`, never a run that ends as if its file were whole. (`finish` used to
/// drop the last flush's error.)
#[test]
fn a_recording_whose_writes_fail_part_way_is_an_error() {
    let fifo = std::env::temp_dir().join(format!("dynasim-test-fifo-{}.rrd", std::process::id()));
    let _ = std::fs::remove_file(&fifo);
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    // The reader takes the first bytes, then goes.
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            use std::io::Read;
            let mut f = std::fs::File::open(&fifo).unwrap();
            let mut first = [0_u8; 64];
            f.read_exact(&mut first).unwrap();
        })
    };
    let mut s = pool_box();
    let terrain = prepare(&mut s).unwrap();
    let mut w = WorldRun::new(&s, terrain);
    let mut st = RerunStream::new(&Sink::Save(fifo.clone()), &w, &[], 30.0).unwrap();
    reader.join().unwrap();
    let mut failed = None;
    for _ in 0..300 {
        w.step().unwrap();
        if let Err(e) = st.observe(&w) {
            failed = Some(e.to_string());
            break;
        }
    }
    let failed = match failed {
        Some(e) => e,
        None => st
            .finish()
            .err()
            .expect("finish reports the failed writes")
            .to_string(),
    };
    let _ = std::fs::remove_file(&fifo);
    assert!(
        failed.contains("Broken pipe") || failed.contains("incomplete"),
        "{failed}"
    );
}

/// A run on navigation sends where the vehicle thinks it is: `world/estimate` (the hull in
/// violet, its pose every frame), `world/estimate_3sigma` (its position's 3σ ellipsoid) and
/// `plots/navigation` (the estimate's distance from the truth and its horizontal 3σ), the
/// error equal to the run's own at each frame.
#[test]
fn a_run_on_navigation_sends_its_estimate_and_its_error() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/nav-survey.toml"),
    )
    .unwrap()
    .replace("duration_s = 1300.0", "duration_s = 20.0");
    let mut s = Scenario::from_toml(Path::new("nav-survey.toml"), &text).unwrap();
    let terrain = prepare(&mut s).unwrap();
    let file = std::env::temp_dir().join(format!("dynasim-test-nav-{}.rrd", std::process::id()));
    let mut w = WorldRun::new(&s, terrain);
    let mut st = RerunStream::new(&Sink::Save(file.clone()), &w, &s.spec.obstacles, 10.0).unwrap();
    let mut expected = Vec::new();
    let mut next = 0.0;
    loop {
        st.observe(&w).unwrap();
        let t = w.run.sim.time_s();
        if t + 0.5 * w.run.sim.dt_s >= next {
            let n = w.run.navigation.as_ref().unwrap();
            let e = (w.run.sim.state.position_ned_m - n.filter.position_ned_m).length();
            expected.push((w.run.sim.step_index() as i64, e));
            next += 0.1;
        }
        if w.finished() {
            break;
        }
        w.step().unwrap();
    }
    st.finish().unwrap();
    let (last_half, _) = w
        .run
        .navigation
        .as_ref()
        .unwrap()
        .filter
        .position_ellipsoid_3sigma();
    let store = read_back(&file);
    // The 3σ ellipsoid of the estimate's position, every frame: its half axes longest first,
    // the last one sent the filter's at the end.
    let half_sizes = rerun::Ellipsoids3D::descriptor_half_sizes().component;
    let halves: Vec<[f32; 3]> = store
        .iter()
        .filter(|c| c.entity_path().to_string() == "/world/estimate_3sigma" && !c.is_static())
        .flat_map(|c| {
            c.iter_slices::<[f32; 3]>(half_sizes)
                .flat_map(|s| s.to_vec())
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(halves.len() >= 100, "{} ellipsoids", halves.len());
    for h in &halves {
        assert!(h[0] >= h[1] && h[1] >= h[2] && h[2] > 0.0, "{h:?}");
    }
    let want = [last_half.x as f32, last_half.y as f32, last_half.z as f32];
    assert!(
        halves.iter().any(|h| h == &want),
        "the last ellipsoid {want:?} among those sent"
    );
    let translation = rerun::Transform3D::descriptor_translation().component;
    let estimate_rows: usize = store
        .iter()
        .filter(|c| c.entity_path().to_string() == "/world/estimate" && !c.is_static())
        .map(|c| c.iter_slices::<[f32; 3]>(translation).count())
        .sum();
    assert!(
        estimate_rows >= 190,
        "{estimate_rows} estimate poses for 201 frames"
    );
    assert!(
        store
            .iter()
            .any(|c| c.entity_path().to_string() == "/world/estimate" && c.is_static()),
        "the estimate's hull"
    );
    let got = series(&store, "/plots/navigation");
    assert!(got.len() > 10, "{} navigation rows", got.len());
    for (tick, error, sigma) in &got {
        let (_, e) = expected.iter().find(|x| x.0 == *tick).unwrap();
        assert!((error - e).abs() < 1e-9, "tick {tick}: {error} vs {e}");
        assert!(*sigma > 0.0);
    }
    // The innovations: the USBL's and the DVL's residuals, small beside their readings.
    let inn = series(&store, "/plots/innovations");
    assert!(inn.len() > 10, "{} innovation rows", inn.len());
    let last = inn.last().unwrap();
    assert!(
        last.1.is_finite() && last.1.abs() < 2.0,
        "USBL north residual {}",
        last.1
    );
}
