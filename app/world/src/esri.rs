//! ESRI ASCII grids (`.asc`): the header (`ncols`, `nrows`, `xllcorner`/`xllcenter`,
//! `yllcorner`/`yllcenter`, `cellsize`, optional `NODATA_value`) then `nrows` lines of `ncols`
//! values, the first line the northernmost row. Values are read as elevations in metres,
//! positive up. Every cell must hold a finite value: NODATA cells are an error (fill them
//! first), as are ragged rows, NaN, and absurd cell sizes.

use crate::grid::ElevationGrid;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What was wrong with a grid file, and where.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{}:{line}: {message}", path.display())]
pub struct GridError {
    /// The file.
    pub path: PathBuf,
    /// 1-based line (0 for the file as a whole).
    pub line: usize,
    /// What was wrong and what was expected.
    pub message: String,
}

/// Largest grid accepted, in cells (a 5000 × 5000 grid: 200 MB of elevations, as much again
/// for the collision world's heightfield). Checked from the header, before any cell is read.
pub const MAX_CELLS: usize = 25_000_000;

/// Largest grid file read (bytes): 1 GiB, some 40 characters a cell at [`MAX_CELLS`]. Checked
/// before the file is read.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

fn err(path: &Path, line: usize, message: impl Into<String>) -> GridError {
    GridError {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

/// What the file-size error calls a grid file.
pub(crate) const GRID_FILE: &str = "an elevation grid file";

/// Reads a grid file: a regular file of at most [`MAX_FILE_BYTES`] ([`dynasim_sim::files`]).
pub fn read(path: &Path) -> Result<ElevationGrid, GridError> {
    let text = dynasim_sim::files::read_text(path, MAX_FILE_BYTES, GRID_FILE)
        .map_err(|e| err(path, 0, format!("cannot read: {e}")))?;
    parse(path, &text)
}

/// Parses grid text; `path` names it in errors.
pub fn parse(path: &Path, text: &str) -> Result<ElevationGrid, GridError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty());
    let mut header: Vec<(usize, String, f64)> = Vec::new();
    let mut first_data: Option<(usize, &str)> = None;
    for (n, line) in lines.by_ref() {
        let mut parts = line.split_whitespace();
        let key = parts.next().unwrap_or_default();
        if key.parse::<f64>().is_ok() || key.eq_ignore_ascii_case("nan") {
            first_data = Some((n, line));
            break;
        }
        let value = parts
            .next()
            .ok_or_else(|| err(path, n, format!("header `{key}` has no value")))?;
        let v: f64 = value.parse().map_err(|_| {
            err(
                path,
                n,
                format!("header `{key}`: `{value}` is not a number"),
            )
        })?;
        if parts.next().is_some() {
            return Err(err(path, n, format!("header `{key}`: expected one value")));
        }
        header.push((n, key.to_ascii_lowercase(), v));
    }
    let get = |k: &str| {
        header
            .iter()
            .find(|(_, key, _)| key == k)
            .map(|(n, _, v)| (*n, *v))
    };
    let need = |k: &str| {
        get(k).ok_or_else(|| {
            err(
                path,
                1,
                format!(
                    "header lacks `{k}` (expected ncols, nrows, xllcorner, yllcorner, cellsize)"
                ),
            )
        })
    };
    for (n, key, _) in &header {
        if !matches!(
            key.as_str(),
            "ncols"
                | "nrows"
                | "xllcorner"
                | "yllcorner"
                | "xllcenter"
                | "yllcenter"
                | "cellsize"
                | "nodata_value"
        ) {
            return Err(err(path, *n, format!("unknown header `{key}`")));
        }
    }
    let count = |k: &str| -> Result<usize, GridError> {
        let (n, v) = need(k)?;
        if v.fract() != 0.0 || !(2.0..=65536.0).contains(&v) {
            return Err(err(
                path,
                n,
                format!("`{k}` = {v}: expected a whole number from 2 to 65536"),
            ));
        }
        Ok(v as usize)
    };
    let ncols = count("ncols")?;
    let nrows = count("nrows")?;
    if ncols * nrows > MAX_CELLS {
        return Err(err(
            path,
            1,
            format!(
                "{ncols} × {nrows} = {} cells is more than the {MAX_CELLS} a grid may have",
                ncols * nrows
            ),
        ));
    }
    let (cn, cell) = need("cellsize")?;
    if !cell.is_finite() || !(1e-3..=1e5).contains(&cell) {
        return Err(err(
            path,
            cn,
            format!("cellsize {cell}: expected a size from 0.001 m to 100 km"),
        ));
    }
    let corner = |corner: &str, center: &str| -> Result<f64, GridError> {
        let within = |n: usize, v: f64| {
            let far = crate::grid::MAX_COORD_M;
            if v.is_finite() && v.abs() <= far {
                Ok(v)
            } else {
                Err(err(
                    path,
                    n,
                    format!("corner at {v} m: expected a finite coordinate within {far} m of the origin"),
                ))
            }
        };
        match (get(corner), get(center)) {
            (Some((n, v)), None) => within(n, v),
            (None, Some((n, v))) => within(n, v - 0.5 * cell),
            (Some((n, _)), Some(_)) => Err(err(
                path,
                n,
                format!("give `{corner}` or `{center}`, not both"),
            )),
            (None, None) => Err(err(
                path,
                1,
                format!("header lacks `{corner}` (or `{center}`)"),
            )),
        }
    };
    let x0 = corner("xllcorner", "xllcenter")?;
    let y0 = corner("yllcorner", "yllcenter")?;
    let nodata = get("nodata_value").map(|(_, v)| v);

    // Every cell takes at least a digit and a space: a file too short for its header is refused
    // before the cells are allocated.
    let cells = ncols * nrows;
    if text.len() < 2 * cells - 1 {
        return Err(err(
            path,
            0,
            format!(
                "{ncols} × {nrows} cells need at least {} bytes of values, but the file has {} bytes in all",
                2 * cells - 1,
                text.len()
            ),
        ));
    }
    // The file runs north to south; the grid stores south to north: rows are read into place
    // from the top.
    let mut elevation_m = vec![0.0; cells];
    let mut rows = 0;
    for (n, line) in first_data.into_iter().chain(lines) {
        if rows == nrows {
            return Err(err(path, n, format!("more than nrows = {nrows} rows")));
        }
        let start = (nrows - 1 - rows) * ncols;
        let row = &mut elevation_m[start..start + ncols];
        let mut count = 0;
        for (c, token) in line.split_whitespace().enumerate() {
            let v: f64 = token.parse().map_err(|_| {
                err(
                    path,
                    n,
                    format!("column {}: `{token}` is not a number", c + 1),
                )
            })?;
            if !v.is_finite() {
                return Err(err(
                    path,
                    n,
                    format!("column {}: {v} is not a finite elevation", c + 1),
                ));
            }
            if Some(v) == nodata {
                return Err(err(
                    path,
                    n,
                    format!(
                        "column {}: NODATA cell; every cell needs an elevation",
                        c + 1
                    ),
                ));
            }
            if let Some(cell) = row.get_mut(c) {
                *cell = v;
            }
            count += 1;
        }
        if count != ncols {
            return Err(err(
                path,
                n,
                format!("row has {count} values, expected ncols = {ncols}"),
            ));
        }
        rows += 1;
    }
    if rows != nrows {
        return Err(err(
            path,
            0,
            format!("{rows} rows of values, expected nrows = {nrows}"),
        ));
    }
    Ok(ElevationGrid {
        ncols,
        nrows,
        cell_m: cell,
        x0_m: x0,
        y0_m: y0,
        elevation_m,
    })
}

/// The grid as ESRI ASCII text; values print exactly (shortest round-trip form).
pub fn to_string(grid: &ElevationGrid) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "ncols {}\nnrows {}\nxllcorner {}\nyllcorner {}\ncellsize {}",
        grid.ncols, grid.nrows, grid.x0_m, grid.y0_m, grid.cell_m
    );
    for row in (0..grid.nrows).rev() {
        let line: Vec<String> = (0..grid.ncols)
            .map(|c| grid.cell(c, row).to_string())
            .collect();
        s.push_str(&line.join(" "));
        s.push('\n');
    }
    s
}

/// Writes a grid file.
pub fn write(path: &Path, grid: &ElevationGrid) -> Result<(), GridError> {
    std::fs::write(path, to_string(grid)).map_err(|e| err(path, 0, format!("cannot write: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = "ncols 3\nnrows 2\nxllcorner 100\nyllcorner 200\ncellsize 5\nNODATA_value -9999\n1 2 3\n4 5 6\n";

    #[test]
    fn reads_rows_north_first() {
        let g = parse(Path::new("g.asc"), OK).unwrap();
        assert_eq!(
            (g.ncols, g.nrows, g.cell_m, g.x0_m, g.y0_m),
            (3, 2, 5.0, 100.0, 200.0)
        );
        // The first line is the northern row.
        assert_eq!(g.cell(0, 1), 1.0);
        assert_eq!(g.cell(2, 0), 6.0);
    }

    #[test]
    fn round_trips_exactly() {
        let g = ElevationGrid {
            ncols: 2,
            nrows: 3,
            cell_m: 9.144,
            x0_m: -3.5,
            y0_m: 0.25,
            elevation_m: vec![0.1, -13.716, 1e-7, 2.5, -0.3333333333333333, 7.0],
        };
        let back = parse(Path::new("rt.asc"), &to_string(&g)).unwrap();
        assert_eq!(back, g);
    }

    #[test]
    fn centre_registration_moves_the_corner() {
        let g = parse(
            Path::new("c.asc"),
            &OK.replace("xllcorner 100", "xllcenter 100"),
        )
        .unwrap();
        assert_eq!(g.x0_m, 97.5);
    }

    fn bad(text: &str) -> String {
        let e = parse(Path::new("bad.asc"), text).unwrap_err().to_string();
        assert!(e.starts_with("bad.asc:") && !e.contains('\n'), "{e}");
        e
    }

    #[test]
    fn bad_files_say_what_and_where() {
        assert!(
            bad(&OK.replace("ncols 3", "ncolz 3")).contains("bad.asc:1: unknown header `ncolz`")
        );
        assert!(bad(&OK.replace("nrows 2\n", "")).contains("header lacks `nrows`"));
        assert!(bad(&OK.replace("4 5 6", "4 5"))
            .contains("bad.asc:8: row has 2 values, expected ncols = 3"));
        assert!(bad(&OK.replace("4 5 6", "4 NaN 6"))
            .contains("bad.asc:8: column 2: NaN is not a finite elevation"));
        assert!(bad(&OK.replace("4 5 6", "4 -9999 6")).contains("column 2: NODATA cell"));
        assert!(bad(&OK.replace("4 5 6", "4 x 6")).contains("column 2: `x` is not a number"));
        assert!(bad(&OK.replace("cellsize 5", "cellsize 0"))
            .contains("bad.asc:5: cellsize 0: expected a size"));
        assert!(bad(&OK.replace("cellsize 5", "cellsize 1e9")).contains("cellsize 1000000000"));
        assert!(bad(&OK.replace("cellsize 5", "cellsize -5")).contains("cellsize -5"));
        assert!(bad(&OK.replace("ncols 3", "ncols 2.5")).contains("`ncols` = 2.5"));
        assert!(bad(&format!("{OK}7 8 9\n")).contains("more than nrows = 2 rows"));
        assert!(bad(&OK.replace("4 5 6\n", "")).contains("1 rows of values, expected nrows = 2"));
    }

    #[test]
    fn a_grid_at_the_cell_limit_still_loads() {
        // 5000 × 5000 = 25 000 000 cells of "0", the smallest text there is: 50 MB.
        let row = vec!["0"; 5000].join(" ");
        let mut text = "ncols 5000\nnrows 5000\nxllcorner 0\nyllcorner 0\ncellsize 1\n".to_string();
        for _ in 0..5000 {
            text.push_str(&row);
            text.push('\n');
        }
        let g = parse(Path::new("limit.asc"), &text).unwrap();
        assert_eq!(g.elevation_m.len(), MAX_CELLS);
        let over = text.replacen("nrows 5000", "nrows 5001", 1) + &row;
        let e = parse(Path::new("over.asc"), &over).unwrap_err().to_string();
        assert!(
            e.contains("5000 × 5001 = 25005000 cells is more than the 25000000"),
            "{e}"
        );
    }
}
