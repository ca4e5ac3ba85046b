//! Errors for bad input: each names the file, the field (or line) and what was expected, on one line.

use std::path::{Path, PathBuf};

/// An error in a vehicle or scenario file, or in reading one.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The file could not be read (or is not a file, or is too large: [`crate::files`]).
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: crate::files::FileError,
    },
    /// The TOML is malformed or does not fit the format (unknown field, wrong type, ...).
    #[error("{}:{line}:{column}: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A value parsed but is not valid (negative mass, NaN, unknown actuator, ...).
    #[error("{}: {field}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Dotted path of the offending field, e.g. `mass.mass_kg`.
        field: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A cell of a log (a CSV) is not what it must be: the file, the line, the column.
    #[error("{}:{line}: column `{column}`: {message}", path.display())]
    Cell {
        /// The file.
        path: PathBuf,
        /// 1-based line (the header is line 1).
        line: usize,
        /// The column's name.
        column: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A named vehicle was not found.
    #[error("{}: vehicle: no vehicle named `{name}` (known: {known}); give a name from `dynasim vehicles` or a path to a .toml file", path.display())]
    UnknownVehicle {
        /// The scenario naming it.
        path: PathBuf,
        /// The name.
        name: String,
        /// Comma-separated known names.
        known: String,
    },
}

impl InputError {
    /// An [`InputError::Invalid`] for `field` of `path`.
    pub fn invalid(path: &Path, field: impl Into<String>, message: impl Into<String>) -> Self {
        InputError::Invalid {
            path: path.to_path_buf(),
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Parses TOML text into `T`, turning a parse error into a one-line [`InputError::Syntax`]
/// with the line and column of the offending spot.
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    path: &Path,
    text: &str,
) -> Result<T, InputError> {
    toml::from_str(text).map_err(|e: toml::de::Error| {
        let (line, column) = match e.span() {
            Some(span) => line_column(text, span.start),
            None => (1, 1),
        };
        InputError::Syntax {
            path: path.to_path_buf(),
            line,
            column,
            message: e.message().replace('\n', " ").trim().to_string(),
        }
    })
}

/// 1-based line and column of byte offset `at` in `text`.
pub(crate) fn line_column(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Checks the fields of one table of one file: every error names the file and the field's
/// dotted path (`mass.mass_kg`, `fins[2].lift.area_m2`) and says what was expected.
///
/// ```
/// # use dynasim_sim::error::Fields;
/// # use std::path::Path;
/// let mass = Fields::new(Path::new("boat.toml")).table("mass");
/// let e = mass.positive("mass_kg", -1.0).unwrap_err().to_string();
/// assert_eq!(e, "boat.toml: mass.mass_kg: expected a number > 0, got -1");
/// ```
#[derive(Debug, Clone)]
pub struct Fields<'a> {
    path: &'a Path,
    prefix: String,
}

impl<'a> Fields<'a> {
    /// The top level of the file at `path`.
    pub fn new(path: &'a Path) -> Fields<'a> {
        Fields {
            path,
            prefix: String::new(),
        }
    }

    /// The file.
    pub fn path(&self) -> &'a Path {
        self.path
    }

    /// A table (or array element) inside this one: `table("mass")`, `table("fins[2]")`.
    pub fn table(&self, name: impl std::fmt::Display) -> Fields<'a> {
        Fields {
            path: self.path,
            prefix: self.name(&name.to_string()),
        }
    }

    /// The dotted path of `field` in this table.
    pub fn name(&self, field: &str) -> String {
        if self.prefix.is_empty() {
            field.to_string()
        } else {
            format!("{}.{field}", self.prefix)
        }
    }

    /// An [`InputError::Invalid`] for `field` of this table.
    pub fn invalid(&self, field: &str, message: impl Into<String>) -> InputError {
        InputError::invalid(self.path, self.name(field), message)
    }

    /// An [`InputError::Invalid`] for this table as a whole (`commands[2]: ...`).
    pub fn invalid_table(&self, message: impl Into<String>) -> InputError {
        InputError::invalid(self.path, self.prefix.clone(), message)
    }

    /// `value`, if finite.
    pub fn finite(&self, field: &str, value: f64) -> Result<f64, InputError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.invalid(field, format!("expected a finite number, got {value}")))
        }
    }

    /// `value`, if finite and > 0.
    pub fn positive(&self, field: &str, value: f64) -> Result<f64, InputError> {
        self.finite(field, value)?;
        if value <= 0.0 {
            return Err(self.invalid(field, format!("expected a number > 0, got {value}")));
        }
        Ok(value)
    }

    /// `value`, if finite and >= 0.
    pub fn non_negative(&self, field: &str, value: f64) -> Result<f64, InputError> {
        self.finite(field, value)?;
        if value < 0.0 {
            return Err(self.invalid(field, format!("expected a number >= 0, got {value}")));
        }
        Ok(value)
    }

    /// `value` or, when absent, `default`, checked by [`Fields::positive`].
    pub fn positive_or(
        &self,
        field: &str,
        value: Option<f64>,
        default: f64,
    ) -> Result<f64, InputError> {
        self.positive(field, value.unwrap_or(default))
    }

    /// `value`, if given, checked by [`Fields::positive`].
    pub fn optional_positive(
        &self,
        field: &str,
        value: Option<f64>,
    ) -> Result<Option<f64>, InputError> {
        value.map(|v| self.positive(field, v)).transpose()
    }

    /// `value`, if in `lo..=hi` (NaN is not): "expected -90..=90 deg, got 95".
    pub fn in_range(
        &self,
        field: &str,
        value: f64,
        lo: f64,
        hi: f64,
        unit: &str,
    ) -> Result<f64, InputError> {
        if (lo..=hi).contains(&value) {
            return Ok(value);
        }
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        Err(self.invalid(
            field,
            format!("expected {lo}..={hi}{unit}, got {}", number(value)),
        ))
    }

    /// `value`, if not above `max`: "expected at most 90 deg, got 95".
    pub fn at_most(
        &self,
        field: &str,
        value: f64,
        max: f64,
        unit: &str,
    ) -> Result<f64, InputError> {
        if value > max {
            return Err(self.invalid(
                field,
                format!("expected at most {max} {unit}, got {}", number(value)),
            ));
        }
        Ok(value)
    }

    /// Each of `values` finite; errors name `field[i]`.
    pub fn finite_each(&self, field: &str, values: &[f64]) -> Result<(), InputError> {
        for (i, v) in values.iter().enumerate() {
            self.finite(&format!("{field}[{i}]"), *v)?;
        }
        Ok(())
    }

    /// Each of `values` finite and > 0; errors name `field[i]`.
    pub fn positive_each(&self, field: &str, values: &[f64]) -> Result<(), InputError> {
        for (i, v) in values.iter().enumerate() {
            self.positive(&format!("{field}[{i}]"), *v)?;
        }
        Ok(())
    }

    /// A vector of three finite components.
    pub fn vec3(&self, field: &str, v: [f64; 3]) -> Result<glam::DVec3, InputError> {
        self.finite_each(field, &v)?;
        Ok(glam::DVec3::from_array(v))
    }

    /// A non-zero direction of three finite components, normalised.
    pub fn unit_vector(&self, field: &str, v: [f64; 3]) -> Result<glam::DVec3, InputError> {
        let d = self.vec3(field, v)?;
        let len = d.length();
        if len < 1e-9 {
            return Err(self.invalid(field, "expected a non-zero direction vector"));
        }
        Ok(d / len)
    }
}

/// A name that becomes part of a CSV column, a rerun entity path or a file name: 1 to `max`
/// characters, each a letter, a digit or one of `extra` (so that no format needs quoting and
/// no spreadsheet reads a formula).
pub fn check_name(name: &str, max: usize, extra: &str) -> Result<(), String> {
    let count = name.chars().count();
    let allowed = |c: char| c.is_ascii_alphanumeric() || extra.contains(c);
    let listed: Vec<String> = extra.chars().map(|c| format!("`{c}`")).collect();
    if count == 0 || count > max || !name.chars().all(allowed) {
        return Err(format!(
            "`{}`: expected 1 to {max} letters, digits and {}",
            shown(name),
            listed.join(" ")
        ));
    }
    Ok(())
}

/// A title (shown, never parsed): at most [`MAX_TITLE_CHARS`](crate::limits::MAX_TITLE_CHARS) characters and no control
/// characters (a newline or an escape sequence would break the line it is shown on).
pub fn check_title(text: &str) -> Result<(), String> {
    use crate::limits::MAX_TITLE_CHARS;
    if text.chars().count() > MAX_TITLE_CHARS || text.chars().any(char::is_control) {
        return Err(format!(
            "`{}`: expected at most {MAX_TITLE_CHARS} characters and no control characters",
            shown(text)
        ));
    }
    Ok(())
}

/// `text` as an error shows it: each control character escaped (`\n`, `\t`, `\u{1b}`), so a
/// name or path echoed in a message cannot break its line or drive the terminal, and at most
/// 80 characters of it (the rest as `…`).
pub fn shown(text: &str) -> String {
    let mut out = String::new();
    for (i, c) in text.chars().enumerate() {
        if i == 80 {
            out.push('…');
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// Every control character of a whole message escaped, as [`shown`] escapes them, the length
/// kept: what the command line prints as its one-line error.
pub fn one_line(text: &str) -> String {
    text.chars()
        .flat_map(|c| {
            let escaped: Vec<char> = match c.is_control() {
                true => c.escape_default().collect(),
                false => vec![c],
            };
            escaped
        })
        .collect()
}

/// `v` as a message shows it: plainly, or in exponent form when very large or very small (so
/// that 1e300 is not three hundred digits).
pub fn number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_name_the_file_the_dotted_field_and_the_expectation() {
        let top = Fields::new(Path::new("x.toml"));
        let fin = top.table("fins[2]").table("lift");
        assert_eq!(fin.name("area_m2"), "fins[2].lift.area_m2");
        assert_eq!(top.name("dt_s"), "dt_s");
        let msg = |r: Result<f64, InputError>| r.unwrap_err().to_string();
        assert_eq!(
            msg(top.finite("dt_s", f64::NAN)),
            "x.toml: dt_s: expected a finite number, got NaN"
        );
        assert_eq!(
            msg(top.positive("dt_s", f64::INFINITY)),
            "x.toml: dt_s: expected a finite number, got inf"
        );
        assert_eq!(
            msg(top.positive("dt_s", 0.0)),
            "x.toml: dt_s: expected a number > 0, got 0"
        );
        assert_eq!(
            msg(top.positive_or("dt_s", Some(f64::NAN), 1.0)),
            "x.toml: dt_s: expected a finite number, got NaN"
        );
        assert_eq!(
            msg(top.positive_or("dt_s", None, -1.0)),
            "x.toml: dt_s: expected a number > 0, got -1"
        );
        assert_eq!(
            msg(top.non_negative("dt_s", -1.5)),
            "x.toml: dt_s: expected a number >= 0, got -1.5"
        );
        assert_eq!(
            msg(top.in_range("pitch_deg", 95.0, -90.0, 90.0, "deg")),
            "x.toml: pitch_deg: expected -90..=90 deg, got 95"
        );
        assert_eq!(
            msg(top.in_range("e", f64::NAN, 0.0, 1.0, "")),
            "x.toml: e: expected 0..=1, got NaN"
        );
        assert_eq!(
            msg(fin.at_most("limit_deg", 95.0, 90.0, "deg")),
            "x.toml: fins[2].lift.limit_deg: expected at most 90 deg, got 95"
        );
        assert_eq!(top.positive("dt_s", 0.01).ok(), Some(0.01));
        assert!(top.in_range("p", 90.0, -90.0, 90.0, "deg").is_ok());
        let e = top.unit_vector("axis", [0.0; 3]).unwrap_err().to_string();
        assert_eq!(e, "x.toml: axis: expected a non-zero direction vector");
        let e = top
            .vec3("cg_m", [0.0, f64::NAN, 0.0])
            .unwrap_err()
            .to_string();
        assert_eq!(e, "x.toml: cg_m[1]: expected a finite number, got NaN");
    }

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("abc", 0), (1, 1));
        assert_eq!(line_column("a\nbc", 3), (2, 2));
    }

    #[test]
    fn syntax_error_is_one_line_with_position() {
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct S {
            a: f64,
        }
        let err = parse_toml::<S>(Path::new("x.toml"), "a = 1.0\nb = 2\n")
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("x.toml:2:1: unknown field `b`"), "{err}");
        assert!(!err.contains('\n'));
    }
}
