//! A strip chart as DYNASIM drew them: a history line (black) over a red zero line, scrolling
//! with time, scaled to what it shows.

use egui::{pos2, Color32, Rect, Sense, Shape, Stroke, Ui, Vec2};
use std::collections::VecDeque;

/// Samples `(t_s, value)` over the last `span_s` seconds.
#[derive(Debug, Clone)]
pub struct Strip {
    /// How much history is kept and drawn (s).
    pub span_s: f64,
    samples: VecDeque<(f64, f64)>,
}

impl Strip {
    /// An empty chart of `span_s` seconds.
    pub fn new(span_s: f64) -> Strip {
        Strip {
            span_s,
            samples: VecDeque::new(),
        }
    }

    /// Adds a sample; drops those older than the span (and all of them if time went back: a
    /// reset).
    pub fn push(&mut self, t_s: f64, value: f64) {
        if self.samples.back().is_some_and(|&(last, _)| t_s < last) {
            self.samples.clear();
        }
        self.samples.push_back((t_s, value));
        while self
            .samples
            .front()
            .is_some_and(|&(t, _)| t < t_s - self.span_s)
        {
            self.samples.pop_front();
        }
    }

    /// The samples held, oldest first.
    pub fn samples(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.samples.iter().copied()
    }

    /// The latest value.
    pub fn latest(&self) -> Option<f64> {
        self.samples.back().map(|s| s.1)
    }

    /// Forgets everything.
    pub fn clear(&mut self) {
        self.samples.clear();
    }

    /// The largest magnitude held (at least `floor`): the chart's half-height.
    pub fn scale(&self, floor: f64) -> f64 {
        self.samples
            .iter()
            .map(|s| s.1.abs())
            .filter(|v| v.is_finite())
            .fold(floor, f64::max)
    }

    /// Draws the chart in a `size` box: zero in red across the middle, the history in `ink`
    /// from the left (oldest) to the right edge (now).
    pub fn show(&self, ui: &mut Ui, size: Vec2, ink: Color32) -> egui::Response {
        self.show_over(ui, size, ink, None)
    }

    /// [`Strip::show`] with another history drawn first in its own colour (a measured run's,
    /// under the run's), on the same time axis and one scale for both.
    pub fn show_over(
        &self,
        ui: &mut Ui,
        size: Vec2,
        ink: Color32,
        under: Option<(&Strip, Color32)>,
    ) -> egui::Response {
        let (response, painter) = ui.allocate_painter(size, Sense::hover());
        let rect = response.rect;
        painter.rect_filled(rect, 2.0, Color32::from_gray(245));
        let mid = rect.center().y;
        painter.line_segment(
            [pos2(rect.left(), mid), pos2(rect.right(), mid)],
            Stroke::new(1.0, Color32::from_rgb(220, 30, 30)),
        );
        let Some(&(now, _)) = self.samples.back() else {
            return response;
        };
        let half = under.map_or(self.scale(1e-9), |(u, _)| u.scale(self.scale(1e-9)));
        let line = |strip: &Strip, colour: Color32| {
            // Runs of finite samples, each its own line (a NaN ends one).
            let mut run = Vec::new();
            for &(t, v) in strip.samples.iter().filter(|s| s.0 >= now - strip.span_s) {
                if v.is_finite() {
                    run.push(to_screen(rect, now, self.span_s, half, t, v));
                } else if run.len() >= 2 {
                    painter.add(Shape::line(
                        std::mem::take(&mut run),
                        Stroke::new(1.2, colour),
                    ));
                } else {
                    run.clear();
                }
            }
            if run.len() >= 2 {
                painter.add(Shape::line(run, Stroke::new(1.2, colour)));
            }
        };
        if let Some((u, colour)) = under {
            line(u, colour);
        }
        line(self, ink);
        response
    }
}

/// Where sample `(t, v)` goes in `rect`: now at the right edge, `span_s` ago at the left,
/// ±`half` at the top and bottom.
fn to_screen(rect: Rect, now: f64, span_s: f64, half: f64, t: f64, v: f64) -> egui::Pos2 {
    let x = rect.right() - ((now - t) / span_s) as f32 * rect.width();
    let y = rect.center().y - (v / half) as f32 * 0.45 * rect.height();
    pos2(x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_strip_keeps_its_span_and_restarts_when_time_goes_back() {
        let mut s = Strip::new(10.0);
        for k in 0..=300 {
            s.push(f64::from(k) * 0.1, f64::from(k));
        }
        let first = s.samples().next().map(|x| x.0);
        assert!(first.is_some_and(|t| (t - 20.0).abs() < 1e-9), "{first:?}");
        assert_eq!(s.latest(), Some(300.0));
        assert_eq!(s.scale(0.0), 300.0);
        s.push(1.0, -2.0);
        assert_eq!(s.samples().count(), 1, "a reset starts a new history");
    }

    #[test]
    fn now_is_at_the_right_edge_and_zero_in_the_middle() {
        let r = Rect::from_min_size(pos2(0.0, 0.0), Vec2::new(100.0, 50.0));
        let p = to_screen(r, 5.0, 10.0, 2.0, 5.0, 0.0);
        assert_eq!((p.x, p.y), (100.0, 25.0));
        let q = to_screen(r, 5.0, 10.0, 2.0, -5.0, 2.0);
        assert_eq!(q.x, 0.0);
        assert!(q.y < 25.0, "positive up");
    }
}
