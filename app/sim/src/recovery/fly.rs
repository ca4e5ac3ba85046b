//! One recovery run: plan from the start, fly the plan with the controllers on the navigation
//! estimate, and judge the arrival at the recovery point.

use super::control::{Commands, ControlGains, Controller, PathErrors, Tracker};
use super::nav::Estimator;
use super::plan::{plan, Plan, PlanParams};
use super::platform::{Cage, Platform, PlatformPose};
use crate::dynamics::{ActuatorValues, VehicleState};
use crate::environment::Current;
use crate::math::{euler_zyx_from_quat, quat_from_euler_zyx, wrap_pi};
use crate::navigation::NavigationSpec;
use crate::vehicle::groups;
use crate::{Mode, Simulation, VehicleModel};
use glam::DVec3;

/// Success bounds of the study (§2.5): ±0.4 m in position, ±10° in orientation.
pub const POSITION_BOUND_M: f64 = 0.4;
/// Orientation bound (deg).
pub const BEARING_BOUND_DEG: f64 = 10.0;

/// Everything one run needs.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The vehicle (its `[kinematic]` speed per rpm gives the screw's feed-forward).
    pub model: VehicleModel,
    /// The platform.
    pub platform: Platform,
    /// Its cage.
    pub cage: Cage,
    /// The planner's parameters.
    pub plan: PlanParams,
    /// Sensor errors.
    pub nav: NavigationSpec,
    /// USBL refresh interval (s).
    pub refresh_s: f64,
    /// Controller.
    pub gains: ControlGains,
    /// Physics step (s).
    pub dt_s: f64,
    /// Longest run (s).
    pub max_time_s: f64,
    /// The vehicle is lost when its bow is farther than this from the plan (m).
    pub lost_m: f64,
    /// Start position in the platform's frame (m).
    pub start_m: DVec3,
    /// Start heading relative to the platform's (rad).
    pub start_yaw_rad: f64,
    /// Start pitch (rad).
    pub start_pitch_rad: f64,
}

/// Why a run failed.
#[derive(Debug, Clone, PartialEq)]
pub enum FailureKind {
    /// The start could not be planned.
    Plan,
    /// The hull entered a forbidden zone (its name).
    Forbidden(&'static str),
    /// It arrived outside the success bounds.
    Missed,
    /// It did not arrive in time.
    Timeout,
    /// Its bow went farther than the limit from the plan.
    Lost,
    /// The step guard stopped it.
    Guard,
}

impl FailureKind {
    /// One word for the results table.
    pub fn label(&self) -> String {
        match self {
            FailureKind::Plan => "plan".into(),
            FailureKind::Forbidden(zone) => format!("forbidden: {zone}"),
            FailureKind::Missed => "missed".into(),
            FailureKind::Timeout => "timeout".into(),
            FailureKind::Lost => "lost".into(),
            FailureKind::Guard => "guard".into(),
        }
    }
}

/// A failure, when and where.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// What.
    pub kind: FailureKind,
    /// In words.
    pub message: String,
    /// When (s).
    pub time_s: f64,
    /// Where the bow was, in the platform's frame (m).
    pub position_m: DVec3,
}

/// What a run ended with.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Arrived within the bounds and touched nothing forbidden.
    pub success: bool,
    /// Time the bow reached the recovery point's plane (s).
    pub arrival_time_s: Option<f64>,
    /// Final horizontal position error (m; positive to starboard).
    pub position_error_h_m: f64,
    /// Final vertical position error (m; positive deep).
    pub position_error_v_m: f64,
    /// Final yaw misalignment with the cage's axis (deg).
    pub bearing_error_yaw_deg: f64,
    /// Final pitch (deg; positive nose up).
    pub bearing_error_pitch_deg: f64,
    /// The first failure, if any.
    pub failure: Option<Failure>,
    /// Physics steps flown.
    pub steps: u64,
    /// Planned path length (m).
    pub plan_length_m: f64,
}

impl Outcome {
    /// √(h² + v²) (m).
    pub fn position_error_m(&self) -> f64 {
        self.position_error_h_m.hypot(self.position_error_v_m)
    }

    fn failed(kind: FailureKind, message: String, time_s: f64, position_m: DVec3) -> Outcome {
        Outcome {
            success: false,
            arrival_time_s: None,
            position_error_h_m: f64::NAN,
            position_error_v_m: f64::NAN,
            bearing_error_yaw_deg: f64::NAN,
            bearing_error_pitch_deg: f64::NAN,
            failure: Some(Failure {
                kind,
                message,
                time_s,
                position_m,
            }),
            steps: 0,
            plan_length_m: 0.0,
        }
    }
}

/// One control step of a run, true and estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceRow {
    /// Time (s).
    pub t_s: f64,
    /// Stage of the plan point the errors are taken at.
    pub stage: u8,
    /// True bow, platform frame (m).
    pub bow_m: DVec3,
    /// Estimated bow, platform frame (m).
    pub bow_estimate_m: DVec3,
    /// Errors from the estimate (what the controllers see).
    pub errors: PathErrors,
    /// True horizontal and vertical errors at the same point (m).
    pub true_errors_m: (f64, f64),
    /// True yaw and climb errors at the same point (rad; ξ_h, ξ_z from the true state).
    pub true_bearing_errors_rad: (f64, f64),
    /// True yaw relative to the platform, pitch and roll (rad).
    pub attitude_rad: (f64, f64, f64),
    /// Commands.
    pub commands: Commands,
    /// Vehicle position in the world (m, NED).
    pub position_ned_m: DVec3,
    /// Recovery point in the world (m, NED).
    pub platform_ned_m: DVec3,
}

/// The sign that makes a positive command of `group` turn the vehicle to port (rudder: a
/// negative yaw moment) or pitch its nose down (planes: a negative pitch moment), from the
/// model's own forces at 1 m/s.
pub(crate) fn command_sign(model: &VehicleModel, group: &str, dof: usize) -> Option<f64> {
    let members = model.group(group)?;
    let nu = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let q = glam::DQuat::IDENTITY;
    let zero = ActuatorValues::default();
    let mut on = ActuatorValues::default();
    for &i in members {
        on.fin_rad[i] = 0.1;
    }
    let d = model.forces(&nu, q, &on).total()[dof] - model.forces(&nu, q, &zero).total()[dof];
    (d != 0.0).then(|| -d.signum())
}

/// The bow's offset from the body origin (m).
pub(crate) fn bow_x_m(model: &VehicleModel) -> f64 {
    0.5 * model.spec.length_m
}

/// Flies one run with the sensor noise of `seed`; `trace` gets one row per control step.
pub fn fly(setup: &Setup, seed: u64, mut trace: Option<&mut Vec<TraceRow>>) -> Outcome {
    let mut flight = match Flight::new(setup, seed) {
        Ok(f) => f,
        Err(o) => return *o,
    };
    loop {
        if let Some(o) = flight.advance(None, trace.as_deref_mut()) {
            return o;
        }
    }
}

/// Fin angles given in place of the controllers' (rad, as the actuators take them: the
/// vehicle's own signs, within its limits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinOverride {
    /// Every member of the rudder group.
    pub rudder_rad: f64,
    /// Every member of the stern-plane group.
    pub stern_plane_rad: f64,
}

/// A recovery run being flown, one control period at a time: [`fly`] is its loop with the
/// study's controllers; a caller may instead steer the fins itself ([`Flight::advance`] with
/// a [`FinOverride`]: the Python module's `Recovery-v0` environment), the screw still on the
/// speed controller. The same steps in the same order as [`fly`], so a flight left to its
/// controllers ends exactly as `fly` does.
#[derive(Debug, Clone)]
pub struct Flight {
    setup: Setup,
    pilot: Pilot,
    /// The vehicle.
    pub sim: Simulation,
    nav: Estimator,
    true_tracker: Tracker,
    radius_m: f64,
    control_every: u64,
    fix_every: u64,
    max_steps: u64,
    zones: Vec<super::platform::Zone>,
    prev_bow: DVec3,
    prev_attitude: (f64, f64),
    k: u64,
}

/// How the study's controllers drive a vehicle: the signs that make a positive rudder turn it
/// to port and positive planes pitch its nose down, the screw's speed per rpm and limit, and
/// the bow's offset from the body origin.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Drive {
    rudder_sign: f64,
    plane_sign: f64,
    /// Through the water (m/s per rpm), the screw's feed-forward.
    pub speed_per_rpm: f64,
    /// The main screws' limit (rpm).
    pub max_rpm: f64,
    /// The bow in the body frame (m).
    pub bow: DVec3,
}

impl Drive {
    /// `model`'s, or why the controllers cannot fly it.
    pub fn of(model: &VehicleModel) -> Result<Drive, &'static str> {
        let Some(speed_per_rpm) = model.kinematic.map(|k| k.speed_mps_per_rpm) else {
            return Err(
                "the vehicle file has no [kinematic] speed_mps_per_rpm for the screw's feed-forward",
            );
        };
        let (Some(rudder_sign), Some(plane_sign)) = (
            command_sign(model, groups::RUDDER, 5),
            command_sign(model, groups::STERN_PLANE, 4),
        ) else {
            return Err("the vehicle needs rudder and stern_plane groups that turn and pitch it");
        };
        let max_rpm = model
            .group(groups::MAIN)
            .unwrap_or_default()
            .iter()
            .map(|&i| model.actuators[i].limit)
            .fold(f64::INFINITY, f64::min);
        Ok(Drive {
            rudder_sign,
            plane_sign,
            speed_per_rpm,
            max_rpm,
            bow: DVec3::new(bow_x_m(model), 0.0, 0.0),
        })
    }
}

/// The plan and the study's controllers flying it (eqs. 1–8): shared by a study's run
/// ([`Flight`]) and a scenario's approach ([`super::approach`]).
#[derive(Debug, Clone)]
pub(crate) struct Pilot {
    /// The vehicle's signs, screw and bow.
    pub drive: Drive,
    /// The plan, in the platform's frame.
    pub plan: Plan,
    controller: Controller,
    tracker: Tracker,
}

/// What the controllers see of the vehicle: its position (m, NED), attitude (world from body)
/// and velocity (m/s, NED).
pub(crate) type Seen = (DVec3, glam::DQuat, DVec3);

impl Pilot {
    /// Flies `plan` with `gains`, the screw at `rpm0` to begin with.
    pub fn new(drive: Drive, plan: Plan, gains: ControlGains, rpm0: f64) -> Pilot {
        Pilot {
            controller: Controller::new(gains, rpm0, drive.max_rpm),
            tracker: Tracker::default(),
            drive,
            plan,
        }
    }

    /// The bow in the platform's frame and its velocity relative to the platform, for what the
    /// controllers see.
    fn bow(&self, pose: &PlatformPose, (p, q, v): Seen) -> (DVec3, DVec3) {
        (
            pose.to_platform(p + q * self.drive.bow),
            pose.relative_velocity(p, v),
        )
    }

    /// The errors from the plan and the bow in the platform's frame, as the next control step
    /// will take them (the tracker untouched).
    pub fn look(&self, pose: &PlatformPose, seen: Seen) -> (PathErrors, DVec3) {
        let (bow_m, v_rel) = self.bow(pose, seen);
        (self.tracker.clone().errors(&self.plan, bow_m, v_rel), bow_m)
    }

    /// One control step: the errors, the three controllers, and their commands to `sim`'s
    /// rudder, stern planes (or `fins` in their place) and screw. Returns the errors, the bow
    /// in the platform's frame and the commands.
    pub fn steer(
        &mut self,
        sim: &mut Simulation,
        pose: &PlatformPose,
        seen: Seen,
        fins: Option<FinOverride>,
    ) -> (PathErrors, DVec3, Commands) {
        let (bow_m, v_rel) = self.bow(pose, seen);
        let e = self.tracker.errors(&self.plan, bow_m, v_rel);
        let ff = water_speed(&self.plan, pose, e.index) / self.drive.speed_per_rpm;
        let c = self.controller.update(&e, ff, seen.2.length());
        let d = &self.drive;
        match fins {
            None => {
                sim.command_group(groups::RUDDER, d.rudder_sign * c.rudder_rad);
                sim.command_group(groups::STERN_PLANE, d.plane_sign * c.plane_rad);
            }
            Some(f) => {
                sim.command_group(groups::RUDDER, f.rudder_rad);
                sim.command_group(groups::STERN_PLANE, f.stern_plane_rad);
            }
        }
        sim.command_group(groups::MAIN, c.rpm);
        (e, bow_m, c)
    }
}

impl Flight {
    /// Plans from the start and puts the vehicle there, at the plan's speed; a start that
    /// cannot be flown is the failed outcome instead.
    pub fn new(setup: &Setup, seed: u64) -> Result<Flight, Box<Outcome>> {
        let start_pose = setup.platform.pose(0.0);
        let plan: Plan = match plan(setup.start_m, setup.start_yaw_rad, &setup.plan) {
            Ok(p) => p,
            Err(e) => {
                return Err(Box::new(Outcome::failed(
                    FailureKind::Plan,
                    e.to_string(),
                    0.0,
                    setup.start_m,
                )))
            }
        };
        let model = &setup.model;
        let drive = Drive::of(model).map_err(|why| {
            Box::new(Outcome::failed(
                FailureKind::Plan,
                why.into(),
                0.0,
                setup.start_m,
            ))
        })?;
        let bow = drive.bow;
        let radius_m = 0.5 * model.spec.beam_m.max(model.spec.height_m);

        // The start: on the plan's first point, moving at the first point's speed relative to
        // the platform, its screw at the matching rpm.
        let heading = start_pose.heading_rad + setup.start_yaw_rad;
        let q0 = quat_from_euler_zyx(0.0, setup.start_pitch_rad, heading);
        let origin0 = start_pose.to_world(setup.start_m) - q0 * bow;
        let u0 = water_speed(&plan, &start_pose, 0);
        let mut state = VehicleState::at_rest();
        state.position_ned_m = origin0;
        state.world_from_body = q0;
        state.nu[0] = u0;
        let mut sim = Simulation::new(
            model.clone(),
            state,
            Current::none(),
            Mode::Dynamic,
            setup.dt_s,
        );
        let rpm0 = (u0 / drive.speed_per_rpm).min(drive.max_rpm);
        sim.start_group_at(groups::MAIN, rpm0);
        let g = model.water.gravity_mps2;
        let nav = Estimator::new(
            &setup.nav,
            g,
            setup.dt_s,
            setup.refresh_s,
            0.0,
            (origin0, q0, [u0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            seed,
        );
        let period = setup.gains.period_s;
        Ok(Flight {
            pilot: Pilot::new(drive, plan, setup.gains, rpm0),
            // The same errors from the true state, for the judge and the log (never the
            // controller).
            true_tracker: Tracker::default(),
            control_every: crate::steps::period_steps(period, setup.dt_s),
            fix_every: crate::steps::period_steps(setup.refresh_s, setup.dt_s),
            max_steps: (setup.max_time_s / setup.dt_s).ceil() as u64,
            zones: setup.cage.zones(),
            prev_bow: setup.start_m,
            prev_attitude: (setup.start_yaw_rad, setup.start_pitch_rad),
            k: 0,
            setup: setup.clone(),
            sim,
            nav,
            radius_m,
        })
    }

    /// The errors of the navigation estimate from the plan now, and the estimated bow in the
    /// platform's frame, as the next control step will take them (its tracker untouched).
    pub fn look(&self) -> (PathErrors, DVec3) {
        let pose = self.setup.platform.pose(self.time_s());
        self.pilot.look(&pose, self.seen())
    }

    /// What the controllers see: the navigation's estimate.
    fn seen(&self) -> Seen {
        self.nav.seen()
    }

    /// The plan being flown.
    pub fn plan(&self) -> &Plan {
        &self.pilot.plan
    }

    /// The run's setup.
    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.k as f64 * self.setup.dt_s
    }

    fn outcome(&self, mut o: Outcome, steps: u64) -> Outcome {
        o.steps = steps;
        o.plan_length_m = self.pilot.plan.length_m();
        o
    }

    /// One control step (the controllers on the navigation estimate; `fins`, if given, in
    /// place of the rudder and plane commands) and the physics steps to the next: the run's
    /// outcome if it ended in them, else `None`.
    pub fn advance(
        &mut self,
        fins: Option<FinOverride>,
        trace: Option<&mut Vec<TraceRow>>,
    ) -> Option<Outcome> {
        if self.k % self.control_every == 0 {
            if let Some(o) = self.control(fins, trace) {
                return Some(o);
            }
        }
        loop {
            if let Some(o) = self.physics_step() {
                return Some(o);
            }
            if self.k >= self.max_steps {
                return Some(self.outcome(
                    Outcome::failed(
                        FailureKind::Timeout,
                        format!(
                            "not at the recovery point after {} s",
                            self.setup.max_time_s
                        ),
                        self.setup.max_time_s,
                        self.prev_bow,
                    ),
                    self.max_steps,
                ));
            }
            if self.k % self.control_every == 0 {
                return None;
            }
        }
    }

    fn control(
        &mut self,
        fins: Option<FinOverride>,
        trace: Option<&mut Vec<TraceRow>>,
    ) -> Option<Outcome> {
        let t = self.time_s();
        let pose = self.setup.platform.pose(t);
        let seen = self.seen();
        let (e, bow_est, c) = self.pilot.steer(&mut self.sim, &pose, seen, fins);
        let (sim, bow) = (&self.sim, self.pilot.drive.bow);
        let bow_true = pose.to_platform(sim.state.position_ned_m + sim.state.world_from_body * bow);
        let v_true = pose.relative_velocity(
            sim.state.position_ned_m,
            sim.state.world_from_body
                * DVec3::new(sim.state.nu[0], sim.state.nu[1], sim.state.nu[2]),
        );
        let truth = self.true_tracker.errors(&self.pilot.plan, bow_true, v_true);
        if truth.distance_m > self.setup.lost_m {
            return Some(self.outcome(
                Outcome::failed(
                    FailureKind::Lost,
                    format!(
                        "the bow is {:.1} m from the plan (limit {} m)",
                        truth.distance_m, self.setup.lost_m
                    ),
                    t,
                    bow_true,
                ),
                self.k,
            ));
        }
        if let Some(rows) = trace {
            let (roll, pitch, yaw) = euler_zyx_from_quat(sim.state.world_from_body);
            rows.push(TraceRow {
                t_s: t,
                stage: self.pilot.plan.points[e.index].stage,
                bow_m: bow_true,
                bow_estimate_m: bow_est,
                errors: e,
                true_errors_m: (truth.horizontal_m, truth.vertical_m),
                true_bearing_errors_rad: (truth.yaw_rad, truth.climb_rad),
                attitude_rad: (wrap_pi(yaw - pose.heading_rad), pitch, roll),
                commands: c,
                position_ned_m: sim.state.position_ned_m,
                platform_ned_m: pose.origin_ned_m,
            });
        }
        None
    }

    /// One physics step, the navigator's propagation and fix, then the judge: a forbidden
    /// zone entered or the recovery point's plane reached ends the run.
    fn physics_step(&mut self) -> Option<Outcome> {
        let (k, dt) = (self.k, self.setup.dt_s);
        let t = k as f64 * dt;
        let sim = &mut self.sim;
        let before = (sim.state.world_from_body, sim.state.nu);
        if let Err(e) = sim.step() {
            return Some(self.outcome(
                Outcome::failed(FailureKind::Guard, e.to_string(), t, self.prev_bow),
                k,
            ));
        }
        self.k = k + 1;
        let after = (sim.state.world_from_body, sim.state.nu);
        let t1 = (k + 1) as f64 * dt;
        let pose = self.setup.platform.pose(t1);
        self.nav.step(
            self.setup.model.water.gravity_mps2,
            dt,
            t1,
            before,
            after,
            sim.state.position_ned_m,
            pose.origin_ned_m,
            (k + 1) % self.fix_every == 0,
        );
        let q = sim.state.world_from_body;
        let origin = sim.state.position_ned_m;
        let bow = self.pilot.drive.bow;
        let bow_m = pose.to_platform(origin + q * bow);
        for point in [
            bow_m,
            pose.to_platform(origin),
            pose.to_platform(origin + q * -bow),
        ] {
            if let Some(z) = self.zones.iter().find(|z| z.contains(point, self.radius_m)) {
                return Some(self.outcome(
                    Outcome::failed(
                        FailureKind::Forbidden(z.name),
                        format!(
                            "the hull entered the {} at ({:.2}, {:.2}, {:.2}) m in the platform's frame",
                            z.name, point.x, point.y, point.z
                        ),
                        t1,
                        point,
                    ),
                    k + 1,
                ));
            }
        }
        let (_, pitch, yaw) = euler_zyx_from_quat(q);
        let attitude = (wrap_pi(yaw - pose.heading_rad), pitch);
        if let Some(o) = arrival(
            (self.prev_bow, self.prev_attitude),
            (bow_m, attitude),
            t,
            dt,
        ) {
            return Some(self.outcome(o, k + 1));
        }
        self.prev_bow = bow_m;
        self.prev_attitude = attitude;
        None
    }
}

/// The water speed the plan asks for at its point `i` (m/s): the platform's motion at the
/// point plus the point's speed along the plan relative to the platform.
pub(crate) fn water_speed(plan: &Plan, pose: &PlatformPose, i: usize) -> f64 {
    let p = plan.points[i];
    let at = pose.to_world(p.position_m);
    (pose.point_velocity_ned_mps(at) + pose.world_from_platform() * (p.tangent * p.speed_mps))
        .length()
}

/// The judge at the recovery point's plane: where the bow crosses x = 0 of the platform's frame
/// between `prev` and `now` (each the bow in the platform's frame and its yaw relative to the
/// platform and pitch, rad; `prev` at `t_s`, `now` a step of `dt_s` later), the arrival
/// interpolated to the crossing, within the study's bounds or missed; `None` before it.
pub fn arrival(
    prev: (DVec3, (f64, f64)),
    now: (DVec3, (f64, f64)),
    t_s: f64,
    dt_s: f64,
) -> Option<Outcome> {
    let ((prev_bow, prev_attitude), (bow_m, attitude)) = (prev, now);
    if !(prev_bow.x < 0.0 && bow_m.x >= 0.0) {
        return None;
    }
    let f = -prev_bow.x / (bow_m.x - prev_bow.x);
    let lerp = |a: f64, b: f64| a + f * (b - a);
    let yaw_e = prev_attitude.0 + f * wrap_pi(attitude.0 - prev_attitude.0);
    let h = lerp(prev_bow.y, bow_m.y);
    let vz = lerp(prev_bow.z, bow_m.z);
    let yaw_deg = wrap_pi(yaw_e).to_degrees();
    let pitch_deg = lerp(prev_attitude.1, attitude.1).to_degrees();
    let within = h.abs() <= POSITION_BOUND_M
        && vz.abs() <= POSITION_BOUND_M
        && yaw_deg.abs() <= BEARING_BOUND_DEG
        && pitch_deg.abs() <= BEARING_BOUND_DEG;
    let arrival = t_s + f * dt_s;
    let failure = (!within).then(|| Failure {
        kind: FailureKind::Missed,
        message: format!(
            "arrived {h:.3} m across, {vz:.3} m deep, yaw {yaw_deg:.1}°, pitch {pitch_deg:.1}°: outside ±{POSITION_BOUND_M} m / ±{BEARING_BOUND_DEG}°"
        ),
        time_s: arrival,
        position_m: DVec3::new(0.0, h, vz),
    });
    Some(Outcome {
        success: within,
        arrival_time_s: Some(arrival),
        position_error_h_m: h,
        position_error_v_m: vz,
        bearing_error_yaw_deg: yaw_deg,
        bearing_error_pitch_deg: pitch_deg,
        failure,
        steps: 0,
        plan_length_m: 0.0,
    })
}
