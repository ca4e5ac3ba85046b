//! What the screenshot tests share: golden PNGs in `tests/golden/` compared with a tolerance.
//! A pixel differs when a channel is off by more than the threshold; a picture fails when
//! more than the allowed fraction of its pixels differ. On failure the actual picture and a
//! diff image are written next to the golden (`NAME.actual.png`, `NAME.diff.png`).
//!
//! To update a golden on purpose (an intended change to what it shows), run the test with
//! `DYNASIM_UPDATE_GOLDENS=1`, look at every changed PNG, and say why in the commit message.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

mod skip;
#[allow(unused_imports)]
pub use skip::{on_ci, skip, skip_line, skip_log, SKIP_PREFIX};

/// Runs the `dynasim` binary with `args` (no user vehicle directory) and waits for it.
pub fn dynasim(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_dynasim"))
        .args(args)
        .env_remove("DYNASIM_VEHICLE_PATH")
        .output()
        .expect("runs")
}

/// Output bytes as text.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// An RGBA picture.
pub type Picture = image::RgbaImage;

/// How different two pictures may be.
#[derive(Debug, Clone, Copy)]
pub struct Tolerance {
    /// A channel off by more than this (of 255) makes a pixel differ.
    pub pixel_threshold: u8,
    /// More than this fraction of differing pixels fails a picture.
    pub max_diff_fraction: f64,
}

/// The tolerance of the scene goldens.
pub const SCENE: Tolerance = Tolerance {
    pixel_threshold: 24,
    max_diff_fraction: 0.002,
};

pub fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Pixels differing beyond `threshold`, and a diff image (differences in red over a faded copy
/// of the expected picture).
pub fn compare(expected: &Picture, actual: &Picture, threshold: u8) -> (usize, Picture) {
    let mut diff = Picture::new(expected.width(), expected.height());
    let mut n = 0;
    for (x, y, e) in expected.enumerate_pixels() {
        let a = actual.get_pixel(x, y);
        let off =
            e.0.iter()
                .zip(a.0.iter())
                .take(3)
                .any(|(p, q)| p.abs_diff(*q) > threshold);
        let fade = |c: u8| 128 + c / 2;
        diff.put_pixel(
            x,
            y,
            if off {
                n += 1;
                image::Rgba([255, 0, 0, 255])
            } else {
                image::Rgba([fade(e[0]), fade(e[1]), fade(e[2]), 255])
            },
        );
    }
    (n, diff)
}

/// A rectangle of a picture (pixels): columns `x0..x1`, rows `y0..y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Region {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl Region {
    /// The part of `p` inside.
    pub fn crop(&self, p: &Picture) -> Picture {
        image::imageops::crop_imm(p, self.x0, self.y0, self.x1 - self.x0, self.y1 - self.y0)
            .to_image()
    }

    /// Pixels inside.
    pub fn pixels(&self) -> u32 {
        (self.x1 - self.x0) * (self.y1 - self.y0)
    }
}

/// Whether `actual` differs from `expected` inside `region` beyond `tol` (its fraction is of
/// the region's pixels).
pub fn differs_beyond_in(
    expected: &Picture,
    actual: &Picture,
    region: Region,
    tol: Tolerance,
) -> bool {
    expected.dimensions() != actual.dimensions()
        || differs_beyond(&region.crop(expected), &region.crop(actual), tol)
}

/// Whether `actual` differs from `expected` beyond `tol`.
pub fn differs_beyond(expected: &Picture, actual: &Picture, tol: Tolerance) -> bool {
    if expected.dimensions() != actual.dimensions() {
        return true;
    }
    let (n, _) = compare(expected, actual, tol.pixel_threshold);
    n as f64 > tol.max_diff_fraction * f64::from(expected.width() * expected.height())
}

/// Checks `actual` against the golden `name`.png within `tol` (writing it when asked to
/// update).
pub fn check_golden(name: &str, actual: &Picture, tol: Tolerance) {
    check_golden_in(name, actual, None, tol);
}

/// Checks the part of `actual` inside `region` against the same part of the golden
/// `name`.png within `tol`, a fraction of the region's pixels (nothing when asked to update:
/// [`check_golden`] writes the whole picture).
pub fn check_golden_region(name: &str, actual: &Picture, region: Region, tol: Tolerance) {
    if std::env::var_os("DYNASIM_UPDATE_GOLDENS").is_none() {
        check_golden_in(name, actual, Some(region), tol);
    }
}

fn check_golden_in(name: &str, actual: &Picture, region: Option<Region>, tol: Tolerance) {
    let dir = golden_dir();
    let golden = dir.join(format!("{name}.png"));
    let actual_path = dir.join(format!("{name}.actual.png"));
    let diff_path = dir.join(format!("{name}.diff.png"));
    if std::env::var_os("DYNASIM_UPDATE_GOLDENS").is_some() {
        actual.save(&golden).unwrap();
        eprintln!("updated {}", golden.display());
        return;
    }
    let expected = match image::open(&golden) {
        Ok(i) => i.to_rgba8(),
        Err(e) => {
            actual.save(&actual_path).unwrap();
            panic!(
                "{}: {e}; the picture is in {} (DYNASIM_UPDATE_GOLDENS=1 makes it the golden)",
                golden.display(),
                actual_path.display()
            );
        }
    };
    assert_eq!(
        expected.dimensions(),
        actual.dimensions(),
        "{name}: size changed"
    );
    let (n, diff) = match region {
        None => compare(&expected, actual, tol.pixel_threshold),
        Some(r) => {
            let (n, _) = compare(&r.crop(&expected), &r.crop(actual), tol.pixel_threshold);
            (n, compare(&expected, actual, tol.pixel_threshold).1)
        }
    };
    let (what, total) = match region {
        None => (
            "the picture".to_string(),
            f64::from(expected.width() * expected.height()),
        ),
        Some(r) => (
            format!(
                "the box x {}..{}, y {}..{} round the vehicle",
                r.x0, r.x1, r.y0, r.y1
            ),
            f64::from(r.pixels()),
        ),
    };
    eprintln!(
        "{name}: {n} pixels of {what} differ by more than {}/255 (allowed {:.0})",
        tol.pixel_threshold,
        tol.max_diff_fraction * total
    );
    if n as f64 > tol.max_diff_fraction * total {
        actual.save(&actual_path).unwrap();
        diff.save(&diff_path).unwrap();
        panic!(
            "{name}: {n} pixels ({:.3} %) of {what} differ by more than {}/255 (allowed {:.2} %); see {} and {}",
            100.0 * n as f64 / total,
            tol.pixel_threshold,
            100.0 * tol.max_diff_fraction,
            actual_path.display(),
            diff_path.display()
        );
    }
    if region.is_none() {
        let _ = std::fs::remove_file(&actual_path);
        let _ = std::fs::remove_file(&diff_path);
    }
}
