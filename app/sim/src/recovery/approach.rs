//! A scenario's `[recovery]`: the recovery study's approach flown inside an ordinary scenario,
//! into the cage of its `[platform]`, so that `dynasim run`, the window, the renderer and the
//! rerun stream show it. At `at_s` the three-stage path is planned in the platform's frame from
//! where the bow is, any mission ends, and the study's controllers fly it every control period
//! with the screw's feed-forward; the arrival at the recovery point's plane is judged as the
//! study judges it. Then the fins centre and the screw turns for the platform's speed and
//! [`HOLD_PRESS_MPS`] more, so the vehicle presses against the cage's front and is carried
//! with it (the captured vehicle). The controllers see what the scenario's `[navigation]`
//! gives, as every other guidance does: the Kalman filter's estimate (the USBL's transceiver
//! on the platform), or with `filter = "reset"` the study's rule started with the approach;
//! the true state without a `[navigation]`. The judge sees the truth, and the cage's walls are
//! met by the world's collisions, not judged here.

use super::control::{Commands, ControlGains, PathErrors};
use super::fly::{arrival, Drive, Outcome, Pilot};
use super::nav::Estimator;
use super::plan::{plan, Plan};
use super::platform::Platform;
use super::study::{check_control, check_plan, plan_params, probe_plan, PlanSpec};
use crate::error::{Fields, InputError};
use crate::math::{euler_zyx_from_quat, wrap_pi};
use crate::navigation::NavigationSpec;
use crate::vehicle::groups;
use crate::{Simulation, VehicleModel};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The `[recovery]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ApproachSpec {
    /// When the approach starts (s): planned from where the bow is then.
    #[serde(default)]
    pub at_s: f64,
    /// Ballast the vehicle to neutral buoyancy for the whole run, as the study does (on when
    /// omitted: Prestero's REMUS 100 is 7 N light and cannot be held down at the arrival's
    /// 0.5 m/s).
    #[serde(default = "yes")]
    pub neutral_buoyancy: bool,
    /// The approach is given up when the bow is farther than this from the plan (m).
    #[serde(default = "default_lost")]
    pub lost_m: f64,
    /// The planner (the study's `[plan]`; its defaults).
    #[serde(default)]
    pub plan: PlanSpec,
    /// The controllers (the study's `[control]`; its defaults).
    #[serde(default)]
    pub control: ControlGains,
}

fn yes() -> bool {
    true
}

fn default_lost() -> f64 {
    30.0
}

impl ApproachSpec {
    /// The approach of a scenario with a `[platform]` but no `[recovery]`: the study's planner
    /// and controllers, started only by the Recover button (or a `recovery_start` command),
    /// the vehicle as the file gives it (no ballast).
    pub fn on_request() -> ApproachSpec {
        ApproachSpec {
            at_s: f64::INFINITY,
            neutral_buoyancy: false,
            lost_m: default_lost(),
            plan: PlanSpec::default(),
            control: ControlGains::default(),
        }
    }

    /// Checks the table (`f`: the scenario's top level) for `model` (already ballasted if
    /// asked) and a run of `duration_s` at `dt_s`.
    pub fn check(
        &self,
        f: &Fields,
        model: &VehicleModel,
        dt_s: f64,
        duration_s: f64,
    ) -> Result<(), InputError> {
        let r = f.table("recovery");
        r.in_range("at_s", self.at_s, 0.0, duration_s, "s")?;
        r.positive("lost_m", self.lost_m)?;
        check_plan(&r.table("plan"), &self.plan)?;
        check_control(&r.table("control"), &self.control, dt_s)?;
        if let Err(why) = Drive::of(model) {
            return Err(r.invalid("", format!("the recovery controller cannot fly it: {why}")));
        }
        probe_plan(
            f.path(),
            "recovery.plan",
            &plan_params(&self.plan, model, 0.0, 0.0),
        )
    }
}

/// What an approach did, for the log.
#[derive(Debug, Clone, PartialEq)]
pub enum ApproachEvent {
    /// Planned and under way.
    Started {
        /// When (s).
        t_s: f64,
        /// The plan's length (m).
        plan_length_m: f64,
        /// The bow's start in the platform's frame (m).
        start_m: DVec3,
    },
    /// No plan from where the bow was.
    CannotPlan {
        /// When (s).
        t_s: f64,
        /// Why.
        message: String,
    },
    /// The bow reached the recovery point's plane.
    Arrived(Outcome),
    /// Something else took the vehicle: a mission or a hold started, or Manual or Neutral
    /// (a command, the console).
    HandedOver {
        /// When (s).
        t_s: f64,
        /// What took it, in words.
        to: &'static str,
    },
    /// The bow went farther from the plan than `lost_m`.
    Lost {
        /// When (s).
        t_s: f64,
        /// How far (m).
        distance_m: f64,
    },
}

impl std::fmt::Display for ApproachEvent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ApproachEvent::Started {
                t_s,
                plan_length_m,
                start_m: s,
            } => write!(
                f,
                "t = {t_s:.2} s: recovery: approach planned from ({:.1}, {:.1}, {:.1}) m in the platform's frame, {plan_length_m:.1} m",
                s.x, s.y, s.z
            ),
            ApproachEvent::CannotPlan { t_s, message } => {
                write!(f, "t = {t_s:.2} s: recovery: no approach from here: {message}")
            }
            ApproachEvent::Arrived(o) => {
                let t = o.arrival_time_s.unwrap_or(f64::NAN);
                match (&o.failure, o.success) {
                    (_, true) => write!(
                        f,
                        "t = {t:.2} s: recovery: arrived {:.3} m across, {:.3} m deep, yaw {:.1}°, pitch {:.1}°: within the bounds",
                        o.position_error_h_m,
                        o.position_error_v_m,
                        o.bearing_error_yaw_deg,
                        o.bearing_error_pitch_deg
                    ),
                    (Some(fail), false) => write!(f, "t = {t:.2} s: recovery: {}", fail.message),
                    (None, false) => write!(f, "t = {t:.2} s: recovery: arrived outside the bounds"),
                }
            }
            ApproachEvent::HandedOver { t_s, to } => {
                write!(f, "t = {t_s:.2} s: recovery: ended: {to} took the vehicle")
            }
            ApproachEvent::Lost { t_s, distance_m } => write!(
                f,
                "t = {t_s:.2} s: recovery: lost: the bow is {distance_m:.1} m from the plan"
            ),
        }
    }
}

/// After the arrival the screw pushes this much faster than the platform moves, holding the
/// vehicle against the cage's front (m/s).
pub const HOLD_PRESS_MPS: f64 = 0.1;

/// Where an approach is.
#[derive(Debug, Clone)]
enum Stage {
    /// Before `at_s`.
    Waiting,
    /// Flying the plan.
    Flying(Box<Flying>),
    /// Arrived: the fins centred, the screw at this rpm, pressing against the cage's front.
    Held {
        /// The screw's speed (rpm).
        rpm: f64,
    },
    /// Lost or unplannable: the controllers are off.
    Done,
}

#[derive(Debug, Clone)]
struct Flying {
    /// The plan and the study's controllers.
    pilot: Pilot,
    /// The step it started at: control steps are counted from it.
    start_step: u64,
    /// The bow in the platform's frame and its relative yaw and pitch after the last step.
    prev: (DVec3, (f64, f64)),
    /// The reset rule's navigation, with the scenario's `filter = "reset"`.
    nav: Option<Estimator>,
    /// The attitude and velocities before the step being taken (for the IMU's sample).
    before: (glam::DQuat, [f64; 6]),
    /// USBL fixes every this many steps.
    fix_every: u64,
}

/// A scenario's approach into the platform's cage.
#[derive(Debug, Clone)]
pub struct Approach {
    /// As written.
    pub spec: ApproachSpec,
    platform: Platform,
    stage: Stage,
    control_every: u64,
    /// The scenario's seed (the navigation's noise).
    seed: u64,
    /// The scenario's `[navigation]` when it asks for the reset rule.
    reset: Option<NavigationSpec>,
    /// When it starts (s): `at_s`, or when the Recover button was pressed.
    due_s: f64,
    /// The errors and commands of the last control step while flying the plan (none before
    /// and after).
    pub last: Option<(PathErrors, Commands)>,
    /// Events not yet taken by the world's log.
    pub events: Vec<ApproachEvent>,
}

impl Approach {
    /// `spec` into `platform`'s cage, at physics steps of `dt_s`; `seed` seeds the
    /// navigation's noise; `reset`: the scenario's `[navigation]` when its filter is the reset
    /// rule, which the approach then runs from its start.
    pub fn new(
        spec: ApproachSpec,
        platform: Platform,
        dt_s: f64,
        seed: u64,
        reset: Option<NavigationSpec>,
    ) -> Approach {
        Approach {
            control_every: crate::steps::period_steps(spec.control.period_s, dt_s),
            seed,
            reset,
            due_s: spec.at_s,
            spec,
            platform,
            stage: Stage::Waiting,
            last: None,
            events: Vec::new(),
        }
    }

    /// Whether the approach has the vehicle (flying the plan, or held in the cage after the
    /// arrival): a mission and the holds stand aside.
    pub fn flying(&self) -> bool {
        matches!(self.stage, Stage::Flying(_) | Stage::Held { .. })
    }

    /// The plan being flown, in the platform's frame.
    pub fn plan(&self) -> Option<&Plan> {
        match &self.stage {
            Stage::Flying(f) => Some(&f.pilot.plan),
            _ => None,
        }
    }

    /// The plan being flown where the platform is at `t_s` (m, NED; fixed in the platform's
    /// frame, it moves with it); empty unless flying.
    pub fn plan_ned_m(&self, t_s: f64) -> Vec<DVec3> {
        let pose = self.platform.pose(t_s);
        self.plan().map_or_else(Vec::new, |p| {
            p.points
                .iter()
                .map(|q| pose.to_world(q.position_m))
                .collect()
        })
    }

    /// The bow in the platform's frame, its yaw relative to the platform and its pitch, for
    /// `sim`'s state now.
    fn bow_in_platform(&self, sim: &Simulation, bow: DVec3) -> (DVec3, (f64, f64)) {
        let pose = self.platform.pose(sim.time_s());
        let s = &sim.state;
        let (_, pitch, yaw) = euler_zyx_from_quat(s.world_from_body);
        (
            pose.to_platform(s.position_ned_m + s.world_from_body * bow),
            (wrap_pi(yaw - pose.heading_rad), pitch),
        )
    }

    /// Before a step: starts the approach when it is due (returns `true` then: the caller
    /// ends its mission and holds) and, on a control step, commands the fins and the screw.
    /// `estimate`: the scenario's navigation estimate (position (m, NED), attitude, velocity
    /// (m/s, NED)) when it has one; the reset rule's, or the truth, otherwise.
    pub fn control(
        &mut self,
        sim: &mut Simulation,
        estimate: Option<(DVec3, glam::DQuat, DVec3)>,
    ) -> bool {
        let (t, dt, step) = (sim.time_s(), sim.dt_s, sim.step_index());
        let mut started = false;
        if matches!(self.stage, Stage::Waiting) && crate::steps::is_due(self.due_s, t, dt) {
            started = self.start(sim);
        }
        if let Stage::Held { rpm } = self.stage {
            sim.command_group(groups::RUDDER, 0.0);
            sim.command_group(groups::STERN_PLANE, 0.0);
            sim.command_group(groups::MAIN, rpm);
            return started;
        }
        let Stage::Flying(f) = &mut self.stage else {
            return started;
        };
        f.before = (sim.state.world_from_body, sim.state.nu);
        if (step - f.start_step) % self.control_every != 0 {
            return started;
        }
        let pose = self.platform.pose(t);
        let s = &sim.state;
        // What the controllers see: the navigation's estimate, or the truth.
        let seen = match (&f.nav, estimate) {
            (Some(n), _) => n.seen(),
            (None, Some(e)) => e,
            (None, None) => (
                s.position_ned_m,
                s.world_from_body,
                s.world_from_body * DVec3::new(s.nu[0], s.nu[1], s.nu[2]),
            ),
        };
        let (e, _, c) = f.pilot.steer(sim, &pose, seen, None);
        if e.distance_m > self.spec.lost_m {
            self.events.push(ApproachEvent::Lost {
                t_s: t,
                distance_m: e.distance_m,
            });
            self.finish(sim);
            return started;
        }
        self.last = Some((e, c));
        started
    }

    fn start(&mut self, sim: &Simulation) -> bool {
        let t = sim.time_s();
        let model = &sim.model;
        let Ok(drive) = Drive::of(model) else {
            // Checked when the scenario was read.
            self.stage = Stage::Done;
            return false;
        };
        let (start_m, (yaw, _)) = self.bow_in_platform(sim, drive.bow);
        let params = plan_params(
            &self.spec.plan,
            model,
            self.platform.speed_mps,
            self.platform.yaw_rate_radps(),
        );
        let plan = match plan(start_m, yaw, &params) {
            Ok(p) => p,
            Err(e) => {
                self.events.push(ApproachEvent::CannotPlan {
                    t_s: t,
                    message: e.to_string(),
                });
                self.stage = Stage::Done;
                return false;
            }
        };
        let rpm0 = model
            .group(groups::MAIN)
            .and_then(|g| g.first())
            .map_or(0.0, |&i| sim.actuators.actuators[i].actual);
        self.events.push(ApproachEvent::Started {
            t_s: t,
            plan_length_m: plan.length_m(),
            start_m,
        });
        let prev = self.bow_in_platform(sim, drive.bow);
        let s = &sim.state;
        let refresh_s = self.reset.and_then(|n| n.usbl).map_or(1.0, |u| u.refresh_s);
        let nav = self.reset.map(|spec| {
            Estimator::new(
                &spec,
                model.water.gravity_mps2,
                sim.dt_s,
                refresh_s,
                sim.time_s(),
                (s.position_ned_m, s.world_from_body, s.nu),
                self.seed,
            )
        });
        self.stage = Stage::Flying(Box::new(Flying {
            nav,
            before: (s.world_from_body, s.nu),
            fix_every: crate::steps::period_steps(refresh_s, sim.dt_s),
            pilot: Pilot::new(drive, plan, self.spec.control, rpm0),
            start_step: sim.step_index(),
            prev,
        }));
        true
    }

    /// After a step: the judge at the recovery point's plane; at the arrival the fins centre
    /// and the screw holds the vehicle against the cage's front.
    pub fn judge(&mut self, sim: &mut Simulation) {
        let Stage::Flying(f) = &mut self.stage else {
            return;
        };
        let s = &sim.state;
        if let Some(nav) = f.nav.as_mut() {
            let after = (s.world_from_body, s.nu);
            let transceiver = self.platform.pose(sim.time_s()).origin_ned_m;
            nav.step(
                sim.model.water.gravity_mps2,
                sim.dt_s,
                sim.time_s(),
                f.before,
                after,
                s.position_ned_m,
                transceiver,
                (sim.step_index() - f.start_step) % f.fix_every == 0,
            );
        }
        let (drive, prev) = (f.pilot.drive, f.prev);
        let plan_length_m = f.pilot.plan.length_m();
        let now = self.bow_in_platform(sim, drive.bow);
        let (dt, t1) = (sim.dt_s, sim.time_s());
        if let Some(mut o) = arrival(prev, now, t1 - dt, dt) {
            o.plan_length_m = plan_length_m;
            o.steps = sim.step_index();
            self.events.push(ApproachEvent::Arrived(o));
            self.last = None;
            let rpm = ((self.platform.speed_mps + HOLD_PRESS_MPS) / drive.speed_per_rpm)
                .min(drive.max_rpm);
            self.stage = Stage::Held { rpm };
            return;
        }
        if let Stage::Flying(f) = &mut self.stage {
            f.prev = now;
        }
    }

    /// Starts the approach at `t_s` (the Recover button): planned then from where the bow is,
    /// whatever became of an earlier one.
    pub fn start_at(&mut self, t_s: f64) {
        self.stage = Stage::Waiting;
        self.due_s = t_s;
        self.last = None;
    }

    /// `to` (in words: "a mission or a hold", "the operator") takes the vehicle: the approach
    /// ends (its last commands stay until they are commanded otherwise).
    pub fn hand_over(&mut self, t_s: f64, to: &'static str) {
        if self.flying() {
            self.stage = Stage::Done;
            self.last = None;
            self.events.push(ApproachEvent::HandedOver { t_s, to });
        }
    }

    /// The controllers off: the screw stopped, the fins centred.
    fn finish(&mut self, sim: &mut Simulation) {
        self.stage = Stage::Done;
        self.last = None;
        sim.command_group(groups::RUDDER, 0.0);
        sim.command_group(groups::STERN_PLANE, 0.0);
        sim.command_group(groups::MAIN, 0.0);
    }
}
