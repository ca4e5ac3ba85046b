//! The actuator tables of a vehicle file, validated and compiled: `[[fins]]`,
//! `[[propellers]]`, `[slipstream]` and `[groups]`. Fins come first in the actuator order,
//! then propellers.

use super::spec::{FinSpec, PropellerSpec, VehicleSpec};
use super::{ActuatorKind, ActuatorSpec, FinLift, Propeller, Slipstream};
use crate::error::{Fields, InputError};
use std::collections::BTreeMap;

/// `[[fins]]`: each fin's actuator appended to `actuators`; the lifting surfaces returned.
pub(super) fn fins(
    f: &Fields,
    fins: &[FinSpec],
    half_rho: f64,
    actuators: &mut Vec<ActuatorSpec>,
) -> Result<Vec<FinLift>, InputError> {
    let mut lifts = Vec::new();
    for (i, fin) in fins.iter().enumerate() {
        let ff = f.table(format!("fins[{i}]"));
        let (actuator, lift) = compile_fin(&ff, i, fin, half_rho, actuators)?;
        actuators.push(actuator);
        lifts.extend(lift);
    }
    Ok(lifts)
}

/// One fin (index `i`, table `f`): its actuator and, if it has one, its lifting surface.
fn compile_fin(
    f: &Fields,
    i: usize,
    fin: &FinSpec,
    half_rho: f64,
    existing: &[ActuatorSpec],
) -> Result<(ActuatorSpec, Option<FinLift>), InputError> {
    check_name(f, &fin.name, existing)?;
    f.positive("limit_deg", fin.limit_deg)?;
    f.at_most("limit_deg", fin.limit_deg, 90.0, "deg")?;
    let rate = f.optional_positive("rate_degps", fin.rate_degps)?;
    let tau = f.optional_positive("time_constant_s", fin.time_constant_s)?;
    let position_m = f.vec3("position_m", fin.position_m)?;
    f.unit_vector("span_axis", fin.span_axis)?;
    f.positive("span_m", fin.span_m)?;
    f.positive("chord_m", fin.chord_m)?;
    let lift = match &fin.lift {
        None => None,
        Some(l) => {
            let lf = f.table("lift");
            lf.positive("area_m2", l.area_m2)?;
            lf.positive("lift_slope_per_rad", l.lift_slope_per_rad)?;
            lf.non_negative("drag_per_rad2", l.drag_per_rad2)?;
            let stall = lf.optional_positive("stall_deg", l.stall_deg)?;
            Some(FinLift {
                fin: i,
                position_m,
                force_axis: lf.unit_vector("force_axis", l.force_axis)?,
                lift_gain: half_rho * l.area_m2 * l.lift_slope_per_rad,
                drag_gain: half_rho * l.area_m2 * l.drag_per_rad2,
                incidence: l.incidence,
                stall_rad: stall.map_or(f64::INFINITY, f64::to_radians),
            })
        }
    };
    let actuator = ActuatorSpec {
        name: fin.name.clone(),
        kind: ActuatorKind::Fin,
        limit: fin.limit_deg.to_radians(),
        rate_limit: rate.map_or(f64::INFINITY, f64::to_radians),
        time_constant_s: tau.unwrap_or(0.0),
    };
    Ok((actuator, lift))
}

/// `[[propellers]]`: each propeller's actuator appended to `actuators` (after the fins).
pub(super) fn propellers(
    f: &Fields,
    propellers: &[PropellerSpec],
    actuators: &mut Vec<ActuatorSpec>,
) -> Result<Vec<Propeller>, InputError> {
    let mut out = Vec::new();
    for (i, p) in propellers.iter().enumerate() {
        let pf = f.table(format!("propellers[{i}]"));
        let (actuator, propeller) = compile_propeller(&pf, p, actuators)?;
        actuators.push(actuator);
        out.push(propeller);
    }
    Ok(out)
}

/// One propeller (table `f`): its actuator and its thrust model.
fn compile_propeller(
    f: &Fields,
    p: &PropellerSpec,
    existing: &[ActuatorSpec],
) -> Result<(ActuatorSpec, Propeller), InputError> {
    check_name(f, &p.name, existing)?;
    f.positive("max_rpm", p.max_rpm)?;
    let rate = f.optional_positive("rate_rpmps", p.rate_rpmps)?;
    let tau = f.optional_positive("time_constant_s", p.time_constant_s)?;
    let position_m = f.vec3("position_m", p.position_m)?;
    f.positive("diameter_m", p.diameter_m)?;
    f.positive("thrust_n_per_rpm2", p.thrust_n_per_rpm2)?;
    f.finite(
        "thrust_advance_n_per_rpm_mps",
        p.thrust_advance_n_per_rpm_mps,
    )?;
    f.finite("torque_nm_per_rpm2", p.torque_nm_per_rpm2)?;
    let att = f.optional_positive("attenuation_speed_mps", p.attenuation_speed_mps)?;
    let propeller = Propeller {
        position_m,
        axis: f.unit_vector("axis", p.axis)?,
        thrust_n_per_rpm2: p.thrust_n_per_rpm2,
        thrust_advance: p.thrust_advance_n_per_rpm_mps,
        torque_nm_per_rpm2: p.torque_nm_per_rpm2,
        attenuation_inv_speed2: att.map_or(0.0, |u0| 1.0 / (u0 * u0)),
    };
    let actuator = ActuatorSpec {
        name: p.name.clone(),
        kind: ActuatorKind::Propeller,
        limit: p.max_rpm,
        rate_limit: rate.unwrap_or(f64::INFINITY),
        time_constant_s: tau.unwrap_or(0.0),
    };
    Ok((actuator, propeller))
}

/// An actuator's `name`: letters, digits and `_`, not a hydrodynamic factor, not taken.
fn check_name(f: &Fields, name: &str, existing: &[ActuatorSpec]) -> Result<(), InputError> {
    crate::error::check_name(name, crate::limits::MAX_LABEL_CHARS, "_")
        .map_err(|m| f.invalid("name", m))?;
    if matches!(name, "u" | "v" | "w" | "p" | "q" | "r" | "U" | "eps") {
        return Err(f.invalid(
            "name",
            format!("`{name}` is reserved for a hydrodynamic factor"),
        ));
    }
    if existing.iter().any(|a| a.name == name) {
        return Err(f.invalid(
            "name",
            format!("`{name}` is already the name of another actuator"),
        ));
    }
    Ok(())
}

/// `[slipstream]`: Healey & Lienard's propeller-wash factor, if the file gives it.
pub(super) fn slipstream(
    f: &Fields,
    spec: &VehicleSpec,
    len: f64,
) -> Result<Option<Slipstream>, InputError> {
    let Some(s) = &spec.slipstream else {
        return Ok(None);
    };
    let f = f.table("slipstream");
    f.positive("advance_m_per_rad", s.advance_m_per_rad)?;
    f.positive("ct_coeff", s.ct_coeff)?;
    if s.propellers.is_empty() {
        return Err(f.invalid("propellers", "expected at least one propeller name"));
    }
    let mut idx = Vec::new();
    for name in &s.propellers {
        let j = spec
            .propellers
            .iter()
            .position(|p| &p.name == name)
            .ok_or_else(|| {
                f.invalid(
                    "propellers",
                    format!("`{name}` is not a propeller of this vehicle"),
                )
            })?;
        idx.push(j);
    }
    let half_c = 0.5 * s.ct_coeff;
    Ok(Some(Slipstream {
        propellers: idx,
        gain: half_c.sqrt() * len * s.advance_m_per_rad,
        normaliser: (half_c * len * len + 1.0).sqrt() - 1.0,
    }))
}

/// `[groups]`: each group's members as actuator indices, all fins or all propellers.
pub(super) fn groups(
    f: &Fields,
    groups: &BTreeMap<String, Vec<String>>,
    actuators: &[ActuatorSpec],
) -> Result<Vec<(String, Vec<usize>)>, InputError> {
    let f = f.table("groups");
    let mut out = Vec::new();
    for (gname, members) in groups {
        if members.is_empty() {
            return Err(f.invalid(gname, "expected at least one actuator name"));
        }
        let mut idx = Vec::new();
        for m in members {
            let i = actuators.iter().position(|a| &a.name == m).ok_or_else(|| {
                f.invalid(
                    gname,
                    format!(
                        "`{m}` is not an actuator of this vehicle (known: {})",
                        names(actuators)
                    ),
                )
            })?;
            if actuators[i].kind != actuators[idx.first().copied().unwrap_or(i)].kind {
                return Err(f.invalid(gname, "a group holds either fins or propellers, not both"));
            }
            idx.push(i);
        }
        out.push((gname.clone(), idx));
    }
    Ok(out)
}

fn names(actuators: &[ActuatorSpec]) -> String {
    actuators
        .iter()
        .map(|a| a.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}
