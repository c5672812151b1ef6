//! The one uniform cell grid of the engine: the geometry of a box cut into cells
//! ([`CellGrid`]: cell coordinates of a point, the index of a cell, the neighbour of a cell
//! along an axis with periodic wrap) and the binning of points into its cells by a stable
//! counting sort ([`counting_sort`]). The neighbour list ([`crate::neighbor::Grid`]) and the
//! multipole field stage choose their own cell widths and bin with these.

use crate::vec3::Vec3;

/// A box of `dims` cells of width `width` from `origin`, cells numbered x fastest:
/// index = (c_z · n_y + c_y) · n_x + c_x.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CellGrid {
    /// Cells per axis.
    pub dims: [usize; 3],
    /// Lower corner of cell (0, 0, 0), m.
    pub origin: Vec3,
    /// Cell width per axis, m.
    pub width: Vec3,
}

impl CellGrid {
    /// Number of cells.
    #[inline]
    pub fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// True when the grid has no cell.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Cell coordinate of `p` along axis `k`, clamped into 0..dims[k] (a point outside the box
    /// belongs to the nearest boundary cell).
    #[inline]
    pub fn coord(&self, p: &Vec3, k: usize) -> usize {
        let c = ((p[k] - self.origin[k]) / self.width[k]).floor();
        if c < 0.0 {
            0
        } else {
            (c as usize).min(self.dims[k] - 1)
        }
    }

    /// Index of the cell with coordinates `c`.
    #[inline]
    pub fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Index of the cell holding `p` ([`Self::coord`] on every axis).
    #[inline]
    pub fn cell(&self, p: &Vec3) -> usize {
        self.index([self.coord(p, 0), self.coord(p, 1), self.coord(p, 2)])
    }

    /// The cell `offset` cells from coordinate `c` along axis `k`: on a `periodic` axis wrapped
    /// into the box, with the number of periods crossed (−1 below, +1 above, 0 inside), so
    /// that a point of that cell shifted by `wraps × period` lies next to cell `c`; on a
    /// bounded axis `None` outside the box.
    #[inline]
    pub fn axis_neighbour(
        &self,
        k: usize,
        c: usize,
        offset: i64,
        periodic: bool,
    ) -> Option<(usize, i64)> {
        let d = self.dims[k] as i64;
        let nb = c as i64 + offset;
        if periodic {
            Some((nb.rem_euclid(d) as usize, nb.div_euclid(d)))
        } else if (0..d).contains(&nb) {
            Some((nb as usize, 0))
        } else {
            None
        }
    }
}

/// Stable counting sort of the indices i < `cells.len()` with `keep(i)` by their cell
/// `cells[i]` (< `total`): on return cell c holds `idx[start[c]..start[c + 1]]`, in increasing
/// i. `start` and `idx` are reused (no allocation once grown, but the fill cursor).
#[inline]
pub fn counting_sort(
    cells: &[usize],
    keep: impl Fn(usize) -> bool,
    total: usize,
    start: &mut Vec<u32>,
    idx: &mut Vec<u32>,
) {
    start.clear();
    start.resize(total + 1, 0);
    let mut m = 0;
    for (i, &c) in cells.iter().enumerate() {
        if keep(i) {
            start[c + 1] += 1;
            m += 1;
        }
    }
    for k in 0..total {
        start[k + 1] += start[k];
    }
    idx.clear();
    idx.resize(m, 0);
    let mut fill: Vec<u32> = start[..total].to_vec();
    for (i, &c) in cells.iter().enumerate() {
        if keep(i) {
            idx[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    fn grid() -> CellGrid {
        CellGrid {
            dims: [5, 4, 3],
            origin: [-1e-3, 0.0, 2e-4],
            width: [2e-4, 2.5e-4, 1e-4],
        }
    }

    fn points(n: usize, g: &CellGrid, seed: u64) -> Vec<Vec3> {
        let mut rng = crate::rng::seeded(seed);
        (0..n)
            .map(|_| {
                [0, 1, 2].map(|k| {
                    let l = g.width[k] * g.dims[k] as f64;
                    // a few points outside the box, which clamp to the boundary cells
                    g.origin[k] + l * (1.2 * rng.random::<f64>() - 0.1)
                })
            })
            .collect()
    }

    /// Every point lands in the cell whose box holds it (or the nearest boundary cell), and the
    /// counting sort lists each kept point once, in its cell, in increasing index.
    #[test]
    fn binning_matches_a_brute_force_assignment() {
        let g = grid();
        let x = points(2000, &g, 3);
        let cells: Vec<usize> = x.iter().map(|p| g.cell(p)).collect();
        for (p, &c) in x.iter().zip(&cells) {
            let brute: Vec<usize> = (0..3)
                .map(|k| {
                    let mut found = 0;
                    for j in 0..g.dims[k] {
                        let lo = g.origin[k] + j as f64 * g.width[k];
                        if p[k] >= lo {
                            found = j;
                        }
                    }
                    found
                })
                .collect();
            assert_eq!(c, g.index([brute[0], brute[1], brute[2]]), "{p:?}");
        }
        let keep = |i: usize| i % 3 != 0;
        let (mut start, mut idx) = (Vec::new(), Vec::new());
        counting_sort(&cells, keep, g.len(), &mut start, &mut idx);
        assert_eq!(start.len(), g.len() + 1);
        assert_eq!(idx.len(), (0..x.len()).filter(|&i| keep(i)).count());
        for c in 0..g.len() {
            let members = &idx[start[c] as usize..start[c + 1] as usize];
            let brute: Vec<u32> = (0..x.len())
                .filter(|&i| keep(i) && cells[i] == c)
                .map(|i| i as u32)
                .collect();
            assert_eq!(members, &brute[..], "cell {c}");
        }
    }

    /// The 27 cells around each point's cell, wrapped on the periodic axes, hold exactly the
    /// points within one cell width of it by minimum image: the pairs of a brute-force
    /// search over all pairs.
    #[test]
    fn periodic_neighbour_cells_find_the_brute_force_pairs() {
        let g = grid();
        let periodic = [true, false, true];
        let len = [0, 1, 2].map(|k| g.width[k] * g.dims[k] as f64);
        let mut x = points(600, &g, 9);
        for p in x.iter_mut() {
            for k in 0..3 {
                p[k] = if periodic[k] {
                    g.origin[k] + (p[k] - g.origin[k]).rem_euclid(len[k])
                } else {
                    p[k].clamp(g.origin[k], g.origin[k] + len[k] * (1.0 - 1e-12))
                };
            }
        }
        let cut = g.width.iter().cloned().fold(f64::INFINITY, f64::min);
        let cells: Vec<usize> = x.iter().map(|p| g.cell(p)).collect();
        let (mut start, mut idx) = (Vec::new(), Vec::new());
        counting_sort(&cells, |_| true, g.len(), &mut start, &mut idx);
        let sep = |i: usize, j: usize, shift: Vec3| {
            let d = [0, 1, 2].map(|k| x[i][k] - (x[j][k] + shift[k]));
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        };
        let mut found = Vec::new();
        for (i, p) in x.iter().enumerate() {
            let c = [0, 1, 2].map(|k| g.coord(p, k));
            for oz in -1..=1 {
                for oy in -1..=1 {
                    for ox in -1..=1 {
                        let o = [ox, oy, oz];
                        let nb = [0, 1, 2].map(|k| g.axis_neighbour(k, c[k], o[k], periodic[k]));
                        let (Some(a), Some(b), Some(d)) = (nb[0], nb[1], nb[2]) else {
                            continue;
                        };
                        let shift = [
                            a.1 as f64 * len[0],
                            b.1 as f64 * len[1],
                            d.1 as f64 * len[2],
                        ];
                        let cell = g.index([a.0, b.0, d.0]);
                        for &j in &idx[start[cell] as usize..start[cell + 1] as usize] {
                            let j = j as usize;
                            if j > i && sep(i, j, shift) < cut {
                                found.push((i, j));
                            }
                        }
                    }
                }
            }
        }
        found.sort_unstable();
        let mut brute = Vec::new();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let mut d = [0, 1, 2].map(|k| x[i][k] - x[j][k]);
                for k in 0..3 {
                    if periodic[k] {
                        d[k] -= len[k] * (d[k] / len[k]).round();
                    }
                }
                if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() < cut {
                    brute.push((i, j));
                }
            }
        }
        assert!(brute.len() > 100, "{} pairs: too few to test", brute.len());
        assert_eq!(found, brute);
        // the wrap counts: one cell below the first is the last, one period down
        assert_eq!(g.axis_neighbour(0, 0, -1, true), Some((4, -1)));
        assert_eq!(g.axis_neighbour(0, 4, 1, true), Some((0, 1)));
        assert_eq!(g.axis_neighbour(1, 0, -1, false), None);
        assert_eq!(g.axis_neighbour(1, 3, 0, false), Some((3, 0)));
    }
}
