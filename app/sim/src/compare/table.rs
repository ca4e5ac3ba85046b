//! The columns of a log read into numbers: a CSV reader here (any log with a header row and
//! comma-separated numbers), a Parquet reader in `dynasim-ops`; both give [`Columns`], whose
//! every cell is a finite number, and errors that name the file, the row (the line, for a CSV)
//! and the column.

use crate::error::InputError;
use std::io::BufRead;
use std::path::{Path, PathBuf};

/// The most bytes a log may have: 2 GiB (ten million rows of the widest CSV dynasim writes).
pub const MAX_LOG_BYTES: u64 = 2 << 30;

/// How a row is named in an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowNames {
    /// A CSV: line numbers (the header is line 1).
    Lines,
    /// Rows counted from 1 (Parquet).
    Rows,
}

/// Some columns of a log, each a finite number in every row.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    /// The file.
    pub path: PathBuf,
    /// Every column the header names, in order.
    pub header: Vec<String>,
    /// The columns read: (name, values).
    pub data: Vec<(String, Vec<f64>)>,
    /// How rows are named.
    pub names: RowNames,
}

impl Columns {
    /// Rows.
    pub fn rows(&self) -> usize {
        self.data.first().map_or(0, |(_, v)| v.len())
    }

    /// The column `name`, if read.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.data
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// Row `k` (0-based, data rows) as an error names it.
    pub fn row_name(&self, k: usize) -> String {
        match self.names {
            RowNames::Lines => format!("line {}", k + 2),
            RowNames::Rows => format!("row {}", k + 1),
        }
    }

    /// An error at row `k` (0-based) of column `column`.
    pub fn cell_error(&self, k: usize, column: &str, message: impl Into<String>) -> InputError {
        let message = message.into();
        match self.names {
            RowNames::Lines => InputError::Cell {
                path: self.path.clone(),
                line: k + 2,
                column: column.to_string(),
                message,
            },
            RowNames::Rows => InputError::invalid(
                &self.path,
                format!("row {}, column `{}`", k + 1, crate::error::shown(column)),
                message,
            ),
        }
    }

    /// The error for a column the log lacks, listing what its header has.
    pub fn missing(&self, column: &str) -> InputError {
        let mut shown: Vec<String> = self
            .header
            .iter()
            .take(40)
            .map(|h| crate::error::shown(h))
            .collect();
        if self.header.len() > 40 {
            shown.push(format!("… ({} in all)", self.header.len()));
        }
        InputError::invalid(
            &self.path,
            format!("column `{}`", crate::error::shown(column)),
            format!(
                "the log has no such column; its header has {}",
                shown.join(", ")
            ),
        )
    }

    /// Checks that every column in `wanted` is in `header`.
    pub fn check_header(
        path: &Path,
        header: &[String],
        wanted: &[String],
    ) -> Result<(), InputError> {
        let c = Columns {
            path: path.to_path_buf(),
            header: header.to_vec(),
            data: Vec::new(),
            names: RowNames::Lines,
        };
        match wanted.iter().find(|w| !header.contains(w)) {
            Some(w) => Err(c.missing(w)),
            None => Ok(()),
        }
    }
}

/// Parses one cell: a finite number, or the reason it is not.
fn cell(text: &str) -> Result<f64, String> {
    let t = text.trim();
    if t.is_empty() {
        return Err("the cell is empty; expected a number (every row must have every column the replay reads)".into());
    }
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!(
            "`{}` is {}; expected a finite number",
            crate::error::shown(t),
            if v.is_nan() {
                "not a number"
            } else {
                "infinite"
            }
        )),
        Err(_) => Err(format!(
            "`{}` is not a number",
            crate::error::shown(&t.chars().take(40).collect::<String>())
        )),
    }
}

/// Reads the columns `wanted` of the CSV at `path` (a header row, then rows of
/// comma-separated cells; no quoting: a log is numbers). Each row must have as many cells as
/// the header, and each wanted cell must be a finite number.
pub fn read_csv(path: &Path, wanted: &[String]) -> Result<Columns, InputError> {
    let read_err = |source| InputError::Read {
        path: path.to_path_buf(),
        source,
    };
    let file = crate::files::open_bounded(path, MAX_LOG_BYTES, "a log").map_err(read_err)?;
    read_csv_from(path, std::io::BufReader::new(file), wanted)
}

/// [`read_csv`] from any reader (the bytes of a file, a test's text).
pub fn read_csv_from(
    path: &Path,
    mut reader: impl BufRead,
    wanted: &[String],
) -> Result<Columns, InputError> {
    use crate::files::FileError;
    let read_err = |source| InputError::Read {
        path: path.to_path_buf(),
        source,
    };
    let mut line = String::new();
    let mut read_line = |line: &mut String, offset: &mut u64| -> Result<bool, InputError> {
        line.clear();
        let mut bytes = Vec::new();
        let n = reader
            .read_until(b'\n', &mut bytes)
            .map_err(|e| read_err(FileError::Io(e)))?;
        let start = *offset;
        *offset += n as u64;
        if *offset > MAX_LOG_BYTES {
            return Err(read_err(FileError::TooLarge {
                bytes: *offset,
                limit: MAX_LOG_BYTES,
                what: "a log",
            }));
        }
        let text = String::from_utf8(bytes).map_err(|e| {
            read_err(FileError::NotText {
                offset: start as usize + e.utf8_error().valid_up_to(),
            })
        })?;
        line.push_str(text.trim_end_matches(['\n', '\r']));
        Ok(n > 0)
    };
    let mut offset = 0u64;
    if !read_line(&mut line, &mut offset)? || line.trim().is_empty() {
        return Err(InputError::invalid(
            path,
            "header",
            "the log is empty; expected a header row naming its columns, then rows of numbers",
        ));
    }
    let header: Vec<String> = line
        .trim_start_matches('\u{feff}')
        .split(',')
        .map(|h| h.trim().to_string())
        .collect();
    Columns::check_header(path, &header, wanted)?;
    let index: Vec<usize> = wanted
        .iter()
        .map(|w| header.iter().position(|h| h == w).unwrap_or(0))
        .collect();
    let mut data: Vec<(String, Vec<f64>)> =
        wanted.iter().map(|w| (w.clone(), Vec::new())).collect();
    let mut cols = Columns {
        path: path.to_path_buf(),
        header,
        data: Vec::new(),
        names: RowNames::Lines,
    };
    let mut row = 0usize;
    while read_line(&mut line, &mut offset)? {
        if line.trim().is_empty() {
            // A blank last line (an editor's) ends the log; a blank line inside it does not.
            let mut rest = String::new();
            let mut more = false;
            while read_line(&mut rest, &mut offset)? {
                if !rest.trim().is_empty() {
                    more = true;
                    break;
                }
            }
            if more {
                return Err(InputError::invalid(
                    path,
                    cols.row_name(row),
                    "a blank line inside the log; expected a row of numbers",
                ));
            }
            break;
        }
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != cols.header.len() {
            let name = cols.row_name(row);
            return Err(InputError::invalid(
                path,
                name,
                format!(
                    "the row has {} cells, the header {}: every row must have one cell a column",
                    cells.len(),
                    cols.header.len()
                ),
            ));
        }
        for (k, &i) in index.iter().enumerate() {
            let v = cell(cells[i]).map_err(|m| cols.cell_error(row, &wanted[k], m))?;
            data[k].1.push(v);
        }
        row += 1;
    }
    cols.data = data;
    Ok(cols)
}
