//! DYNASIM's Control Panel (Magrino 1991, App. C §J): the Box, Snake and Figure 8 buttons, the
//! rudder and plane bars, the six RPM bars, the Sep Ruds / Sep Planes / Sep RPM pairings,
//! Neutral, and Auto Depth / Course / Speed.
//!
//! Our readings of the manual: the left and right rudder (plane) bars are the bow and stern
//! rudders (planes) of the NPS AUV III; "an opposite reaction on the other side" without Sep
//! Ruds is what turns the vehicle with both, which in this simulator's fin convention is the
//! same command on both (the autopilot commands them alike), so a coupled bar follows the
//! other. Paired RPM bars take the same value, as the manual says. There is no spaceball, so
//! the Mouse box is always on; Soft and Hard Constants were never built and are left out.
//! The bars' ranges are the vehicle's limits (DYNASIM's ±40° and ±1000 rpm were the NPS AUV
//! III's). While a mission flies, the bars show its commands and do not take input.

use crate::{help, Action};
use dynasim_sim::mission::MissionKind;
use dynasim_sim::vehicle::groups;
use dynasim_sim::ScenarioRun;
use dynasim_sim::VehicleModel;
use egui::{Slider, Ui};

/// The fin bars.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FinBar {
    /// Bow rudders (the manual's left rudder bar).
    BowRudder,
    /// Stern rudders (right rudder bar); all rudders on a vehicle that does not split them.
    SternRudder,
    /// Bow planes (left plane bar).
    BowPlane,
    /// Stern planes (right plane bar).
    SternPlane,
}

impl FinBar {
    /// The bar's hover help.
    pub fn help(self) -> &'static str {
        match self {
            FinBar::BowRudder => {
                "Bow rudders (deg). Click anywhere on the bar to snap there, or drag. Unless Sep \
                 Ruds is ticked the stern rudders move with it, so both turn the vehicle the same \
                 way. Positive turns to port."
            }
            FinBar::SternRudder => {
                "Stern rudders (deg); on a vehicle with one set of rudders, all of them. Unless Sep \
                 Ruds is ticked the bow rudders move with it. Positive turns to port."
            }
            FinBar::BowPlane => {
                "Bow planes (deg). Unless Sep Planes is ticked the stern planes move with it. \
                 Positive pushes the bow up."
            }
            FinBar::SternPlane => {
                "Stern planes (deg). Unless Sep Planes is ticked the bow planes move with it. \
                 Positive pitches the nose down."
            }
        }
    }

    /// All four, in panel order.
    pub const ALL: [FinBar; 4] = [
        FinBar::BowRudder,
        FinBar::SternRudder,
        FinBar::BowPlane,
        FinBar::SternPlane,
    ];

    /// The label on the panel.
    pub fn label(self) -> &'static str {
        match self {
            FinBar::BowRudder => "Bow rudders",
            FinBar::SternRudder => "Stern rudders",
            FinBar::BowPlane => "Bow planes",
            FinBar::SternPlane => "Stern planes",
        }
    }

    /// The vehicle's actuator group this bar moves, if it has one.
    pub fn group(self, model: &VehicleModel) -> Option<&'static str> {
        let first =
            |names: &[&'static str]| names.iter().copied().find(|g| model.group(g).is_some());
        match self {
            FinBar::BowRudder => first(&["bow_rudder"]),
            FinBar::SternRudder => first(&["stern_rudder", groups::RUDDER]),
            FinBar::BowPlane => first(&[groups::BOW_PLANE]),
            FinBar::SternPlane => first(&[groups::STERN_PLANE]),
        }
    }

    /// The bar it is paired with (Sep Ruds / Sep Planes off).
    fn partner(self) -> FinBar {
        match self {
            FinBar::BowRudder => FinBar::SternRudder,
            FinBar::SternRudder => FinBar::BowRudder,
            FinBar::BowPlane => FinBar::SternPlane,
            FinBar::SternPlane => FinBar::BowPlane,
        }
    }
}

/// The six RPM bars: label, the vehicle group and which member of it.
pub const RPM_BARS: [(&str, &str, usize); 6] = [
    ("L. M. RPM", groups::MAIN, 0),
    ("R. M. RPM", groups::MAIN, 1),
    ("F. H. RPM", groups::LATERAL, 0),
    ("R. H. RPM", groups::LATERAL, 1),
    ("F. V. RPM", groups::VERTICAL, 0),
    ("R. V. RPM", groups::VERTICAL, 1),
];

/// The actuator an RPM bar drives on `model`, if it has one.
pub fn rpm_actuator(model: &VehicleModel, bar: usize) -> Option<usize> {
    let (_, group, k) = RPM_BARS.get(bar)?;
    model.group(group)?.get(*k).copied()
}

/// One bar: present on this vehicle or not, its range, its value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bar {
    /// Whether the vehicle has what it drives.
    pub present: bool,
    /// ± range (deg for fins, rpm).
    pub limit: f64,
    /// Where it stands (deg or rpm).
    pub value: f64,
}

/// The Control Panel's state.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlPanel {
    /// Bow rudders, stern rudders, bow planes, stern planes (deg).
    pub fins: [Bar; 4],
    /// The six RPM bars (rpm).
    pub rpm: [Bar; 6],
    /// Sep Ruds: the rudder bars move alone.
    pub sep_ruds: bool,
    /// Sep Planes: the plane bars move alone.
    pub sep_planes: bool,
    /// Sep RPM: the six RPM bars move alone (else in pairs).
    pub sep_rpm: bool,
    /// Auto Depth.
    pub auto_depth: bool,
    /// Auto Course.
    pub auto_course: bool,
    /// Auto Speed.
    pub auto_speed: bool,
    /// Whether a mission is flying (the bars then show its commands).
    pub flying: bool,
    /// Whether the scenario has a `[recovery]` approach (the Recover button shows).
    pub can_recover: bool,
}

impl ControlPanel {
    /// The panel for `model`: the bars it has, at the vehicle's limits, all at zero.
    pub fn for_vehicle(model: &VehicleModel) -> ControlPanel {
        let fin = |b: FinBar| {
            let limit = b
                .group(model)
                .and_then(|g| model.group(g))
                .and_then(|m| m.first())
                .map(|&i| model.actuators[i].limit.to_degrees());
            Bar {
                present: limit.is_some(),
                limit: limit.unwrap_or(40.0),
                value: 0.0,
            }
        };
        let rpm = |k: usize| {
            let limit = rpm_actuator(model, k).map(|i| model.actuators[i].limit);
            Bar {
                present: limit.is_some(),
                limit: limit.unwrap_or(1000.0),
                value: 0.0,
            }
        };
        ControlPanel {
            fins: FinBar::ALL.map(fin),
            rpm: [0, 1, 2, 3, 4, 5].map(rpm),
            sep_ruds: false,
            sep_planes: false,
            sep_rpm: false,
            auto_depth: false,
            auto_course: false,
            auto_speed: false,
            flying: false,
            can_recover: false,
        }
    }

    /// Takes the bars' positions from the run (its commands), e.g. while a mission flies or
    /// after a reset.
    pub fn follow(&mut self, run: &ScenarioRun) {
        let model = &run.sim.model;
        for (bar, b) in FinBar::ALL.iter().zip(&mut self.fins) {
            if let Some(v) = bar.group(model).and_then(|g| run.commanded(g)) {
                b.value = v.to_degrees();
            }
        }
        for (k, b) in self.rpm.iter_mut().enumerate() {
            if let Some(i) = rpm_actuator(model, k) {
                b.value = run.sim.actuators.actuators[i].command;
            }
        }
        // A mission or the recovery approach has the bars.
        self.flying = run.mission.is_some() || run.approach.as_ref().is_some_and(|a| a.flying());
        self.can_recover = run.approach.is_some();
        self.auto_depth = run.holds.depth_m.is_some();
        self.auto_course = run.holds.heading_rad.is_some();
        self.auto_speed = run.holds.speed_mps.is_some();
    }

    /// Draws the panel's contents; what the operator did comes back as actions.
    pub fn ui(&mut self, ui: &mut Ui) -> Vec<Action> {
        let mut out = Vec::new();
        ui.horizontal(|ui| {
            for (label, kind) in [
                ("Box", MissionKind::Box),
                ("Snake", MissionKind::Snake),
                ("Figure 8", MissionKind::Figure8),
            ] {
                if ui
                    .button(label)
                    .on_hover_text(help::pattern(kind))
                    .clicked()
                {
                    out.push(Action::Mission(kind));
                }
            }
            if ui
                .add_enabled(self.flying, egui::Button::new("Manual"))
                .on_hover_text(help::MANUAL)
                .on_disabled_hover_text(help::MANUAL)
                .clicked()
            {
                out.push(Action::Manual);
            }
            if self.can_recover && ui.button("Recover").on_hover_text(help::RECOVER).clicked() {
                out.push(Action::Recover);
            }
        });
        ui.separator();
        egui::Grid::new("fins").num_columns(2).show(ui, |ui| {
            for (k, bar) in FinBar::ALL.into_iter().enumerate() {
                let b = self.fins[k];
                let mut v = b.value;
                let r = ui
                    .add_enabled(
                        b.present && !self.flying,
                        Slider::new(&mut v, -b.limit..=b.limit)
                            .fixed_decimals(1)
                            .suffix("°")
                            .text(bar.label()),
                    )
                    .on_hover_text(bar.help())
                    .on_disabled_hover_text(help::BAR_WHILE_FLYING);
                ui.end_row();
                if r.changed() {
                    out.extend(self.set_fin(bar, v));
                }
            }
        });
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.sep_ruds, "Sep Ruds")
                .on_hover_text(help::SEP_RUDS);
            ui.checkbox(&mut self.sep_planes, "Sep Planes")
                .on_hover_text(help::SEP_PLANES);
            ui.checkbox(&mut self.sep_rpm, "Sep RPM")
                .on_hover_text(help::SEP_RPM);
        });
        ui.separator();
        egui::Grid::new("rpm").num_columns(2).show(ui, |ui| {
            for k in 0..6 {
                let b = self.rpm[k];
                let mut v = b.value;
                let r = ui
                    .add_enabled(
                        b.present && !self.flying,
                        Slider::new(&mut v, -b.limit..=b.limit)
                            .fixed_decimals(1)
                            .text(RPM_BARS[k].0),
                    )
                    .on_hover_text(help::rpm_bar(k))
                    .on_disabled_hover_text(help::BAR_WHILE_FLYING);
                ui.end_row();
                if r.changed() {
                    out.extend(self.set_rpm(k, v));
                }
            }
        });
        ui.separator();
        ui.horizontal(|ui| {
            if ui.button("Neutral").on_hover_text(help::NEUTRAL).clicked() {
                out.push(self.neutral());
            }
            let holds = [
                (&mut self.auto_depth, Hold::Depth),
                (&mut self.auto_course, Hold::Course),
                (&mut self.auto_speed, Hold::Speed),
            ];
            for (on, hold) in holds {
                if ui
                    .checkbox(on, hold.label())
                    .on_hover_text(hold.help())
                    .changed()
                {
                    out.push(Action::Hold { hold, on: *on });
                }
            }
        });
        out
    }

    /// Moves fin bar `bar` to `deg` (clamped to its range) as the operator would, and its
    /// partner with it unless Sep Ruds / Sep Planes: the actions that carry it out. Nothing
    /// while a mission flies or for a bar the vehicle does not have.
    pub fn set_fin(&mut self, bar: FinBar, deg: f64) -> Vec<Action> {
        let k = bar as usize;
        let b = self.fins[k];
        if !b.present || self.flying {
            return Vec::new();
        }
        let v = deg.clamp(-b.limit, b.limit);
        self.fins[k].value = v;
        let mut out = vec![fin_action(bar, v)];
        let sep = match bar {
            FinBar::BowRudder | FinBar::SternRudder => self.sep_ruds,
            FinBar::BowPlane | FinBar::SternPlane => self.sep_planes,
        };
        let partner = bar.partner() as usize;
        if !sep && self.fins[partner].present {
            let p = v.clamp(-self.fins[partner].limit, self.fins[partner].limit);
            self.fins[partner].value = p;
            out.push(fin_action(bar.partner(), p));
        }
        out
    }

    /// Moves RPM bar `k` (0–5, [`RPM_BARS`]) to `rpm` (clamped), and its pair with it unless
    /// Sep RPM: the actions that carry it out.
    pub fn set_rpm(&mut self, k: usize, rpm: f64) -> Vec<Action> {
        let Some(b) = self.rpm.get(k).copied() else {
            return Vec::new();
        };
        if !b.present || self.flying {
            return Vec::new();
        }
        let v = rpm.clamp(-b.limit, b.limit);
        self.rpm[k].value = v;
        let mut out = vec![Action::Rpm { bar: k, rpm: v }];
        let partner = k ^ 1;
        if !self.sep_rpm && self.rpm[partner].present {
            let p = v.clamp(-self.rpm[partner].limit, self.rpm[partner].limit);
            self.rpm[partner].value = p;
            out.push(Action::Rpm {
                bar: partner,
                rpm: p,
            });
        }
        out
    }

    /// Neutral: every bar to zero.
    pub fn neutral(&mut self) -> Action {
        for b in self.fins.iter_mut().chain(&mut self.rpm) {
            b.value = 0.0;
        }
        Action::Neutral
    }
}

fn fin_action(bar: FinBar, deg: f64) -> Action {
    Action::Fin { bar, deg }
}

/// DYNASIM's Auto boxes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// Auto Depth: the depth when switched on.
    Depth,
    /// Auto Course: the heading when switched on.
    Course,
    /// Auto Speed: the speed when switched on.
    Speed,
}

impl Hold {
    /// The box's hover help.
    pub fn help(self) -> &'static str {
        match self {
            Hold::Depth => "Hold the depth the vehicle is at now with the planes; the plane bars then have no effect.",
            Hold::Course => "Hold the present heading with the rudders; the rudder bars then have no effect.",
            Hold::Speed => "Hold the present speed with the main screws; the RPM bars then have no effect on speed.",
        }
    }

    /// The box's label.
    pub fn label(self) -> &'static str {
        match self {
            Hold::Depth => "Auto Depth",
            Hold::Course => "Auto Course",
            Hold::Speed => "Auto Speed",
        }
    }
}
