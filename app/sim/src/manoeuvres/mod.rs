//! Standard manoeuvres (ITTC style) run on a vehicle model: steady speed, turning circle,
//! zig-zag and dive response. Used to validate vehicles against published figures and by a
//! hydrodynamicist tuning coefficients.
//!
//! The figures follow ITTC's definitions ([`ittc`]). The functions here start from a given
//! surge speed with everything else at rest, as MSS's reference runs of Healey & Lienard's NPS
//! AUV do (`tests/data/mss_npsauv`); [`standard_figures`] starts from the vehicle's trim and
//! gives the figures a tuner compares, cheap enough to recompute in the background
//! ([`FiguresJob`]) after each edit of a [`crate::tuning::Tuning`].

pub mod ittc;
mod standard;

pub use standard::{
    standard_figures, standard_figures_for, DiveFigures, FigureRequest, FiguresJob,
    StandardFigures, TurningFigures, ZigZagFigures, DIVE_STERN_PLANE_DEG, DIVE_TIME_S,
    LEVEL_TOLERANCE_M, ZIGZAG_SWITCH_DEG,
};

use crate::dynamics::VehicleState;
use crate::environment::Current;
use crate::math::euler_zyx_from_quat;
use crate::scenario::Mode;
use crate::simulation::Simulation;
use crate::vehicle::groups;
use crate::vehicle::VehicleModel;
use ittc::{TrackPoint, TurnTracker, ZigZagLogic};

/// Physics step of every manoeuvre (s).
pub const DT_S: f64 = 0.01;

fn simulation(model: &VehicleModel, u0_mps: f64, rpm: f64) -> Result<Simulation, String> {
    let mut state = VehicleState::at_rest();
    state.nu[0] = u0_mps;
    let mut sim = Simulation::new(model.clone(), state, Current::none(), Mode::Dynamic, DT_S);
    if !sim.start_group_at(groups::MAIN, rpm) {
        return Err(format!(
            "vehicle `{}` has no `main` propeller group",
            model.spec.name
        ));
    }
    Ok(sim)
}

fn command_group(sim: &mut Simulation, group: &str, value: f64) -> Result<(), String> {
    if sim.command_group(group, value) {
        Ok(())
    } else {
        Err(format!(
            "vehicle `{}` has no `{group}` group",
            sim.model.spec.name
        ))
    }
}

/// Steps `sim` for `seconds`, calling `each` after every step; a step the guard refuses ends
/// it with the guard's message.
fn run_for(
    sim: &mut Simulation,
    seconds: f64,
    mut each: impl FnMut(&Simulation),
) -> Result<(), String> {
    let steps = (seconds / sim.dt_s).round() as u64;
    for _ in 0..steps {
        sim.step().map_err(|e| e.to_string())?;
        each(sim);
    }
    Ok(())
}

/// Surge speed after `seconds` at `rpm` with the fins at zero, from `u0_mps`.
pub fn steady_speed(
    model: &VehicleModel,
    rpm: f64,
    u0_mps: f64,
    seconds: f64,
) -> Result<f64, String> {
    let mut sim = simulation(model, u0_mps, rpm)?;
    run_for(&mut sim, seconds, |_| {})?;
    Ok(sim.state.nu[0])
}

/// Figures of a turning circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurningCircle {
    /// Steady speed through the water (m/s).
    pub speed_mps: f64,
    /// Steady yaw rate (rad/s).
    pub yaw_rate_radps: f64,
    /// `U / |r|` at the end (m).
    pub radius_m: f64,
    /// Radius of the least-squares circle through the horizontal track of the last
    /// `fit_window_s` seconds (m).
    pub radius_fit_m: f64,
    /// Distance along the initial heading when the heading has changed by 90° (m).
    pub advance_m: f64,
    /// Distance across the initial heading when the heading has changed by 90° (m).
    pub transfer_m: f64,
    /// Distance across the initial heading when the heading has changed by 180° (m).
    pub tactical_diameter_m: f64,
    /// Drift angle `atan2(v, u)` at the end (rad).
    pub drift_rad: f64,
    /// Roll at the end (rad).
    pub roll_rad: f64,
    /// Pitch at the end (rad).
    pub pitch_rad: f64,
    /// Heave rate of the track at the end, positive down (m/s).
    pub depth_rate_mps: f64,
}

/// The track sample of `sim` now.
fn track_point(sim: &Simulation) -> TrackPoint {
    let p = sim.state.position_ned_m;
    TrackPoint {
        t_s: sim.time_s(),
        north_m: p.x,
        east_m: p.y,
        yaw_rad: sim.euler_rad().2,
    }
}

/// Turning circle: at `rpm` from the steady speed `u0_mps`, the `rudder` group is put to
/// `rudder_rad` at t = 0 and held for `seconds`. Advance, transfer and tactical diameter as ITTC
/// defines them ([`TurnTracker`]; NaN when the heading never changed by 90° or 180°); the
/// steady values at the end.
pub fn turning_circle(
    model: &VehicleModel,
    rpm: f64,
    u0_mps: f64,
    rudder_rad: f64,
    seconds: f64,
    fit_window_s: f64,
) -> Result<TurningCircle, String> {
    let mut sim = simulation(model, u0_mps, rpm)?;
    command_group(&mut sim, groups::RUDDER, rudder_rad)?;
    let mut tracker = TurnTracker::new(track_point(&sim));
    let mut track: Vec<(f64, f64, f64)> = Vec::new();
    let fit_from = seconds - fit_window_s;
    run_for(&mut sim, seconds, |s| {
        tracker.push(track_point(s));
        if s.time_s() >= fit_from {
            let p = s.state.position_ned_m;
            track.push((p.x, p.y, p.z));
        }
    })?;
    let nu = sim.state.nu;
    let speed = (nu[0] * nu[0] + nu[1] * nu[1] + nu[2] * nu[2]).sqrt();
    let (roll, pitch, _) = euler_zyx_from_quat(sim.state.world_from_body);
    let depth_rate = (sim.state.world_from_body * glam::DVec3::new(nu[0], nu[1], nu[2])).z;
    Ok(TurningCircle {
        speed_mps: speed,
        yaw_rate_radps: nu[5],
        radius_m: speed / nu[5].abs(),
        radius_fit_m: fit_circle(&track),
        advance_m: tracker.advance_m().unwrap_or(f64::NAN),
        transfer_m: tracker.transfer_m().unwrap_or(f64::NAN),
        tactical_diameter_m: tracker.tactical_diameter_m().unwrap_or(f64::NAN),
        drift_rad: nu[1].atan2(nu[0]),
        roll_rad: roll,
        pitch_rad: pitch,
        depth_rate_mps: depth_rate,
    })
}

/// Least-squares (Kåsa) circle through points in the horizontal plane; its radius.
pub fn fit_circle(points: &[(f64, f64, f64)]) -> f64 {
    if points.len() < 3 {
        return f64::NAN;
    }
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    // Solve for centre (a, b) and c in x² + y² = 2ax + 2by + c on centred coordinates.
    let (mut suu, mut suv, mut svv, mut suuu, mut svvv, mut suvv, mut svuu) =
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for p in points {
        let u = p.0 - mx;
        let v = p.1 - my;
        suu += u * u;
        suv += u * v;
        svv += v * v;
        suuu += u * u * u;
        svvv += v * v * v;
        suvv += u * v * v;
        svuu += v * u * u;
    }
    let b1 = 0.5 * (suuu + suvv);
    let b2 = 0.5 * (svvv + svuu);
    let det = suu * svv - suv * suv;
    let uc = (b1 * svv - b2 * suv) / det;
    let vc = (suu * b2 - suv * b1) / det;
    (uc * uc + vc * vc + (suu + svv) / n).sqrt()
}

/// Figures of a zig-zag manoeuvre.
#[derive(Debug, Clone, PartialEq)]
pub struct ZigZag {
    /// Overshoot beyond the switching heading after each rudder switch (rad).
    pub overshoots_rad: Vec<f64>,
    /// Times of the rudder switches (s).
    pub switch_times_s: Vec<f64>,
}

/// Zig-zag `rudder_rad` / `switch_rad` ([`ZigZagLogic`]): rudder to +δ (a turn to port,
/// heading decreasing in Fossen's convention); when the heading change passes −ψ switch to −δ,
/// when it passes +ψ switch back, for `seconds`.
pub fn zigzag(
    model: &VehicleModel,
    rpm: f64,
    u0_mps: f64,
    rudder_rad: f64,
    switch_rad: f64,
    seconds: f64,
) -> Result<ZigZag, String> {
    let mut sim = simulation(model, u0_mps, rpm)?;
    let rudder = model
        .group(groups::RUDDER)
        .ok_or("no `rudder` group")?
        .to_vec();
    let plan = ZigZagPlan {
        rudder: &rudder,
        centre_rad: 0.0,
        rudder_rad,
        switch_rad,
        seconds,
        overshoots: usize::MAX,
    };
    let z = fly_zigzag(&mut sim, &plan, &|| false)?;
    Ok(ZigZag {
        overshoots_rad: z.overshoots_rad().to_vec(),
        switch_times_s: z.reversal_times_s().to_vec(),
    })
}

/// A zig-zag to fly: the `rudder` actuators at `centre_rad ± rudder_rad`, reversing at heading
/// changes of ±`switch_rad`, for at most `seconds` or until `overshoots` overshoots are known.
struct ZigZagPlan<'a> {
    rudder: &'a [usize],
    centre_rad: f64,
    rudder_rad: f64,
    switch_rad: f64,
    seconds: f64,
    overshoots: usize,
}

/// Flies `plan` from where `sim` is (t = 0 now); `stop` is asked once a simulated second and
/// ends the run when it says so.
fn fly_zigzag(
    sim: &mut Simulation,
    plan: &ZigZagPlan,
    stop: &dyn Fn() -> bool,
) -> Result<ZigZagLogic, String> {
    let start_time = sim.time_s();
    let mut tracker = TurnTracker::new(track_point(sim));
    let mut logic = ZigZagLogic::new(plan.switch_rad);
    let command = |sim: &mut Simulation, sign: f64| {
        sim.actuators
            .command_all(plan.rudder, plan.centre_rad + sign * plan.rudder_rad);
    };
    command(sim, logic.rudder_sign());
    let steps = (plan.seconds / sim.dt_s).round() as u64;
    let per_second = crate::steps::period_steps(1.0, sim.dt_s);
    for k in 1..=steps {
        sim.step().map_err(|e| e.to_string())?;
        tracker.push(track_point(sim));
        if let Some(sign) = logic.update(sim.time_s() - start_time, tracker.heading_change_rad()) {
            command(sim, sign);
        }
        if logic.overshoots_rad().len() >= plan.overshoots || (k % per_second == 0 && stop()) {
            break;
        }
    }
    Ok(logic)
}

/// Pitch (rad) and depth (m) samples of a dive response.
#[derive(Debug, Clone, PartialEq)]
pub struct DiveResponse {
    /// (t, pitch, w, q, z) at every second.
    pub samples: Vec<(f64, f64, f64, f64, f64)>,
}

impl DiveResponse {
    /// The sample at `t_s` (s), if taken.
    pub fn at(&self, t_s: f64) -> Option<(f64, f64, f64, f64, f64)> {
        self.samples
            .iter()
            .copied()
            .find(|s| (s.0 - t_s).abs() < 1e-6)
    }
}

/// Dive response: at `rpm` from `u0_mps`, group `group` (e.g. `stern_plane`) to `plane_rad`.
pub fn dive_response(
    model: &VehicleModel,
    rpm: f64,
    u0_mps: f64,
    group: &str,
    plane_rad: f64,
    seconds: f64,
) -> Result<DiveResponse, String> {
    let mut sim = simulation(model, u0_mps, rpm)?;
    command_group(&mut sim, group, plane_rad)?;
    let mut samples = Vec::new();
    let per_second = (1.0 / DT_S).round() as u64;
    run_for(&mut sim, seconds, |s| {
        if s.step_index() % per_second == 0 {
            let (_, pitch, _) = euler_zyx_from_quat(s.state.world_from_body);
            samples.push((
                s.time_s(),
                pitch,
                s.state.nu[2],
                s.state.nu[4],
                s.state.position_ned_m.z,
            ));
        }
    })?;
    Ok(DiveResponse { samples })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_fit_recovers_radius() {
        let pts: Vec<_> = (0..100)
            .map(|i| {
                let a = i as f64 * 0.07;
                (3.0 + 7.5 * a.cos(), -2.0 + 7.5 * a.sin(), 0.0)
            })
            .collect();
        assert!((fit_circle(&pts) - 7.5).abs() < 1e-9);
    }
}
