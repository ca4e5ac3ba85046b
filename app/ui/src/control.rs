//! DYNASIM's Control Panel (Magrino 1991, App. C §J): the Box, Snake and Figure 8 buttons, the
//! rudder and plane bars, the six RPM bars, the Sep Ruds / Sep Planes / Sep RPM pairings,
//! Neutral, and Auto Depth / Course / Speed.
//!
//! The fin bars are the manual's: two rudder bars, one above the other, and two plane bars side
//! by side, the left bar the port planes and the right bar the starboard planes. The manual
//! calls the rudder bars left and right; our vehicles' rudders stand above and below the hull,
//! so the top bar is the upper rudders and the bottom bar the lower ones. Unless Sep Ruds (Sep
//! Planes) is ticked the two bars move together, so both sides turn (pitch) the vehicle the
//! same way; ticked, each side moves alone (a differential deflection rolls the vehicle). A
//! vehicle with bow fins as well (the NPS AUV III) has a choice of which set the bars drive:
//! the stern fins, the bow fins, or both, the bow planes then deflected against the stern
//! planes so that both pitch the vehicle the same way (bow rudders and stern rudders turn it
//! the same way at the same deflection). The NPS AUV III's eight fins on the bars:
//!
//! | bar              | Stern fins            | Bow fins             |
//! |------------------|-----------------------|----------------------|
//! | Upper rudders    | `rudder_stern_top`    | `rudder_bow_top`     |
//! | Lower rudders    | `rudder_stern_bottom` | `rudder_bow_bottom`  |
//! | Port planes      | `stern_plane_port`    | `bow_plane_port`     |
//! | Starboard planes | `stern_plane_stbd`    | `bow_plane_stbd`     |
//!
//! A fin on the centre line (the NPS AUV's single rudder and stern plane) is on both bars of
//! its kind. Paired RPM bars take the same value, as the manual says. There is no spaceball, so
//! the Mouse box is always on; Soft and Hard Constants were never built and are left out. The
//! bars' ranges are the vehicle's limits (DYNASIM's ±40° and ±1000 rpm were the NPS AUV III's).
//! While a mission flies, the bars show its commands and do not take input.

use crate::{help, Action};
use dynasim_sim::mission::MissionKind;
use dynasim_sim::vehicle::groups;
use dynasim_sim::ScenarioRun;
use dynasim_sim::VehicleModel;
use egui::{Slider, Ui};

/// The largest force (N) or moment (N·m) the panel's Push field takes.
pub const MAX_PANEL_PUSH: f64 = 10_000.0;

/// What a fin does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FinKind {
    /// Turns the vehicle (a vertical fin).
    Rudder,
    /// Pitches it (a horizontal fin).
    Plane,
}

/// The four fin bars.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FinBar {
    /// The top rudder bar: the rudders above the hull (or on its centre line).
    UpperRudder,
    /// The bottom rudder bar: the rudders below the hull (or on its centre line).
    LowerRudder,
    /// The left plane bar: the port planes (or one on the centre line).
    PortPlane,
    /// The right plane bar: the starboard planes (or one on the centre line).
    StarboardPlane,
}

impl FinBar {
    /// All four, in panel order.
    pub const ALL: [FinBar; 4] = [
        FinBar::UpperRudder,
        FinBar::LowerRudder,
        FinBar::PortPlane,
        FinBar::StarboardPlane,
    ];

    /// The label on the panel (and a script's name for the bar).
    pub fn label(self) -> &'static str {
        match self {
            FinBar::UpperRudder => "Upper rudders",
            FinBar::LowerRudder => "Lower rudders",
            FinBar::PortPlane => "Port planes",
            FinBar::StarboardPlane => "Starboard planes",
        }
    }

    /// The bar's hover help.
    pub fn help(self) -> &'static str {
        match self {
            FinBar::UpperRudder => {
                "The rudders above the hull (deg; the manual's top rudder bar). Click anywhere on \
                 the bar to snap there, or drag. Unless Sep Ruds is ticked the lower rudders move \
                 with them. Positive turns to port."
            }
            FinBar::LowerRudder => {
                "The rudders below the hull (deg; the manual's bottom rudder bar). Unless Sep Ruds \
                 is ticked the upper rudders move with them; alone, upper against lower rolls the \
                 vehicle. Positive turns to port."
            }
            FinBar::PortPlane => {
                "The port planes (deg; the manual's left plane bar). Unless Sep Planes is ticked \
                 the starboard planes move with them; alone, port against starboard rolls the \
                 vehicle. Positive stern planes pitch the nose down."
            }
            FinBar::StarboardPlane => {
                "The starboard planes (deg; the manual's right plane bar). Unless Sep Planes is \
                 ticked the port planes move with them. Positive stern planes pitch the nose down."
            }
        }
    }

    /// Rudders or planes.
    pub fn kind(self) -> FinKind {
        match self {
            FinBar::UpperRudder | FinBar::LowerRudder => FinKind::Rudder,
            FinBar::PortPlane | FinBar::StarboardPlane => FinKind::Plane,
        }
    }

    /// The other bar of its kind (Sep Ruds / Sep Planes off move it too).
    pub fn partner(self) -> FinBar {
        match self {
            FinBar::UpperRudder => FinBar::LowerRudder,
            FinBar::LowerRudder => FinBar::UpperRudder,
            FinBar::PortPlane => FinBar::StarboardPlane,
            FinBar::StarboardPlane => FinBar::PortPlane,
        }
    }

    /// Whether a fin of this kind at `position_m` (body frame: x forward, y starboard, z
    /// down) is on this bar's side; one on the centre line is on both.
    fn side_has(self, position_m: [f64; 3]) -> bool {
        const CENTRE_M: f64 = 1e-6;
        let (across, negative) = match self {
            FinBar::UpperRudder => (position_m[2], true),
            FinBar::LowerRudder => (position_m[2], false),
            FinBar::PortPlane => (position_m[1], true),
            FinBar::StarboardPlane => (position_m[1], false),
        };
        across.abs() < CENTRE_M || (across < 0.0) == negative
    }
}

/// Which fins the bars drive, on a vehicle with bow and stern sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FinSet {
    /// The stern fins (the autopilot's).
    Stern,
    /// The bow fins.
    Bow,
    /// Both: bow rudders as the stern rudders, bow planes against the stern planes.
    Both,
}

impl FinSet {
    /// All three, in panel order.
    pub const ALL: [FinSet; 3] = [FinSet::Both, FinSet::Stern, FinSet::Bow];

    /// The radio button's label (a script presses it).
    pub fn label(self) -> &'static str {
        match self {
            FinSet::Stern => "Stern fins",
            FinSet::Bow => "Bow fins",
            FinSet::Both => "Bow & stern",
        }
    }

    /// The radio button's hover help.
    pub fn help(self) -> &'static str {
        match self {
            FinSet::Stern => "The fin bars drive the stern rudders and planes only.",
            FinSet::Bow => "The fin bars drive the bow rudders and planes only.",
            FinSet::Both => {
                "The fin bars drive bow and stern fins together: the bow rudders as the stern \
                 rudders, the bow planes against the stern planes, so that both turn and pitch \
                 the vehicle the same way. The bars read as the stern fins."
            }
        }
    }
}

/// Whether fin actuator `i` of `model` is a bow fin, and its kind, from its groups.
fn fin_place(model: &VehicleModel, i: usize) -> Option<(FinKind, bool)> {
    let member = |g: &str| model.group(g).is_some_and(|m| m.contains(&i));
    if member("bow_rudder") {
        Some((FinKind::Rudder, true))
    } else if member(groups::BOW_PLANE) {
        Some((FinKind::Plane, true))
    } else if member("stern_rudder") || member(groups::RUDDER) {
        Some((FinKind::Rudder, false))
    } else if member(groups::STERN_PLANE) {
        Some((FinKind::Plane, false))
    } else {
        None
    }
}

/// The fins bar `bar` drives in set `set` on `model`: each one's actuator index and the sign
/// of its deflection against the bar's (−1 for a bow plane driven with the stern planes).
pub fn fin_members(model: &VehicleModel, bar: FinBar, set: FinSet) -> Vec<(usize, f64)> {
    model
        .spec
        .fins
        .iter()
        .enumerate()
        .filter_map(|(i, fin)| {
            let (kind, bow) = fin_place(model, i)?;
            let in_set = match set {
                FinSet::Stern => !bow,
                FinSet::Bow => bow,
                FinSet::Both => true,
            };
            let opposed = set == FinSet::Both && bow && kind == FinKind::Plane;
            (kind == bar.kind() && in_set && bar.side_has(fin.position_m))
                .then_some((i, if opposed { -1.0 } else { 1.0 }))
        })
        .collect()
}

/// Whether `model` has bow fins (the bars then offer a choice of set).
pub fn has_bow_fins(model: &VehicleModel) -> bool {
    (0..model.spec.fins.len()).any(|i| fin_place(model, i).is_some_and(|(_, bow)| bow))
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
    /// Upper and lower rudders, port and starboard planes (deg), in [`FinBar::ALL`]'s order,
    /// for the set the bars drive.
    pub fins: [Bar; 4],
    /// Which fins the bars drive.
    pub fin_set: FinSet,
    /// Whether the vehicle has bow fins (the choice of set shows).
    pub has_bow: bool,
    /// Each bar's fins in each set, in [`FinSet::ALL`]'s order: actuator index, sign.
    members: [[Vec<(usize, f64)>; 3]; 4],
    /// Each fin actuator's limit (deg).
    fin_limits_deg: Vec<f64>,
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
    /// The bars are to take their values from the run at the next frame (another set was
    /// chosen).
    pub refollow: bool,
    /// The Push's axis (0–5: surge, sway, heave, roll, pitch, yaw; [`PUSH_AXES`]).
    pub push_axis: usize,
    /// The Push's force (N) or moment (N·m).
    pub push_amount: f64,
    /// How long the Push acts (s).
    pub push_for_s: f64,
}

/// The Push's axes: name, unit.
pub const PUSH_AXES: [(&str, &str); 6] = [
    ("surge", "N"),
    ("sway", "N"),
    ("heave", "N"),
    ("roll", "N·m"),
    ("pitch", "N·m"),
    ("yaw", "N·m"),
];

impl ControlPanel {
    /// The panel for `model`: the bars it has, at the vehicle's limits, all at zero.
    pub fn for_vehicle(model: &VehicleModel) -> ControlPanel {
        let members = FinBar::ALL.map(|b| FinSet::ALL.map(|s| fin_members(model, b, s)));
        let fin_limits_deg = (0..model.spec.fins.len())
            .map(|i| model.actuators[i].limit.to_degrees())
            .collect();
        let has_bow = has_bow_fins(model);
        let rpm = |k: usize| {
            let limit = rpm_actuator(model, k).map(|i| model.actuators[i].limit);
            Bar {
                present: limit.is_some(),
                limit: limit.unwrap_or(1000.0),
                value: 0.0,
            }
        };
        let mut panel = ControlPanel {
            fins: [Bar {
                present: false,
                limit: 40.0,
                value: 0.0,
            }; 4],
            fin_set: if has_bow { FinSet::Both } else { FinSet::Stern },
            has_bow,
            members,
            fin_limits_deg,
            rpm: [0, 1, 2, 3, 4, 5].map(rpm),
            sep_ruds: false,
            sep_planes: false,
            sep_rpm: false,
            auto_depth: false,
            auto_course: false,
            auto_speed: false,
            flying: false,
            can_recover: false,
            refollow: false,
            push_axis: 1,
            push_amount: 50.0,
            push_for_s: 2.0,
        };
        panel.choose_set(panel.fin_set);
        panel
    }

    /// The fins bar `bar` drives in the chosen set: actuator index and sign.
    pub fn members(&self, bar: FinBar) -> &[(usize, f64)] {
        let set = FinSet::ALL.iter().position(|&s| s == self.fin_set);
        &self.members[bar as usize][set.unwrap_or(0)]
    }

    /// Makes the bars drive `set`: which bars are present and their ranges (the smallest
    /// limit among their fins); their values come from the run at the next
    /// [`ControlPanel::follow`].
    pub fn choose_set(&mut self, set: FinSet) {
        self.fin_set = set;
        for bar in FinBar::ALL {
            let limit = self
                .members(bar)
                .iter()
                .filter_map(|&(i, _)| self.fin_limits_deg.get(i).copied())
                .fold(f64::INFINITY, f64::min);
            self.fins[bar as usize].present = limit.is_finite();
            self.fins[bar as usize].limit = if limit.is_finite() { limit } else { 40.0 };
        }
    }

    /// Takes the bars' positions from the run (its commands), e.g. while a mission flies or
    /// after a reset.
    pub fn follow(&mut self, run: &ScenarioRun) {
        self.refollow = false;
        let model = &run.sim.model;
        for bar in FinBar::ALL {
            if let Some(&(i, sign)) = self.members(bar).first() {
                let v = run.sim.actuators.actuators[i].command * sign;
                self.fins[bar as usize].value = v.to_degrees();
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
        // Tight rows: the panel stands above the main menu even at 1280×720.
        ui.spacing_mut().item_spacing.y = 2.0;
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
        ui.horizontal(|ui| {
            if ui.button("Push").on_hover_text(help::PUSH).clicked() {
                out.push(self.push());
            }
            egui::ComboBox::from_id_salt("push axis")
                .selected_text(PUSH_AXES[self.push_axis].0)
                .width(64.0)
                .show_ui(ui, |ui| {
                    for (k, (name, _)) in PUSH_AXES.iter().enumerate() {
                        ui.selectable_value(&mut self.push_axis, k, *name);
                    }
                })
                .response
                .on_hover_text(help::PUSH_AXIS);
            let unit = PUSH_AXES[self.push_axis].1;
            ui.label("of");
            ui.add(
                egui::DragValue::new(&mut self.push_amount)
                    .range(-MAX_PANEL_PUSH..=MAX_PANEL_PUSH)
                    .suffix(format!(" {unit}")),
            )
            .on_hover_text(help::PUSH_AMOUNT)
            .widget_info(|| {
                egui::WidgetInfo::labeled(egui::accesskit::Role::SpinButton, true, "Push amount")
            });
            ui.label("for");
            ui.add(
                egui::DragValue::new(&mut self.push_for_s)
                    .range(0.01..=600.0)
                    .speed(0.1)
                    .suffix(" s"),
            )
            .on_hover_text(help::PUSH_TIME)
            .widget_info(|| {
                egui::WidgetInfo::labeled(egui::accesskit::Role::SpinButton, true, "Push seconds")
            });
        });
        ui.separator();
        if self.has_bow {
            ui.horizontal(|ui| {
                for set in FinSet::ALL {
                    if ui
                        .radio(self.fin_set == set, set.label())
                        .on_hover_text(set.help())
                        .clicked()
                    {
                        self.choose_set(set);
                        self.refollow = true;
                    }
                }
            });
        }
        ui.horizontal(|ui| {
            // The rudder bars, one above the other, each with its value on the left, and the
            // three Sep boxes under them.
            ui.vertical(|ui| {
                ui.spacing_mut().slider_width = 90.0;
                for bar in [FinBar::UpperRudder, FinBar::LowerRudder] {
                    ui.horizontal(|ui| {
                        let b = self.fins[bar as usize];
                        ui.add_sized(
                            [44.0, 18.0],
                            egui::Label::new(format!("{:+.1}°", b.value + 0.0)),
                        )
                        .on_hover_text(bar.help());
                        if let Some(v) = self.fin_bar(ui, bar, false) {
                            out.extend(self.set_fin(bar, v));
                        }
                    });
                }
                ui.horizontal(|ui| {
                    ui.checkbox(&mut self.sep_ruds, "Sep Ruds")
                        .on_hover_text(help::SEP_RUDS);
                    ui.checkbox(&mut self.sep_planes, "Sep Planes")
                        .on_hover_text(help::SEP_PLANES);
                });
            });
            ui.separator();
            // The plane bars side by side, each with its value under it.
            ui.spacing_mut().slider_width = 40.0;
            for bar in [FinBar::PortPlane, FinBar::StarboardPlane] {
                ui.vertical(|ui| {
                    if let Some(v) = self.fin_bar(ui, bar, true) {
                        out.extend(self.set_fin(bar, v));
                    }
                    let b = self.fins[bar as usize];
                    ui.label(format!("{:+.1}°", b.value + 0.0))
                        .on_hover_text(bar.help());
                });
            }
        });
        ui.separator();
        // The six RPM bars in their pairs: main, lateral, vertical; left (fore) and right (aft).
        egui::Grid::new("rpm").num_columns(2).show(ui, |ui| {
            for k in 0..6 {
                let b = self.rpm[k];
                let mut v = b.value;
                ui.spacing_mut().slider_width = 60.0;
                let r = ui
                    .add_enabled(
                        b.present && !self.flying,
                        Slider::new(&mut v, -b.limit..=b.limit)
                            .fixed_decimals(1)
                            .text(RPM_BARS[k].0),
                    )
                    .on_hover_text(help::rpm_bar(k))
                    .on_disabled_hover_text(if b.present {
                        help::BAR_WHILE_FLYING
                    } else {
                        help::NO_SUCH_SCREW
                    });
                if k % 2 == 1 {
                    ui.end_row();
                }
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
            ui.checkbox(&mut self.sep_rpm, "Sep RPM")
                .on_hover_text(help::SEP_RPM);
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

    /// One fin bar: a horizontal bar for a rudder, a vertical one for a plane, its name as
    /// its label (what a script and the screen reader call it); where the operator moved it.
    fn fin_bar(&self, ui: &mut Ui, bar: FinBar, vertical: bool) -> Option<f64> {
        let b = self.fins[bar as usize];
        let mut v = b.value;
        let mut slider = Slider::new(&mut v, -b.limit..=b.limit)
            .show_value(false)
            .text(bar.label());
        if vertical {
            slider = slider.vertical();
        }
        let r = ui
            .add_enabled(b.present && !self.flying, slider)
            .on_hover_text(bar.help())
            .on_disabled_hover_text(if b.present {
                help::BAR_WHILE_FLYING
            } else {
                help::NO_SUCH_FIN
            });
        r.changed().then_some(v)
    }

    /// Moves fin bar `bar` to `deg` (clamped to its range) as the operator would, and its
    /// partner with it unless Sep Ruds / Sep Planes: the actions that carry it out. Nothing
    /// while a mission flies or for a bar the vehicle does not have.
    pub fn set_fin(&mut self, bar: FinBar, deg: f64) -> Vec<Action> {
        let sep = match bar.kind() {
            FinKind::Rudder => self.sep_ruds,
            FinKind::Plane => self.sep_planes,
        };
        let mut out = self.set_one(bar, deg);
        if !sep && !out.is_empty() {
            out.extend(self.set_one(bar.partner(), deg));
        }
        out
    }

    /// Moves both bars of `bar`'s kind to `deg`, whatever Sep Ruds / Sep Planes say (the
    /// arrow keys).
    pub fn set_pair(&mut self, bar: FinBar, deg: f64) -> Vec<Action> {
        let mut out = self.set_one(bar, deg);
        out.extend(self.set_one(bar.partner(), deg));
        out
    }

    /// Moves bar `bar` alone.
    fn set_one(&mut self, bar: FinBar, deg: f64) -> Vec<Action> {
        let k = bar as usize;
        let b = self.fins[k];
        if !b.present || self.flying {
            return Vec::new();
        }
        let v = deg.clamp(-b.limit, b.limit);
        self.fins[k].value = v;
        vec![Action::Fin {
            bar,
            set: self.fin_set,
            deg: v,
        }]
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

    /// The Push as the panel is set: its axis, amount and time.
    pub fn push(&self) -> Action {
        let mut w = [0.0; 6];
        w[self.push_axis.min(5)] = self.push_amount;
        Action::Push(dynasim_sim::scenario::PushSpec {
            surge_n: w[0],
            sway_n: w[1],
            heave_n: w[2],
            roll_nm: w[3],
            pitch_nm: w[4],
            yaw_nm: w[5],
            for_s: self.push_for_s,
        })
    }

    /// Neutral: every bar to zero.
    pub fn neutral(&mut self) -> Action {
        for b in self.fins.iter_mut().chain(&mut self.rpm) {
            b.value = 0.0;
        }
        Action::Neutral
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use dynasim_sim::catalog;

    /// Every fin of every built-in vehicle is on a bar of its kind in the stern or the bow set,
    /// so Sep Ruds / Sep Planes and the choice of set reach each one alone.
    #[test]
    fn every_fin_of_every_vehicle_is_on_a_bar() {
        for (name, text) in catalog::BUILTIN {
            let model = VehicleModel::from_toml(
                std::path::Path::new(name),
                text,
                dynasim_sim::environment::Water::default(),
            )
            .unwrap();
            for i in 0..model.spec.fins.len() {
                let on: Vec<_> = FinBar::ALL
                    .into_iter()
                    .flat_map(|b| [FinSet::Stern, FinSet::Bow].map(|s| (b, s)))
                    .filter(|&(b, s)| fin_members(&model, b, s).iter().any(|m| m.0 == i))
                    .collect();
                assert!(
                    !on.is_empty(),
                    "{name}: {} on no bar",
                    model.actuators[i].name
                );
                assert!(
                    on.iter().all(|(b, _)| b.kind() == on[0].0.kind()),
                    "{name}: {} on bars of both kinds",
                    model.actuators[i].name
                );
            }
        }
    }
}
