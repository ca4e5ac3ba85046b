//! The window for real: the binary opens a window on a virtual X display (Xvfb) with Mesa's
//! software rasterizer, plays a scripted operator session (`tests/data/window-session.toml`),
//! writes its last presented frame (`--screenshot`), and while it lingers a capture of the X
//! display itself (ImageMagick's `import -window root`) proves the frame reached the screen.
//! Both pictures are compared with goldens in `tests/golden/` (the status line, which shows
//! wall-clock figures, masked). Needs `Xvfb`, `import` and a Vulkan or GL adapter: without them
//! the test skips (a `SKIPPED:` line, counted by `.ci/run`, which fails on any skip), and on CI
//! (`CI=true`) it fails.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{check_golden, Picture, Tolerance};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};

/// The window's size.
const SIZE: (u32, u32) = (1280, 720);
/// The virtual screen's: bigger than the window, whose corner is at the screen's, so that the
/// pointer (which Xvfb puts in the middle of the screen) is off the window and shows no
/// tooltip.
const SCREEN: (u32, u32) = (2800, 1600);
/// Rows at the bottom holding the status line (wall-clock frame rate and real-time factor).
const STATUS_ROWS: u32 = 30;
/// The window goldens: 0.02 % (184 px) of the window may be off by more than 24/255. They
/// hold the 3-D view and the panels' layout: another rudder setting changes some 2 700 px
/// (`a_different_rudder_setting_fails_the_window_goldens`); lavapipe against llvmpipe
/// (`WGPU_BACKEND=gl`) differ in 4. One reading's text is 80–130 px (the heading's "93.8°"
/// is 118), under the allowance: the panels' text is held pixel for pixel by dynasim-ui's
/// snapshots (`app/ui/tests/snapshots.rs`, `panels.rs`; egui_kittest allows no pixel off).
const WINDOW: Tolerance = Tolerance {
    pixel_threshold: 24,
    max_diff_fraction: 0.0002,
};

/// A virtual X display, stopped when dropped.
struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    /// SIGTERM, so that Xvfb removes its lock file and socket (after a SIGKILL they stay, and
    /// the display number looks taken to whatever starts next).
    fn drop(&mut self) {
        let terminated = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .is_ok_and(|s| s.success());
        if !terminated {
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
    }
}

fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Starts Xvfb on a free display of its choosing (`-displayfd`: it skips displays in use,
/// clears stale locks, and writes the number once it accepts connections), or says why not.
fn xvfb() -> Result<Xvfb, String> {
    for tool in ["Xvfb", "import"] {
        if !have(tool) {
            return Err(format!(
                "`{tool}` not found (apt-get install xvfb imagemagick)"
            ));
        }
    }
    let screen = format!("{}x{}x24", SCREEN.0, SCREEN.1);
    let mut child = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            &screen,
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| format!("Xvfb: {e}"))?;
    let mut number = String::new();
    let read = BufReader::new(child.stdout.take().unwrap()).read_line(&mut number);
    let number = number.trim().to_string();
    let x = Xvfb {
        child,
        display: format!(":{number}"),
    };
    match read {
        Ok(_) if !number.is_empty() && number.bytes().all(|b| b.is_ascii_digit()) => Ok(x),
        _ => Err(format!("Xvfb did not start (it wrote {number:?})")),
    }
}

/// The status line's rows blacked out (they show wall-clock figures).
fn masked(mut p: Picture) -> Picture {
    let h = p.height();
    for y in h.saturating_sub(STATUS_ROWS)..h {
        for x in 0..p.width() {
            p.put_pixel(x, y, image::Rgba([0, 0, 0, 255]));
        }
    }
    p
}

/// The frame a session left (`--screenshot`) and what the X display showed of it, each with
/// the status line masked.
struct Session {
    window: Picture,
    screen: Picture,
}

/// One session at a time: two windows rendering at once would only slow each other.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// The turn to use a virtual display (held until dropped) and the display, or `None` (a skip,
/// a failure on CI) where there is none.
fn display() -> Option<(std::sync::MutexGuard<'static, ()>, Xvfb)> {
    let one = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    match xvfb() {
        Ok(x) => Some((one, x)),
        Err(e) => {
            common::skip(&format!("no virtual display: {e}"));
            None
        }
    }
}

/// Plays `script` in a real window for 12 simulated seconds; `None` (a skip) without a
/// virtual display or where the window does not open; on CI both are failures.
fn session(script: &Path, tag: &str) -> Option<Session> {
    let (_one, x) = display()?;
    let out = std::env::temp_dir().join(format!("dynasim-window-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let shot = out.join("window.png");
    let mut child = Command::new(env!("CARGO_BIN_EXE_dynasim"))
        .args(["window", "--script"])
        .arg(script)
        .args([
            "--exit-after",
            "12",
            "--size",
            &format!("{}x{}", SIZE.0, SIZE.1),
        ])
        .args(["--linger-s", "30", "--screenshot"])
        .arg(&shot)
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the session's end (the window then lingers on its last frame).
    let stdout = child.stdout.take().unwrap();
    let mut lines = BufReader::new(stdout).lines();
    let mut ended = None;
    for line in lines.by_ref() {
        let line = line.unwrap();
        eprintln!("dynasim: {line}");
        if line.starts_with("ended") {
            ended = Some(line);
            break;
        }
    }
    let Some(ended) = ended else {
        let status = child.wait().unwrap();
        common::skip(&format!(
            "the window never ended its session ({status}): it did not open here"
        ));
        return None;
    };
    assert!(ended.contains("t = 12.00 s"), "{ended}");
    // What the X server shows, while the window lingers.
    let capture = out.join("root.png");
    let status = Command::new("import")
        .args(["-display", &x.display, "-window", "root"])
        .arg(&capture)
        .status()
        .unwrap();
    assert!(status.success(), "import -window root failed");
    let _ = child.kill();
    let _ = child.wait();

    let window = image::open(&shot).unwrap().to_rgba8();
    assert_eq!(window.dimensions(), SIZE);
    let screen = image::open(&capture).unwrap().to_rgba8();
    assert_eq!(screen.dimensions(), SCREEN);
    let screen = image::imageops::crop_imm(&screen, 0, 0, SIZE.0, SIZE.1).to_image();
    let _ = std::fs::remove_dir_all(&out);
    Some(Session {
        window: masked(window),
        screen: masked(screen),
    })
}

#[test]
fn a_scripted_session_presents_its_frames_in_a_real_window() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let Some(s) = session(&root.join("tests/data/window-session.toml"), "golden") else {
        return;
    };
    // The screen shows the presented frame: the window sits at the display's corner.
    let (n, _) = common::compare(&s.window, &s.screen, 24);
    assert!(
        (n as f64) < 0.01 * f64::from(SIZE.0 * SIZE.1),
        "the X display differs from the frame written in {n} pixels"
    );
    check_golden("window-session", &s.window, WINDOW);
    check_golden("window-screen", &s.screen, WINDOW);
}

/// The window goldens see the session: the same session with the stern rudders set to 10°
/// instead of 15° (the vehicle turns less: another heading, other sonar ranges and charts, the
/// pool seen from another side) fails both. The figures are printed.
#[test]
fn a_different_rudder_setting_fails_the_window_goldens() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("tests/data/window-session.toml")).unwrap();
    let from = "set = \"Upper rudders\"\nvalue = 15.0";
    assert_eq!(
        text.matches(from).count(),
        1,
        "the session sets the rudders once"
    );
    let script = std::env::temp_dir().join(format!(
        "dynasim-window-{}-rudder-10.toml",
        std::process::id()
    ));
    std::fs::write(
        &script,
        text.replace(from, "set = \"Upper rudders\"\nvalue = 10.0"),
    )
    .unwrap();
    let Some(s) = session(&script, "rudder-10") else {
        return;
    };
    let _ = std::fs::remove_file(&script);
    let allowed = WINDOW.max_diff_fraction * f64::from(SIZE.0 * SIZE.1);
    for (name, p) in [("window-session", &s.window), ("window-screen", &s.screen)] {
        let g = image::open(common::golden_dir().join(format!("{name}.png")))
            .unwrap()
            .to_rgba8();
        let n = common::compare(&g, p, WINDOW.pixel_threshold).0;
        eprintln!(
            "{name}: stern rudders at 10° instead of 15°: {n} pixels differ (allowed {allowed:.0})"
        );
        assert!(
            common::differs_beyond(&g, p, WINDOW),
            "{name}: the rudders at 10° must fail the golden ({n} pixels differ, allowed {allowed:.0})"
        );
    }
}

/// Hostile inputs in a real window: a screenshot to a full device is an error naming the file
/// and the cause (it said "the image format could not be determined"), and a session given
/// `--exit-after` whose run the step guard stops ends there with the guard's error (it stayed
/// open for ever, its simulated time stopped short of the end). Each under `timeout`.
#[test]
fn a_window_session_ends_in_an_error_when_its_screenshot_or_its_run_fails() {
    let Some((_one, x)) = display() else {
        return;
    };
    let diverging = std::env::temp_dir().join(format!(
        "dynasim-window-{}-diverging.toml",
        std::process::id()
    ));
    std::fs::write(
        &diverging,
        "vehicle = \"nps-auv-iii\"\nterrain = \"pool\"\nduration_s = 60.0\n[initial]\nz_m = 1.0\n\
         u_mps = 1.0\n[[commands]]\nat_s = 0.0\ncoefficients = { 'hydro.X.\"u*|u|\"' = 0.05 }\n",
    )
    .unwrap();
    let run = |args: &[&str]| {
        let out = Command::new("timeout")
            .arg("120")
            .arg(env!("CARGO_BIN_EXE_dynasim"))
            .args(["window", "--size", "640x360", "--warp", "20"])
            .args(args)
            .env("DISPLAY", &x.display)
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&out.stderr).into_owned();
        assert_ne!(out.status.code(), Some(124), "{args:?} hung: {e}");
        (out.status, e)
    };
    let (status, e) = run(&["--exit-after", "1", "--screenshot", "/dev/full"]);
    if e.contains("the window cannot open") {
        common::skip(&format!("the window did not open here: {e}"));
        return;
    }
    assert!(!status.success(), "{e}");
    assert!(
        e.contains("/dev/full: cannot write the screenshot") && e.contains("No space left"),
        "{e}"
    );
    let (status, e) = run(&[diverging.to_str().unwrap(), "--exit-after", "50"]);
    assert!(!status.success(), "{e}");
    assert!(
        e.contains("the run stopped") && e.contains("before --exit-after's 50 s"),
        "{e}"
    );
    let _ = std::fs::remove_file(&diverging);
}

/// `dynasim window --log`: a measured run read into the session draws its track in magenta
/// beside the trail (none without it), and a bad log is one line before any window opens.
#[test]
fn a_log_read_into_the_window_draws_its_track_in_magenta() {
    let Some((_one, x)) = display() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("dynasim-window-{}-log", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The session: the NPS AUV turning one way, then the other. The "measured" run: the same
    // commands flown with half its yaw damping (a tighter S).
    let session = "vehicle = \"nps-auv\"\nduration_s = 120.0\ndt_s = 0.02\n[initial]\nz_m = 10.0\n\
                   u_mps = 1.5\nrpm = 1200.0\n[[commands]]\nat_s = 5.0\nrudder_deg = 10.0\n\
                   [[commands]]\nat_s = 60.0\nrudder_deg = -10.0\n";
    let measured = session.replace(
        "[[commands]]\nat_s = 5.0",
        "[[commands]]\nat_s = 0.0\ncoefficients = { 'hydro.N.\"u*r\"' = -0.008 }\n[[commands]]\nat_s = 5.0",
    );
    let (scenario, source, log) = (
        dir.join("turn.toml"),
        dir.join("measured.toml"),
        dir.join("measured.csv"),
    );
    std::fs::write(&scenario, session).unwrap();
    std::fs::write(&source, measured).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dynasim"))
        .arg("run")
        .arg(&source)
        .arg("--csv")
        .arg(&log)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let shot = |with_log: bool, name: &str| {
        let png = dir.join(name);
        let mut cmd = Command::new("timeout");
        cmd.arg("120")
            .arg(env!("CARGO_BIN_EXE_dynasim"))
            .arg("window")
            .arg(&scenario)
            .args([
                "--size",
                "800x500",
                "--warp",
                "20",
                "--exit-after",
                "30",
                "--screenshot",
            ])
            .arg(&png)
            .env("DISPLAY", &x.display)
            .env_remove("WAYLAND_DISPLAY");
        if with_log {
            cmd.arg("--log").arg(&log);
        }
        let out = cmd.output().unwrap();
        let e = String::from_utf8_lossy(&out.stderr).into_owned();
        (out.status.success(), e, png)
    };
    let (ok, e, with) = shot(true, "with.png");
    if e.contains("the window cannot open") {
        common::skip(&format!("the window did not open here: {e}"));
        return;
    }
    assert!(ok, "{e}");
    let (ok, e, without) = shot(false, "without.png");
    assert!(ok, "{e}");
    // Pixels of the track's colour: red and blue well above green (REFERENCE_RGB through the
    // water's haze comes out near (167, 136, 186); the water, the yellow trail and the cyan
    // ghost all have green above red or blue).
    let magenta = |p: &Path| {
        let img = image::open(p).unwrap().to_rgb8();
        img.pixels()
            .filter(|q| {
                let [r, g, b] = q.0.map(i32::from);
                r >= g + 20 && b >= g + 30
            })
            .count()
    };
    let (m_with, m_without) = (magenta(&with), magenta(&without));
    assert!(
        m_with > 300 && m_without < 20,
        "magenta pixels: {m_with} with the log, {m_without} without"
    );
    // A log of another vehicle: one line naming the column, and no window.
    let remus = dir.join("remus.toml");
    std::fs::write(&remus, session.replace("nps-auv", "remus100")).unwrap();
    let out = Command::new("timeout")
        .arg("60")
        .arg(env!("CARGO_BIN_EXE_dynasim"))
        .arg("window")
        .arg(&remus)
        .arg("--log")
        .arg(&log)
        .env("DISPLAY", &x.display)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(
        e.contains("measured.csv") && e.contains("no such column"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
