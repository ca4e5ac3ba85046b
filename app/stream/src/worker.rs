//! The stream's worker thread: it turns the simulation's frames into rerun columns and sends
//! them, so that the simulation's thread only copies numbers.

use crate::columns::{Feed, Frames};
use crate::rerun::{self, RecordingStream, TimeColumn};
use crate::StreamError;
use std::sync::mpsc;

/// A line logged whole (a piece of the trail), at a frame.
pub(crate) struct Strip {
    pub path: String,
    pub t_s: f64,
    pub tick: i64,
    pub points: Vec<[f32; 3]>,
    pub color: rerun::Color,
}

impl Strip {
    fn send(&self, rec: &RecordingStream) -> Result<(), StreamError> {
        let times = [
            TimeColumn::new_duration_secs("sim_time", [self.t_s]),
            TimeColumn::new_sequence("tick", [self.tick]),
        ];
        let cols = rerun::LineStrips3D::new([self.points.iter().copied()])
            .with_colors([self.color])
            .columns([1])?;
        rec.send_columns(self.path.as_str(), times, cols)?;
        Ok(())
    }
}

/// What a flush hands the worker: the frames since the last one, and whole lines.
#[derive(Default)]
pub(crate) struct Batch {
    pub frames: Frames,
    pub strips: Vec<Strip>,
}

/// The worker thread and the channels to it.
pub(crate) struct Worker {
    tx: Option<mpsc::SyncSender<Batch>>,
    /// Frame buffers sent, cleared, for reuse (fresh ones would cost page faults every batch).
    back: mpsc::Receiver<Frames>,
    thread: Option<std::thread::JoinHandle<Result<(), StreamError>>>,
}

impl Worker {
    /// Starts the thread feeding `feed` and sending on `rec`.
    pub fn start(rec: RecordingStream, mut feed: Feed) -> Result<Worker, StreamError> {
        // Two batches in flight at most: a run faster than the sink waits for it.
        let (tx, rx) = mpsc::sync_channel::<Batch>(2);
        let (back_tx, back) = mpsc::channel();
        let thread = std::thread::Builder::new()
            .name("dynasim-rerun".into())
            .spawn(move || {
                for mut batch in rx {
                    feed.take(&batch.frames);
                    feed.flush(&rec)?;
                    for strip in &batch.strips {
                        strip.send(&rec)?;
                    }
                    batch.frames.clear();
                    // The stream may be gone already: then nobody needs the buffers.
                    let _ = back_tx.send(batch.frames);
                }
                Ok(())
            })
            .map_err(|e| StreamError::Worker(format!("cannot start its thread: {e}")))?;
        Ok(Worker {
            tx: Some(tx),
            back,
            thread: Some(thread),
        })
    }

    /// A cleared frame buffer the worker is done with, if one is back.
    pub fn spare(&self) -> Option<Frames> {
        self.back.try_recv().ok()
    }

    /// Hands a batch over (waits while two are in flight).
    pub fn hand_over(&mut self, batch: Batch) -> Result<(), StreamError> {
        let sent = self.tx.as_ref().is_some_and(|tx| tx.send(batch).is_ok());
        if sent {
            Ok(())
        } else {
            // The worker stopped: its error says why.
            self.finish()
                .and(Err(StreamError::Worker("stopped".into())))
        }
    }

    /// Waits until everything handed over is sent.
    pub fn finish(&mut self) -> Result<(), StreamError> {
        self.tx = None;
        match self.thread.take().map(std::thread::JoinHandle::join) {
            None | Some(Ok(Ok(()))) => Ok(()),
            Some(Ok(Err(e))) => Err(e),
            Some(Err(_)) => Err(StreamError::Worker("its thread panicked".into())),
        }
    }
}
