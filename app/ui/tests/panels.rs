//! DYNASIM's panels driven as an operator would, through egui_kittest: clicks and bar
//! settings go through the console's actions to the run.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use dynasim_sim::Scenario;
use dynasim_ui::{apply, Action, Applied, Console};
use dynasim_world::{prepare, WorldRun};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use std::path::Path;

struct Bench {
    console: Console,
    world: WorldRun,
    /// Actions the run did not take (for the host).
    host: Vec<Action>,
}

fn bench() -> Bench {
    let text = "vehicle = \"nps-auv-iii\"\nterrain = \"pool\"\nduration_s = 60.0\n\
                [initial]\nx_m = 9.2\ny_m = 4.0\nz_m = 0.8\nyaw_deg = 90.0\nu_mps = 0.6\nrpm = 600.0\n";
    let mut s = Scenario::from_toml(Path::new("console.toml"), text).unwrap();
    let terrain = prepare(&mut s).unwrap();
    let mut world = WorldRun::new(&s, terrain);
    world.run.run_endlessly();
    let console = Console::new(&world, "pool", 40.0);
    Bench {
        console,
        world,
        host: Vec::new(),
    }
}

fn harness(b: Bench) -> Harness<'static, Bench> {
    let mut h = Harness::builder()
        .with_size(egui::Vec2::new(1400.0, 1000.0))
        .build_ui_state(
            |ui, b: &mut Bench| {
                b.console.observe(&b.world);
                for a in b.console.show(ui.ctx(), &b.world) {
                    if apply(&a, &mut b.world).unwrap() == Applied::Host {
                        b.host.push(a);
                    }
                }
            },
            b,
        );
    h.run();
    h
}

/// Opens or closes a panel with its main-menu box.
fn open(h: &mut Harness<'_, Bench>, panel: &str) {
    h.get_by_role_and_label(Role::CheckBox, panel).click();
    h.run();
}

/// Steps the run `steps` times without drawing, then lets the console see it.
fn advance(h: &mut Harness<'_, Bench>, steps: usize) {
    advance_quietly(h, steps);
    h.run();
}

/// Steps the run `steps` times without drawing.
fn advance_quietly(h: &mut Harness<'_, Bench>, steps: usize) {
    for _ in 0..steps {
        h.state_mut().world.step().unwrap();
    }
}

/// Sets a bar as a drag to `value` would.
fn set_bar(h: &mut Harness<'_, Bench>, bar: &str, value: f64) {
    h.get_by_role_and_label(Role::Slider, bar)
        .set_value_accesskit(value);
    h.run();
}

fn commanded(b: &Bench, group: &str) -> Vec<f64> {
    let m = &b.world.run.sim.model;
    m.group(group)
        .unwrap()
        .iter()
        .map(|&i| b.world.run.sim.actuators.actuators[i].command)
        .collect()
}

/// Each fin's commanded deflection (deg), by actuator name.
fn fin_deg(b: &Bench, name: &str) -> f64 {
    let m = &b.world.run.sim.model;
    let i = m.actuators.iter().position(|a| a.name == name).unwrap();
    b.world.run.sim.actuators.actuators[i].command.to_degrees()
}

#[test]
fn rudder_bars_move_both_sides_unless_sep_ruds() {
    let mut h = harness(bench());
    open(&mut h, "Control Panel");
    set_bar(&mut h, "Upper rudders", 10.0);
    let ten = 10f64.to_radians();
    // Bow & stern is the NPS AUV III's default set: all four rudders turn it alike.
    assert_eq!(commanded(h.state(), "stern_rudder"), vec![ten, ten]);
    assert_eq!(commanded(h.state(), "bow_rudder"), vec![ten, ten], "paired");
    h.get_by_label("Sep Ruds").click();
    h.run();
    set_bar(&mut h, "Upper rudders", -5.0);
    for (fin, deg) in [
        ("rudder_bow_top", -5.0),
        ("rudder_stern_top", -5.0),
        ("rudder_bow_bottom", 10.0),
        ("rudder_stern_bottom", 10.0),
    ] {
        assert!((fin_deg(h.state(), fin) - deg).abs() < 1e-9, "{fin}");
    }
}

#[test]
fn a_port_plane_set_alone_reaches_only_the_port_plane() {
    let mut h = harness(bench());
    open(&mut h, "Control Panel");
    h.get_by_label("Stern fins").click();
    h.run();
    h.get_by_label("Sep Planes").click();
    h.run();
    set_bar(&mut h, "Port planes", 8.0);
    for (fin, deg) in [
        ("stern_plane_port", 8.0),
        ("stern_plane_stbd", 0.0),
        ("bow_plane_port", 0.0),
        ("bow_plane_stbd", 0.0),
    ] {
        assert!((fin_deg(h.state(), fin) - deg).abs() < 1e-9, "{fin}");
    }
    // The bow set's starboard plane alone, too: every fin can be reached.
    h.get_by_label("Bow fins").click();
    h.run();
    set_bar(&mut h, "Starboard planes", -4.0);
    assert!((fin_deg(h.state(), "bow_plane_stbd") + 4.0).abs() < 1e-9);
    assert!((fin_deg(h.state(), "bow_plane_port")).abs() < 1e-9);
    assert!((fin_deg(h.state(), "stern_plane_port") - 8.0).abs() < 1e-9);
}

#[test]
fn with_bow_and_stern_the_bow_planes_pitch_the_same_way_as_the_stern_planes() {
    let mut h = harness(bench());
    open(&mut h, "Control Panel");
    set_bar(&mut h, "Port planes", 6.0);
    // Stern planes positive pitch the nose down; bow planes positive push the bow up.
    for (fin, deg) in [
        ("stern_plane_port", 6.0),
        ("stern_plane_stbd", 6.0),
        ("bow_plane_port", -6.0),
        ("bow_plane_stbd", -6.0),
    ] {
        assert!((fin_deg(h.state(), fin) - deg).abs() < 1e-9, "{fin}");
    }
    // The bars read as the stern planes.
    let c = &h.state().console.control;
    assert_eq!(c.fins[2].value, 6.0);
    assert_eq!(c.fins[3].value, 6.0);
}

#[test]
fn rpm_bars_pair_unless_sep_rpm_and_neutral_zeroes_everything() {
    let mut h = harness(bench());
    open(&mut h, "Control Panel");
    set_bar(&mut h, "F. V. RPM", 300.0);
    assert_eq!(commanded(h.state(), "vertical"), vec![300.0, 300.0]);
    h.get_by_label("Sep RPM").click();
    h.run();
    set_bar(&mut h, "R. V. RPM", -200.0);
    assert_eq!(commanded(h.state(), "vertical"), vec![300.0, -200.0]);
    h.get_by_label("Neutral").click();
    h.run();
    let b = h.state();
    assert!(
        b.world
            .run
            .sim
            .actuators
            .actuators
            .iter()
            .all(|a| a.command == 0.0),
        "every fin and screw at zero"
    );
    assert!(b.console.control.rpm.iter().all(|r| r.value == 0.0));
}

#[test]
fn the_box_button_flies_the_box_and_manual_takes_back_control() {
    let mut h = harness(bench());
    open(&mut h, "Control Panel");
    h.get_by_label("Box").click();
    h.run();
    assert!(h.state().world.run.mission.is_some(), "flying the box");
    advance(&mut h, 300);
    let b = h.state();
    assert!(b.console.control.flying);
    let rudder = b.world.run.commanded("stern_rudder").unwrap().to_degrees();
    let shown = b.console.control.fins[1].value;
    assert!(
        (shown - rudder).abs() < 1e-9,
        "the bar shows the mission's rudder"
    );
    h.get_by_label("Manual").click();
    h.run();
    assert!(h.state().world.run.mission.is_none());
}

#[test]
fn auto_depth_holds_the_depth_it_finds() {
    let mut h = harness(bench());
    open(&mut h, "Control Panel");
    h.get_by_label("Auto Depth").click();
    h.run();
    let held = h.state().world.run.holds.depth_m.expect("holding depth");
    assert!((held - 0.8).abs() < 0.05, "{held}");
    h.get_by_label("Auto Depth").click();
    h.run();
    assert!(h.state().world.run.holds.depth_m.is_none());
}

#[test]
fn sonar_boxes_switch_sonars_and_the_panel_reads_ranges() {
    let mut h = harness(bench());
    open(&mut h, "Sonar");
    advance(&mut h, 50);
    assert!(h.state().world.sensors.spec.sonar[1].enabled);
    h.get_by_label("2").click();
    h.run();
    assert!(!h.state().world.sensors.spec.sonar[1].enabled);
    // The pool's far wall is in sonar 1's beam: a range is shown.
    let b = h.state();
    assert!(
        b.console.sonar.ranges_m[0].is_some(),
        "{:?}",
        b.console.sonar.ranges_m
    );
    h.get_by_label_contains("1: ");
    assert!(
        b.console.sonar.depth.samples().count() > 0,
        "the contour grows"
    );
    // Closing the panel clears the contour.
    open(&mut h, "Sonar");
    assert_eq!(h.state().console.sonar.depth.samples().count(), 0);
}

#[test]
fn velocities_panel_reads_the_run() {
    let mut h = harness(bench());
    open(&mut h, "Velocities");
    advance(&mut h, 100);
    let u = h.state().world.run.sim.state.nu[0];
    h.get_by_label(&format!("vel. {u:+.3} m/s"));
    assert!(h.state().console.velocities.charts[0].samples().count() > 0);
}

#[test]
fn terrain_reset_and_exit_go_to_the_host() {
    let mut h = harness(bench());
    h.get_by_label("Harbor").click();
    h.run();
    h.get_by_label("Reset").click();
    h.run();
    assert_eq!(
        h.state().host,
        vec![Action::Terrain("harbor"), Action::Reset],
        "the run cannot change terrain by itself"
    );
}

/// The console with the Control Panel, Velocities and Sonar open after ten seconds in the pool,
/// against `tests/snapshots/console.png` (rendered with wgpu; no pixel may be off). On a
/// machine without an adapter it is a skip that shows and is counted (`.ci/run` fails on it),
/// and on CI a failure. `UPDATE_SNAPSHOTS=1` rewrites the snapshot.
#[test]
fn console_snapshot() {
    let mut h = harness(bench());
    for panel in ["Control Panel", "Velocities", "Sonar"] {
        open(&mut h, panel);
    }
    advance_quietly(&mut h, 1000);
    set_bar(&mut h, "Upper rudders", 12.5);
    h.run();
    if common::skip_without_adapter() {
        return;
    }
    h.snapshot("console");
}

/// The needles' directions on the Sonar panel as drawn (clockwise from up, rad, −π to π), in
/// the order drawn: the speed dial's, then the heading dial's.
fn needles(h: &Harness<'_, Bench>) -> Vec<f32> {
    use dynasim_ui::instruments::NEEDLE;
    h.output()
        .shapes
        .iter()
        .filter_map(|s| match &s.shape {
            egui::Shape::LineSegment { points, stroke } if stroke.color == NEEDLE => {
                let d = points[1] - points[0];
                Some(d.x.atan2(-d.y))
            }
            _ => None,
        })
        .collect()
}

/// The Sonar panel's dials as drawn: the speed needle where the run's speed puts it, moving
/// when the vehicle speeds up; the heading needle east at 90°.
#[test]
fn the_sonar_dials_needles_follow_the_run() {
    use dynasim_ui::instruments::{heading_needle_rad, speed_needle_rad};
    let mut h = harness(bench());
    open(&mut h, "Sonar");
    advance(&mut h, 10);
    let at_start = needles(&h);
    assert_eq!(at_start.len(), 2, "{at_start:?}");
    let sonar = &h.state().console.sonar;
    let expect = speed_needle_rad(sonar.speed_mps, sonar.full_scale_mps);
    assert!(
        (at_start[0] - expect).abs() < 1e-3,
        "speed {} m/s: needle {} rad, expected {expect}",
        sonar.speed_mps,
        at_start[0]
    );
    let east = heading_needle_rad(sonar.heading_deg);
    assert!((at_start[1] - east).abs() < 0.02 && (east - std::f32::consts::FRAC_PI_2).abs() < 0.02);
    // Faster: the speed needle turns clockwise, to where the new speed puts it.
    h.state_mut().world.run.sim.state.nu[0] = 1.2;
    advance(&mut h, 10);
    let faster = needles(&h);
    let sonar = &h.state().console.sonar;
    let expect = speed_needle_rad(sonar.speed_mps, sonar.full_scale_mps);
    assert!(
        (faster[0] - expect).abs() < 1e-3,
        "{} vs {expect}",
        faster[0]
    );
    assert!(
        faster[0] > at_start[0] + 0.5,
        "{} -> {} rad",
        at_start[0],
        faster[0]
    );
}

/// The heights (points) of the rectangles filled with `colour` as drawn.
fn filled(h: &Harness<'_, Bench>, colour: egui::Color32) -> Vec<f32> {
    h.output()
        .shapes
        .iter()
        .filter_map(|s| match &s.shape {
            egui::Shape::Rect(r) if r.fill == colour => Some(r.rect.height()),
            _ => None,
        })
        .collect()
}

/// The Sonar panel's bar graphs as drawn: the Depth bar filled from the surface down to the
/// vehicle's depth, the Floor bar's ground rising from its bottom to the floor, on the 8 ft
/// scale, and the Depth bar deepening as the vehicle dives.
#[test]
fn the_sonar_bar_graphs_fill_to_the_depths() {
    use dynasim_ui::instruments::{bar_fraction, BAR_H, DEPTH_FILL, GROUND_FILL};
    let mut h = harness(bench());
    open(&mut h, "Sonar");
    advance(&mut h, 10);
    let sonar = h.state().console.sonar.clone();
    let depth = filled(&h, DEPTH_FILL);
    assert_eq!(depth.len(), 1);
    let want = bar_fraction(sonar.depth_m, sonar.bar_scale_m) * BAR_H;
    assert!((depth[0] - want).abs() < 0.01, "{} vs {want}", depth[0]);
    let floor = sonar.floor_m.expect("the altimeter sees the pool's floor");
    let ground = filled(&h, GROUND_FILL);
    let want = (1.0 - bar_fraction(floor, sonar.bar_scale_m)) * BAR_H;
    assert!((ground[0] - want).abs() < 0.01, "{} vs {want}", ground[0]);
    // Deeper: the Depth bar's fill grows.
    h.state_mut().world.run.sim.state.position_ned_m.z += 0.6;
    advance(&mut h, 10);
    let deeper = filled(&h, DEPTH_FILL)[0];
    assert!(deeper > depth[0] + 0.2 * BAR_H, "{} -> {deeper}", depth[0]);
}
