//! [`VehicleModel::compile`]: a vehicle file validated, table by table, and compiled into SI
//! coefficients, the mass matrix and its inverse. The actuator tables (fins, propellers, the
//! slipstream, groups) are compiled in [`super::actuator_tables`].

use super::actuator_tables::{fins, groups, propellers, slipstream};
use super::kernel::ForceKernel;
use super::spec::{AddedMassSpec, CrossflowSpec, HydroSpec, KinematicSpec, MassSpec};
use super::spec::{FinSpec, PerStrip, Scaling, VehicleSpec};
use super::terms::{parse_monomial, Polynomial, Term, MAX_FINS};
use super::{Kinematic, Strip, VehicleModel, MAX_PROPELLERS};
use crate::environment::Water;
use crate::error::{Fields, InputError};
use crate::math::{mat6_add, mat6_cholesky, mat6_inverse, Mat6, MAT6_ZERO};
use glam::DVec3;
use std::path::Path;

/// Mass properties, checked: weight, centres and the rigid-body mass matrix.
struct MassProperties {
    weight_n: f64,
    cg_m: DVec3,
    cb_m: DVec3,
    m_rb: Mat6,
}

impl VehicleModel {
    /// Validates `spec` and compiles it for `water`.
    pub fn compile(
        path: &Path,
        spec: VehicleSpec,
        water: Water,
    ) -> Result<VehicleModel, InputError> {
        let f = Fields::new(path);
        check_hull(&f, &spec)?;
        let len = spec.length_m;
        let half_rho = 0.5 * water.density_kgpm3;
        let mass = mass_properties(&f.table("mass"), &spec.mass, water)?;
        let m_a = added_mass(&f.table("added_mass"), &spec.added_mass, half_rho, len)?;
        let m_inv = mass_inverse(&f, &mass.m_rb, &m_a)?;
        check_actuator_counts(&f, &spec)?;
        let mut actuators = Vec::new();
        let fin_lifts = fins(&f, &spec.fins, half_rho, &mut actuators)?;
        let propellers = propellers(&f, &spec.propellers, &mut actuators)?;
        let fin_names: Vec<String> = spec.fins.iter().map(|fin| fin.name.clone()).collect();
        let slipstream = slipstream(&f, &spec, len)?;
        let terms = hydro_terms(
            &f.table("hydro"),
            &spec.hydro,
            &fin_names,
            slipstream.is_some(),
            half_rho,
            len,
        )?;
        let strips = match &spec.crossflow {
            None => Vec::new(),
            Some(c) => crossflow(&f.table("crossflow"), c, half_rho)?,
        };
        let groups = groups(&f, &spec.groups, &actuators)?;
        let kinematic = match &spec.kinematic {
            None => None,
            Some(k) => Some(kinematic(&f.table("kinematic"), k)?),
        };
        debug_assert_eq!(fin_names.len() + propellers.len(), actuators.len());
        let roll_drag_nms2 = fin_roll_drag(&spec.fins, half_rho);
        let polynomial = Polynomial::from_terms(&terms);
        let kernel = ForceKernel::new(&strips, &fin_lifts);
        Ok(VehicleModel {
            roll_drag_nms2,
            water,
            mass_kg: spec.mass.mass_kg,
            weight_n: mass.weight_n,
            buoyancy_n: spec.mass.buoyancy_n,
            cg_m: mass.cg_m,
            cb_m: mass.cb_m,
            m_rb: mass.m_rb,
            m_a,
            m_inv,
            added_mass_coriolis: spec.added_mass.coriolis,
            polynomial,
            kernel,
            terms,
            strips,
            fin_lifts,
            propellers,
            slipstream,
            actuators,
            groups,
            kinematic,
            spec,
        })
    }
}

/// Drag coefficient of a fin plate moving broadside (a flat plate, Hoerner).
const FIN_PLATE_CD: f64 = 1.2;

/// The fins' drag against rolling, `K = ½ρ C_D Σ chord (r_tip⁴ − r_root⁴)/4` (N·m·s²): a fin
/// whose span runs out from the axis sweeps broadside through the water as the hull rolls, each
/// strip at radius r meeting p·r. The published derivatives damp roll only in proportion to the
/// forward speed (K_p u p), so without it a vehicle stopped against a wall with its screws
/// turning spun up in roll without bound (the soak saw 20 rad/s).
fn fin_roll_drag(fins: &[FinSpec], half_rho: f64) -> f64 {
    fins.iter()
        .map(|fin| {
            let c = DVec3::from_array(fin.position_m);
            let axis = DVec3::from_array(fin.span_axis).normalize_or_zero();
            // The span's radial part: a fin along the hull sweeps nothing.
            let radial = DVec3::new(0.0, axis.y, axis.z).length();
            let r = DVec3::new(0.0, c.y, c.z).length();
            let (r0, r1) = (
                (r - 0.5 * fin.span_m * radial).max(0.0),
                r + 0.5 * fin.span_m * radial,
            );
            FIN_PLATE_CD * fin.chord_m * (r1.powi(4) - r0.powi(4)) / 4.0
        })
        .sum::<f64>()
        * half_rho
}

/// The hull's size and the vehicle's name.
fn check_hull(f: &Fields, spec: &VehicleSpec) -> Result<(), InputError> {
    f.positive("length_m", spec.length_m)?;
    f.positive("beam_m", spec.beam_m)?;
    f.positive("height_m", spec.height_m)?;
    crate::error::check_name(&spec.name, crate::limits::MAX_VEHICLE_NAME_CHARS, "_-.+")
        .map_err(|m| f.invalid("name", m))?;
    Ok(())
}

/// `[mass]`: mass, weight, buoyancy, centres, inertia; `f` is the table.
fn mass_properties(f: &Fields, ms: &MassSpec, water: Water) -> Result<MassProperties, InputError> {
    f.positive("mass_kg", ms.mass_kg)?;
    let weight_n = f.positive(
        "weight_n",
        ms.weight_n.unwrap_or(ms.mass_kg * water.gravity_mps2),
    )?;
    f.positive("buoyancy_n", ms.buoyancy_n)?;
    let cg_m = f.vec3("cg_m", ms.cg_m)?;
    let cb_m = f.vec3("cb_m", ms.cb_m)?;
    f.positive("ixx_kgm2", ms.ixx_kgm2)?;
    f.positive("iyy_kgm2", ms.iyy_kgm2)?;
    f.positive("izz_kgm2", ms.izz_kgm2)?;
    f.finite("ixy_kgm2", ms.ixy_kgm2)?;
    f.finite("iyz_kgm2", ms.iyz_kgm2)?;
    f.finite("ixz_kgm2", ms.ixz_kgm2)?;
    Ok(MassProperties {
        weight_n,
        cg_m,
        cb_m,
        m_rb: rigid_body_mass(ms.mass_kg, cg_m, ms),
    })
}

/// `M_RB = [m I, −m S(r_g); m S(r_g), I_o]` (Fossen 2021, eq. 3.44), with `I_o` about the origin.
fn rigid_body_mass(m: f64, rg: DVec3, ms: &MassSpec) -> Mat6 {
    let mut out = MAT6_ZERO;
    for i in 0..3 {
        out[i][i] = m;
    }
    // S(r) = [[0, -z, y], [z, 0, -x], [-y, x, 0]]
    let s = [[0.0, -rg.z, rg.y], [rg.z, 0.0, -rg.x], [-rg.y, rg.x, 0.0]];
    for i in 0..3 {
        for j in 0..3 {
            out[i][3 + j] = -m * s[i][j];
            out[3 + i][j] = m * s[i][j];
        }
    }
    let inertia = [
        [ms.ixx_kgm2, -ms.ixy_kgm2, -ms.ixz_kgm2],
        [-ms.ixy_kgm2, ms.iyy_kgm2, -ms.iyz_kgm2],
        [-ms.ixz_kgm2, -ms.iyz_kgm2, ms.izz_kgm2],
    ];
    for i in 0..3 {
        for j in 0..3 {
            out[3 + i][3 + j] = inertia[i][j];
        }
    }
    out
}

/// `[added_mass]`: the added mass matrix `M_A` (the derivatives negated); `f` is the table.
fn added_mass(f: &Fields, am: &AddedMassSpec, half_rho: f64, len: f64) -> Result<Mat6, InputError> {
    let mut m_a = MAT6_ZERO;
    for (name, &value) in &am.derivatives {
        let field = format!("derivatives.{name}");
        f.finite(&field, value)?;
        let (row, col) = parse_added_mass_name(name).ok_or_else(|| {
            f.invalid(
                &field,
                "expected a name like Xudot, Yrdot or Nvdot: <X|Y|Z|K|M|N><u|v|w|p|q|r>dot",
            )
        })?;
        let scale = match am.scaling {
            Scaling::Dimensional => 1.0,
            Scaling::Prime => half_rho * len.powi(3 + i32::from(row >= 3) + i32::from(col >= 3)),
        };
        m_a[row][col] = -value * scale;
    }
    Ok(m_a)
}

/// `"Yrdot"` → (1, 5).
pub(crate) fn parse_added_mass_name(name: &str) -> Option<(usize, usize)> {
    let mut chars = name.chars();
    let f = chars.next()?;
    let a = chars.next()?;
    if chars.as_str() != "dot" {
        return None;
    }
    let row = "XYZKMN".find(f)?;
    let col = "uvwpqr".find(a)?;
    Some((row, col))
}

/// `(M_RB + M_A)⁻¹`, for a mass matrix that is regular with a positive diagonal, symmetric and
/// positive definite: the kinetic energy `½ νᵀ M ν` of the body and the water it carries must be
/// positive for every motion, or the equations of motion have no physical solution (Fossen 2021:
/// `M_RB = M_RBᵀ > 0`, and `M_A = M_Aᵀ > 0` for a body at rest in an ideal fluid).
/// `M_RB` is symmetric by construction, so an asymmetry comes from an added-mass pair such as
/// `Yrdot`/`Nvdot`; a rigid body alone fails when its inertia about the centre of gravity is not
/// positive definite (a centre of gravity far from the origin for the inertia given).
fn mass_inverse(f: &Fields, m_rb: &Mat6, m_a: &Mat6) -> Result<Mat6, InputError> {
    let m = mat6_add(m_rb, m_a);
    let m_inv = mat6_inverse(&m).ok_or_else(|| {
        f.invalid(
            "added_mass",
            "the mass matrix M_RB + M_A is singular; check the mass, inertia and added mass",
        )
    })?;
    for i in 0..6 {
        if m[i][i] <= 0.0 {
            return Err(f.invalid(
                "added_mass.derivatives",
                format!("diagonal {i} of M_RB + M_A is {} (must be > 0): added mass derivatives are negative by convention (Xudot < 0)", m[i][i]),
            ));
        }
    }
    check_symmetric(f, m_a, &m)?;
    if let Err((k, pivot)) = mat6_cholesky(&m) {
        return Err(f.invalid(
            "added_mass",
            format!(
                "the mass matrix M_RB + M_A is not positive definite (Cholesky pivot {k} is {pivot}), so the kinetic energy ½ νᵀ M ν would not be positive for every motion; check the mass, inertia, centre of gravity and added mass derivatives"
            ),
        ));
    }
    Ok(m_inv)
}

/// The SNAME name of the added-mass derivative at `(row, col)` of `M_A`: (1, 5) → `Yrdot`.
pub(crate) fn added_mass_name(row: usize, col: usize) -> String {
    let f = ['X', 'Y', 'Z', 'K', 'M', 'N'][row];
    let a = ['u', 'v', 'w', 'p', 'q', 'r'][col];
    format!("{f}{a}dot")
}

/// `M_A` symmetric (to `1e-9` of the largest diagonal of `m`): each pair such as `Yrdot` and
/// `Nvdot` equal.
fn check_symmetric(f: &Fields, m_a: &Mat6, m: &Mat6) -> Result<(), InputError> {
    let scale = (0..6).fold(0.0_f64, |acc, i| acc.max(m[i][i].abs()));
    for i in 0..6 {
        for j in i + 1..6 {
            if (m_a[i][j] - m_a[j][i]).abs() > 1e-9 * scale {
                let (a, b) = (added_mass_name(i, j), added_mass_name(j, i));
                return Err(f.invalid(
                    "added_mass.derivatives",
                    format!(
                        "{a} and {b} must be equal (the mass matrix M_RB + M_A must be symmetric), got M_A[{i}][{j}] = {} and M_A[{j}][{i}] = {}",
                        m_a[i][j], m_a[j][i]
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// At most [`MAX_FINS`] fins and [`MAX_PROPELLERS`] propellers.
fn check_actuator_counts(f: &Fields, spec: &VehicleSpec) -> Result<(), InputError> {
    if spec.fins.len() > MAX_FINS {
        return Err(f.invalid(
            "fins",
            format!("{} fins; at most {MAX_FINS}", spec.fins.len()),
        ));
    }
    if spec.propellers.len() > MAX_PROPELLERS {
        return Err(f.invalid(
            "propellers",
            format!(
                "{} propellers; at most {MAX_PROPELLERS}",
                spec.propellers.len()
            ),
        ));
    }
    Ok(())
}

/// `[hydro]`: the polynomial terms of every degree of freedom in SI; `f` is the table.
fn hydro_terms(
    f: &Fields,
    h: &HydroSpec,
    fin_names: &[String],
    has_slipstream: bool,
    half_rho: f64,
    len: f64,
) -> Result<Vec<Term>, InputError> {
    let mut terms = Vec::new();
    let tables = [
        ("X", &h.x),
        ("Y", &h.y),
        ("Z", &h.z),
        ("K", &h.k),
        ("M", &h.m),
        ("N", &h.n),
    ];
    for (dof, (letter, table)) in tables.into_iter().enumerate() {
        for (mono, &coef) in table {
            let field = format!("{letter}.\"{mono}\"");
            f.finite(&field, coef)?;
            let parsed = parse_monomial(mono, fin_names, has_slipstream)
                .map_err(|m| f.invalid(&field, m))?;
            let scale = match h.scaling {
                Scaling::Dimensional => 1.0,
                Scaling::Prime => {
                    if parsed.velocity_degree != 2 {
                        return Err(f.invalid(
                            &field,
                            format!(
                                "prime-scaled terms must be of degree 2 in velocity (u v w p q r, |.|, U); this one has degree {}",
                                parsed.velocity_degree
                            ),
                        ));
                    }
                    half_rho * len.powi(2 + parsed.angular_degree as i32 + i32::from(dof >= 3))
                }
            };
            if coef != 0.0 {
                terms.push(Term::new(dof, coef * scale, &parsed));
            }
        }
    }
    Ok(terms)
}

/// `[crossflow]`: the strips of the cross-flow drag; `f` is the table.
fn crossflow(f: &Fields, c: &CrossflowSpec, half_rho: f64) -> Result<Vec<Strip>, InputError> {
    f.non_negative("cd_y", c.cd_y)?;
    f.non_negative("cd_z", c.cd_z)?;
    if c.x_m.is_empty() {
        return Err(f.invalid("x_m", "expected at least one strip station"));
    }
    let n = c.x_m.len();
    let dx = per_strip(f, "dx_m", &c.dx_m, n)?;
    let hh = per_strip(f, "height_m", &c.height_m, n)?;
    let bb = per_strip(f, "width_m", &c.width_m, n)?;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        f.finite(&format!("x_m[{i}]"), c.x_m[i])?;
        out.push(Strip {
            x_m: c.x_m[i],
            ky: half_rho * c.cd_y * hh[i] * dx[i],
            kz: half_rho * c.cd_z * bb[i] * dx[i],
        });
    }
    Ok(out)
}

/// A number per strip (given once for all, or once each), every one >= 0.
fn per_strip(f: &Fields, field: &str, v: &PerStrip, n: usize) -> Result<Vec<f64>, InputError> {
    let out = match v {
        PerStrip::All(x) => vec![*x; n],
        PerStrip::Each(xs) => {
            if xs.len() != n {
                return Err(f.invalid(
                    field,
                    format!(
                        "expected {n} values (one per x_m station), got {}",
                        xs.len()
                    ),
                ));
            }
            xs.clone()
        }
    };
    for (i, x) in out.iter().enumerate() {
        f.non_negative(&format!("{field}[{i}]"), *x)?;
    }
    Ok(out)
}

/// `[kinematic]`: the calibration of kinematic mode, in SI; `f` is the table.
fn kinematic(f: &Fields, k: &KinematicSpec) -> Result<Kinematic, InputError> {
    f.positive("speed_mps_per_rpm", k.speed_mps_per_rpm)?;
    f.positive(
        "turn_radius_m_at_full_rudder",
        k.turn_radius_m_at_full_rudder,
    )?;
    f.positive(
        "pitch_rate_degps_at_full_plane",
        k.pitch_rate_degps_at_full_plane,
    )?;
    f.finite("lateral_mps_per_rpm", k.lateral_mps_per_rpm)?;
    f.finite("vertical_mps_per_rpm", k.vertical_mps_per_rpm)?;
    Ok(Kinematic {
        speed_mps_per_rpm: k.speed_mps_per_rpm,
        curvature_per_m_at_full_rudder: 1.0 / k.turn_radius_m_at_full_rudder,
        pitch_rate_radps_at_full_plane: k.pitch_rate_degps_at_full_plane.to_radians(),
        lateral_mps_per_rpm: k.lateral_mps_per_rpm,
        vertical_mps_per_rpm: k.vertical_mps_per_rpm,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn added_mass_names() {
        assert_eq!(parse_added_mass_name("Xudot"), Some((0, 0)));
        assert_eq!(parse_added_mass_name("Nvdot"), Some((5, 1)));
        assert_eq!(parse_added_mass_name("Kpdot"), Some((3, 3)));
        assert_eq!(parse_added_mass_name("Xud"), None);
        assert_eq!(parse_added_mass_name("Qudot"), None);
    }
}
