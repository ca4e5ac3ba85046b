//! GeoTIFF elevation grids: one band of elevations (8-, 16-, 32- or 64-bit integers or 32- or
//! 64-bit floats), placed by the `ModelPixelScale` (33550) and `ModelTiepoint` (33922) tags,
//! pixels as areas (GDAL's default). The model coordinates are taken as metres, x east and y
//! north (a projected CRS such as UTM: reproject geographic grids first). Values are
//! elevations in metres, positive up; a `GDAL_NODATA` (42113) value must not occur. Export
//! writes 64-bit floats, so a grid round-trips exactly.

use crate::esri::GridError;
use crate::grid::ElevationGrid;
use std::path::Path;
use tiff::decoder::{Decoder, DecodingResult};
use tiff::encoder::{colortype, TiffEncoder};
use tiff::tags::Tag;

const MODEL_PIXEL_SCALE: u16 = 33550;
const MODEL_TIEPOINT: u16 = 33922;
const GDAL_NODATA: u16 = 42113;

fn err(path: &Path, message: impl Into<String>) -> GridError {
    GridError {
        path: path.to_path_buf(),
        line: 0,
        message: message.into(),
    }
}

/// Reads a GeoTIFF elevation grid: at most [`crate::esri::MAX_FILE_BYTES`] of file and
/// [`crate::esri::MAX_CELLS`] pixels, both checked before any pixel is decoded.
pub fn read(path: &Path) -> Result<ElevationGrid, GridError> {
    let file =
        dynasim_sim::files::open_regular(path, crate::esri::MAX_FILE_BYTES, crate::esri::GRID_FILE)
            .map_err(|e| err(path, format!("cannot read: {e}")))?;
    let tiff = |e: tiff::TiffError| err(path, format!("not a readable TIFF: {e}"));
    let mut d = Decoder::new(std::io::BufReader::new(file)).map_err(tiff)?;
    let (w, h) = d.dimensions().map_err(tiff)?;
    let (ncols, nrows) = (w as usize, h as usize);
    if ncols < 2 || nrows < 2 || ncols * nrows > crate::esri::MAX_CELLS {
        return Err(err(
            path,
            format!(
                "{ncols} × {nrows} pixels: expected at least 2 × 2 and at most the {} cells a grid may have",
                crate::esri::MAX_CELLS
            ),
        ));
    }
    match d.colortype().map_err(tiff)? {
        tiff::ColorType::Gray(_) => {}
        other => {
            return Err(err(
                path,
                format!("{other:?} pixels: expected one band of elevations (grey)"),
            ))
        }
    }
    let scale = d
        .get_tag_f64_vec(Tag::Unknown(MODEL_PIXEL_SCALE))
        .map_err(|_| {
            err(
                path,
                "no ModelPixelScale tag (33550): the grid's cell size is unknown",
            )
        })?;
    let tie = d
        .get_tag_f64_vec(Tag::Unknown(MODEL_TIEPOINT))
        .map_err(|_| {
            err(
                path,
                "no ModelTiepoint tag (33922): the grid's position is unknown",
            )
        })?;
    if scale.len() < 2 || tie.len() < 6 {
        return Err(err(
            path,
            "ModelPixelScale needs 3 values and ModelTiepoint 6",
        ));
    }
    let (sx, sy) = (scale[0], scale[1]);
    if !(sx.is_finite() && (1e-3..=1e5).contains(&sx)) || (sx - sy).abs() > 1e-9 * sx {
        return Err(err(
            path,
            format!("pixel scale {sx} × {sy}: expected square cells from 0.001 m to 100 km"),
        ));
    }
    let nodata: Option<f64> = d
        .get_tag_ascii_string(Tag::Unknown(GDAL_NODATA))
        .ok()
        .and_then(|s| s.trim_matches(char::from(0)).trim().parse().ok());
    let values: Vec<f64> = match d.read_image().map_err(tiff)? {
        DecodingResult::F64(v) => v,
        DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U32(v) => v.into_iter().map(f64::from).collect(),
        _ => {
            return Err(err(
                path,
                "unsupported sample type: expected 8/16/32-bit integers or 32/64-bit floats",
            ))
        }
    };
    if values.len() != ncols * nrows {
        return Err(err(
            path,
            format!(
                "{} samples for {ncols} × {nrows} pixels: expected one band",
                values.len()
            ),
        ));
    }
    for (i, v) in values.iter().enumerate() {
        if !v.is_finite() || Some(*v) == nodata {
            return Err(err(
                path,
                format!(
                    "pixel (row {}, column {}) is {v}: every cell needs a finite elevation",
                    i / ncols,
                    i % ncols
                ),
            ));
        }
    }
    // Tiepoint: raster (i, j) at model (X, Y); rows run south from the top.
    let x0 = tie[3] - tie[0] * sx;
    let y_top = tie[4] + tie[1] * sy;
    let y0 = y_top - nrows as f64 * sy;
    if ![x0, y0, y_top]
        .iter()
        .all(|v| v.is_finite() && v.abs() <= crate::grid::MAX_COORD_M)
    {
        return Err(err(
            path,
            format!(
                "tie point {:?} puts the grid's corner at ({x0}, {y0}) m: expected finite \
                 coordinates within {} m of the origin",
                &tie[..6],
                crate::grid::MAX_COORD_M
            ),
        ));
    }
    let mut elevation_m = Vec::with_capacity(values.len());
    for row in (0..nrows).rev() {
        elevation_m.extend_from_slice(&values[row * ncols..(row + 1) * ncols]);
    }
    Ok(ElevationGrid {
        ncols,
        nrows,
        cell_m: sx,
        x0_m: x0,
        y0_m: y0,
        elevation_m,
    })
}

/// Writes a grid as a GeoTIFF of 64-bit floats.
pub fn write(path: &Path, grid: &ElevationGrid) -> Result<(), GridError> {
    let file = std::fs::File::create(path).map_err(|e| err(path, format!("cannot create: {e}")))?;
    let tiff = |e: tiff::TiffError| err(path, format!("writing the TIFF: {e}"));
    let mut enc = TiffEncoder::new(std::io::BufWriter::new(file)).map_err(tiff)?;
    let mut image = enc
        .new_image::<colortype::Gray64Float>(grid.ncols as u32, grid.nrows as u32)
        .map_err(tiff)?;
    let top = grid.y0_m + grid.height_m();
    image
        .encoder()
        .write_tag(
            Tag::Unknown(MODEL_PIXEL_SCALE),
            &[grid.cell_m, grid.cell_m, 0.0][..],
        )
        .map_err(tiff)?;
    image
        .encoder()
        .write_tag(
            Tag::Unknown(MODEL_TIEPOINT),
            &[0.0, 0.0, 0.0, grid.x0_m, top, 0.0][..],
        )
        .map_err(tiff)?;
    let mut data = Vec::with_capacity(grid.elevation_m.len());
    for row in (0..grid.nrows).rev() {
        data.extend_from_slice(&grid.elevation_m[row * grid.ncols..(row + 1) * grid.ncols]);
    }
    image.write_data(&data).map_err(tiff)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_geotiff_round_trips_exactly_and_places_the_grid() {
        let g = ElevationGrid {
            ncols: 3,
            nrows: 2,
            cell_m: 25.0,
            x0_m: 500_000.0,
            y0_m: 4_000_000.0,
            elevation_m: vec![-1.5, -2.25, 3.0, -4.0, 0.125, -6.0],
        };
        let path = std::env::temp_dir().join(format!("dynasim-geotiff-{}.tif", std::process::id()));
        write(&path, &g).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(back, g);
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn a_tiff_without_georeferencing_is_refused() {
        let path = std::env::temp_dir().join(format!("dynasim-plain-{}.tif", std::process::id()));
        {
            let f = std::fs::File::create(&path).unwrap();
            let mut enc = TiffEncoder::new(f).unwrap();
            enc.write_image::<colortype::Gray32Float>(2, 2, &[1.0, 2.0, 3.0, 4.0])
                .unwrap();
        }
        let e = read(&path).unwrap_err().to_string();
        assert!(e.contains("no ModelPixelScale tag"), "{e}");
        let _ = std::fs::remove_file(&path);
    }
}
