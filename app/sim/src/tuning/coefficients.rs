//! Which numbers of a vehicle file a tuner reaches for, table by table, with their units.
//!
//! The tables are the Coefficients panel's seven selectors of DYNASIM (Magrino 1991, App. C
//! §C: Added Mass, Surge, Sway, Heave, Roll, Pitch, Yaw), then the cross-flow drag, the mass
//! properties and the actuator constants, which this format keeps outside the derivative tables.

use super::document::{self, Seg, Slot};
use crate::vehicle::compile::parse_added_mass_name;
use crate::vehicle::spec::{Scaling, VehicleSpec};
use toml_edit::DocumentMut;

/// A group of coefficients, as the Coefficients panel selects them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CoefficientTable {
    /// `[added_mass.derivatives]`: `Xudot`, `Yrdot`, … (SNAME names).
    AddedMass,
    /// `[hydro.X]`: surge force terms.
    Surge,
    /// `[hydro.Y]`: sway force terms.
    Sway,
    /// `[hydro.Z]`: heave force terms.
    Heave,
    /// `[hydro.K]`: roll moment terms.
    Roll,
    /// `[hydro.M]`: pitch moment terms.
    Pitch,
    /// `[hydro.N]`: yaw moment terms.
    Yaw,
    /// `[crossflow]`: the strip-theory drag coefficients `cd_y`, `cd_z`.
    Crossflow,
    /// `[mass]`: mass, weight, buoyancy, centres of gravity and buoyancy, inertia.
    Mass,
    /// `[[fins]]` lifting surfaces, `[[propellers]]` thrust constants, `[slipstream]`.
    Actuators,
}

impl CoefficientTable {
    /// Every table, in the panel's order: DYNASIM's seven selectors first.
    pub const ALL: [CoefficientTable; 10] = [
        CoefficientTable::AddedMass,
        CoefficientTable::Surge,
        CoefficientTable::Sway,
        CoefficientTable::Heave,
        CoefficientTable::Roll,
        CoefficientTable::Pitch,
        CoefficientTable::Yaw,
        CoefficientTable::Crossflow,
        CoefficientTable::Mass,
        CoefficientTable::Actuators,
    ];

    /// The selector's label, as the manual writes the first seven.
    pub fn label(self) -> &'static str {
        match self {
            CoefficientTable::AddedMass => "Added Mass",
            CoefficientTable::Surge => "Surge",
            CoefficientTable::Sway => "Sway",
            CoefficientTable::Heave => "Heave",
            CoefficientTable::Roll => "Roll",
            CoefficientTable::Pitch => "Pitch",
            CoefficientTable::Yaw => "Yaw",
            CoefficientTable::Crossflow => "Cross-flow",
            CoefficientTable::Mass => "Mass",
            CoefficientTable::Actuators => "Actuators",
        }
    }

    /// The hydrodynamic tables with their force letter, `[hydro.<letter>]`.
    const HYDRO: [(CoefficientTable, &'static str); 6] = [
        (CoefficientTable::Surge, "X"),
        (CoefficientTable::Sway, "Y"),
        (CoefficientTable::Heave, "Z"),
        (CoefficientTable::Roll, "K"),
        (CoefficientTable::Pitch, "M"),
        (CoefficientTable::Yaw, "N"),
    ];
}

/// One tunable number of a vehicle file.
#[derive(Debug, Clone, PartialEq)]
pub struct Coefficient {
    /// Its key: the dotted path in the file, exactly as the crate's errors name the field
    /// (`added_mass.derivatives.Xudot`, `hydro.Y."u*v"`, `mass.cg_m[2]`,
    /// `fins[2].lift.lift_slope_per_rad`, `propellers[0].thrust_n_per_rpm2`).
    pub key: String,
    /// The table it is listed under.
    pub table: CoefficientTable,
    /// Its name as the file writes it: `Xudot`, `u*v` (the monomial), `mass_kg`, `cg_m[2]`,
    /// `lift_slope_per_rad`.
    pub name: String,
    /// The fin or propeller it belongs to, for the actuator constants.
    pub actuator: Option<String>,
    /// Its unit: `nondimensional (prime)` for derivatives in the prime system, otherwise the SI
    /// unit of the number as written (`kg/m`, `kg·m²`, `N/rpm²`, `1/rad`).
    pub unit: String,
    /// The trailing comment of its line in the base file (`Yv`, `W / g`), empty if none.
    pub comment: String,
    /// The value in the base file.
    pub base: f64,
    /// The value now.
    pub current: f64,
}

impl Coefficient {
    /// Whether it differs from the base file (bit for bit: −0.0 is a change from 0.0).
    pub fn is_changed(&self) -> bool {
        self.current.to_bits() != self.base.to_bits()
    }
}

/// A coefficient with where it is and how its base value is written.
#[derive(Debug, Clone)]
pub(super) struct Entry {
    pub coef: Coefficient,
    pub slot: Slot,
    pub base_repr: String,
}

/// Every tunable number of `doc` (whose parsed form is `spec`), table by table, in file order
/// within the derivative tables.
pub(super) fn list(spec: &VehicleSpec, doc: &DocumentMut) -> Vec<Entry> {
    let mut out = Vec::new();
    let mut push = |table, slot: Slot, name: String, actuator: Option<String>, unit: String| {
        let Some((base, base_repr)) = document::find(doc, &slot).and_then(document::number) else {
            return;
        };
        out.push(Entry {
            coef: Coefficient {
                key: document::dotted(&slot),
                table,
                name,
                actuator,
                unit,
                comment: document::line_comment(doc, &slot),
                base,
                current: base,
            },
            slot,
            base_repr,
        });
    };
    let am = document::slot(&["added_mass", "derivatives"]);
    for (name, _) in document::entries(doc, &am) {
        let unit = added_mass_unit(spec.added_mass.scaling, name);
        let s = [am.clone(), document::slot(&[name])].concat();
        push(CoefficientTable::AddedMass, s, name.to_string(), None, unit);
    }
    for (table, letter) in CoefficientTable::HYDRO {
        let t = document::slot(&["hydro", letter]);
        let moment = matches!(letter, "K" | "M" | "N");
        for (mono, _) in document::entries(doc, &t) {
            let unit = hydro_unit(spec.hydro.scaling, moment, mono);
            let s = [t.clone(), document::slot(&[mono])].concat();
            push(table, s, mono.to_string(), None, unit);
        }
    }
    for (field, unit) in [("cd_y", "nondimensional"), ("cd_z", "nondimensional")] {
        let s = document::slot(&["crossflow", field]);
        push(
            CoefficientTable::Crossflow,
            s,
            field.into(),
            None,
            unit.into(),
        );
    }
    for (field, unit) in MASS_FIELDS {
        let s = document::slot(&["mass", field]);
        if matches!(field, "cg_m" | "cb_m") {
            for i in 0..3 {
                let si = [s.clone(), vec![Seg::Index(i)]].concat();
                push(
                    CoefficientTable::Mass,
                    si,
                    format!("{field}[{i}]"),
                    None,
                    unit.into(),
                );
            }
        } else {
            push(CoefficientTable::Mass, s, field.into(), None, unit.into());
        }
    }
    for (i, fin) in spec.fins.iter().enumerate() {
        for (field, unit) in FIN_LIFT_FIELDS {
            let s = [
                document::slot(&["fins"]),
                vec![Seg::Index(i)],
                document::slot(&["lift", field]),
            ]
            .concat();
            let who = Some(fin.name.clone());
            push(
                CoefficientTable::Actuators,
                s,
                field.into(),
                who,
                unit.into(),
            );
        }
    }
    for (i, p) in spec.propellers.iter().enumerate() {
        for (field, unit) in PROPELLER_FIELDS {
            let s = [
                document::slot(&["propellers"]),
                vec![Seg::Index(i), Seg::Key(field.to_string())],
            ]
            .concat();
            let who = Some(p.name.clone());
            push(
                CoefficientTable::Actuators,
                s,
                field.into(),
                who,
                unit.into(),
            );
        }
    }
    for (field, unit) in SLIPSTREAM_FIELDS {
        let s = document::slot(&["slipstream", field]);
        push(
            CoefficientTable::Actuators,
            s,
            field.into(),
            None,
            unit.into(),
        );
    }
    out
}

const MASS_FIELDS: [(&str, &str); 11] = [
    ("mass_kg", "kg"),
    ("weight_n", "N"),
    ("buoyancy_n", "N"),
    ("cg_m", "m"),
    ("cb_m", "m"),
    ("ixx_kgm2", "kg·m²"),
    ("iyy_kgm2", "kg·m²"),
    ("izz_kgm2", "kg·m²"),
    ("ixy_kgm2", "kg·m²"),
    ("iyz_kgm2", "kg·m²"),
    ("ixz_kgm2", "kg·m²"),
];

const FIN_LIFT_FIELDS: [(&str, &str); 4] = [
    ("area_m2", "m²"),
    ("lift_slope_per_rad", "1/rad"),
    ("drag_per_rad2", "1/rad²"),
    ("stall_deg", "deg"),
];

const PROPELLER_FIELDS: [(&str, &str); 4] = [
    ("thrust_n_per_rpm2", "N/rpm²"),
    ("thrust_advance_n_per_rpm_mps", "N/(rpm·m/s)"),
    ("torque_nm_per_rpm2", "N·m/rpm²"),
    ("attenuation_speed_mps", "m/s"),
];

const SLIPSTREAM_FIELDS: [(&str, &str); 2] = [
    ("advance_m_per_rad", "m/rad"),
    ("ct_coeff", "nondimensional"),
];

/// What prime-system derivatives are measured in.
pub const PRIME: &str = "nondimensional (prime)";

/// The unit of added-mass derivative `name`: force per linear acceleration is kg, force per
/// angular acceleration or moment per linear acceleration kg·m, moment per angular
/// acceleration kg·m² (radians counted as 1).
pub(super) fn added_mass_unit(scaling: Scaling, name: &str) -> String {
    match (scaling, parse_added_mass_name(name)) {
        (Scaling::Prime, _) => PRIME.to_string(),
        (Scaling::Dimensional, Some((row, col))) => {
            ["kg", "kg·m", "kg·m²"][usize::from(row >= 3) + usize::from(col >= 3)].to_string()
        }
        (Scaling::Dimensional, None) => String::new(),
    }
}

/// The unit of a hydrodynamic coefficient of `monomial`: the force (kg·m/s²) or moment
/// (kg·m²/s²) divided by each factor's unit: m/s for `u v w`, their magnitudes and `U`, 1/s
/// for the rates `p q r` (radians counted as 1), rad for a fin, 1 for `eps`.
pub(super) fn hydro_unit(scaling: Scaling, moment: bool, monomial: &str) -> String {
    if scaling == Scaling::Prime {
        return PRIME.to_string();
    }
    let (mut metre, mut second, mut rad) = (1 + i32::from(moment), -2, 0);
    for factor in monomial.split('*').map(str::trim) {
        let bare = factor.trim_matches('|');
        match bare {
            "u" | "v" | "w" | "U" => {
                metre -= 1;
                second += 1;
            }
            "p" | "q" | "r" => second += 1,
            "eps" => {}
            _ => rad += 1,
        }
    }
    format_unit(&[("kg", 1), ("m", metre), ("s", second), ("rad", -rad)])
}

/// `kg·m/(s·rad²)` from base units and exponents.
fn format_unit(parts: &[(&str, i32)]) -> String {
    let power = |name: &str, e: i32| match e {
        1 => name.to_string(),
        2 => format!("{name}²"),
        3 => format!("{name}³"),
        4 => format!("{name}⁴"),
        _ => format!("{name}^{e}"),
    };
    let num: Vec<String> = parts
        .iter()
        .filter(|p| p.1 > 0)
        .map(|p| power(p.0, p.1))
        .collect();
    let den: Vec<String> = parts
        .iter()
        .filter(|p| p.1 < 0)
        .map(|p| power(p.0, -p.1))
        .collect();
    let num = if num.is_empty() {
        "1".to_string()
    } else {
        num.join("·")
    };
    match den.len() {
        0 => num,
        1 => format!("{num}/{}", den[0]),
        _ => format!("{num}/({})", den.join("·")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hydro_units_follow_the_factors() {
        let d = Scaling::Dimensional;
        // Prestero 2001's units: Yv|v| kg/m, Yur kg, Nr|r| kg·m², Yuudr kg/(m·rad).
        assert_eq!(hydro_unit(d, false, "v*|v|"), "kg/m");
        assert_eq!(hydro_unit(d, false, "u*r"), "kg");
        assert_eq!(hydro_unit(d, true, "r*|r|"), "kg·m²");
        assert_eq!(hydro_unit(d, true, "u*v"), "kg");
        assert_eq!(hydro_unit(d, false, "u*u*rudder"), "kg/(m·rad)");
        assert_eq!(hydro_unit(d, true, "u*u*rudder*rudder"), "kg/rad²");
        assert_eq!(hydro_unit(d, false, "u"), "kg/s");
        assert_eq!(hydro_unit(d, false, "u*q*stern_plane*eps"), "kg/rad");
        assert_eq!(hydro_unit(Scaling::Prime, true, "u*v"), PRIME);
    }

    #[test]
    fn added_mass_units_follow_row_and_column() {
        let d = Scaling::Dimensional;
        assert_eq!(added_mass_unit(d, "Xudot"), "kg");
        assert_eq!(added_mass_unit(d, "Yrdot"), "kg·m");
        assert_eq!(added_mass_unit(d, "Mwdot"), "kg·m");
        assert_eq!(added_mass_unit(d, "Kpdot"), "kg·m²");
        assert_eq!(added_mass_unit(Scaling::Prime, "Kpdot"), PRIME);
    }
}
