//! Grids above the stated limits are refused from their headers, before their cells are
//! allocated: this test binary counts every allocation and checks that refusing a header that
//! claims a huge grid never asks for more than a megabyte at once.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
// Counting allocations takes a global allocator, which is an unsafe trait: it forwards every
// call to the system allocator unchanged. Nothing else in the project needs unsafe code.
#![allow(unsafe_code)]

use dynasim_world::esri::{self, MAX_CELLS, MAX_FILE_BYTES};
use dynasim_world::{geotiff, ElevationGrid, Terrain};
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, noting the largest single allocation since the last reset.
struct Largest;

static LARGEST: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Largest {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Largest = Largest;

const MEGABYTE: usize = 1 << 20;

/// `f`'s error, and the largest single allocation it made (bytes).
fn refused<T: std::fmt::Debug>(f: impl FnOnce() -> Result<T, esri::GridError>) -> (String, usize) {
    LARGEST.store(0, Ordering::Relaxed);
    let e = f().expect_err("refused");
    (e.to_string(), LARGEST.load(Ordering::Relaxed))
}

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("dynasim-limits-{}-{name}", std::process::id()))
}

/// A small GeoTIFF whose ImageWidth and ImageLength tags are then set to `width` × `height`
/// (or 65535 where the encoder wrote them as 16-bit values), its one strip as tall as the
/// image.
fn geotiff_claiming(path: &Path, width: u32, height: u32) {
    let g = ElevationGrid {
        ncols: 3,
        nrows: 2,
        cell_m: 10.0,
        x0_m: 0.0,
        y0_m: 0.0,
        elevation_m: vec![-1.0; 6],
    };
    geotiff::write(path, &g).unwrap();
    let mut bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..4], b"II*\0", "a little-endian TIFF");
    let u16_at = |b: &[u8], i: usize| u16::from_le_bytes([b[i], b[i + 1]]);
    let ifd = u32::from_le_bytes(bytes[4..8].try_into().unwrap()) as usize;
    let entries = u16_at(&bytes, ifd) as usize;
    let mut patched = 0;
    for k in 0..entries {
        let e = ifd + 2 + 12 * k;
        let (tag, kind) = (u16_at(&bytes, e), u16_at(&bytes, e + 2));
        let value = match tag {
            256 => width,
            257 | 278 => height,
            _ => continue,
        };
        match kind {
            3 => bytes[e + 8..e + 10].copy_from_slice(&(value.min(65535) as u16).to_le_bytes()),
            4 => bytes[e + 8..e + 12].copy_from_slice(&value.to_le_bytes()),
            other => panic!("dimension tag of type {other}"),
        }
        patched += 1;
    }
    assert_eq!(patched, 3);
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn grids_above_the_limits_are_refused_from_their_headers_without_allocating_them() {
    assert_eq!(MAX_CELLS, 25_000_000);
    let header = |ncols: u64, nrows: u64| {
        format!("ncols {ncols}\nnrows {nrows}\nxllcorner 0\nyllcorner 0\ncellsize 10\n1 2 3\n")
    };
    // 10^12 cells: past the per-axis limit.
    let (e, largest) =
        refused(|| esri::parse(Path::new("huge.asc"), &header(1_000_000, 1_000_000)));
    assert_eq!(
        e,
        "huge.asc:1: `ncols` = 1000000: expected a whole number from 2 to 65536"
    );
    assert!(largest < MEGABYTE, "allocated {largest} bytes");
    // 10^8 cells, each axis allowed: past the cell limit.
    let (e, largest) = refused(|| esri::parse(Path::new("big.asc"), &header(10_000, 10_000)));
    assert_eq!(
        e,
        "big.asc:1: 10000 × 10000 = 100000000 cells is more than the 25000000 a grid may have"
    );
    assert!(largest < MEGABYTE, "allocated {largest} bytes");
    // At the limit but with a file far too short to hold it: refused before the 200 MB of
    // cells is allocated.
    let (e, largest) = refused(|| esri::parse(Path::new("short.asc"), &header(5000, 5000)));
    assert!(
        e.starts_with("short.asc:0: 5000 × 5000 cells need at least 49999999 bytes of values"),
        "{e}"
    );
    assert!(largest < MEGABYTE, "allocated {largest} bytes");

    // A file over 1 GiB is refused before it is read (a sparse file: no disk is used).
    let path = temp("sparse.asc");
    std::fs::File::create(&path)
        .unwrap()
        .set_len(MAX_FILE_BYTES + 1)
        .unwrap();
    let (e, largest) = refused(|| Terrain::load(path.to_str().unwrap()));
    assert!(
        e.ends_with(&format!(
            ":0: cannot read: {} bytes (1 GiB) is more than the 1073741824 bytes (1 GiB) an \
             elevation grid file may have",
            MAX_FILE_BYTES + 1
        )),
        "{e}"
    );
    assert!(largest < MEGABYTE, "allocated {largest} bytes");
    let _ = std::fs::remove_file(&path);

    // A GeoTIFF whose header claims 10^12 pixels.
    let path = temp("huge.tif");
    geotiff_claiming(&path, 1_000_000, 1_000_000);
    let (e, largest) = refused(|| Terrain::load(path.to_str().unwrap()));
    assert!(
        e.contains(
            "pixels: expected at least 2 × 2 and at most the 25000000 cells a grid may have"
        ),
        "{e}"
    );
    assert!(largest < MEGABYTE, "allocated {largest} bytes");
    let _ = std::fs::remove_file(&path);
}

/// Grid files that are not regular files: `/dev/zero` (its size reads as 0, and it would be
/// read until memory ran out), a FIFO nobody writes to (opening it would block), a directory,
/// a `.tif` link to a device. Each refused at once, naming what it is, allocating nothing large.
#[test]
fn grid_paths_that_are_not_regular_files_are_refused_without_reading() {
    let fifo = temp("grid.asc");
    let _ = std::fs::remove_file(&fifo);
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let tif = temp("zero.tif");
    let _ = std::fs::remove_file(&tif);
    std::os::unix::fs::symlink("/dev/zero", &tif).unwrap();
    let dir = temp("dir.asc");
    std::fs::create_dir_all(&dir).unwrap();
    for (path, what) in [
        (PathBuf::from("/dev/zero"), "a character device"),
        (fifo.clone(), "a FIFO"),
        (dir.clone(), "a directory"),
    ] {
        let (e, largest) = refused(|| esri::read(&path));
        assert!(
            e.contains(":0: cannot read: it is ") && e.contains(what),
            "{e}"
        );
        assert!(largest < MEGABYTE, "allocated {largest} bytes");
    }
    let (e, largest) = refused(|| geotiff::read(&tif));
    assert!(e.contains("cannot read: it is a character device"), "{e}");
    assert!(largest < MEGABYTE, "allocated {largest} bytes");
    let _ = std::fs::remove_file(&fifo);
    let _ = std::fs::remove_file(&tif);
    let _ = std::fs::remove_dir(&dir);
}
