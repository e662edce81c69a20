//! A uniform grid over an arena for culling: each cell lists the shapes that can matter to a robot
//! whose centre is in that cell.
//!
//! Invariant (what the world relies on): for every point `p` inside cell `k`, every shape whose
//! surface is within [`GRID_REACH`] of `p` is listed in cell `k`. A point outside the grid is farther
//! than `GRID_REACH` from every shape (the grid covers the shapes' bounding box grown by the reach),
//! so its list is empty. Lists are stored flat (`items[offsets[k]..offsets[k + 1]]`), built once.

use crate::geometry::{Shape, Vec2};

/// How far from a cell (metres, centre of the robot to a shape's surface) the cell's list reaches.
/// A world needs the body radius plus the sensor range plus its near-list slack (1.5 cm): 0.1 m
/// culls for sensor ranges up to 0.0565 m (the default is 0.05); a world with a longer range falls
/// back to testing every shape (same results, slower).
pub const GRID_REACH: f64 = 0.1;

/// Edge of a cell, metres (grown for huge arenas so that the grid stays at most `MAX_CELLS_PER_AXIS`
/// cells across).
const CELL_SIZE: f64 = 0.05;
const MAX_CELLS_PER_AXIS: usize = 1024;

#[derive(Clone, Debug)]
pub(crate) struct Grid {
    origin: Vec2,
    inv_cell: f64,
    nx: usize,
    ny: usize,
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    /// Builds the grid over `shapes`, whose surfaces lie inside `[lo, hi]`.
    pub fn build(shapes: &[Shape], lo: Vec2, hi: Vec2) -> Grid {
        let origin = Vec2::new(lo.x - GRID_REACH, lo.y - GRID_REACH);
        let extent = Vec2::new(
            hi.x - lo.x + 2.0 * GRID_REACH,
            hi.y - lo.y + 2.0 * GRID_REACH,
        );
        let cell = CELL_SIZE.max(extent.x.max(extent.y) / MAX_CELLS_PER_AXIS as f64);
        let nx = ((extent.x / cell).ceil() as usize).max(1);
        let ny = ((extent.y / cell).ceil() as usize).max(1);
        let mut offsets = Vec::with_capacity(nx * ny + 1);
        let mut items = Vec::new();
        offsets.push(0);
        for j in 0..ny {
            for i in 0..nx {
                let c_lo = Vec2::new(origin.x + i as f64 * cell, origin.y + j as f64 * cell);
                let c_hi = Vec2::new(c_lo.x + cell, c_lo.y + cell);
                for (k, shape) in shapes.iter().enumerate() {
                    // A small margin keeps floating rounding at cell borders on the safe side.
                    if shape.surface_distance_to_box(c_lo, c_hi) <= GRID_REACH + 1e-9 {
                        items.push(k as u32);
                    }
                }
                offsets.push(items.len() as u32);
            }
        }
        Grid {
            origin,
            inv_cell: 1.0 / cell,
            nx,
            ny,
            offsets,
            items,
        }
    }

    /// The indices of the shapes within reach of `p` (see the module invariant).
    #[inline]
    pub fn near(&self, p: Vec2) -> &[u32] {
        let fx = (p.x - self.origin.x) * self.inv_cell;
        let fy = (p.y - self.origin.y) * self.inv_cell;
        // `!(x >= 0)` also rejects NaN.
        if !(fx >= 0.0 && fy >= 0.0) {
            return &[];
        }
        let (i, j) = (fx as usize, fy as usize);
        if i >= self.nx || j >= self.ny {
            return &[];
        }
        let k = j * self.nx + i;
        &self.items[self.offsets[k] as usize..self.offsets[k + 1] as usize]
    }

    /// The longest cell list (for tests and diagnostics).
    pub fn max_list_len(&self) -> usize {
        self.offsets
            .windows(2)
            .map(|w| (w[1] - w[0]) as usize)
            .max()
            .unwrap_or(0)
    }
}
