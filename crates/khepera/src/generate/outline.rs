//! A random room's outline: an `n × n` lattice of cells in which each column (or each row,
//! transposed) keeps one run of cells, traced into a polygon; and the random positions drawn in
//! it: the start, spurs, free-standing walls, L shapes, points.
//!
//! # Invariants
//! - `vertices` are the polygon's corners, anticlockwise, no point repeated and no three
//!   consecutive ones collinear (`simplify`); neighbouring columns overlap, so the polygon is
//!   simple, rectilinear, and has no slot narrower than a cell.
//! - Positions are whole millimetres (`i64`) until `metres` turns them into metres.
//! - The start is the centre of a cell, with a heading along which the body swept `START_AHEAD`
//!   keeps `START_CLEARANCE` from every outer wall.

use crate::BODY_RADIUS;
use crate::arena::Wall;
use crate::geometry::{Shape, Vec2, segment_segment_distance};

use super::options::{GenerateOptions, outline_cell_mm, size_mm};
use super::{HEADINGS, Rng, START_AHEAD, START_CLEARANCE, metres, wall_mm};

/// A random room's outline: on an `n × n` lattice of cells `cell` millimetres wide, column `i`
/// (a row instead when `transposed`) holds the cells `bottom[i]..top[i]`.
pub(super) struct Outline {
    pub(super) n: i64,
    pub(super) cell: i64,
    bottom: Vec<i64>,
    top: Vec<i64>,
    transposed: bool,
    /// The polygon's corners, anticlockwise, millimetres.
    pub(super) vertices: Vec<[i64; 2]>,
}

impl Outline {
    pub(super) fn random(rng: &mut Rng, options: &GenerateOptions) -> Outline {
        let width = size_mm(options.size);
        let n = (width / outline_cell_mm(options.min_gap)).max(2);
        let cell = width / n;
        // Bottoms in the lowest fifth or so, tops in the highest: for every n >= 2 a bottom lies
        // below every top by at least one cell (2 depth + 1 <= n), so neighbouring columns
        // overlap. Deeper notches would leave little room for the clutter.
        let depth = (n + 2) / 5;
        let (mut b, mut t) = (rng.between(0, depth), n - rng.between(0, depth));
        let (mut bottom, mut top) = (Vec::new(), Vec::new());
        for i in 0..n {
            if i > 0 && rng.coin() {
                b = rng.between(0, depth);
            }
            if i > 0 && rng.coin() {
                t = n - rng.between(0, depth);
            }
            bottom.push(b);
            top.push(t);
        }
        let transposed = rng.coin();
        let mut outline = Outline {
            n,
            cell,
            bottom,
            top,
            transposed,
            vertices: Vec::new(),
        };
        outline.vertices = outline.trace();
        outline
    }

    /// The room's width, millimetres.
    pub(super) fn width_mm(&self) -> i64 {
        self.n * self.cell
    }

    /// Lattice point `(column, row)` in millimetres, `x, y`.
    fn point(&self, column: i64, row: i64) -> [i64; 2] {
        let (c, r) = (column * self.cell, row * self.cell);
        if self.transposed { [r, c] } else { [c, r] }
    }

    /// The corners: along the bottoms left to right, up the last column, along the tops right to
    /// left, down the first; collinear and repeated points dropped, turned anticlockwise.
    fn trace(&self) -> Vec<[i64; 2]> {
        let n = self.n as usize;
        let mut lattice = vec![(0, self.bottom[0])];
        for i in 0..n {
            lattice.push((i as i64 + 1, self.bottom[i]));
            if i + 1 < n {
                lattice.push((i as i64 + 1, self.bottom[i + 1]));
            }
        }
        for i in (0..n).rev() {
            lattice.push((i as i64 + 1, self.top[i]));
            lattice.push((i as i64, self.top[i]));
            if i > 0 {
                lattice.push((i as i64, self.top[i - 1]));
            }
        }
        let points: Vec<[i64; 2]> = lattice.iter().map(|&(c, r)| self.point(c, r)).collect();
        let mut corners = simplify(&points);
        // Traced anticlockwise in (column, row); with rows in the columns' place, mirrored
        // across the diagonal, the same trace runs clockwise.
        if signed_area(&corners) < 0 {
            corners.reverse();
        }
        corners
    }

    /// The outer walls, one per side of the polygon, each starting where the previous ends.
    pub(super) fn walls(&self) -> Vec<Wall> {
        let v = &self.vertices;
        (0..v.len())
            .map(|k| wall_mm(v[k], v[(k + 1) % v.len()]))
            .collect()
    }

    /// Whether the point (millimetres) lies in a cell of the room.
    pub(super) fn inside(&self, p: [i64; 2]) -> bool {
        let (c, r) = if self.transposed {
            (p[1], p[0])
        } else {
            (p[0], p[1])
        };
        if c < 0 || r < 0 {
            return false;
        }
        let (i, j) = (c / self.cell, r / self.cell);
        i < self.n && j >= self.bottom[i as usize] && j < self.top[i as usize]
    }

    /// A random point of the room's square on a 1 cm lattice, millimetres.
    pub(super) fn random_point(&self, rng: &mut Rng) -> [i64; 2] {
        let last = self.width_mm() / 10;
        [10 * rng.between(0, last), 10 * rng.between(0, last)]
    }

    /// A random length from 10 cm up to `permille` thousandths of the room's width (at least
    /// 15 cm), on a 1 cm lattice, millimetres.
    fn length(&self, rng: &mut Rng, permille: i64) -> i64 {
        10 * rng.between(10, (self.width_mm() * permille / 10_000).max(15))
    }

    /// The start: `(position in millimetres, heading index)`. The centre of a random cell is at
    /// least half a cell (0.1 m) from every outer wall's centre line, and facing a neighbouring
    /// cell of the room the body has 0.1 m of free run, so some heading always fits.
    pub(super) fn start(&self, rng: &mut Rng, outline: &[Shape]) -> ([i64; 2], usize) {
        let cells: Vec<(i64, i64)> = (0..self.n)
            .flat_map(|i| (self.bottom[i as usize]..self.top[i as usize]).map(move |j| (i, j)))
            .collect();
        let first = rng.below(cells.len() as u64) as usize;
        let half = self.cell / 2;
        for k in 0..cells.len() {
            let (i, j) = cells[(first + k) % cells.len()];
            let mut centre = self.point(i, j);
            centre = [centre[0] + half, centre[1] + half];
            let p = Vec2::new(metres(centre[0]), metres(centre[1]));
            let clear: Vec<usize> = (0..HEADINGS.len())
                .filter(|&h| {
                    let (c, s) = HEADINGS[h];
                    let q = p + Vec2::new(c, s) * START_AHEAD;
                    outline.iter().all(|w| {
                        segment_segment_distance(p, q, w.a, w.b) - w.radius - BODY_RADIUS
                            >= START_CLEARANCE
                    })
                })
                .collect();
            if !clear.is_empty() {
                return (centre, clear[rng.below(clear.len() as u64) as usize]);
            }
        }
        // Unreachable (see above); the arena's validation would still judge this pose.
        ([half, half], 0)
    }

    /// A wall reaching into the room from a random point of a random outer wall, at right
    /// angles: `(walls, index of the outer wall it stands on)`.
    pub(super) fn spur(&self, rng: &mut Rng, permille: i64) -> Option<(Vec<Wall>, Option<usize>)> {
        let base = rng.below(self.vertices.len() as u64) as usize;
        let a = self.vertices[base];
        let b = self.vertices[(base + 1) % self.vertices.len()];
        let (dx, dy) = ((b[0] - a[0]).signum(), (b[1] - a[1]).signum());
        let along = (b[0] - a[0]).abs() + (b[1] - a[1]).abs();
        let s = 10 * rng.between(0, along / 10);
        let foot = [a[0] + dx * s, a[1] + dy * s];
        // Left of an anticlockwise outline is inside.
        let (nx, ny) = (-dy, dx);
        let length = self.length(rng, permille);
        let tip = [foot[0] + nx * length, foot[1] + ny * length];
        Some((vec![wall_mm(foot, tip)], Some(base)))
    }

    /// A free-standing straight wall, along an axis or at 45°, centred at a random point inside.
    pub(super) fn free_wall(
        &self,
        rng: &mut Rng,
        permille: i64,
    ) -> Option<(Vec<Wall>, Option<usize>)> {
        let centre = self.random_point(rng);
        if !self.inside(centre) {
            return None;
        }
        let half = self.length(rng, permille) / 2;
        // Half a diagonal's extent along each axis, rounded to the millimetre.
        let d = (half as f64 * std::f64::consts::FRAC_1_SQRT_2).round() as i64;
        let (ex, ey) = [(half, 0), (0, half), (d, d), (d, -d)][rng.below(4) as usize];
        let wall = wall_mm(
            [centre[0] - ex, centre[1] - ey],
            [centre[0] + ex, centre[1] + ey],
        );
        Some((vec![wall], None))
    }

    /// A free-standing L: two walls along the axes from a random corner inside.
    pub(super) fn l_shape(
        &self,
        rng: &mut Rng,
        permille: i64,
    ) -> Option<(Vec<Wall>, Option<usize>)> {
        let corner = self.random_point(rng);
        if !self.inside(corner) {
            return None;
        }
        let sx = if rng.coin() { 1 } else { -1 };
        let sy = if rng.coin() { 1 } else { -1 };
        let (lx, ly) = (self.length(rng, permille), self.length(rng, permille));
        Some((
            vec![
                wall_mm(corner, [corner[0] + sx * lx, corner[1]]),
                wall_mm(corner, [corner[0], corner[1] + sy * ly]),
            ],
            None,
        ))
    }
}

/// Drops repeated points and the middle one of three collinear, the ring closed.
fn simplify(points: &[[i64; 2]]) -> Vec<[i64; 2]> {
    let collinear = |a: [i64; 2], b: [i64; 2], c: [i64; 2]| {
        (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) == 0
    };
    let mut out: Vec<[i64; 2]> = Vec::with_capacity(points.len());
    for &p in points {
        if out.last() == Some(&p) {
            continue;
        }
        while out.len() >= 2 && collinear(out[out.len() - 2], out[out.len() - 1], p) {
            out.pop();
        }
        out.push(p);
    }
    while out.len() > 1 && out.last() == out.first() {
        out.pop();
    }
    // The seam: the last point between its neighbour and the first, or the first between the
    // last and the second.
    loop {
        let k = out.len();
        if k > 3 && collinear(out[k - 2], out[k - 1], out[0]) {
            out.pop();
        } else if k > 3 && collinear(out[k - 1], out[0], out[1]) {
            out.remove(0);
        } else {
            return out;
        }
    }
}

/// Twice the polygon's signed area (positive when anticlockwise).
fn signed_area(v: &[[i64; 2]]) -> i64 {
    (0..v.len())
        .map(|k| {
            let (p, q) = (v[k], v[(k + 1) % v.len()]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::ROOM_STREAM;

    #[test]
    fn simplify_keeps_only_corners() {
        let square = [
            [0, 0],
            [1, 0],
            [2, 0],
            [2, 2],
            [2, 2],
            [0, 2],
            [0, 1],
            [0, 0],
        ];
        assert_eq!(simplify(&square), vec![[0, 0], [2, 0], [2, 2], [0, 2]]);
        assert!(signed_area(&simplify(&square)) > 0);
    }

    #[test]
    fn the_outline_is_a_closed_rectilinear_polygon_around_its_cells() {
        for seed in 0..100 {
            let mut rng = Rng::new(seed, ROOM_STREAM);
            let room = Outline::random(&mut rng, &GenerateOptions::default());
            let v = &room.vertices;
            assert!(v.len() >= 4 && v.len().is_multiple_of(2), "{v:?}");
            assert!(signed_area(v) > 0);
            for k in 0..v.len() {
                let (p, q) = (v[k], v[(k + 1) % v.len()]);
                assert!((p[0] == q[0]) != (p[1] == q[1]), "{p:?} {q:?}");
            }
            // Twice the area equals the cells' count times twice a cell's area.
            let cells: i64 = (0..room.n as usize)
                .map(|i| room.top[i] - room.bottom[i])
                .sum();
            assert_eq!(signed_area(v), 2 * cells * room.cell * room.cell);
        }
    }
}
