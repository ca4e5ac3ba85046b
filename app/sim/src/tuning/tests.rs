#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::*;
use crate::catalog::{builtin_text, BUILTIN};
use crate::vehicle::spec::VehicleSpec;
use proptest::prelude::*;

fn tuning(name: &str) -> Tuning {
    let path = PathBuf::from(format!("{name}.toml"));
    Tuning::from_text(&path, builtin_text(name).unwrap(), Water::default()).unwrap()
}

fn spec(name: &str) -> VehicleSpec {
    toml::from_str(builtin_text(name).unwrap()).unwrap()
}

fn compile(name: &str, spec: VehicleSpec) -> VehicleModel {
    VehicleModel::compile(
        &PathBuf::from(format!("{name}.toml")),
        spec,
        Water::default(),
    )
    .unwrap()
}

/// Reads `text` back as `dynasim check` does and asserts every compiled number equals the
/// tuned model's, bit for bit (the Debug form tells −0.0 from 0.0), and that every changed
/// number is written as exactly the value asked for.
fn assert_reads_back(t: &Tuning, text: &str) {
    let reread = Tuning::from_text(t.path(), text, t.water()).unwrap();
    for c in t.changed() {
        let written = reread.get(&c.key).unwrap().base;
        assert_eq!(written.to_bits(), c.current.to_bits(), "{}", c.key);
    }
    let back = VehicleModel::from_toml(t.path(), text, t.water()).unwrap();
    assert_eq!(back.m_rb, t.model().m_rb);
    assert_eq!(back.m_a, t.model().m_a);
    assert_eq!(back.m_inv, t.model().m_inv);
    assert_eq!(back.terms, t.model().terms);
    assert_eq!(&back, t.model());
    assert_eq!(format!("{back:?}"), format!("{:?}", t.model()));
}

#[test]
fn lists_the_panel_tables_with_file_names_units_comments_and_base_values() {
    let t = tuning("nps-auv");
    let am: Vec<&str> = t
        .table(CoefficientTable::AddedMass)
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(am.len(), 14);
    assert_eq!(&am[..3], ["Xudot", "Yvdot", "Ypdot"], "file order");
    let yv = t.get("hydro.Y.\"u*v\"").unwrap();
    assert_eq!(
        (
            yv.table,
            yv.name.as_str(),
            yv.unit.as_str(),
            yv.comment.as_str()
        ),
        (CoefficientTable::Sway, "u*v", PRIME, "Yv")
    );
    assert_eq!((yv.base, yv.current), (-0.1, -0.1));
    assert_eq!(t.table(CoefficientTable::Surge).count(), 23);
    for table in CoefficientTable::ALL {
        assert!(t.table(table).count() > 0, "{table:?} is empty");
    }
    let zg = t.get("mass.cg_m[2]").unwrap();
    assert_eq!(
        (zg.name.as_str(), zg.unit.as_str(), zg.base),
        ("cg_m[2]", "m", 0.061)
    );
    assert_eq!(t.get("mass.weight_n").unwrap().unit, "N");
    assert_eq!(t.get("mass.ixz_kgm2").unwrap().base, -13.58);
    let thrust = t.get("propellers[0].thrust_n_per_rpm2").unwrap();
    assert_eq!(thrust.actuator.as_deref(), Some("screw"));
    assert_eq!(thrust.unit, "N/rpm²");
    assert_eq!(t.get("slipstream.ct_coeff").unwrap().base, 0.008);
    assert_eq!(t.get("crossflow.cd_z").unwrap().base, 0.6);
    let mut keys: Vec<&str> = t.coefficients().map(|c| c.key.as_str()).collect();
    let n = keys.len();
    keys.sort_unstable();
    keys.dedup();
    assert_eq!(keys.len(), n, "keys are unique");
    assert_eq!(t.changed().count(), 0);

    // Dimensional files carry SI units; fins with lifting surfaces list their constants.
    let r = tuning("remus100");
    assert_eq!(r.get("hydro.Y.\"v*|v|\"").unwrap().unit, "kg/m");
    assert_eq!(r.get("hydro.N.\"r*|r|\"").unwrap().unit, "kg·m²");
    assert_eq!(r.get("added_mass.derivatives.Yrdot").unwrap().unit, "kg·m");
    assert!(
        r.get("mass.ixy_kgm2").is_none(),
        "only what the file writes"
    );
    assert_eq!(r.table(CoefficientTable::Crossflow).count(), 0);
    let iii = tuning("nps-auv-iii");
    let cla = iii.get("fins[0].lift.lift_slope_per_rad").unwrap();
    assert_eq!(cla.actuator.as_deref(), Some("rudder_bow_top"));
    assert_eq!((cla.unit.as_str(), cla.base), ("1/rad", 3.0));
    assert!(iii.get("mass.weight_n").is_none());
}

/// Each kind of edit gives the model that editing the parsed file and compiling it gives.
#[test]
fn set_gives_the_model_of_the_edited_file() {
    type Edit = fn(&mut VehicleSpec, f64);
    let cases: [(&str, &str, f64, Edit); 8] = [
        ("nps-auv", "hydro.Y.\"u*v\"", -0.12, |s, v| {
            s.hydro.y.insert("u*v".into(), v);
        }),
        ("nps-auv", "added_mass.derivatives.Xudot", -0.01, |s, v| {
            s.added_mass.derivatives.insert("Xudot".into(), v);
        }),
        ("nps-auv", "mass.cg_m[2]", 0.1, |s, v| s.mass.cg_m[2] = v),
        ("nps-auv", "crossflow.cd_y", 0.45, |s, v| {
            if let Some(c) = s.crossflow.as_mut() {
                c.cd_y = v;
            }
        }),
        ("nps-auv", "slipstream.ct_coeff", 0.009, |s, v| {
            if let Some(c) = s.slipstream.as_mut() {
                c.ct_coeff = v;
            }
        }),
        ("nps-auv-iii", "fins[3].lift.area_m2", 0.0125, |s, v| {
            if let Some(l) = s.fins[3].lift.as_mut() {
                l.area_m2 = v;
            }
        }),
        (
            "nps-auv-iii",
            "propellers[1].torque_nm_per_rpm2",
            3e-8,
            |s, v| {
                s.propellers[1].torque_nm_per_rpm2 = v;
            },
        ),
        ("remus100", "mass.buoyancy_n", 299.0, |s, v| {
            s.mass.buoyancy_n = v
        }),
    ];
    for (name, key, value, edit) in cases {
        let mut t = tuning(name);
        let before = t.model().clone();
        let model = t.set(key, value).unwrap();
        let mut s = spec(name);
        edit(&mut s, value);
        assert_eq!(model, compile(name, s), "{name} {key}");
        assert_ne!(model, before, "{name} {key} changes the model");
        assert_eq!(&model, t.model());
        let c = t.get(key).unwrap();
        assert_eq!(c.current, value);
        assert!(c.is_changed());
    }
}

/// Values such as 0.1 and 1/3, an exponent, −0.0, and one ulp off the base: written in place
/// with enough digits, they read back as the same f64 and the same compiled model.
#[test]
fn to_toml_reads_back_bit_identical_for_edits_of_every_kind() {
    let edits: [(&str, &[(&str, f64)]); 3] = [
        (
            "nps-auv",
            &[
                ("hydro.Y.\"u*v\"", -0.1 - 1.0 / 3.0 * 1e-3),
                ("hydro.N.\"u*u*rudder\"", -0.013 * (1.0 + f64::EPSILON)),
                ("added_mass.derivatives.Yrdot", 0.1 / 70.0),
                ("mass.cg_m[2]", 0.1),
                ("mass.cg_m[0]", -0.0),
                ("mass.ixx_kgm2", 2_100.000_000_000_001),
                ("mass.iyy_kgm2", 13587.0 / 7.0 * 6.0),
                ("mass.weight_n", 53_400.5),
                ("crossflow.cd_z", 0.7 / 3.0),
                ("slipstream.advance_m_per_rad", 0.0121),
                ("propellers[0].thrust_n_per_rpm2", 8.8e-5 / 3.0),
            ],
        ),
        (
            "nps-auv-iii",
            &[
                ("fins[0].lift.lift_slope_per_rad", 0.1 * 31.0),
                ("fins[7].lift.drag_per_rad2", 1.0 / 3.0),
                ("hydro.X.\"u*|u|\"", -4e-3),
                ("added_mass.derivatives.Kpdot", -3.7e-4),
                ("propellers[2].attenuation_speed_mps", 0.55),
            ],
        ),
        (
            "remus100",
            &[
                ("hydro.Z.\"w*|w|\"", -1310.0),
                ("mass.mass_kg", 30.1),
                ("added_mass.derivatives.Zqdot", -2.1),
            ],
        ),
    ];
    for (name, list) in edits {
        let mut t = tuning(name);
        for &(key, value) in list {
            t.set(key, value).unwrap_or_else(|e| panic!("{e}"));
        }
        let text = t.to_toml("12:34:56");
        assert_reads_back(&t, &text);
        let base: Vec<&str> = t.base_text().lines().collect();
        let out: Vec<&str> = text.lines().collect();
        assert_eq!(out.len(), base.len(), "{name}: no line added or lost");
        let changed: Vec<usize> = (0..out.len()).filter(|&i| out[i] != base[i]).collect();
        for &i in &changed {
            assert!(
                out[i].contains("tuned ") && out[i].ends_with(", 12:34:56"),
                "{name}: {}",
                out[i]
            );
        }
        // One line per edit, plus the partners Nvdot (of Yrdot) and Mwdot (of Zqdot), less
        // one for the two elements of cg_m that share a line.
        let lines_expected = match name {
            "nps-auv" => list.len(),
            "remus100" => list.len() + 1,
            _ => list.len(),
        };
        assert_eq!(changed.len(), lines_expected, "{name}: {changed:?}");
    }
    let mut t = tuning("nps-auv");
    t.set("hydro.Y.\"u*v\"", -0.12).unwrap();
    let text = t.to_toml("");
    assert!(
        text.contains("\"u*v\" = -1.2e-1               # Yv; tuned from -1.0e-1\n"),
        "{text}"
    );
}

#[test]
fn unchanged_tuning_writes_the_base_file_byte_for_byte() {
    for (name, text) in BUILTIN {
        let mut t = tuning(name);
        assert_eq!(t.to_toml("now"), text);
        let key = t.table(CoefficientTable::Sway).next().unwrap().key.clone();
        let base = t.get(&key).unwrap().base;
        t.set(&key, base * 1.1).unwrap();
        t.set(&key, base).unwrap();
        assert_eq!(t.to_toml("now"), text, "{name}: set back to base");
    }
}

#[test]
fn refused_edits_name_the_coefficient_and_keep_the_last_good_state() {
    let mut t = tuning("nps-auv");
    t.set("hydro.Y.\"u*v\"", -0.12).unwrap();
    let good_model = t.model().clone();
    let good_text = t.to_toml("x");
    let refused = |t: &mut Tuning, key: &str, value: f64| -> String {
        let e = match t.set(key, value) {
            Ok(_) => panic!("{key} = {value} accepted"),
            Err(e) => e.to_string(),
        };
        assert!(!e.contains('\n'), "one line: {e}");
        e
    };
    // (m·zG)² against (Ixx + Kṗ)(m + Yv̇): with zG = 2 m the roll–sway block of the mass matrix
    // is no longer positive definite, although every diagonal entry is positive.
    let e = refused(&mut t, "mass.cg_m[2]", 2.0);
    assert!(
        e.starts_with("nps-auv.toml: mass.cg_m[2]: 2 refused: added_mass: the mass matrix M_RB + M_A is not positive definite (Cholesky pivot 3 is"),
        "{e}"
    );
    let e = refused(&mut t, "added_mass.derivatives.Yrdot", 1.0);
    assert!(e.contains("not positive definite"), "{e}");
    let e = refused(&mut t, "added_mass.derivatives.Xudot", 1.0);
    assert!(
        e.contains("Xudot: 1 refused: added_mass.derivatives: diagonal 0 of M_RB + M_A is"),
        "{e}"
    );
    let e = refused(&mut t, "mass.mass_kg", -1.0);
    assert_eq!(
        e,
        "nps-auv.toml: mass.mass_kg: -1 refused: expected a number > 0, got -1"
    );
    let e = refused(&mut t, "hydro.Y.\"u*r\"", f64::NAN);
    assert_eq!(
        e,
        "nps-auv.toml: hydro.Y.\"u*r\": expected a finite number, got NaN"
    );
    let e = refused(&mut t, "hydro.Y.\"u*w\"", 1.0);
    assert!(e.contains("not a coefficient of this vehicle file"), "{e}");
    assert_eq!(t.model(), &good_model);
    assert_eq!(t.to_toml("x"), good_text);
    assert_eq!(t.get("mass.cg_m[2]").unwrap().current, 0.061);
    assert_eq!(t.changed().count(), 1);
}

#[test]
fn off_diagonal_added_mass_moves_with_its_transpose() {
    let mut t = tuning("nps-auv");
    let m = t.set("added_mass.derivatives.Yrdot", 2.0e-3).unwrap();
    assert_eq!(
        t.get("added_mass.derivatives.Nvdot").unwrap().current,
        2.0e-3
    );
    assert_eq!(m.m_a[1][5], m.m_a[5][1]);
    assert_ne!(m.m_a[1][5], tuning("nps-auv").model().m_a[1][5]);
    t.reset("added_mass.derivatives.Nvdot").unwrap();
    assert_eq!(t.changed().count(), 0);
    assert_eq!(t.model(), tuning("nps-auv").model());
}

#[test]
fn reset_and_reset_table_restore_the_base() {
    let base = tuning("nps-auv-iii");
    let mut t = base.clone();
    t.set("hydro.Y.\"u*v\"", -0.04).unwrap();
    t.set("hydro.Y.\"u*r\"", 0.012).unwrap();
    t.set("hydro.N.\"u*r\"", -0.006).unwrap();
    t.set("fins[2].lift.area_m2", 0.011).unwrap();
    let m = t.reset_table(CoefficientTable::Sway).unwrap();
    let left: Vec<&str> = t.changed().map(|c| c.key.as_str()).collect();
    assert_eq!(left, ["hydro.N.\"u*r\"", "fins[2].lift.area_m2"]);
    assert_eq!(&m, t.model());
    t.reset("hydro.N.\"u*r\"").unwrap();
    assert_eq!(t.changed().count(), 1);
    assert_eq!(&t.reset_all(), base.model());
    assert_eq!(t.to_toml("n"), base.base_text());
}

#[test]
fn files_that_do_not_load_are_named_with_file_and_field() {
    let text = builtin_text("nps-auv").unwrap();
    let p = Path::new("mine.toml");
    let e = Tuning::from_text(
        p,
        &text.replace("ixx_kgm2 = 2038.0", "ixx_kgm2 = -1.0"),
        Water::default(),
    )
    .unwrap_err()
    .to_string();
    assert_eq!(e, "mine.toml: mass.ixx_kgm2: expected a number > 0, got -1");
    let e = Tuning::from_text(p, "name = \n", Water::default())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("mine.toml:1:"), "{e}");
    let e = Tuning::read(Path::new("/nonexistent/boat.toml"), Water::default())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("/nonexistent/boat.toml: cannot read"), "{e}");
}

#[test]
fn a_saved_file_read_back_is_the_new_base() {
    let mut t = tuning("remus100");
    t.set("hydro.N.\"u*r\"", -2.5).unwrap();
    let path = std::env::temp_dir().join(format!("dynasim-tuning-{}.toml", std::process::id()));
    std::fs::write(&path, t.to_toml("saved")).unwrap();
    let read = Tuning::read(&path, Water::default());
    std::fs::remove_file(&path).unwrap();
    let read = read.unwrap();
    assert_eq!(read.model(), t.model());
    assert_eq!(read.changed().count(), 0);
    let c = read.get("hydro.N.\"u*r\"").unwrap();
    assert_eq!(c.base, -2.5);
    assert_eq!(c.comment, "Nur; tuned from -2.0, saved");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn any_accepted_value_reads_back_bit_identical(
        mantissa in -1.0f64..1.0,
        exponent in -12i32..4,
        which in 0usize..4,
    ) {
        let key = ["hydro.Y.\"u*v\"", "hydro.M.\"u*q*eps\"", "mass.cg_m[0]", "crossflow.cd_y"][which];
        let value = mantissa * 10f64.powi(exponent);
        let mut t = tuning("nps-auv");
        if t.set(key, value).is_ok() {
            prop_assert_eq!(t.get(key).unwrap().current.to_bits(), value.to_bits());
            assert_reads_back(&t, &t.to_toml("p"));
        } else {
            // A negative drag coefficient, or a centre of gravity so far forward that the
            // inertia about it is no longer positive.
            let expected = (which == 3 && value < 0.0) || (which == 2 && value.abs() > 1.0);
            prop_assert!(expected, "{} = {} refused", key, value);
        }
    }
}
