//! Live coefficient tuning: DYNASIM's Coefficients panel (Magrino 1991, App. C §C) without the
//! panel. A [`Tuning`] holds a vehicle file as its base and the operator's edits; each edit
//! recompiles the vehicle, and an edit that would make the model unusable is refused with the
//! reason, the tuning keeping its last good state. [`Tuning::to_toml`] writes the tuned vehicle
//! as the base file with the changed numbers replaced in place, so that a saved set reads back
//! bit for bit and keeps the base file's comments and layout (the manual's *Save File*);
//! [`Tuning::read`] makes any vehicle file the new base (*Read File*).
//!
//! # Keys
//!
//! A coefficient's key is its dotted path in the file, the same name the crate's errors give the
//! field: `added_mass.derivatives.Xudot`, `hydro.Y."u*v"` (the monomial always quoted),
//! `crossflow.cd_y`, `mass.mass_kg`, `mass.cg_m[2]`, `fins[2].lift.lift_slope_per_rad`,
//! `propellers[0].thrust_n_per_rpm2`, `slipstream.ct_coeff`. Only numbers the file writes are
//! listed (an omitted `weight_n` or product of inertia is not).
//!
//! # Meanings and units
//!
//! The derivatives are SNAME's (Healey & Lienard 1993 for the NPS AUV, Prestero 2001 for
//! REMUS 100): `Yrdot` is the sway force per unit yaw acceleration, a hydro term `"u*v" = c`
//! under `[hydro.Y]` is `Yv` (`Y = c u v`), `"u*u*rudder"` the rudder's control derivative.
//! A file with `scaling = "prime"` gives them nondimensional in the prime system (unit
//! `nondimensional (prime)`); with `"dimensional"` each has the SI unit of its force or moment
//! over its factors (`kg/m` for `Yv|v|`). Mass properties and actuator constants are in the
//! SI units their field names carry.

mod coefficients;
mod document;

pub use coefficients::{Coefficient, CoefficientTable, PRIME};

use crate::environment::Water;
use crate::error::{line_column, Fields, InputError};
use crate::vehicle::compile::{added_mass_name, parse_added_mass_name};
use crate::vehicle::VehicleModel;
use coefficients::Entry;
use document::Change;
use std::path::{Path, PathBuf};
use toml_edit::DocumentMut;

/// A vehicle file (the base) and the operator's edits of its coefficients.
#[derive(Debug, Clone)]
pub struct Tuning {
    path: PathBuf,
    base_text: String,
    base_doc: DocumentMut,
    water: Water,
    entries: Vec<Entry>,
    model: VehicleModel,
}

impl Tuning {
    /// Reads the vehicle file at `path` as the base, compiled for `water`.
    pub fn read(path: &Path, water: Water) -> Result<Tuning, InputError> {
        let text = crate::files::read_toml_text(path).map_err(|source| InputError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_text(path, &text, water)
    }

    /// Takes vehicle TOML `text` as the base; `path` names it in errors (a built-in's text
    /// from [`crate::catalog::builtin_text`] with a label such as `nps-auv.toml (built-in)`).
    /// The file must load as [`VehicleModel::from_toml`] loads it.
    pub fn from_text(path: &Path, text: &str, water: Water) -> Result<Tuning, InputError> {
        let model = VehicleModel::from_toml(path, text, water)?;
        let base_doc: DocumentMut = text.parse().map_err(|e: toml_edit::TomlError| {
            let (line, column) = e
                .span()
                .map_or((1, 1), |span| line_column(text, span.start));
            InputError::Syntax {
                path: path.to_path_buf(),
                line,
                column,
                message: e.message().replace('\n', " ").trim().to_string(),
            }
        })?;
        let entries = coefficients::list(&model.spec, &base_doc);
        Ok(Tuning {
            path: path.to_path_buf(),
            base_text: text.to_string(),
            base_doc,
            water,
            entries,
            model,
        })
    }

    /// The vehicle a scenario flies as the base: `source` is where [`crate::catalog::resolve`]
    /// found it (a path, or `"built-in"` for the built-in named `name`).
    pub fn of_vehicle(source: &str, name: &str, water: Water) -> Result<Tuning, InputError> {
        if source == "built-in" {
            let text = crate::catalog::builtin_text(name).ok_or_else(|| {
                InputError::invalid(Path::new(name), "vehicle", "no such built-in vehicle")
            })?;
            Tuning::from_text(&crate::catalog::builtin_label(name), text, water)
        } else {
            Tuning::read(Path::new(source), water)
        }
    }

    /// The base file's path (or label).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The base file's text.
    pub fn base_text(&self) -> &str {
        &self.base_text
    }

    /// The water the model is compiled for.
    pub fn water(&self) -> Water {
        self.water
    }

    /// The vehicle as tuned now.
    pub fn model(&self) -> &VehicleModel {
        &self.model
    }

    /// Every tunable coefficient, table by table in [`CoefficientTable::ALL`]'s order.
    pub fn coefficients(&self) -> impl Iterator<Item = &Coefficient> {
        CoefficientTable::ALL
            .into_iter()
            .flat_map(move |t| self.table(t))
    }

    /// The coefficients of one table, in file order.
    pub fn table(&self, table: CoefficientTable) -> impl Iterator<Item = &Coefficient> {
        self.entries
            .iter()
            .map(|e| &e.coef)
            .filter(move |c| c.table == table)
    }

    /// The coefficients that differ from the base.
    pub fn changed(&self) -> impl Iterator<Item = &Coefficient> {
        self.coefficients().filter(|c| c.is_changed())
    }

    /// The coefficient with `key`.
    pub fn get(&self, key: &str) -> Option<&Coefficient> {
        self.entries.iter().map(|e| &e.coef).find(|c| c.key == key)
    }

    /// Sets coefficient `key` to `value` and returns the recompiled vehicle. An off-diagonal
    /// added-mass derivative moves with its transpose (`Yrdot` with `Nvdot`), which keeps the
    /// mass matrix symmetric as an ideal fluid makes it (Fossen 2021). Refused, with the
    /// tuning unchanged, for an unknown key, a value that is not finite, or a value the vehicle
    /// file's validation rejects: a mass matrix that is not symmetric positive definite, a
    /// negative mass or fin area, and so on; the error names the file and `key` and gives the
    /// reason.
    pub fn set(&mut self, key: &str, value: f64) -> Result<VehicleModel, InputError> {
        let i = self.index(key)?;
        Fields::new(&self.path).finite(key, value)?;
        let mut changes = vec![(i, value)];
        changes.extend(self.partner(i).map(|j| (j, value)));
        self.apply(&changes)
            .map_err(|e| self.refused(key, &format!("{value} refused"), e))
    }

    /// Puts coefficient `key` (and a linked added-mass partner) back to its base value.
    pub fn reset(&mut self, key: &str) -> Result<VehicleModel, InputError> {
        let i = self.index(key)?;
        let mut changes = vec![(i, self.entries[i].coef.base)];
        changes.extend(self.partner(i).map(|j| (j, self.entries[j].coef.base)));
        self.apply(&changes)
            .map_err(|e| self.refused(key, "reset refused", e))
    }

    /// Puts every coefficient of `table` back to its base value.
    pub fn reset_table(&mut self, table: CoefficientTable) -> Result<VehicleModel, InputError> {
        let changes: Vec<(usize, f64)> = (0..self.entries.len())
            .filter(|&i| self.entries[i].coef.table == table)
            .map(|i| (i, self.entries[i].coef.base))
            .collect();
        self.apply(&changes).map_err(|e| {
            let name = format!("{} table", table.label());
            self.refused(&name, "reset refused", e)
        })
    }

    /// The base vehicle, compiled from the base file as it was read.
    pub fn base_model(&self) -> Result<VehicleModel, InputError> {
        self.compile(&self.base_text)
    }

    /// Puts every coefficient back to its base value (the base always compiles).
    pub fn reset_all(&mut self) -> VehicleModel {
        for e in &mut self.entries {
            e.coef.current = e.coef.base;
        }
        if let Ok(m) = self.compile(&self.base_text) {
            self.model = m;
        }
        self.model.clone()
    }

    /// The tuned vehicle as a complete vehicle file: the base text with each changed number
    /// replaced in place (written so that it reads back as exactly the same f64) and a comment
    /// on its line, `tuned from <base value as written>, <note>` (after the line's own comment,
    /// if it has one). Every other line is the base file's, byte for byte; with no changes it
    /// is the base text. Reading it back gives a model equal, coefficient for coefficient, to
    /// [`Tuning::model`].
    pub fn to_toml(&self, note: &str) -> String {
        // The current values were all written by `render` when they were accepted, into the
        // same slots, so this cannot fail; the base text is the fallback all the same.
        self.render(true, note)
            .unwrap_or_else(|_| self.base_text.clone())
    }

    fn index(&self, key: &str) -> Result<usize, InputError> {
        self.entries
            .iter()
            .position(|e| e.coef.key == key)
            .ok_or_else(|| {
                InputError::invalid(
                    &self.path,
                    key,
                    "not a coefficient of this vehicle file (`dynasim manoeuvres VEHICLE --keys` lists them)",
                )
            })
    }

    /// The transpose partner of an off-diagonal added-mass derivative, if the file has it.
    fn partner(&self, i: usize) -> Option<usize> {
        let c = &self.entries[i].coef;
        if c.table != CoefficientTable::AddedMass {
            return None;
        }
        let (row, col) = parse_added_mass_name(&c.name)?;
        if row == col {
            return None;
        }
        let name = added_mass_name(col, row);
        self.entries
            .iter()
            .position(|e| e.coef.table == CoefficientTable::AddedMass && e.coef.name == name)
    }

    /// Compiles the tuning with `changes` made; keeps them and the model if it compiles.
    fn apply(&mut self, changes: &[(usize, f64)]) -> Result<VehicleModel, InputError> {
        let old: Vec<f64> = self.entries.iter().map(|e| e.coef.current).collect();
        for &(i, v) in changes {
            self.entries[i].coef.current = v;
        }
        let compiled = self
            .render(false, "")
            .map_err(|m| InputError::invalid(&self.path, "", m))
            .and_then(|text| self.compile(&text));
        match compiled {
            Ok(model) => {
                self.model = model;
                Ok(self.model.clone())
            }
            Err(e) => {
                for (entry, v) in self.entries.iter_mut().zip(old) {
                    entry.coef.current = v;
                }
                Err(e)
            }
        }
    }

    fn compile(&self, text: &str) -> Result<VehicleModel, InputError> {
        VehicleModel::from_toml(&self.path, text, self.water)
    }

    /// The base text with the current values written in.
    fn render(&self, annotate: bool, note: &str) -> Result<String, String> {
        let changes: Vec<Change> = self
            .entries
            .iter()
            .filter(|e| e.coef.is_changed())
            .map(|e| Change {
                slot: &e.slot,
                value: e.coef.current,
                base_repr: &e.base_repr,
            })
            .collect();
        if changes.is_empty() {
            return Ok(self.base_text.clone());
        }
        let mut doc = self.base_doc.clone();
        document::write(&mut doc, &changes, annotate, note)?;
        Ok(doc.to_string())
    }

    /// An error of the tuned file turned into one about `key`: `<what>: <field>: <reason>`.
    fn refused(&self, key: &str, what: &str, e: InputError) -> InputError {
        let reason = match e {
            InputError::Invalid { field, message, .. } if field == key => message,
            InputError::Invalid { field, message, .. } => format!("{field}: {message}"),
            InputError::Syntax {
                line,
                column,
                message,
                ..
            } => format!("line {line}, column {column}: {message}"),
            other => other.to_string(),
        };
        InputError::invalid(&self.path, key, format!("{what}: {reason}"))
    }
}

#[cfg(test)]
mod tests;
