//! `--rerun save`'s sink: rerun's encoder writing to the file on the SDK's forwarding thread,
//! with the first failure kept and returned by every flush after it.
//!
//! rerun's own `FileSink` writes on a thread of its own; when one of its writes fails (a full
//! disk, a file-size limit) the thread ends with a log line, and a flush already queued behind
//! that write waits for an answer that never comes: `--rerun save` hung for ever at the end of
//! the run. Here a failed write is an error that names the file, returned by the next flush.

use crate::rerun::log::LogMsg;
use crate::rerun::sink::{LogSink, SinkFlushError};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

type Encoder = re_log_encoding::Encoder<BufWriter<File>>;

/// The most bytes a recording may take, counted as it is written: a run's estimate is checked
/// before it starts (`dynasim_ops::headless::check_rrd_size`), an endless session (the window,
/// Python's `endless=True`) has none, and every recording stops here.
pub const MAX_RRD_BYTES: u64 = 2_000_000_000;

struct State {
    path: PathBuf,
    /// Bytes written so far.
    written: u64,
    /// The most it may write.
    limit_bytes: u64,
    /// None once finished.
    encoder: Option<Encoder>,
    /// The first failure, which every later call returns.
    failed: Option<String>,
}

impl State {
    fn fail(&mut self, what: impl std::fmt::Display) -> String {
        let message = format!(
            "{}: cannot write the recording: {what}",
            self.path.display()
        );
        // The encoder is dropped without its footer: what reached the file stays.
        self.encoder = None;
        self.failed.get_or_insert(message).clone()
    }
}

/// A shared handle to an `.rrd` file being written: the SDK holds one as its sink, the stream
/// another to finish the file.
#[derive(Clone)]
pub struct CheckedFileSink {
    state: Arc<Mutex<State>>,
}

impl CheckedFileSink {
    /// Creates `path` and writes the stream header; at most [`MAX_RRD_BYTES`].
    pub fn create(path: &Path) -> Result<CheckedFileSink, String> {
        CheckedFileSink::create_with_limit(path, MAX_RRD_BYTES)
    }

    /// As [`CheckedFileSink::create`], at most `limit_bytes` of messages.
    pub fn create_with_limit(path: &Path, limit_bytes: u64) -> Result<CheckedFileSink, String> {
        let file = File::create(path)
            .map_err(|e| format!("{}: cannot create the recording: {e}", path.display()))?;
        let encoder = re_log_encoding::Encoder::new_eager(
            re_build_info::CrateVersion::LOCAL,
            re_log_encoding::rrd::EncodingOptions::PROTOBUF_COMPRESSED,
            BufWriter::new(file),
        )
        .map_err(|e| format!("{}: cannot write the recording: {e}", path.display()))?;
        Ok(CheckedFileSink {
            state: Arc::new(Mutex::new(State {
                path: path.to_path_buf(),
                written: 0,
                limit_bytes,
                encoder: Some(encoder),
                failed: None,
            })),
        })
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // A panic while holding the lock leaves the state as it was; keep using it.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The first failure, if a write failed.
    pub fn failure(&self) -> Option<String> {
        self.lock().failed.clone()
    }

    /// Writes the footer and flushes the file: the recording is complete. The first failure,
    /// if any write failed.
    pub fn finish(&self) -> Result<(), String> {
        let mut s = self.lock();
        if let Some(f) = &s.failed {
            return Err(f.clone());
        }
        let Some(mut encoder) = s.encoder.take() else {
            return Ok(());
        };
        if let Err(e) = encoder.finish() {
            return Err(s.fail(e));
        }
        match encoder.into_inner() {
            Ok(w) => match w.into_inner() {
                Ok(file) => file.sync_all().map_err(|e| s.fail(e)),
                Err(e) => Err(s.fail(e.error())),
            },
            Err(e) => Err(s.fail(e)),
        }
    }
}

impl LogSink for CheckedFileSink {
    fn send(&self, msg: LogMsg) {
        let mut s = self.lock();
        let Some(encoder) = s.encoder.as_mut() else {
            return;
        };
        match encoder.append(&msg) {
            Ok(bytes) => {
                s.written += bytes;
                if s.written > s.limit_bytes {
                    let limit = s.limit_bytes;
                    s.fail(format!(
                        "it passed its limit of {limit} bytes (lower the rate or the length)"
                    ));
                }
            }
            Err(e) => {
                s.fail(e);
            }
        }
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        let mut s = self.lock();
        if let Some(f) = &s.failed {
            return Err(SinkFlushError::failed(f.clone()));
        }
        let Some(encoder) = s.encoder.as_mut() else {
            return Ok(());
        };
        match encoder.flush_blocking() {
            Ok(()) => Ok(()),
            Err(e) => Err(SinkFlushError::failed(s.fail(e))),
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// Estimates that are wrong (hostile inputs): a recording is bounded by the bytes it
    /// writes, not only by the estimate made before a run (an endless session has none): past
    /// its limit it stops, and every flush after says why, naming the file.
    #[test]
    fn a_recording_stops_at_its_byte_limit_and_says_so() {
        let path =
            std::env::temp_dir().join(format!("dynasim-sink-limit-{}.rrd", std::process::id()));
        let sink = CheckedFileSink::create_with_limit(&path, 20_000).unwrap();
        let rec = crate::rerun::RecordingStreamBuilder::new("limit")
            .buffered()
            .unwrap();
        rec.set_sink(Box::new(sink.clone()));
        // Numbers that do not compress: a linear congruential sequence.
        let mut x: u32 = 1;
        let points: Vec<[f32; 3]> = (0..20_000)
            .map(|_| {
                x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                [x as f32, (x >> 8) as f32, (x >> 16) as f32]
            })
            .collect();
        rec.log("points", &crate::rerun::Points3D::new(points))
            .unwrap();
        let e = rec.flush_blocking().unwrap_err().to_string();
        assert!(e.contains("passed its limit of 20000 bytes"), "{e}");
        assert!(e.contains(&path.display().to_string()), "{e}");
        assert!(sink.finish().is_err());
        let _ = std::fs::remove_file(&path);
    }
}
