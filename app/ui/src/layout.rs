//! Where the console's windows open: the manual's places (Magrino 1991, App. C: the main menu
//! in the bottom right corner with the view dials at its top, the Control Panel above it, the
//! Sonar upper right, Velocities upper left, the Recorder, Coefficients and Frames bottom
//! left), each moved along its edge of the screen until it covers no other window, and never
//! the menu.
//!
//! A window is placed when it opens (once egui knows its size: a window shown for the first
//! time is measured in an invisible pass first) and when the window changes size; otherwise it
//! stays where it is, so the operator may drag it anywhere. Placing one window moves no other.

use crate::console::{work_area, Panel};
use egui::{pos2, vec2, Context, Id, Pos2, Rect, Vec2};

/// Space between windows and round the screen's edge (points).
pub const GAP: f32 = 8.0;

/// A window the layout places.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// The main menu (with the view dials).
    Menu,
    /// A panel the menu opens.
    Panel(Panel),
}

impl Slot {
    /// The window's title, which is also its egui id.
    pub fn title(self) -> &'static str {
        match self {
            Slot::Menu => MENU_TITLE,
            Slot::Panel(p) => p.label(),
        }
    }

    /// The window's egui id.
    pub fn id(self) -> Id {
        Id::unique(self.title())
    }
}

/// The main menu's title.
pub const MENU_TITLE: &str = "Main menu";

/// The layout's memory between frames.
#[derive(Debug, Clone, Default)]
pub struct Layout {
    /// The work area the windows were placed in.
    area: Option<Rect>,
    /// Windows open last frame.
    open: Vec<Slot>,
    /// Windows to place as soon as their size is known.
    pending: Vec<Slot>,
    /// Where windows were placed this frame (before egui remembers them).
    placed: Vec<(Slot, Rect)>,
    /// Where each window was last placed, to place it again if it changes size where it was
    /// put (its contents grew or shrank) but not once the operator moved it.
    last: Vec<(Slot, Rect)>,
}

impl Layout {
    /// Starts a frame in which `open` windows are shown: those that just opened, and all of
    /// them when the work area changed, are to be placed.
    pub fn begin(&mut self, ctx: &Context, open: &[Slot]) {
        let area = work_area(ctx);
        if self.area != Some(area) {
            self.area = Some(area);
            self.pending = open.to_vec();
        } else {
            for &s in open {
                if !self.open.contains(&s) && !self.pending.contains(&s) {
                    self.pending.push(s);
                }
            }
            let now = |s: Slot| ctx.memory(|m| m.area_rect(s.id()));
            // Where the layout put it and the operator left it.
            let unmoved =
                |s: Slot, put: Rect| now(s).is_some_and(|r| r.min.distance(put.min) < 0.5);
            let mut again = Vec::new();
            for &(s, put) in &self.last {
                let Some(r) = now(s) else { continue };
                if unmoved(s, put) && (r.size() - put.size()).length() > 1.0 && open.contains(&s) {
                    again.push(s);
                    // What it grew over is placed again after it.
                    for &(t, put_t) in &self.last {
                        let covered = now(t).is_some_and(|rt| rt.intersects(r));
                        if t != s && t != Slot::Menu && covered && unmoved(t, put_t) {
                            again.push(t);
                        }
                    }
                }
            }
            for s in again {
                if open.contains(&s) && !self.pending.contains(&s) {
                    self.pending.push(s);
                }
            }
        }
        self.pending.retain(|s| open.contains(s));
        self.open = open.to_vec();
        self.placed.clear();
    }

    /// Where `slot` is to be put this frame (its top-left corner), if it is to be placed now;
    /// `None` leaves it where it is (or lets egui measure it).
    pub fn place(&mut self, ctx: &Context, slot: Slot) -> Option<Pos2> {
        if !self.pending.contains(&slot) {
            return None;
        }
        let size = ctx.memory(|m| m.area_rect(slot.id()))?.size();
        let area = self.area.unwrap_or_else(|| work_area(ctx));
        // The windows already where they stay: placed before (or moved by the operator), or
        // placed this frame; not those still to be placed.
        let others: Vec<Rect> = self
            .open
            .iter()
            .filter(|&&s| s != slot && !self.pending.contains(&s))
            .filter_map(|&s| self.rect_of(ctx, s))
            .collect();
        let menu = self.rect_of(ctx, Slot::Menu);
        let rect = position(slot, size, area, menu, &others);
        self.pending.retain(|&s| s != slot);
        self.placed.push((slot, rect));
        self.last.retain(|&(s, _)| s != slot);
        self.last.push((slot, rect));
        Some(rect.min)
    }

    /// Where window `slot` is now: placed this frame, or as egui remembers it.
    fn rect_of(&self, ctx: &Context, slot: Slot) -> Option<Rect> {
        self.placed
            .iter()
            .find(|(s, _)| *s == slot)
            .map(|(_, r)| *r)
            .or_else(|| ctx.memory(|m| m.area_rect(slot.id())))
    }
}

/// Where a window of `size` goes in `area`, clear of `others` if it can be (`menu` is the
/// main menu's rectangle, if known).
pub fn position(slot: Slot, size: Vec2, area: Rect, menu: Option<Rect>, others: &[Rect]) -> Rect {
    let inner = area.shrink(GAP);
    let at = |x: f32, y: f32| Rect::from_min_size(pos2(x, y), size);
    let left = vec2(-1.0, 0.0);
    let right = vec2(1.0, 0.0);
    let up = vec2(0.0, -1.0);
    let bottom_left = at(inner.left(), inner.bottom() - size.y);
    let tries: Vec<(Rect, Vec2)> = match slot {
        Slot::Menu => vec![(at(inner.right() - size.x, inner.bottom() - size.y), left)],
        Slot::Panel(Panel::Control) => {
            let menu = menu.unwrap_or(Rect::from_min_max(
                inner.right_bottom(),
                inner.right_bottom(),
            ));
            vec![
                // Above the main menu, right-aligned with it; then further left at that height.
                (at(inner.right() - size.x, menu.top() - GAP - size.y), left),
                // Too tall to stand above it: beside it, on its left.
                (
                    at(menu.left() - GAP - size.x, inner.bottom() - size.y),
                    left,
                ),
            ]
        }
        Slot::Panel(Panel::Sonar) => vec![(at(inner.right() - size.x, inner.top()), left)],
        Slot::Panel(Panel::Velocities) => vec![(at(inner.left(), inner.top()), right)],
        Slot::Panel(Panel::Frames | Panel::Recorder | Panel::Coefficients) => {
            vec![(bottom_left, up), (bottom_left, right)]
        }
        Slot::Panel(Panel::Help | Panel::Planner) => {
            let c = inner.center() - size / 2.0;
            vec![(at(c.x, c.y), right), (at(c.x, c.y), left)]
        }
    };
    for &(start, direction) in &tries {
        if let Some(r) = slide(start, direction, inner, others) {
            return r;
        }
    }
    // Nowhere clear: where the manual puts it, inside the screen.
    let r = tries[0].0;
    let x = r.left().min(inner.right() - size.x).max(inner.left());
    let y = r.top().min(inner.bottom() - size.y).max(inner.top());
    at(x, y)
}

/// `window` given `slot`'s id, and put at its place this frame if the layout places it now.
pub fn placed<'a>(
    window: egui::Window<'a>,
    layout: &mut Layout,
    ctx: &Context,
    slot: Slot,
) -> egui::Window<'a> {
    let window = window.id(slot.id());
    match layout.place(ctx, slot) {
        // (In title-bar drag mode egui 0.37 puts a window back where it was before
        // `current_pos`; for the frame it is placed it is dragged from anywhere instead.)
        Some(p) => window
            .drag_area(egui::containers::WindowDrag::Anywhere)
            .current_pos(p),
        None => window,
    }
}

/// `r` moved along `direction` (a unit step left, right or up) past each window it would
/// cover, until it covers none; `None` if it leaves `inner` first.
fn slide(mut r: Rect, direction: Vec2, inner: Rect, others: &[Rect]) -> Option<Rect> {
    for _ in 0..=others.len() {
        if !inner.expand(0.5).contains_rect(r) {
            return None;
        }
        let Some(o) = others
            .iter()
            .find(|o| o.expand(GAP / 2.0 - 0.5).intersects(r))
        else {
            return Some(r);
        };
        let by = if direction.x < 0.0 {
            vec2(o.left() - GAP - r.right(), 0.0)
        } else if direction.x > 0.0 {
            vec2(o.right() + GAP - r.left(), 0.0)
        } else {
            vec2(0.0, o.top() - GAP - r.bottom())
        };
        r = r.translate(by);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn screen(w: f32, h: f32) -> Rect {
        Rect::from_min_size(pos2(0.0, 0.0), vec2(w, h))
    }

    #[test]
    fn the_control_panel_stands_above_the_menu_and_the_sonar_moves_left_of_it() {
        let area = screen(1280.0, 694.0);
        let menu = position(Slot::Menu, vec2(330.0, 300.0), area, None, &[]);
        assert_eq!(menu.right_bottom(), pos2(1272.0, 686.0));
        let control = position(
            Slot::Panel(Panel::Control),
            vec2(420.0, 300.0),
            area,
            Some(menu),
            &[menu],
        );
        assert_eq!(control.bottom(), menu.top() - GAP, "above the menu");
        assert_eq!(control.right(), menu.right());
        let sonar = position(
            Slot::Panel(Panel::Sonar),
            vec2(330.0, 250.0),
            area,
            Some(menu),
            &[menu, control],
        );
        assert!(!sonar.intersects(control) && !sonar.intersects(menu));
        assert_eq!(sonar.top(), GAP, "still at the top");
        assert!(sonar.center().x > area.center().x, "still on the right");
    }

    #[test]
    fn bottom_left_panels_stack_upwards_then_move_right() {
        let area = screen(1280.0, 694.0);
        let velocities = position(
            Slot::Panel(Panel::Velocities),
            vec2(320.0, 490.0),
            area,
            None,
            &[],
        );
        let frames = position(
            Slot::Panel(Panel::Frames),
            vec2(240.0, 150.0),
            area,
            None,
            &[velocities],
        );
        assert_eq!(frames.left_bottom(), pos2(GAP, 686.0));
        let recorder = position(
            Slot::Panel(Panel::Recorder),
            vec2(300.0, 120.0),
            area,
            None,
            &[velocities, frames],
        );
        assert!(!recorder.intersects(frames) && !recorder.intersects(velocities));
        assert_eq!(recorder.bottom(), 686.0, "at the bottom, right of Frames");
    }

    #[test]
    fn a_window_that_fits_nowhere_stays_on_screen() {
        let area = screen(640.0, 400.0);
        let big = position(
            Slot::Panel(Panel::Planner),
            vec2(900.0, 300.0),
            area,
            None,
            &[],
        );
        assert_eq!(big.left(), GAP);
    }
}
