//! Data survives a crash: `dynasim run` killed with SIGKILL at seeded moments while it writes a
//! CSV log (`--csv`) and a rerun recording (`--rerun save`), and a session's Recorder
//! (`RecordingWriter`) killed while it records, leave files that read back up to where they
//! got: the CSV a prefix of whole rows, the .rrd every message written whole (rerun's own
//! decoder), the recording a scenario with every change recorded before the kill. The moments
//! come from a fixed seed ([`SEED`]); each is an amount of output written (not a time), so the
//! kill lands mid-run on a fast machine as on a slow one. The figures (rows, frames and
//! simulated time kept, what was lost) are printed: `cargo test --test crash -- --nocapture`.
//!
//! Also: the rerun servers bind 127.0.0.1 unless told otherwise (`/proc/net/tcp`).
#![cfg(unix)]
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::recording::RecordingWriter;
use dynasim_sim::scenario::CommandSpec;
use dynasim_sim::{Scenario, ScenarioRun};
use dynasim_stream::rerun::{self, log::Chunk, log::LogMsg, StoreKind};
use re_log_encoding::DecoderApp;
use std::io::{BufRead, BufReader, Write};
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The seed of the kill moments.
const SEED: u64 = 0x00d1_5a57_e5ee_d014;
/// The long run: an hour of the NPS AUV weaving in a current (about a second of wall time
/// here: 36 001 CSV rows, 15 MB; 108 001 rerun frames, 20 MB).
const ONE_HOUR: &str = "assets/scenarios/one-hour.toml";
/// Its time step (s) and the rates of the CSV (its scenario's default, rows per simulated
/// second) and of the stream (frames per simulated second).
const DT_S: f64 = 0.01;
const CSV_HZ: f64 = 10.0;
const RERUN_HZ: f64 = 30.0;

/// SplitMix64: the moments, from [`SEED`].
struct Moments(u64);

impl Moments {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `lo..hi`.
    fn within(&mut self, lo: u64, hi: u64) -> u64 {
        lo + self.next() % (hi - lo)
    }
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynasim-crash-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn size(p: &Path) -> u64 {
    std::fs::metadata(p).map_or(0, |m| m.len())
}

/// A hang guard (not a figure): far more than any run here needs.
const HANG_GUARD: Duration = Duration::from_secs(300);

/// Waits until `file` holds `at_bytes`, then `then_ms` more, then kills `child` with SIGKILL;
/// panics if the child ended by itself first (the kill must land mid-run). Returns the wall
/// time from `started` to the kill (s).
fn kill_when(child: &mut Child, file: &Path, at_bytes: u64, then_ms: u64, started: Instant) -> f64 {
    let t0 = Instant::now();
    while size(file) < at_bytes {
        if let Some(status) = child.try_wait().unwrap() {
            panic!(
                "the run ended ({status}) before {} held {at_bytes} bytes",
                file.display()
            );
        }
        assert!(
            t0.elapsed() < HANG_GUARD,
            "{} stopped growing",
            file.display()
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    std::thread::sleep(Duration::from_millis(then_ms));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended before the kill: it must land mid-run"
    );
    let at_s = started.elapsed().as_secs_f64();
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(9), "killed by SIGKILL: {status}");
    at_s
}

/// `dynasim run ONE_HOUR` with `args`, its output unread.
fn run_one_hour(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_dynasim"))
        .arg("run")
        .arg(ONE_HOUR)
        .args(args)
        .env_remove("DYNASIM_VEHICLE_PATH")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// Checks that `csv` is a valid prefix of the run's log: whole lines, the header's column
/// count on every row, every cell a finite number or empty, rows at every 1/CSV_HZ s from 0
/// with none missing. Returns the rows and the last row's time (s).
fn check_csv_prefix(csv: &Path) -> (usize, f64) {
    let text = std::fs::read_to_string(csv).unwrap();
    assert!(
        text.ends_with('\n'),
        "{}: ends inside a line: {:?}",
        csv.display(),
        &text[text.len().saturating_sub(80)..]
    );
    let mut lines = text.lines();
    let header = lines.next().expect("a header");
    assert!(header.starts_with("t_s,x_m,y_m,z_m,"), "{header}");
    let columns = header.split(',').count();
    let mut rows = 0;
    let mut last_t = f64::NAN;
    for (k, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(
            cells.len(),
            columns,
            "row {k}: {} cells, the header has {columns}: {line}",
            cells.len()
        );
        for c in &cells {
            assert!(
                c.is_empty() || c.parse::<f64>().is_ok_and(f64::is_finite),
                "row {k}: cell {c:?} is no number: {line}"
            );
        }
        let t: f64 = cells[0].parse().unwrap();
        let expected = k as f64 / CSV_HZ;
        assert!(
            (t - expected).abs() < 1e-6,
            "row {k} at t = {t} s, expected {expected} s"
        );
        rows += 1;
        last_t = t;
    }
    (rows, last_t)
}

/// Kill -9 at seeded moments of `run --csv`: the CSV is always a prefix of whole rows.
#[test]
fn a_killed_run_leaves_its_csv_a_prefix_of_whole_rows() {
    let mut m = Moments(SEED);
    for i in 0..4 {
        let csv = tmp(&format!("killed-{i}.csv"));
        let _ = std::fs::remove_file(&csv);
        let at_bytes = m.within(16 << 10, 6 << 20);
        let then_ms = m.within(0, 20);
        let started = Instant::now();
        let mut child = run_one_hour(&["--csv", csv.to_str().unwrap()]);
        kill_when(&mut child, &csv, at_bytes, then_ms, started);
        let (rows, t) = check_csv_prefix(&csv);
        eprintln!(
            "csv: killed {then_ms} ms after {at_bytes} bytes: {} bytes, {rows} whole rows up to t = {t} s",
            size(&csv)
        );
        assert!(rows > 0, "the kill came after some rows");
        let _ = std::fs::remove_file(&csv);
    }
}

/// What an .rrd holds up to where it was cut: the messages written whole (by the file's own
/// framing: a 12-byte stream header, then per message a 16-byte header, kind and length, and
/// its bytes), the bytes after the last whole one, and whether the stream was ended.
struct Framing {
    whole_messages: usize,
    tail_bytes: u64,
    ended: bool,
}

fn framing(rrd: &Path) -> Framing {
    let b = std::fs::read(rrd).unwrap();
    assert!(
        b.len() >= 12 && &b[..4] == b"RRF2",
        "{}: no .rrd header",
        rrd.display()
    );
    let u64_at = |at: usize| u64::from_le_bytes(b[at..at + 8].try_into().unwrap());
    let (mut at, mut whole_messages) = (12usize, 0);
    loop {
        if at + 16 > b.len() {
            break;
        }
        let (kind, len) = (u64_at(at), u64_at(at + 8) as usize);
        if kind == 0 {
            return Framing {
                whole_messages,
                tail_bytes: 0,
                ended: true,
            };
        }
        if at + 16 + len > b.len() {
            break;
        }
        at += 16 + len;
        whole_messages += 1;
    }
    Framing {
        whole_messages,
        tail_bytes: (b.len() - at) as u64,
        ended: false,
    }
}

/// The messages rerun's decoder reads from `rrd`, and the vehicle's pose frames among them
/// (their `tick`s, sorted). Panics on a decoding error.
fn read_back(rrd: &Path) -> (usize, Vec<i64>) {
    let reader = BufReader::new(std::fs::File::open(rrd).unwrap());
    let translation = rerun::Transform3D::descriptor_translation().component;
    let (mut messages, mut ticks) = (0, Vec::new());
    for msg in DecoderApp::decode_lazy(reader) {
        let msg = msg.unwrap_or_else(|e| panic!("{}: message {messages}: {e}", rrd.display()));
        messages += 1;
        if let LogMsg::ArrowMsg(store, arrow) = msg {
            if store.kind() != StoreKind::Recording {
                continue;
            }
            let c = Chunk::from_arrow_msg(&arrow).unwrap();
            if c.entity_path().to_string() != "/world/vehicle" || c.is_static() {
                continue;
            }
            let t = c.timelines().get(&"tick".into()).unwrap().times_raw();
            assert_eq!(c.iter_slices::<[f32; 3]>(translation).count(), t.len());
            ticks.extend_from_slice(t);
        }
    }
    ticks.sort_unstable();
    (messages, ticks)
}

/// The steps between frames at `RERUN_HZ` with steps of `DT_S`: 3 or 4 (1/30 s = 3⅓ steps).
const MAX_FRAME_GAP_STEPS: i64 = 4;

/// Kills `dynasim run --csv --rerun save` at `at_bytes` of the .rrd (plus `then_ms`) and checks
/// the .rrd; prints what was kept and lost against the CSV (written every row, so it says
/// where the run was). Returns the simulated seconds lost.
fn kill_a_saving_run(tag: &str, extra: &[&str], at_bytes: u64, then_ms: u64) -> f64 {
    let (csv, rrd) = (tmp(&format!("{tag}.csv")), tmp(&format!("{tag}.rrd")));
    let _ = std::fs::remove_file(&csv);
    let _ = std::fs::remove_file(&rrd);
    let mut args = vec![
        "--csv",
        csv.to_str().unwrap(),
        "--rerun",
        "save",
        rrd.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let started = Instant::now();
    let mut child = run_one_hour(&args);
    let wall_s = kill_when(&mut child, &rrd, at_bytes, then_ms, started);
    let (_, csv_t) = check_csv_prefix(&csv);
    let f = framing(&rrd);
    assert!(!f.ended, "a killed run cannot have ended its stream");
    let (messages, ticks) = read_back(&rrd);
    // Every message written whole reads back: the cut tail, if any, is the only loss.
    assert_eq!(
        messages, f.whole_messages,
        "rerun's decoder reads every whole message ({} bytes of a cut one after them)",
        f.tail_bytes
    );
    // The poses read back are the run's frames from its start, none missing.
    assert!(
        !ticks.is_empty(),
        "pose frames were written before the kill"
    );
    assert_eq!(ticks[0], 0, "from the first step");
    for w in ticks.windows(2) {
        assert!(
            w[1] > w[0] && w[1] - w[0] <= MAX_FRAME_GAP_STEPS,
            "pose frames at ticks {} and {}: a hole or a repeat",
            w[0],
            w[1]
        );
    }
    let rrd_t = *ticks.last().unwrap() as f64 * DT_S;
    let lost_s = csv_t - rrd_t;
    let speed = csv_t / wall_s;
    eprintln!(
        "rrd ({tag}): killed {then_ms} ms after {at_bytes} bytes: {} whole messages ({} bytes of a cut one), \
         {} pose frames up to t = {rrd_t:.2} s; the CSV reached t = {csv_t:.1} s: {lost_s:.2} s of \
         simulated frames lost ({:.0} frames), about {:.3} s of wall time at {speed:.0}x real time",
        f.whole_messages,
        f.tail_bytes,
        ticks.len(),
        lost_s * RERUN_HZ,
        lost_s / speed
    );
    let _ = std::fs::remove_file(&csv);
    let _ = std::fs::remove_file(&rrd);
    lost_s
}

/// Kill -9 at seeded moments of `run --rerun save` (with `--csv`, which says where the run
/// was): the .rrd reads back with rerun's decoder up to its last message written whole, its
/// poses a gapless prefix of the run's frames. A run much faster than real time sends a batch
/// every 4096 frames (136 s simulated at 30 Hz), so that much and what is on its way to the
/// file can be lost: printed, not asserted (it is a matter of timing).
#[test]
fn a_killed_run_leaves_its_rrd_readable_up_to_its_last_batch() {
    let mut m = Moments(SEED ^ 0x0072_7264);
    for i in 0..3 {
        let at_bytes = m.within(1 << 20, 10 << 20);
        let then_ms = m.within(0, 20);
        kill_a_saving_run(&format!("fast-{i}"), &[], at_bytes, then_ms);
    }
}

/// The same at real time (`--realtime`), where the stream sends a batch every half second of
/// wall time: what is lost is then about half a second of frames (printed, not asserted).
#[test]
fn a_killed_real_time_run_leaves_its_rrd_readable_up_to_its_last_batch() {
    let mut m = Moments(SEED ^ 0x7265_616c);
    for i in 0..2 {
        // The meshes and layout first (some 84 kB), then a batch every half second (about
        // 20 kB): from one to six batches in.
        let at_bytes = m.within(112 << 10, 220 << 10);
        let then_ms = m.within(0, 500);
        kill_a_saving_run(&format!("realtime-{i}"), &["--realtime"], at_bytes, then_ms);
    }
}

/// The session the Recorder test records: open water, long, so it is killed mid-run.
const SESSION: &str = "vehicle = \"nps-auv-iii\"\nduration_s = 36000.0\n[initial]\nz_m = 5.0\nu_mps = 0.6\nrpm = 600.0\n";
/// Steps between the operator's changes.
const CHANGE_EVERY_STEPS: u64 = 37;

/// The operator's `k`-th change (k from 0): the rudders to one of nine settings, made live
/// before step `(k + 1) · CHANGE_EVERY_STEPS`.
fn change(s: &Scenario, k: u64) -> CommandSpec {
    let at_s = ((k + 1) * CHANGE_EVERY_STEPS) as f64 * s.spec.dt_s;
    let deg = 5.0 * ((k % 9) as f64 - 4.0);
    CommandSpec::fin_group(&s.model, "rudder", deg, at_s).unwrap()
}

/// Writes `path` as a live session would, a change every [`CHANGE_EVERY_STEPS`] and a mark
/// every 100 steps, printing `recorded K` once change K is written; never returns.
fn record_until_killed(path: &Path) -> ! {
    let s = Scenario::from_toml(Path::new("crash-session.toml"), SESSION).unwrap();
    let mut run = ScenarioRun::new(&s);
    run.run_endlessly();
    let mut writer = RecordingWriter::create(path, &s, &[], 0.0).unwrap();
    let mut out = std::io::stdout().lock();
    let mut k = 0;
    loop {
        let step = run.sim.step_index();
        if step > 0 && step % CHANGE_EVERY_STEPS == 0 {
            let c = change(&s, k);
            let deg = c.fins_deg.values().next().copied().unwrap();
            assert!(run.sim.command_group("rudder", deg.to_radians()));
            writer.record(&c).unwrap();
            writeln!(out, "recorded {k}").unwrap();
            out.flush().unwrap();
            k += 1;
        }
        run.step().unwrap();
        if step % 100 == 0 {
            writer.mark(run.sim.time_s()).unwrap();
        }
    }
}

/// Kill -9 at seeded moments of a session being recorded (this test binary run again as the
/// session, `DYNASIM_CRASH_RECORD` naming the file): the recording is a scenario whose
/// commands are the operator's changes in order, every one reported written before the kill
/// among them, and whose duration reaches the last.
#[test]
fn a_killed_recorder_leaves_a_scenario_up_to_its_last_change() {
    if let Some(path) = std::env::var_os("DYNASIM_CRASH_RECORD") {
        record_until_killed(Path::new(&path));
    }
    let s = Scenario::from_toml(Path::new("crash-session.toml"), SESSION).unwrap();
    let mut m = Moments(SEED ^ 0x7265_636f);
    for i in 0..4 {
        let path = tmp(&format!("recording-{i}.toml"));
        let _ = std::fs::remove_file(&path);
        let after = m.within(1, 400);
        let then_ms = m.within(0, 5);
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                "a_killed_recorder_leaves_a_scenario_up_to_its_last_change",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("DYNASIM_CRASH_RECORD", &path)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
        let mut reported = 0;
        while reported < after {
            let line = lines
                .next()
                .expect("the session reports its changes")
                .unwrap();
            if line.starts_with("recorded ") {
                reported += 1;
            }
        }
        std::thread::sleep(Duration::from_millis(then_ms));
        assert!(child.try_wait().unwrap().is_none(), "the session runs on");
        child.kill().unwrap();
        assert_eq!(child.wait().unwrap().signal(), Some(9));

        let text = std::fs::read_to_string(&path).unwrap();
        let r = Scenario::from_toml(&path, &text)
            .unwrap_or_else(|e| panic!("the recording killed after {after} changes: {e}"));
        let got = &r.spec.commands;
        assert!(
            got.len() as u64 >= reported,
            "{} changes in the file, {reported} reported written",
            got.len()
        );
        for (k, c) in got.iter().enumerate() {
            assert_eq!(*c, change(&s, k as u64), "change {k}");
        }
        let last_s = got.last().unwrap().at_s;
        assert!(
            r.spec.duration_s >= last_s,
            "duration {} s",
            r.spec.duration_s
        );
        eprintln!(
            "recording: killed {then_ms} ms after change {after} was written: {} changes in the file, \
             up to t = {last_s} s; duration_s {} s",
            got.len(),
            r.spec.duration_s
        );
        let _ = std::fs::remove_file(&path);
    }
}

/// TCP sockets listening on `port` in /proc/net/tcp and tcp6: their local addresses as the
/// kernel writes them (`0100007F` is 127.0.0.1, `00000000` any IPv4 address).
fn listening_on(port: u16) -> Vec<String> {
    let mut found = Vec::new();
    for table in ["/proc/net/tcp", "/proc/net/tcp6"] {
        let Ok(text) = std::fs::read_to_string(table) else {
            continue;
        };
        for line in text.lines().skip(1) {
            let f: Vec<&str> = line.split_whitespace().collect();
            let (Some(local), Some(state)) = (f.get(1), f.get(3)) else {
                continue;
            };
            let Some((addr, p)) = local.split_once(':') else {
                continue;
            };
            // 0A: LISTEN.
            if *state == "0A" && u16::from_str_radix(p, 16) == Ok(port) {
                found.push(addr.to_string());
            }
        }
    }
    found
}

/// Two ports free now (the kernel's choice for port 0).
fn free_ports() -> (u16, u16) {
    let a = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let b = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    (
        a.local_addr().unwrap().port(),
        b.local_addr().unwrap().port(),
    )
}

/// `dynasim run --rerun serve` with `bind` (none: the default), lingering; the local
/// addresses its web and gRPC servers listen on.
fn serve_and_look(bind: Option<&str>) -> (Vec<String>, Vec<String>) {
    let (web, grpc) = free_ports();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_dynasim"));
    cmd.args(["run", "--rerun", "serve"])
        .args(["--rerun-web-port", &web.to_string()])
        .args(["--rerun-grpc-port", &grpc.to_string()])
        .args(["--rerun-linger-s", "60"])
        .env_remove("DYNASIM_VEHICLE_PATH")
        .stdout(Stdio::piped())
        .stderr(Stdio::null());
    if let Some(b) = bind {
        cmd.args(["--rerun-bind", b]);
    }
    let mut child = cmd.spawn().unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    // Both servers are up once the run is over and it lingers.
    let serving = lines
        .by_ref()
        .map(Result::unwrap)
        .find(|l| l.starts_with("rerun     serving"))
        .expect("dynasim says it is serving");
    let found = (listening_on(web), listening_on(grpc));
    child.kill().unwrap();
    let _ = child.wait();
    eprintln!("{serving}: web on {:?}, gRPC on {:?}", found.0, found.1);
    found
}

/// The rerun servers listen on 127.0.0.1 alone unless `--rerun-bind` names another address.
#[cfg(target_os = "linux")]
#[test]
fn the_rerun_servers_bind_loopback_unless_told_otherwise() {
    let loopback = vec!["0100007F".to_string()];
    let (web, grpc) = serve_and_look(None);
    assert_eq!(web, loopback, "the web viewer's server, by default");
    assert_eq!(grpc, loopback, "the gRPC server, by default");
    // Told otherwise, they bind where they are told (all IPv4 addresses here).
    let (web, grpc) = serve_and_look(Some("0.0.0.0"));
    assert_eq!(
        web,
        vec!["00000000".to_string()],
        "web with --rerun-bind 0.0.0.0"
    );
    assert_eq!(
        grpc,
        vec!["00000000".to_string()],
        "gRPC with --rerun-bind 0.0.0.0"
    );
}
