//! What the screenshot tests share: golden PNGs in `tests/golden/` compared with a tolerance.
//! A pixel differs when a channel is off by more than the threshold; a picture fails when
//! more than the allowed fraction of its pixels differ. On failure the actual picture and a
//! diff image are written next to the golden (`NAME.actual.png`, `NAME.diff.png`).
//!
//! To update a golden on purpose (an intended change to what it shows), run the test with
//! `DYNASIM_UPDATE_GOLDENS=1`, look at every changed PNG, and say why in the commit message.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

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
    let (n, diff) = compare(&expected, actual, tol.pixel_threshold);
    let total = f64::from(expected.width() * expected.height());
    if n as f64 > tol.max_diff_fraction * total {
        actual.save(&actual_path).unwrap();
        diff.save(&diff_path).unwrap();
        panic!(
            "{name}: {n} pixels ({:.3} %) differ by more than {}/255 (allowed {:.1} %); see {} and {}",
            100.0 * n as f64 / total,
            tol.pixel_threshold,
            100.0 * tol.max_diff_fraction,
            actual_path.display(),
            diff_path.display()
        );
    }
    let _ = std::fs::remove_file(&actual_path);
    let _ = std::fs::remove_file(&diff_path);
}

/// Whether this is CI (`CI=true`), where nothing may be skipped for want of a tool.
pub fn on_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}
