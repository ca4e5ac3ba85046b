//! Where the console's windows open (Magrino 1991, App. C): at 1280×720, 1600×900 and
//! 1920×1080 the operator opens the Control Panel, Velocities and Sonar, then Frames and the
//! Recorder; each window stands where the manual puts it and none covers another or the
//! main menu.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::Scenario;
use dynasim_ui::console::{work_area, Panel};
use dynasim_ui::layout::{Slot, GAP};
use dynasim_ui::{App, Start};
use egui::accesskit::Role;
use egui::Rect;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use std::path::Path;

fn session() -> Start {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/session.toml");
    Start::prepare(Scenario::load(&path).unwrap()).unwrap()
}

fn rect(h: &Harness<'_, App>, slot: Slot) -> Rect {
    h.ctx
        .memory(|m| m.area_rect(slot.id()))
        .unwrap_or_else(|| panic!("{slot:?} was never shown"))
}

/// Opens `panels` one after another from the main menu, as an operator would, a few frames
/// apart; the windows' rectangles once they have settled.
fn open(size: (f32, f32), panels: &[Panel]) -> (Rect, Vec<(Slot, Rect)>) {
    let mut h = Harness::builder()
        .with_size(egui::Vec2::new(size.0, size.1))
        .build_ui_state(|ui, app: &mut App| app.ui(ui), App::new(session()));
    h.run();
    for p in panels {
        h.get_by_role_and_label(Role::CheckBox, p.label()).click();
        for _ in 0..3 {
            h.state_mut().advance(0.05);
            h.run();
        }
    }
    for _ in 0..10 {
        h.state_mut().advance(0.05);
        h.run();
    }
    let area = work_area(&h.ctx);
    let mut rects = vec![(Slot::Menu, rect(&h, Slot::Menu))];
    rects.extend(
        panels
            .iter()
            .map(|&p| (Slot::Panel(p), rect(&h, Slot::Panel(p)))),
    );
    (area, rects)
}

fn find(rects: &[(Slot, Rect)], slot: Slot) -> Rect {
    rects.iter().find(|(s, _)| *s == slot).unwrap().1
}

const OPERATOR: [Panel; 5] = [
    Panel::Control,
    Panel::Velocities,
    Panel::Sonar,
    Panel::Frames,
    Panel::Recorder,
];

#[test]
fn the_operators_panels_open_where_the_manual_puts_them_at_three_sizes() {
    for size in [(1280.0, 720.0), (1600.0, 900.0), (1920.0, 1080.0)] {
        let (area, rects) = open(size, &OPERATOR);
        let at = |s| format!("{size:?} {s:?}: {rects:?}");
        for (k, &(a, ra)) in rects.iter().enumerate() {
            assert!(area.contains_rect(ra), "{} is off the screen", at(a));
            for &(b, rb) in &rects[k + 1..] {
                assert!(
                    !ra.shrink(0.5).intersects(rb.shrink(0.5)),
                    "{} covers {b:?}",
                    at(a)
                );
            }
        }
        let menu = find(&rects, Slot::Menu);
        let close = |a: f32, b: f32| (a - b).abs() <= 1.0;
        assert!(
            close(menu.right(), area.right() - GAP) && close(menu.bottom(), area.bottom() - GAP),
            "{}",
            at(Slot::Menu)
        );
        let control = find(&rects, Slot::Panel(Panel::Control));
        assert!(
            close(control.bottom(), menu.top() - GAP) && control.right() > menu.left(),
            "{}: not above the main menu",
            at(Slot::Panel(Panel::Control))
        );
        let velocities = find(&rects, Slot::Panel(Panel::Velocities));
        assert!(
            close(velocities.left(), area.left() + GAP)
                && close(velocities.top(), area.top() + GAP),
            "{}: not upper left",
            at(Slot::Panel(Panel::Velocities))
        );
        let sonar = find(&rects, Slot::Panel(Panel::Sonar));
        assert!(
            close(sonar.top(), area.top() + GAP) && sonar.center().x > area.center().x,
            "{}: not upper right",
            at(Slot::Panel(Panel::Sonar))
        );
        for p in [Panel::Frames, Panel::Recorder] {
            let r = find(&rects, Slot::Panel(p));
            assert!(
                r.bottom() > area.center().y && r.center().x < area.center().x,
                "{}: not bottom left",
                at(Slot::Panel(p))
            );
        }
    }
}
