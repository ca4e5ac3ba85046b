//! Per-frame data as rerun columns: each entity's rows, without repeats, sent in batches.
//!
//! The simulation's thread writes a frame's numbers in one flat row ([`Frames`]); the stream's
//! worker splits each row among the entities ([`Feed`]) and sends their columns.

use crate::rerun::{self, RecordingStream, TimeColumn};
use crate::StreamError;

/// What an entity's rows are, and how they are sent.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Kind {
    /// Scalars for a time-series plot (`width` a row).
    Scalars,
    /// A pose: translation (3) and quaternion xyzw (4).
    Pose,
    /// A rotation about a fixed axis: the angle (rad).
    Turn { axis: [f32; 3] },
    /// Two-point lines: from (3), to (3), each.
    Beams,
    /// A point (3).
    Point,
    /// An ellipsoid: centre (3), half sizes (3), quaternion xyzw (4).
    Ellipsoid,
}

/// Frames as the simulation's thread writes them: times, and `width` values a frame, the
/// entities' rows one after another in the [`Feed`]'s order. An entity absent from a frame
/// (no guidance point yet, no echo) has NaN as its first value.
#[derive(Debug, Default)]
pub(crate) struct Frames {
    pub times_s: Vec<f64>,
    pub ticks: Vec<i64>,
    pub values: Vec<f64>,
}

impl Frames {
    pub fn len(&self) -> usize {
        self.times_s.len()
    }

    /// No frames, with room for as many as these.
    pub fn empty_like(&self) -> Frames {
        Frames {
            times_s: Vec::with_capacity(self.times_s.len()),
            ticks: Vec::with_capacity(self.ticks.len()),
            values: Vec::with_capacity(self.values.len()),
        }
    }

    pub fn clear(&mut self) {
        self.times_s.clear();
        self.ticks.clear();
        self.values.clear();
    }
}

/// One entity's rows, buffered until the next flush.
///
/// A row equal to the one before it is not sent: rerun shows the latest value at any time,
/// so a held fin angle, rpm or sonar ping need not be repeated at every frame. A plot draws
/// straight lines between its points, so for scalars the last frame of a hold is sent before
/// the value changes (and at each flush, so a live plot reaches the present): the line drawn is
/// the same as with every frame sent.
pub(crate) struct Track {
    path: String,
    kind: Kind,
    /// Values a row.
    width: usize,
    rows: Frames,
    /// The last row sent (empty before the first); the buffer's tail holds it while rows are
    /// buffered.
    last: Vec<f64>,
    /// The latest frame whose row equalled the last one and was not sent.
    held: Option<(f64, i64)>,
}

impl Track {
    pub fn new(path: impl Into<String>, kind: Kind, width: usize) -> Track {
        Track {
            path: path.into(),
            kind,
            width,
            rows: Frames::default(),
            last: Vec::new(),
            held: None,
        }
    }

    pub fn scalars(path: impl Into<String>, width: usize) -> Track {
        Track::new(path, Kind::Scalars, width)
    }

    /// Values a row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// The last row taken: the buffer's tail, or what was sent last.
    fn last_row(&self) -> &[f64] {
        let v = &self.rows.values;
        match v.len().checked_sub(self.width) {
            Some(start) if !v.is_empty() => &v[start..],
            _ => &self.last,
        }
    }

    /// Takes a frame's row (`width` values).
    pub fn push(&mut self, t_s: f64, tick: i64, row: &[f64]) {
        debug_assert_eq!(row.len(), self.width, "{}", self.path);
        if row == self.last_row() {
            self.held = Some((t_s, tick));
            return;
        }
        self.release_held();
        self.rows.times_s.push(t_s);
        self.rows.ticks.push(tick);
        self.rows.values.extend_from_slice(row);
    }

    /// Sends a plot's hold up to its latest frame (others show the latest value anyway).
    fn release_held(&mut self) {
        if let Some((t_s, tick)) = self.held.take() {
            if matches!(self.kind, Kind::Scalars) {
                self.rows.times_s.push(t_s);
                self.rows.ticks.push(tick);
                let v = &mut self.rows.values;
                match v.len().checked_sub(self.width) {
                    Some(start) if !v.is_empty() => v.extend_from_within(start..),
                    _ => v.extend_from_slice(&self.last),
                }
            }
        }
    }

    /// Sends the rows buffered since the last flush, if any.
    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), StreamError> {
        self.release_held();
        if self.rows.len() == 0 {
            return Ok(());
        }
        let tail = self.last_row().to_vec();
        self.last = tail;
        let sent = self.send(rec);
        self.rows.clear();
        sent
    }

    /// The buffered rows as columns.
    fn send(&self, rec: &RecordingStream) -> Result<(), StreamError> {
        let rows = &self.rows;
        let n = rows.len();
        let times = [
            TimeColumn::new_duration_secs("sim_time", rows.times_s.iter().copied()),
            TimeColumn::new_sequence("tick", rows.ticks.iter().copied()),
        ];
        let ones = || std::iter::repeat_n(1, n);
        let v = &rows.values;
        let f = |i: usize| v[i] as f32;
        let v3 = |r: usize, at: usize| {
            let i = r * self.width + at;
            [f(i), f(i + 1), f(i + 2)]
        };
        let path = self.path.as_str();
        match self.kind {
            Kind::Scalars => {
                let cols = rerun::Scalars::new(v.iter().copied())
                    .columns(std::iter::repeat_n(self.width, n))?;
                rec.send_columns(path, times, cols)?;
            }
            Kind::Pose => {
                let cols = rerun::Transform3D::update_fields()
                    .with_many_translation((0..n).map(|r| v3(r, 0)))
                    .with_many_quaternion((0..n).map(|r| {
                        let i = r * 7 + 3;
                        rerun::Quaternion::from_xyzw([f(i), f(i + 1), f(i + 2), f(i + 3)])
                    }))
                    .columns(ones())?;
                rec.send_columns(path, times, cols)?;
            }
            Kind::Turn { axis } => {
                let cols = rerun::Transform3D::update_fields()
                    .with_many_rotation_axis_angle(v.iter().map(|&a| {
                        rerun::RotationAxisAngle::new(axis, rerun::Angle::from_radians(a as f32))
                    }))
                    .columns(ones())?;
                rec.send_columns(path, times, cols)?;
            }
            Kind::Beams => {
                let per_row = self.width / 6;
                let strips = (0..n).flat_map(|r| (0..per_row).map(move |b| (r, 6 * b)));
                let cols = rerun::LineStrips3D::update_fields()
                    .with_strips(strips.map(|(r, at)| vec![v3(r, at), v3(r, at + 3)]))
                    .columns(std::iter::repeat_n(per_row, n))?;
                rec.send_columns(path, times, cols)?;
            }
            Kind::Point => {
                let cols = rerun::Points3D::update_fields()
                    .with_positions((0..n).map(|r| v3(r, 0)))
                    .columns(ones())?;
                rec.send_columns(path, times, cols)?;
            }
            Kind::Ellipsoid => {
                let cols = rerun::Ellipsoids3D::update_fields()
                    .with_centers((0..n).map(|r| v3(r, 0)))
                    .with_half_sizes((0..n).map(|r| v3(r, 3)))
                    .with_quaternions((0..n).map(|r| {
                        let i = r * 10 + 6;
                        rerun::Quaternion::from_xyzw([f(i), f(i + 1), f(i + 2), f(i + 3)])
                    }))
                    .columns(ones())?;
                rec.send_columns(path, times, cols)?;
            }
        }
        Ok(())
    }
}

/// The entities fed from each frame, in the order of the frame's values.
pub(crate) struct Feed {
    pub tracks: Vec<Track>,
}

impl Feed {
    /// Values a frame.
    pub fn width(&self) -> usize {
        self.tracks.iter().map(Track::width).sum()
    }

    /// Splits each frame among the entities.
    pub fn take(&mut self, frames: &Frames) {
        let width = self.width();
        for (r, (&t_s, &tick)) in frames.times_s.iter().zip(&frames.ticks).enumerate() {
            let mut row = &frames.values[r * width..(r + 1) * width];
            for tr in &mut self.tracks {
                let (mine, rest) = row.split_at(tr.width);
                row = rest;
                if !mine[0].is_nan() {
                    tr.push(t_s, tick, mine);
                }
            }
        }
    }

    /// Sends what each entity has buffered.
    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), StreamError> {
        for tr in &mut self.tracks {
            tr.flush(rec)?;
        }
        Ok(())
    }
}
