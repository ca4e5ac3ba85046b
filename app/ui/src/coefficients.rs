//! The Coefficients panel (Magrino 1991, App. C §C): the manual's selectors (Added Mass, Surge,
//! Sway, Heave, Roll, Pitch, Yaw) and beyond them the cross-flow, mass properties and actuator
//! constants, each coefficient of the vehicle file as a slider with a numeric field (its name
//! as in the file, unit, base value, a mark where it differs from the base, a reset), a reset
//! per table, Save File and Read File. A change takes effect at the next physics step; an edit
//! that leaves the model unusable is refused with the reason.
//!
//! Beyond DYNASIM, what a tuner needs: the standard manoeuvre figures (turning circle, 20/20
//! zig-zag, dive) of the base and the edited model side by side, recomputed in the background
//! after each change, and a ghost of the base vehicle flying the same commands (drawn by the
//! window); with a measured run read into the session (`dynasim window --log`), the base and
//! edited models' fit to it (its commands replayed, the RMS differences), recomputed as a
//! slider moves.

use crate::action::{Action, HostAction};
use dynasim_sim::manoeuvres::{FigureRequest, FiguresJob, StandardFigures};
use dynasim_sim::tuning::{Coefficient, CoefficientTable, Tuning};
use dynasim_sim::VehicleModel;
use egui::{Color32, Ui};

/// The figures of one model: being computed, or done.
#[derive(Debug, Default)]
pub struct Figures {
    job: Option<FiguresJob>,
    /// The last result.
    pub result: Option<Result<StandardFigures, String>>,
}

impl Figures {
    /// Starts computing the figures of `model` (the one under way is dropped).
    pub fn start(&mut self, model: VehicleModel, request: FigureRequest) {
        if let Some(old) = self.job.take() {
            old.cancel();
        }
        self.job = Some(FiguresJob::spawn(model, request));
    }

    /// Takes the result if the job is done; whether one came.
    pub fn poll(&mut self) -> bool {
        let Some(job) = self.job.as_mut() else {
            return false;
        };
        match job.poll() {
            Some(r) => {
                self.result = Some(r.clone());
                self.job = None;
                true
            }
            None => false,
        }
    }

    /// Whether a computation is under way.
    pub fn busy(&self) -> bool {
        self.job.is_some()
    }

    /// Waits for the computation under way (tests, headless).
    pub fn wait(&mut self) {
        if let Some(job) = self.job.take() {
            self.result = Some(job.wait());
        }
    }
}

/// How far a model's replay of a measured run is from it: the few figures the panel shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitFigures {
    /// RMS of the position difference (m, all three axes).
    pub position_rms_m: f64,
    /// RMS of the heading difference (deg).
    pub heading_rms_deg: f64,
    /// RMS of the surge difference (m/s).
    pub surge_rms_mps: f64,
    /// RMS of the yaw-rate difference (deg/s).
    pub yaw_rate_rms_degps: f64,
    /// Whether the replay stopped before the log's end (the model diverged).
    pub stopped: bool,
}

impl FitFigures {
    /// The figures of a comparison.
    pub fn of(c: &dynasim_sim::compare::Comparison) -> FitFigures {
        let rms = |name: &str| c.channel(name).map_or(f64::NAN, |f| f.rms);
        FitFigures {
            position_rms_m: (rms("x_m").powi(2) + rms("y_m").powi(2) + rms("z_m").powi(2)).sqrt(),
            heading_rms_deg: rms("yaw_rad").to_degrees(),
            surge_rms_mps: rms("u_mps"),
            yaw_rate_rms_degps: rms("r_radps").to_degrees(),
            stopped: c.stopped.is_some(),
        }
    }
}

/// One model's replay of the session's measured run, in the background: at most one runs at a
/// time, and a model asked for while one runs waits for it (only the latest waits), so that
/// dragging a slider keeps one replay going and the figure follows the drag.
#[derive(Debug, Default)]
pub struct FitJob {
    running: Option<std::thread::JoinHandle<Result<FitFigures, String>>>,
    pending: Option<VehicleModel>,
    /// The last result.
    pub result: Option<Result<FitFigures, String>>,
}

/// A measured run the panel fits the model to.
#[derive(Debug)]
pub struct LogFit {
    /// The log.
    pub log: std::sync::Arc<dynasim_sim::compare::log::Log>,
    /// Its file's name, as the panel shows it.
    pub label: String,
    /// The physics step and mode of the replays.
    pub dt_s: f64,
    /// Dynamic or kinematic.
    pub mode: dynasim_sim::scenario::Mode,
    /// The base model's fit.
    pub base: FitJob,
    /// The edited model's fit.
    pub edited: FitJob,
    /// Whether the session can estimate coefficients from the log ("Fit to log").
    pub can_identify: bool,
    /// The estimation under way.
    pub identifying:
        Option<std::thread::JoinHandle<Result<Vec<crate::reference::Estimate>, String>>>,
    /// The last estimation's result, as applied.
    pub identified: Option<Result<Vec<crate::reference::Estimate>, String>>,
}

impl LogFit {
    /// Starts the replay of `model` in `job` (or queues it behind the one running).
    pub fn start(&mut self, edited: bool, model: VehicleModel) {
        let job = if edited {
            &mut self.edited
        } else {
            &mut self.base
        };
        job.pending = Some(model);
        let (log, dt_s, mode) = (self.log.clone(), self.dt_s, self.mode);
        job.launch(&log, dt_s, mode);
    }

    /// Takes finished replays and starts waiting ones; whether a result came.
    pub fn poll(&mut self) -> bool {
        let (log, dt_s, mode) = (self.log.clone(), self.dt_s, self.mode);
        let a = self.base.poll(&log, dt_s, mode);
        let b = self.edited.poll(&log, dt_s, mode);
        a || b
    }

    /// Waits for every replay asked for (tests, headless).
    pub fn wait(&mut self) {
        let (log, dt_s, mode) = (self.log.clone(), self.dt_s, self.mode);
        for job in [&mut self.base, &mut self.edited] {
            while job.running.is_some() || job.pending.is_some() {
                if let Some(h) = job.running.take() {
                    job.result = Some(h.join().unwrap_or_else(|_| Err("the replay failed".into())));
                }
                job.launch(&log, dt_s, mode);
            }
        }
    }

    /// Whether a replay is under way or waiting.
    pub fn busy(&self) -> bool {
        [&self.base, &self.edited]
            .iter()
            .any(|j| j.running.is_some() || j.pending.is_some())
    }
}

impl FitJob {
    fn launch(
        &mut self,
        log: &std::sync::Arc<dynasim_sim::compare::log::Log>,
        dt_s: f64,
        mode: dynasim_sim::scenario::Mode,
    ) {
        if self.running.is_some() {
            return;
        }
        let Some(model) = self.pending.take() else {
            return;
        };
        let log = log.clone();
        self.running = Some(std::thread::spawn(move || {
            use dynasim_sim::compare::{compare, Start};
            compare(&model, &log, Start::FromLog { dt_s, mode })
                .map(|c| FitFigures::of(&c))
                .map_err(|e| e.to_string())
        }));
    }

    fn poll(
        &mut self,
        log: &std::sync::Arc<dynasim_sim::compare::log::Log>,
        dt_s: f64,
        mode: dynasim_sim::scenario::Mode,
    ) -> bool {
        let done = self.running.as_ref().is_some_and(|h| h.is_finished());
        if done {
            if let Some(h) = self.running.take() {
                self.result = Some(h.join().unwrap_or_else(|_| Err("the replay failed".into())));
            }
        }
        self.launch(log, dt_s, mode);
        done
    }
}

/// A session's tuning: the coefficients, and the figures of the base and edited models.
#[derive(Debug)]
pub struct Tuned {
    /// The vehicle file as the base, and the edits.
    pub tuning: Tuning,
    /// The manoeuvres the figures are of.
    pub request: FigureRequest,
    /// The base model's figures.
    pub base: Figures,
    /// The edited model's figures.
    pub edited: Figures,
    /// The base and edited models' fit to the session's measured run, with a log read in.
    pub fit: Option<LogFit>,
}

impl Tuned {
    /// Tuning `tuning` with figures at `request`; the base figures start at once.
    pub fn new(tuning: Tuning, request: FigureRequest) -> Tuned {
        let mut base = Figures::default();
        base.start(tuning.model().clone(), request);
        Tuned {
            tuning,
            request,
            base,
            edited: Figures::default(),
            fit: None,
        }
    }

    /// Whether any coefficient differs from the base.
    pub fn edited(&self) -> bool {
        self.tuning.changed().next().is_some()
    }
}

/// The panel's own state.
#[derive(Debug, Clone)]
pub struct CoefficientsPanel {
    /// The selector shown.
    pub table: CoefficientTable,
    /// Where Save File writes.
    pub save_path: String,
    /// What Read File reads.
    pub read_path: String,
}

impl Default for CoefficientsPanel {
    fn default() -> Self {
        CoefficientsPanel {
            table: CoefficientTable::AddedMass,
            save_path: "tuned-vehicle.toml".into(),
            read_path: String::new(),
        }
    }
}

/// The slider's range for `c`: round its base (three times its size either way, or, for a
/// base of zero, as far as the largest coefficient of its table), always including the value.
pub fn range(c: &Coefficient, table_scale: f64) -> std::ops::RangeInclusive<f64> {
    let span = if c.base != 0.0 {
        2.0 * c.base.abs()
    } else if table_scale > 0.0 {
        table_scale
    } else {
        1.0
    };
    let lo = (c.base - span).min(c.current);
    let hi = (c.base + span).max(c.current);
    lo..=hi
}

impl CoefficientsPanel {
    /// Draws the panel for `tuned`; the actions it asks for.
    pub fn ui(&mut self, ui: &mut Ui, tuned: &Tuned) -> Vec<Action> {
        let mut out = Vec::new();
        ui.horizontal_wrapped(|ui| {
            for t in CoefficientTable::ALL {
                let n = tuned.tuning.table(t).count();
                if n > 0 {
                    let changed = tuned.tuning.table(t).any(Coefficient::is_changed);
                    let label = if changed {
                        format!("{} *", t.label())
                    } else {
                        t.label().to_string()
                    };
                    ui.selectable_value(&mut self.table, t, label)
                        .on_hover_text(format!(
                            "Show {}; each row gives its unit, and * marks a table with a changed value.",
                            table_hover(t)
                        ));
                }
            }
        });
        ui.separator();
        out.extend(self.table_ui(ui, tuned));
        ui.separator();
        out.extend(figures_ui(ui, tuned));
        ui.separator();
        ui.horizontal(|ui| {
            let l = ui.label("Vehicle file");
            ui.text_edit_singleline(&mut self.save_path)
                .labelled_by(l.id)
                .on_hover_text("Where Save File writes the tuned vehicle (a path; relative to the working directory).");
            if ui
                .button("Save File")
                .on_hover_text("Write the tuned vehicle as a complete vehicle file: the base file with the changed values, each marked with its base value.")
                .clicked()
            {
                out.push(Action::Host(HostAction::SaveVehicle(self.save_path.clone().into())));
            }
        });
        ui.horizontal(|ui| {
            let l = ui.label("Base file");
            ui.text_edit_singleline(&mut self.read_path)
                .labelled_by(l.id)
                .on_hover_text("The vehicle file Read File takes as the new base (a path).");
            if ui
                .add_enabled(!self.read_path.is_empty(), egui::Button::new("Read File"))
                .on_hover_text("Read a vehicle file as the new base (its coefficients replace the base values).")
                .clicked()
            {
                out.push(Action::Host(HostAction::ReadVehicle(self.read_path.clone().into())));
            }
        });
        out
    }

    /// The selected table's coefficients.
    fn table_ui(&mut self, ui: &mut Ui, tuned: &Tuned) -> Vec<Action> {
        let mut out = Vec::new();
        let coefficients: Vec<&Coefficient> = tuned.tuning.table(self.table).collect();
        let scale = coefficients
            .iter()
            .map(|c| c.base.abs())
            .fold(0.0_f64, f64::max);
        ui.horizontal(|ui| {
            ui.strong(self.table.label());
            if ui
                .add_enabled(
                    coefficients.iter().any(|c| c.is_changed()),
                    egui::Button::new("Reset table"),
                )
                .on_hover_text("Every coefficient of this table back to its base value.")
                .on_disabled_hover_text("Nothing in this table differs from the base.")
                .clicked()
            {
                out.push(Action::Host(HostAction::ResetTable(self.table)));
            }
        });
        // The table scrolls; it leaves room for the figures and the file rows on a small screen.
        let table_h = (ui.ctx().content_rect().height() - 480.0).clamp(120.0, 300.0);
        egui::ScrollArea::vertical()
            .max_height(table_h)
            .show(ui, |ui| {
                egui::Grid::new("coefficients")
                    .num_columns(5)
                    .striped(true)
                    .show(ui, |ui| {
                        for c in coefficients {
                            let mark = if c.is_changed() { "*" } else { " " };
                            let name = match &c.actuator {
                                Some(a) => format!("{a}: {}", c.name),
                                None => c.name.clone(),
                            };
                            let mut hover =
                                format!("{}\nunit: {}\nbase value: {}", c.key, c.unit, c.base);
                            if !c.comment.is_empty() {
                                hover.push_str(&format!("\nin the file: {}", c.comment));
                            }
                            ui.label(mark).on_hover_text(hover.clone());
                            let mut v = c.current;
                            let slider = ui
                                .add(
                                    egui::Slider::new(&mut v, range(c, scale))
                                        .show_value(false)
                                        .text(name),
                                )
                                .on_hover_text(hover);
                            let field = ui
                                .add(
                                    egui::DragValue::new(&mut v)
                                        .speed((c.base.abs().max(scale) * 1e-3).max(1e-9)),
                                )
                                .labelled_by(slider.id);
                            if (slider.changed() || field.changed())
                                && v.to_bits() != c.current.to_bits()
                            {
                                out.push(Action::Host(HostAction::Coefficient {
                                    key: c.key.clone(),
                                    value: v,
                                }));
                            }
                            ui.label(&c.unit);
                            if ui
                                .add_enabled(c.is_changed(), egui::Button::new("reset").small())
                                .on_hover_text(format!("back to {}", c.base))
                                .clicked()
                            {
                                out.push(Action::Host(HostAction::ResetCoefficient(c.key.clone())));
                            }
                            ui.end_row();
                        }
                    });
            });
        out
    }
}

/// What a table selector's table holds, for its hover text.
fn table_hover(t: CoefficientTable) -> &'static str {
    match t {
        CoefficientTable::AddedMass => "the added-mass derivatives, [added_mass.derivatives] (Xudot, Yvdot, …)",
        CoefficientTable::Surge => "the surge force terms, [hydro.X]: one coefficient per polynomial term of the velocities and fin angles (\"v*v\", \"w*q\", …)",
        CoefficientTable::Sway => "the sway force terms, [hydro.Y]: one coefficient per polynomial term of the velocities and fin angles (\"u*v\", \"u*r\", …)",
        CoefficientTable::Heave => "the heave force terms, [hydro.Z]: one coefficient per polynomial term of the velocities and fin angles (\"u*w\", \"u*q\", …)",
        CoefficientTable::Roll => "the roll moment terms, [hydro.K]: one coefficient per polynomial term of the velocities and fin angles (\"u*v\", \"|u|*p\", …)",
        CoefficientTable::Pitch => "the pitch moment terms, [hydro.M]: one coefficient per polynomial term of the velocities and fin angles (\"u*w\", \"u*q\", …)",
        CoefficientTable::Yaw => "the yaw moment terms, [hydro.N]: one coefficient per polynomial term of the velocities and fin angles (\"u*v\", \"u*r\", …)",
        CoefficientTable::Crossflow => "the strip-theory cross-flow drag coefficients, [crossflow] (cd_y, cd_z)",
        CoefficientTable::Mass => "the mass properties, [mass]: mass (kg), weight and buoyancy (N), the centres of gravity and buoyancy (m), the moments of inertia (kg·m²)",
        CoefficientTable::Actuators => "the fins' lift constants, the propellers' thrust constants and the slipstream ([[fins]], [[propellers]], [slipstream])",
    }
}

/// One figure read from a set of standard manoeuvre figures.
type Figure = fn(&StandardFigures) -> Option<f64>;

/// The base and edited figures side by side (and, with a log, the fit to it).
fn figures_ui(ui: &mut Ui, tuned: &Tuned) -> Option<Action> {
    let r = tuned.request;
    ui.label(format!(
        "Standard manoeuvres at {:.0} rpm: turning circle and zig-zag at {:.0}° rudder, dive at {:.0}° stern plane",
        r.rpm, r.rudder_deg, r.stern_plane_deg
    ));
    let base = tuned.base.result.as_ref();
    let edited = if tuned.edited() {
        tuned.edited.result.as_ref().or(base)
    } else {
        base
    };
    let busy = tuned.base.busy() || tuned.edited.busy();
    let m = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.2}"));
    let rows: [(&str, Figure); 9] = [
        ("advance (m)", |f| f.turning_circle.advance_m),
        ("transfer (m)", |f| f.turning_circle.transfer_m),
        ("tactical diameter (m)", |f| {
            f.turning_circle.tactical_diameter_m
        }),
        ("steady diameter (m)", |f| {
            f.turning_circle.steady_diameter_m
        }),
        ("steady speed (m/s)", |f| f.turning_circle.steady_speed_mps),
        // A turn at fixed planes may spiral down or up: how far it went.
        ("turn's depth change (m)", |f| {
            Some(f.turning_circle.depth_change_m)
        }),
        ("first overshoot (°)", |f| {
            f.zigzag.overshoots_deg.first().copied()
        }),
        ("depth at 60 s (m)", |f| Some(f.dive.depth_at_60s_m)),
        ("pitch at 60 s (°)", |f| Some(f.dive.pitch_at_60s_deg)),
    ];
    egui::Grid::new("figures")
        .num_columns(3)
        .striped(true)
        .show(ui, |ui| {
            ui.strong("");
            ui.strong("base");
            ui.strong(if busy {
                "edited (computing…)"
            } else {
                "edited"
            });
            ui.end_row();
            for (label, get) in rows {
                ui.label(label);
                let cell = |r: Option<&Result<StandardFigures, String>>| match r {
                    Some(Ok(f)) => m(get(f)),
                    Some(Err(_)) => "error".into(),
                    None => "…".into(),
                };
                let (b, e) = (cell(base), cell(edited));
                ui.label(&b);
                if b != e {
                    ui.colored_label(Color32::from_rgb(240, 190, 60), e);
                } else {
                    ui.label(e);
                }
                ui.end_row();
            }
        });
    for r in [base, edited].into_iter().flatten() {
        if let Err(e) = r {
            ui.colored_label(Color32::from_rgb(230, 60, 60), e);
        }
    }
    tuned.fit.as_ref().and_then(|fit| fit_ui(ui, tuned, fit))
}

/// One figure read from a fit.
type FitFigure = fn(&FitFigures) -> f64;

/// The base and edited models' fit to the measured run: its replay's RMS differences.
fn fit_ui(ui: &mut Ui, tuned: &Tuned, fit: &LogFit) -> Option<Action> {
    ui.label(format!(
        "Fit to {} (its commands replayed from its first row; smaller is closer)",
        fit.label
    ));
    let base = fit.base.result.as_ref();
    let edited = if tuned.edited() {
        fit.edited.result.as_ref().or(base)
    } else {
        base
    };
    let rows: [(&str, FitFigure); 4] = [
        ("position rms (m)", |f| f.position_rms_m),
        ("heading rms (°)", |f| f.heading_rms_deg),
        ("surge rms (m/s)", |f| f.surge_rms_mps),
        ("yaw rate rms (°/s)", |f| f.yaw_rate_rms_degps),
    ];
    egui::Grid::new("fit")
        .num_columns(3)
        .striped(true)
        .show(ui, |ui| {
            ui.strong("");
            ui.strong("base");
            ui.strong(if fit.busy() {
                "edited (replaying…)"
            } else {
                "edited"
            });
            ui.end_row();
            for (label, get) in rows {
                ui.label(label);
                let cell = |r: Option<&Result<FitFigures, String>>| match r {
                    Some(Ok(f)) if f.stopped => format!("{:.3} (diverged)", get(f)),
                    Some(Ok(f)) => format!("{:.3}", get(f)),
                    Some(Err(_)) => "error".into(),
                    None => "…".into(),
                };
                let (b, e) = (cell(base), cell(edited));
                ui.label(&b);
                let better = match (base, edited) {
                    (Some(Ok(b)), Some(Ok(e))) => get(e) < get(b),
                    _ => false,
                };
                if b == e {
                    ui.label(e);
                } else if better {
                    ui.colored_label(Color32::from_rgb(60, 170, 60), e);
                } else {
                    ui.colored_label(Color32::from_rgb(240, 190, 60), e);
                }
                ui.end_row();
            }
        });
    for r in [base, edited].into_iter().flatten() {
        if let Err(e) = r {
            ui.colored_label(Color32::from_rgb(230, 60, 60), e);
        }
    }
    let mut action = None;
    if fit.can_identify {
        ui.horizontal(|ui| {
            let busy = fit.identifying.is_some();
            let label = if busy { "Fitting…" } else { "Fit to log" };
            let b = ui
                .add_enabled(tuned.edited() && !busy, egui::Button::new(label))
                .on_hover_text(
                    "Estimate the coefficients you have changed from the log (output error, as dynasim identify does it) and set them to the estimates; change a coefficient first to choose which.",
                )
                .on_disabled_hover_text("Change the coefficients to estimate first (or wait for the fit under way).");
            if b.clicked() {
                action = Some(Action::Host(HostAction::FitToLog));
            }
        });
        match &fit.identified {
            Some(Ok(estimates)) => {
                for (key, value, se) in estimates {
                    ui.label(format!(
                        "fitted {key} = {value:.6e} ± {:.3e} (95 %)",
                        1.96 * se
                    ));
                }
            }
            Some(Err(e)) => {
                ui.colored_label(Color32::from_rgb(230, 60, 60), format!("Fit to log: {e}"));
            }
            None => {}
        }
    }
    action
}
