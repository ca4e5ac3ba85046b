//! A regular elevation grid. Between cell centres the surface is linear on two triangles per
//! cell, split along the diagonal from the cell's south-west centre to its north-east centre:
//! the surface the collision world's heightfield is made of and the renderer draws, so that the
//! floor depth the grid reports is the floor the hull strikes.

/// How far from the origin a grid's corner may be (m): a local frame, not a whole-Earth one.
pub const MAX_COORD_M: f64 = 1.0e8;

/// Elevations on a regular grid (m, positive up; the water surface is 0).
#[derive(Debug, Clone, PartialEq)]
pub struct ElevationGrid {
    /// Columns (along x, east).
    pub ncols: usize,
    /// Rows (along y, north).
    pub nrows: usize,
    /// Cell size (m).
    pub cell_m: f64,
    /// East of the lower-left corner of the lower-left cell (m).
    pub x0_m: f64,
    /// North of that corner (m).
    pub y0_m: f64,
    /// Elevations at cell centres, row-major from the southernmost row (m).
    pub elevation_m: Vec<f64>,
}

impl ElevationGrid {
    /// Width east–west (m).
    pub fn width_m(&self) -> f64 {
        self.ncols as f64 * self.cell_m
    }

    /// Height north–south (m).
    pub fn height_m(&self) -> f64 {
        self.nrows as f64 * self.cell_m
    }

    /// Elevation of cell (column, row from the south).
    pub fn cell(&self, col: usize, row: usize) -> f64 {
        self.elevation_m[row * self.ncols + col]
    }

    /// Smallest and largest elevation (m).
    pub fn range_m(&self) -> (f64, f64) {
        self.elevation_m
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }

    /// Elevation at a point of the grid's frame (m): linear on the two triangles of the cell
    /// of centres around it (split from its south-west to its north-east centre), held at the
    /// edge value outside the centres.
    pub fn elevation_at(&self, x_east_m: f64, y_north_m: f64) -> f64 {
        self.surface_at(x_east_m, y_north_m).0
    }

    /// Elevation (m) and its slope `(∂h/∂x east, ∂h/∂y north)` at a point of the grid's frame,
    /// on the surface [`ElevationGrid::elevation_at`] describes (zero slope along an axis where
    /// the value is held).
    pub fn surface_at(&self, x_east_m: f64, y_north_m: f64) -> (f64, (f64, f64)) {
        let (gx, gy) = (
            (x_east_m - self.x0_m) / self.cell_m - 0.5,
            (y_north_m - self.y0_m) / self.cell_m - 0.5,
        );
        let (top_c, top_r) = ((self.ncols - 1) as f64, (self.nrows - 1) as f64);
        let (fx, fy) = (gx.clamp(0.0, top_c), gy.clamp(0.0, top_r));
        let (c0, r0) = (
            (fx.floor() as usize).min(self.ncols.saturating_sub(2)),
            (fy.floor() as usize).min(self.nrows.saturating_sub(2)),
        );
        let (c1, r1) = ((c0 + 1).min(self.ncols - 1), (r0 + 1).min(self.nrows - 1));
        let (tx, ty) = (fx - c0 as f64, fy - r0 as f64);
        let (h00, h10) = (self.cell(c0, r0), self.cell(c1, r0));
        let (h01, h11) = (self.cell(c0, r1), self.cell(c1, r1));
        // Per unit of tx and ty on the triangle below the diagonal (tx ≥ ty) or above it.
        let (dx, dy) = if tx >= ty {
            (h10 - h00, h11 - h10)
        } else {
            (h11 - h01, h01 - h00)
        };
        let h = h00 + tx * dx + ty * dy;
        let held = |g: f64, top: f64| if (0.0..=top).contains(&g) { 1.0 } else { 0.0 };
        (
            h,
            (
                dx / self.cell_m * held(gx, top_c),
                dy / self.cell_m * held(gy, top_r),
            ),
        )
    }

    /// Water depth below the surface at a NED point (m): minus the elevation, so negative on
    /// land.
    pub fn depth_at_ned(&self, north_m: f64, east_m: f64) -> f64 {
        -self.elevation_at(east_m, north_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> ElevationGrid {
        ElevationGrid {
            ncols: 2,
            nrows: 2,
            cell_m: 10.0,
            x0_m: 0.0,
            y0_m: 0.0,
            elevation_m: vec![-1.0, -3.0, -5.0, -7.0],
        }
    }

    #[test]
    fn linear_on_triangles_between_centres_and_held_at_the_edges() {
        let g = grid();
        assert_eq!(g.elevation_at(5.0, 5.0), -1.0);
        assert_eq!(g.elevation_at(15.0, 15.0), -7.0);
        assert_eq!(g.elevation_at(10.0, 10.0), -4.0);
        assert_eq!(g.elevation_at(-100.0, 5.0), -1.0);
        assert_eq!(g.depth_at_ned(15.0, 5.0), 5.0);
        assert_eq!(g.range_m(), (-7.0, -1.0));
        // A cell whose corners do not lie in a plane: on the diagonal from the south-west
        // centre (5, 5) to the north-east one (15, 15) the surface is the mean of those two,
        // not the mean of all four as a bilinear surface would be.
        let twisted = ElevationGrid {
            elevation_m: vec![0.0, -4.0, -4.0, 0.0],
            ..grid()
        };
        assert_eq!(twisted.elevation_at(10.0, 10.0), 0.0);
        assert_eq!(twisted.elevation_at(12.5, 7.5), -2.0);
        assert_eq!(twisted.elevation_at(7.5, 12.5), -2.0);
        let (h, (sx, sy)) = twisted.surface_at(12.5, 7.5);
        assert_eq!((h, sx, sy), (-2.0, -0.4, 0.4));
        assert_eq!(
            twisted.surface_at(-3.0, 7.5).1 .0,
            0.0,
            "held outside the centres"
        );
    }
}
