//! Hover help on every control (the manual's right-mouse help, Magrino 1991, App. C §I): with
//! every panel open, each button, box, radio button, bar, dial and field of the console has a
//! description, the text shown when the pointer rests on it. A control added without one fails
//! here by name.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::Scenario;
use dynasim_ui::console::Panel;
use dynasim_ui::{App, Start};
use egui::accesskit::Role;
use egui_kittest::kittest::{by, NodeT, Queryable};
use egui_kittest::Harness;
use std::path::Path;

fn session() -> Start {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/session.toml");
    Start::prepare(Scenario::load(&path).unwrap()).unwrap()
}

/// The roles an operator acts on.
const CONTROLS: [Role; 8] = [
    Role::Button,
    Role::CheckBox,
    Role::RadioButton,
    Role::Slider,
    Role::SpinButton,
    Role::TextInput,
    Role::ComboBox,
    Role::Link,
];

#[test]
fn every_control_of_every_panel_has_hover_help() {
    let mut h = Harness::builder()
        .with_size(egui::Vec2::new(2400.0, 1600.0))
        .build_ui_state(|ui, app: &mut App| app.ui(ui), App::new(session()));
    h.run();
    for p in Panel::ALL {
        h.get_by_role_and_label(Role::CheckBox, p.label()).click();
        h.run();
    }
    for _ in 0..5 {
        h.state_mut().advance(0.05);
        h.run();
    }
    let described = |n: &egui_kittest::kittest::AccessKitNode<'_>| {
        n.description().is_some_and(|d| !d.trim().is_empty())
    };
    // Sliders with their help, by label: a slider's number field is part of the slider and
    // shows the slider's help (egui gives the two one response), so it counts as described.
    let sliders: Vec<String> = h
        .query_all(by().role(Role::Slider))
        .map(|n| n.accesskit_node())
        .filter(|n| described(n))
        .filter_map(|n| n.label())
        .collect();
    let mut seen = 0;
    let mut missing = Vec::new();
    for node in h.query_all(by().predicate(|n| CONTROLS.contains(&n.role()))) {
        let n = node.accesskit_node();
        let label = n.label().unwrap_or_default();
        seen += 1;
        // egui's own window buttons: their names are their help.
        let chrome = n.role() == Role::Button && ["Hide", "Close window"].contains(&label.as_str());
        let number_field = n.role() == Role::SpinButton && sliders.contains(&label);
        if !described(&n) && !chrome && !number_field {
            missing.push(format!("{:?} {label:?}", n.role()));
        }
    }
    assert!(
        seen > 100,
        "only {seen} controls found: are the panels open?"
    );
    assert!(
        missing.is_empty(),
        "{} controls without hover help: {missing:#?}",
        missing.len()
    );
}
