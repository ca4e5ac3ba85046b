//! The window for real: the binary opens a window on a virtual X display (Xvfb) with Mesa's
//! software rasterizer, plays a scripted operator session (`tests/data/window-session.toml`),
//! writes its last presented frame (`--screenshot`), and while it lingers a capture of the X
//! display itself (ImageMagick's `import -window root`) proves the frame reached the screen.
//! Both pictures are compared with goldens in `tests/golden/` (the status line, which shows
//! wall-clock figures, masked). Needs `Xvfb`, `import` and a Vulkan or GL adapter: skipped
//! without them on a developer box, a failure on CI (`CI=true`).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{check_golden, on_ci, Picture, Tolerance};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The window's size.
const SIZE: (u32, u32) = (1280, 720);
/// The virtual screen's: bigger than the window, whose corner is at the screen's, so that the
/// pointer (which Xvfb puts in the middle of the screen) is off the window and shows no
/// tooltip.
const SCREEN: (u32, u32) = (2800, 1600);
/// Rows at the bottom holding the status line (wall-clock frame rate and real-time factor).
const STATUS_ROWS: u32 = 30;
/// The window goldens: text and thin lines of the panels, so a tight per-pixel threshold and a
/// small allowance. Moving a panel, changing a label or a reading changes far more pixels.
const WINDOW: Tolerance = Tolerance {
    pixel_threshold: 24,
    max_diff_fraction: 0.002,
};

/// A virtual X display, stopped when dropped.
struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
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

/// Starts Xvfb on the first free display from :91, or says why not.
fn xvfb() -> Result<Xvfb, String> {
    for tool in ["Xvfb", "import"] {
        if !have(tool) {
            return Err(format!(
                "`{tool}` not found (apt-get install xvfb imagemagick)"
            ));
        }
    }
    for n in 91..110 {
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
        if socket.exists() || Path::new(&format!("/tmp/.X{n}-lock")).exists() {
            continue;
        }
        let screen = format!("{}x{}x24", SCREEN.0, SCREEN.1);
        let child = Command::new("Xvfb")
            .args([
                &format!(":{n}"),
                "-screen",
                "0",
                &screen,
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| format!("Xvfb: {e}"))?;
        let x = Xvfb {
            child,
            display: format!(":{n}"),
        };
        let t0 = Instant::now();
        while !socket.exists() {
            if t0.elapsed() > Duration::from_secs(20) {
                return Err(format!("Xvfb :{n} did not start within 20 s"));
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        return Ok(x);
    }
    Err("no free X display between :91 and :109".into())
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

#[test]
fn a_scripted_session_presents_its_frames_in_a_real_window() {
    let x = match xvfb() {
        Ok(x) => x,
        Err(e) if on_ci() => panic!("CI=true and no virtual display: {e}"),
        Err(e) => {
            eprintln!("skipped: {e}");
            return;
        }
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("dynasim-window-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let shot = out.join("window.png");
    let mut child = Command::new(env!("CARGO_BIN_EXE_dynasim"))
        .args(["window", "--script"])
        .arg(root.join("tests/data/window-session.toml"))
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
        assert!(
            !on_ci(),
            "the window never ended its session ({status}); on CI it must open"
        );
        eprintln!("skipped: the window did not open here ({status})");
        return;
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
    // The screen shows the presented frame: the window sits at the display's corner.
    let (n, _) = common::compare(&masked(window.clone()), &masked(screen.clone()), 24);
    assert!(
        (n as f64) < 0.01 * f64::from(SIZE.0 * SIZE.1),
        "the X display differs from the frame written in {n} pixels"
    );
    check_golden("window-session", &masked(window), WINDOW);
    check_golden("window-screen", &masked(screen), WINDOW);
    let _ = std::fs::remove_dir_all(&out);
}
