//! Where vehicles come from: the files shipped in `assets/vehicles` (embedded in the binary, so
//! a run needs no files), a user's own directories, or a path.
//!
//! A name is looked up, in order, in each directory of `DYNASIM_VEHICLE_PATH` (separated like
//! `PATH`), in `$XDG_CONFIG_HOME/dynasim/vehicles` (or `~/.config/dynasim/vehicles`), then among
//! the built-ins; a user's file shadows a built-in of the same name. A value that ends in
//! `.toml` or contains a path separator is a path, relative to the scenario's directory.

use crate::environment::Water;
use crate::error::InputError;
use crate::vehicle::VehicleModel;
use std::path::{Path, PathBuf};

/// The built-in vehicles: name and file text.
pub const BUILTIN: [(&str, &str); 3] = [
    (
        "nps-auv-iii",
        include_str!("../../../assets/vehicles/nps-auv-iii.toml"),
    ),
    (
        "nps-auv",
        include_str!("../../../assets/vehicles/nps-auv.toml"),
    ),
    (
        "remus100",
        include_str!("../../../assets/vehicles/remus100.toml"),
    ),
];

/// The default vehicle (the thesis's).
pub const DEFAULT_VEHICLE: &str = "nps-auv-iii";

/// One available vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Its name.
    pub name: String,
    /// Its file, or `built-in`.
    pub source: String,
    /// Its one-line description, or the error that stops it loading.
    pub description: Result<String, String>,
    /// Whether a user's file hides a built-in of the same name.
    pub shadows_builtin: bool,
}

/// Directories searched for user vehicles, in order.
pub fn user_dirs() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::env::var_os("DYNASIM_VEHICLE_PATH")
        .map(|v| {
            std::env::split_paths(&v)
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        })
        .unwrap_or_default();
    let config = std::env::var_os("XDG_CONFIG_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config")));
    if let Some(c) = config {
        dirs.push(c.join("dynasim").join("vehicles"));
    }
    dirs
}

fn find_user_file(name: &str) -> Option<PathBuf> {
    user_dirs()
        .into_iter()
        .map(|d| d.join(format!("{name}.toml")))
        .find(|p| p.is_file())
}

/// A built-in vehicle's text.
pub fn builtin_text(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// How errors name the built-in vehicle `name`: `assets/vehicles/NAME.toml (built-in)`.
pub fn builtin_label(name: &str) -> PathBuf {
    PathBuf::from(format!("assets/vehicles/{name}.toml (built-in)"))
}

/// The file (or, for a built-in, the label) a vehicle that [`resolve`] found at `source` is
/// named by: what its `VehicleModel` and its errors name.
pub fn source_path(source: &str, name: &str) -> PathBuf {
    if source == "built-in" {
        builtin_label(name)
    } else {
        PathBuf::from(source)
    }
}

/// Loads the vehicle a scenario at `scenario_path` names; returns it and where it came from.
pub fn resolve(
    scenario_path: &Path,
    vehicle: &str,
    water: Water,
) -> Result<(VehicleModel, String), InputError> {
    let is_path = vehicle.ends_with(".toml")
        || vehicle.contains('/')
        || vehicle.contains(std::path::MAIN_SEPARATOR);
    if is_path {
        let base = scenario_path.parent().unwrap_or(Path::new("."));
        let p = base.join(vehicle);
        if !p.is_file() {
            return Err(InputError::invalid(
                scenario_path,
                "vehicle",
                format!("no vehicle file at {}", p.display()),
            ));
        }
        let model = VehicleModel::load(&p, water)?;
        return Ok((model, p.display().to_string()));
    }
    if let Some(p) = find_user_file(vehicle) {
        let model = VehicleModel::load(&p, water)?;
        return Ok((model, p.display().to_string()));
    }
    if let Some(text) = builtin_text(vehicle) {
        let label = builtin_label(vehicle);
        let model = VehicleModel::from_toml(&label, text, water)?;
        return Ok((model, "built-in".to_string()));
    }
    let known: Vec<String> = list().into_iter().map(|e| e.name).collect();
    Err(InputError::UnknownVehicle {
        path: scenario_path.to_path_buf(),
        name: vehicle.to_string(),
        known: known.join(", "),
    })
}

/// Every available vehicle: user files first (in search order), then built-ins not shadowed.
pub fn list() -> Vec<Entry> {
    let mut out: Vec<Entry> = Vec::new();
    for dir in user_dirs() {
        let Ok(rd) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut files: Vec<PathBuf> = rd
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        files.sort();
        for p in files {
            let Some(name) = p.file_stem().and_then(|s| s.to_str()).map(str::to_string) else {
                continue;
            };
            if out.iter().any(|e| e.name == name) {
                continue;
            }
            let description = VehicleModel::load(&p, Water::default())
                .map(|m| m.spec.description)
                .map_err(|e| e.to_string());
            out.push(Entry {
                shadows_builtin: builtin_text(&name).is_some(),
                name,
                source: p.display().to_string(),
                description,
            });
        }
    }
    for (name, text) in BUILTIN {
        if out.iter().any(|e| e.name == name) {
            continue;
        }
        let label = builtin_label(name);
        let description = VehicleModel::from_toml(&label, text, Water::default())
            .map(|m| m.spec.description)
            .map_err(|e| e.to_string());
        out.push(Entry {
            name: name.to_string(),
            source: "built-in".into(),
            description,
            shadows_builtin: false,
        });
    }
    out
}
