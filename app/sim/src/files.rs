//! Reading input files within bounds. Every reader of the project (scenarios, vehicles,
//! studies, scripts, plans, grids, a sweep's tables) goes through here, so each input:
//!
//! - is a regular file, or a link to one: a FIFO would block the reader for ever, a device
//!   such as `/dev/zero` would be read until memory runs out (its size reads as 0), a
//!   directory cannot be read; each is refused, named, before it is opened;
//! - has at most the bytes its kind may have, checked from its size before it is read and
//!   again while reading (a file that grows, or lies about its size, is cut off at the limit
//!   and refused), so no input makes the process ask for more memory than its cap;
//! - is text where text is expected: bytes that are not UTF-8 are refused with their offset.

use std::fmt;
use std::io::Read;
use std::path::Path;

/// The most bytes a TOML input (scenario, vehicle, study, operator script, plan, recording)
/// may have: 32 MiB, some hundred times the largest the project writes (a recording of an
/// hour's live session), and a size the TOML parser turns into well under a gigabyte.
pub const MAX_TOML_BYTES: u64 = 32 << 20;

/// Why an input file could not be read. Shown after the file's name: `FILE: cannot read: ...`.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The operating system refused (no such file, no permission, ...).
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// Not a regular file.
    #[error("it is {0}, not a regular file; give a file")]
    NotAFile(&'static str),
    /// More bytes than its kind may have.
    #[error("{} is more than the {} {what} may have", Bytes(*bytes), Bytes(*limit))]
    TooLarge {
        /// Its size (or, for a file that grew while read, what was read: more than the limit).
        bytes: u64,
        /// The limit.
        limit: u64,
        /// What kind of input, with its article ("a scenario or vehicle file").
        what: &'static str,
    },
    /// Text expected, other bytes found.
    #[error("not UTF-8 text (byte {offset} is not part of a UTF-8 character)")]
    NotText {
        /// Offset of the first bad byte.
        offset: usize,
    },
}

/// A byte count as people read it: `33554432 bytes (32 MiB)`.
struct Bytes(u64);

impl fmt::Display for Bytes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let b = self.0;
        let (v, unit) = if b >= 1 << 30 {
            (b as f64 / (1u64 << 30) as f64, "GiB")
        } else if b >= 1 << 20 {
            (b as f64 / (1u64 << 20) as f64, "MiB")
        } else if b >= 1 << 10 {
            (b as f64 / 1024.0, "KiB")
        } else {
            return write!(f, "{b} bytes");
        };
        write!(f, "{b} bytes ({v:.0} {unit})")
    }
}

/// What `path` is when it is not a regular file (following links), or `None` for a regular file.
fn not_regular(meta: &std::fs::Metadata) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_file() {
        None
    } else if t.is_dir() {
        Some("a directory")
    } else if t.is_fifo() {
        Some("a FIFO (named pipe)")
    } else if t.is_char_device() {
        Some("a character device")
    } else if t.is_block_device() {
        Some("a block device")
    } else if t.is_socket() {
        Some("a socket")
    } else {
        Some("not a file")
    }
}

/// Opens `path` for reading if it is a regular file of at most `limit` bytes; the reader it
/// returns stops one byte past the limit, so a file that grows is caught by [`read_all`].
pub fn open_bounded(
    path: &Path,
    limit: u64,
    what: &'static str,
) -> Result<std::io::Take<std::fs::File>, FileError> {
    Ok(open_regular(path, limit, what)?.take(limit + 1))
}

/// Opens `path` if it is a regular file of at most `limit` bytes when opened (for a reader that
/// seeks, as a TIFF decoder does; [`open_bounded`] also bounds what is read).
pub fn open_regular(
    path: &Path,
    limit: u64,
    what: &'static str,
) -> Result<std::fs::File, FileError> {
    // The type is looked at before the file is opened: opening a FIFO blocks.
    let meta = std::fs::metadata(path)?;
    if let Some(kind) = not_regular(&meta) {
        return Err(FileError::NotAFile(kind));
    }
    if meta.len() > limit {
        return Err(FileError::TooLarge {
            bytes: meta.len(),
            limit,
            what,
        });
    }
    let file = std::fs::File::open(path)?;
    // Opened by name again: make sure it is still what was looked at.
    if let Some(kind) = not_regular(&file.metadata()?) {
        return Err(FileError::NotAFile(kind));
    }
    Ok(file)
}

/// Every byte of `reader` up to `limit`; refused, once one byte more has been read, if longer.
pub fn read_all(reader: impl Read, limit: u64, what: &'static str) -> Result<Vec<u8>, FileError> {
    let mut bytes = Vec::new();
    reader.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(FileError::TooLarge {
            bytes: bytes.len() as u64,
            limit,
            what,
        });
    }
    Ok(bytes)
}

/// The text of `path`, a regular file of at most `limit` bytes of UTF-8; `what` names its kind
/// in the error ("a scenario or vehicle file").
pub fn read_text(path: &Path, limit: u64, what: &'static str) -> Result<String, FileError> {
    let bytes = read_all(open_bounded(path, limit, what)?, limit, what)?;
    String::from_utf8(bytes).map_err(|e| FileError::NotText {
        offset: e.utf8_error().valid_up_to(),
    })
}

/// The text of a TOML input at `path` ([`MAX_TOML_BYTES`]).
pub fn read_toml_text(path: &Path) -> Result<String, FileError> {
    read_text(
        path,
        MAX_TOML_BYTES,
        "a TOML input (scenario, vehicle, study, script or plan)",
    )
}

/// Whether `a` and `b` name the same existing file (the same device and inode: through links,
/// `..` and other spellings alike).
pub fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("dynasim-files-{}-{name}", std::process::id()))
    }

    #[test]
    fn devices_directories_and_fifos_are_refused_without_reading_or_blocking() {
        let e = read_toml_text(Path::new("/dev/zero"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "it is a character device, not a regular file; give a file"
        );
        let e = read_toml_text(&std::env::temp_dir())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("it is a directory"), "{e}");
        let fifo = tmp("fifo");
        let _ = std::fs::remove_file(&fifo);
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        // Nothing writes to it: reading it would block this test for ever.
        let e = read_toml_text(&fifo).unwrap_err().to_string();
        let _ = std::fs::remove_file(&fifo);
        assert!(e.starts_with("it is a FIFO"), "{e}");
    }

    #[test]
    fn a_link_to_a_device_is_the_device() {
        let link = tmp("link");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        let e = read_toml_text(&link).unwrap_err().to_string();
        let _ = std::fs::remove_file(&link);
        assert!(e.starts_with("it is a character device"), "{e}");
    }

    #[test]
    fn a_huge_sparse_file_is_refused_from_its_size_before_it_is_read() {
        let big = tmp("sparse.toml");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(2 << 30).unwrap();
        let e = read_toml_text(&big).unwrap_err().to_string();
        let _ = std::fs::remove_file(&big);
        assert_eq!(
            e,
            "2147483648 bytes (2 GiB) is more than the 33554432 bytes (32 MiB) a TOML input \
             (scenario, vehicle, study, script or plan) may have"
        );
    }

    #[test]
    fn a_reader_longer_than_its_limit_is_cut_and_refused() {
        let e = read_all(std::io::repeat(b'a').take(1000), 100, "a test input")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "101 bytes is more than the 100 bytes a test input may have"
        );
        assert_eq!(read_all(&b"abc"[..], 3, "x").unwrap(), b"abc");
    }

    #[test]
    fn bytes_that_are_not_utf8_are_named_by_offset() {
        let p = tmp("latin1.toml");
        std::fs::write(&p, b"vehicle = \"caf\xe9\"\n").unwrap();
        let e = read_toml_text(&p).unwrap_err().to_string();
        let _ = std::fs::remove_file(&p);
        assert_eq!(
            e,
            "not UTF-8 text (byte 14 is not part of a UTF-8 character)"
        );
    }
}
