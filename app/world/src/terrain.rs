//! Terrains by name: the NPS pool, the synthetic Monterey Harbor and Bay (terrains/*.asc,
//! embedded), or a grid file of the user's. Each has a default start pose.

use crate::esri::{self, GridError};
use crate::grid::ElevationGrid;
use crate::pool::Pool;
use dynasim_sim::mission::{POOL_LENGTH_M, POOL_WIDTH_M};
use glam::DVec3;
use std::path::Path;

/// The synthetic Monterey Harbor boat basin (see terrains/README.md).
pub const HARBOR_ASC: &str = include_str!("../../../terrains/harbor.asc");
/// The synthetic Monterey Bay (see terrains/README.md).
pub const BAY_ASC: &str = include_str!("../../../terrains/bay.asc");

/// A terrain.
#[derive(Debug, Clone, PartialEq)]
pub enum Terrain {
    /// The NPS pool.
    Pool(Pool),
    /// An elevation grid.
    Grid(ElevationGrid),
}

/// Where a vehicle starts when a scenario names the terrain but no position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartPose {
    /// Position (m, NED).
    pub position_ned_m: DVec3,
    /// Heading (deg).
    pub yaw_deg: f64,
}

impl Terrain {
    /// A built-in terrain by name (`pool`, `harbor`, `bay`), or a grid file path: GeoTIFF
    /// (`.tif`, `.tiff`) or ESRI ASCII (anything else).
    pub fn load(name_or_path: &str) -> Result<Terrain, GridError> {
        match name_or_path {
            "pool" => Ok(Terrain::Pool(Pool)),
            "harbor" => Ok(Terrain::Grid(esri::parse(
                Path::new("terrains/harbor.asc (built-in)"),
                HARBOR_ASC,
            )?)),
            "bay" => Ok(Terrain::Grid(esri::parse(
                Path::new("terrains/bay.asc (built-in)"),
                BAY_ASC,
            )?)),
            path if path.ends_with(".tif") || path.ends_with(".tiff") => {
                Ok(Terrain::Grid(crate::geotiff::read(Path::new(path))?))
            }
            path => Ok(Terrain::Grid(esri::read(Path::new(path))?)),
        }
    }

    /// Water depth at a NED position (m below the surface; negative on land).
    pub fn depth_at_ned(&self, north_m: f64, east_m: f64) -> f64 {
        match self {
            Terrain::Pool(p) => p.floor_depth_m(north_m, east_m),
            Terrain::Grid(g) => g.depth_at_ned(north_m, east_m),
        }
    }

    /// The default start: mid-pool at mid-depth heading along its length; on a grid, the
    /// middle of the water between the grid's centre and its deepest cell, at half the depth
    /// there, heading towards the deepest cell.
    pub fn default_start(&self) -> StartPose {
        match self {
            Terrain::Pool(p) => {
                let (n, e) = (0.5 * POOL_WIDTH_M, 0.5 * POOL_LENGTH_M);
                StartPose {
                    position_ned_m: DVec3::new(n, e, 0.5 * p.floor_depth_m(n, e)),
                    yaw_deg: 90.0,
                }
            }
            Terrain::Grid(g) => {
                let deepest = (0..g.elevation_m.len())
                    .min_by(|&a, &b| g.elevation_m[a].total_cmp(&g.elevation_m[b]))
                    .unwrap_or(0);
                let (col, row) = (deepest % g.ncols, deepest / g.ncols);
                let deep_e = g.x0_m + (col as f64 + 0.5) * g.cell_m;
                let deep_n = g.y0_m + (row as f64 + 0.5) * g.cell_m;
                let (centre_e, centre_n) =
                    (g.x0_m + 0.5 * g.width_m(), g.y0_m + 0.5 * g.height_m());
                let (n, e) = (0.5 * (deep_n + centre_n), 0.5 * (deep_e + centre_e));
                let depth = g.depth_at_ned(n, e).max(0.0);
                let yaw = (deep_e - e).atan2(deep_n - n).to_degrees();
                StartPose {
                    position_ned_m: DVec3::new(n, e, 0.5 * depth),
                    yaw_deg: yaw,
                }
            }
        }
    }
}

impl dynasim_sim::navigation::terrain::FloorMap for Terrain {
    /// The floor's depth where the terrain has water or land (a grid's cells, the pool's
    /// walls); `None` outside a grid.
    fn floor_depth_m(&self, north_m: f64, east_m: f64) -> Option<f64> {
        match self {
            Terrain::Pool(p) => Some(p.floor_depth_m(north_m, east_m)),
            Terrain::Grid(g) => {
                let (x, y) = (east_m - g.x0_m, north_m - g.y0_m);
                let inside = (0.0..=g.width_m()).contains(&x) && (0.0..=g.height_m()).contains(&y);
                inside.then(|| g.depth_at_ned(north_m, east_m))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harbor_is_the_thesis_size_and_depth() {
        let Terrain::Grid(g) = Terrain::load("harbor").unwrap() else {
            panic!("a grid")
        };
        let ft = 0.3048;
        assert_eq!((g.ncols, g.nrows), (60, 48));
        assert!((g.cell_m - 30.0 * ft).abs() < 1e-9);
        assert!(
            (g.width_m() - 1800.0 * ft).abs() < 1e-6 && (g.height_m() - 1440.0 * ft).abs() < 1e-6
        );
        let (lo, hi) = g.range_m();
        assert!(
            (lo + 45.0 * ft).abs() < 0.01,
            "deepest {lo} m, thesis 45 ft"
        );
        assert!(hi > 0.0, "there is land");
        // The deepest water is in the north-east corner.
        assert!((g.cell(59, 47) - lo).abs() < 1e-9);
    }

    #[test]
    fn bay_is_the_thesis_size_with_a_deep_canyon() {
        let Terrain::Grid(g) = Terrain::load("bay").unwrap() else {
            panic!("a grid")
        };
        assert_eq!((g.ncols, g.nrows, g.cell_m), (245, 222, 200.0));
        assert!((g.width_m() - 49_000.0).abs() < 1e-6 && (g.height_m() - 44_400.0).abs() < 1e-6);
        let (lo, hi) = g.range_m();
        assert!(lo < -7000.0 * 0.3048, "canyon deeper than 7000 ft: {lo} m");
        assert!(hi > 0.0);
    }

    #[test]
    fn default_starts_are_in_water() {
        for name in ["pool", "harbor", "bay"] {
            let t = Terrain::load(name).unwrap();
            let s = t.default_start();
            let floor = t.depth_at_ned(s.position_ned_m.x, s.position_ned_m.y);
            assert!(
                s.position_ned_m.z > 0.0 && s.position_ned_m.z < floor,
                "{name}: start {:?}, floor {floor}",
                s.position_ned_m
            );
        }
        let pool = Terrain::load("pool").unwrap().default_start();
        assert_eq!(pool.yaw_deg, 90.0);
        assert!((pool.position_ned_m.z - 1.145).abs() < 1e-12);
    }

    #[test]
    fn an_exported_grid_imports_back_unchanged() {
        let Terrain::Grid(g) = Terrain::load("harbor").unwrap() else {
            panic!("a grid")
        };
        let path = std::env::temp_dir().join(format!("dynasim-harbor-{}.asc", std::process::id()));
        esri::write(&path, &g).unwrap();
        let Terrain::Grid(back) = Terrain::load(path.to_str().unwrap()).unwrap() else {
            panic!("a grid")
        };
        assert_eq!(back, g);
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn the_bay_exported_as_geotiff_loads_back_unchanged() {
        let Terrain::Grid(g) = Terrain::load("bay").unwrap() else {
            panic!("a grid")
        };
        let path = std::env::temp_dir().join(format!("dynasim-bay-{}.tif", std::process::id()));
        crate::geotiff::write(&path, &g).unwrap();
        let Terrain::Grid(back) = Terrain::load(path.to_str().unwrap()).unwrap() else {
            panic!("a grid")
        };
        assert_eq!(back, g);
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn a_missing_grid_file_is_named() {
        let e = Terrain::load("no/such/grid.asc").unwrap_err().to_string();
        assert!(e.starts_with("no/such/grid.asc:0: cannot read"), "{e}");
    }
}
