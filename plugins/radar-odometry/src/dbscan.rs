//! DBSCAN (Ester et al. 1996) on a grid, exact, in two or three dimensions. A point is a
//! core point when at least `min_points` points (itself included) lie within `eps` of it;
//! core points within `eps` of each other share a cluster; a point that is not core joins
//! the cluster of its nearest core point within `eps`, and is noise without one. The
//! conventions are scikit-learn's `DBSCAN(eps, min_samples)` and linfa-clustering's
//! `Dbscan::params(min_points).tolerance(eps)`, and the core points' clusters are theirs.
//!
//! The grid (Gunawan 2013; de Berg et al. 2017): cells of side `eps / sqrt(D)`, so any two
//! points of one cell are within `eps`. A cell holding `min_points` points is core throughout
//! with no distance computed, the other points count their neighbours in the few cells
//! that can reach them (stopping at `min_points`), and two core cells join when any pair of
//! their core points is within `eps` (stopping at the first). Dense clusters, where a
//! neighbour search pays for every one of thousands of neighbours of every point, cost
//! little more than sorting the points into cells. Cells are processed in parallel (rayon).

use fusemap_core::{CoreError, Result};
use rayon::prelude::*;

/// DBSCAN's two parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DbscanSettings {
    /// Neighbourhood radius, in the points' units.
    pub eps: f64,
    /// Points within `eps` (the point included) that make a core point.
    pub min_points: usize,
}

/// The cluster of each point (numbered from 0 in the order of their first points), `None`
/// for noise. Fails on a non-finite coordinate, a non-positive `eps` or `min_points` 0.
pub fn dbscan<const D: usize>(
    points: &[[f64; D]],
    s: &DbscanSettings,
) -> Result<Vec<Option<usize>>> {
    if !(s.eps.is_finite() && s.eps > 0.0) || s.min_points == 0 {
        return Err(CoreError::invalid(
            "DBSCAN",
            format!(
                "eps {} and min_points {}: eps must be positive and min_points at least 1",
                s.eps, s.min_points
            ),
        ));
    }
    if let Some(i) = points.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
        return Err(CoreError::invalid(
            "DBSCAN",
            format!("point {i} has a non-finite coordinate"),
        ));
    }
    // Cells are i64 keys offset by up to 2; coordinates beyond 2^52 cells from the origin
    // would saturate the keys and merge far-apart points into one cell.
    let reach = s.eps / (D as f64).sqrt() * 2f64.powi(52);
    if let Some(i) = points
        .iter()
        .position(|p| p.iter().any(|v| v.abs() >= reach))
    {
        return Err(CoreError::invalid(
            "DBSCAN",
            format!(
                "point {i} at {:?} lies beyond the grid's reach ({reach:.3e} in each \
                 coordinate, 2^52 cells of eps {})",
                points[i], s.eps
            ),
        ));
    }
    let grid = Grid::new(points, s.eps);
    let eps2 = s.eps * s.eps;
    let near = |a: usize, b: usize| dist2(&points[a], &points[b]) <= eps2;

    // Core points, cell by cell.
    let core: Vec<Vec<bool>> = per_cell(grid.len(), |c| {
        let members = grid.members(c);
        if members.len() >= s.min_points {
            return vec![true; members.len()];
        }
        members
            .iter()
            .map(|&p| {
                let mut count = 0;
                grid.neighbour_cells(c).any(|n| {
                    count += grid.members(n).iter().filter(|&&q| near(p, q)).count();
                    count >= s.min_points
                })
            })
            .collect()
    });
    let core_of = |c: usize| {
        grid.members(c)
            .iter()
            .zip(&core[c])
            .filter(|(_, k)| **k)
            .map(|(p, _)| *p)
    };

    // Core cells joined: each cell lists the later core cells it touches.
    let links: Vec<Vec<usize>> = per_cell(grid.len(), |c| {
        if !core[c].contains(&true) {
            return Vec::new();
        }
        grid.neighbour_cells(c)
            .filter(|&n| n > c && core[n].contains(&true))
            .filter(|&n| core_of(c).any(|p| core_of(n).any(|q| near(p, q))))
            .collect()
    });
    let mut sets = DisjointSets::new(grid.len());
    for (c, ns) in links.iter().enumerate() {
        for &n in ns {
            sets.union(c, n);
        }
    }

    // Each point's cell of clustering: its own if core, else the cell of its nearest core
    // point within eps.
    let home: Vec<Vec<Option<usize>>> = per_cell(grid.len(), |c| {
        grid.members(c)
            .iter()
            .zip(&core[c])
            .map(|(&p, &k)| {
                if k {
                    return Some(c);
                }
                grid.neighbour_cells(c)
                    .flat_map(|n| core_of(n).map(move |q| (n, q)))
                    .map(|(n, q)| (dist2(&points[p], &points[q]), n))
                    .filter(|(d, _)| *d <= eps2)
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .map(|(_, n)| n)
            })
            .collect()
    });
    let mut cell_of_point = vec![None; points.len()];
    for (c, h) in home.iter().enumerate() {
        for (&p, h) in grid.members(c).iter().zip(h) {
            cell_of_point[p] = h.map(|n| sets.find(n));
        }
    }
    let mut number = vec![None; grid.len()];
    let mut clusters = 0;
    Ok(cell_of_point
        .into_iter()
        .map(|root| {
            root.map(|r| {
                *number[r].get_or_insert_with(|| {
                    clusters += 1;
                    clusters - 1
                })
            })
        })
        .collect())
}

/// `f` of each of `n` cells, in parallel when there are enough to pay for the threads.
fn per_cell<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync + Send) -> Vec<T> {
    if n < 2048 {
        (0..n).map(f).collect()
    } else {
        (0..n).into_par_iter().map(f).collect()
    }
}

/// The squared Euclidean distance between `a` and `b`.
pub fn dist2<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The points sorted into cells of side `eps / sqrt(D)`.
struct Grid<const D: usize> {
    /// Point indices, cell after cell.
    order: Vec<usize>,
    /// Where each cell's points start in `order` (one more entry than cells).
    start: Vec<usize>,
    /// Each cell's occupied cells that can hold a point within `eps` of one of its points.
    neighbours: Vec<Vec<usize>>,
}

impl<const D: usize> Grid<D> {
    fn new(points: &[[f64; D]], eps: f64) -> Self {
        let side = eps / (D as f64).sqrt();
        let mut keyed: Vec<([i64; D], usize)> = points
            .iter()
            .enumerate()
            .map(|(i, p)| (p.map(|v| (v / side).floor() as i64), i))
            .collect();
        if points.len() < 20_000 {
            keyed.sort_unstable();
        } else {
            keyed.par_sort_unstable();
        }
        let (mut cells, mut start) = (Vec::new(), Vec::new());
        for (at, (k, _)) in keyed.iter().enumerate() {
            if cells.last() != Some(k) {
                cells.push(*k);
                start.push(at);
            }
        }
        start.push(keyed.len());
        // Cells `o` apart are nearer than eps when sum(max(|o_i| - 1, 0)^2) side^2 < eps^2,
        // that is when that sum is under D; |o_i| up to ceil(sqrt(D)). For each choice of
        // the first D - 1 offsets the last runs over an interval, and the cells there are
        // consecutive in the sorted list: one binary search finds them.
        let reach = (D as f64).sqrt().ceil() as i64;
        let span = (2 * reach + 1) as usize;
        let gap = |o: i64| (o.abs() - 1).max(0).pow(2);
        let rows: Vec<([i64; D], i64)> = (0..span.pow(D as u32 - 1))
            .filter_map(|mut n| {
                let mut o = [0; D];
                for v in &mut o[..D - 1] {
                    *v = (n % span) as i64 - reach;
                    n /= span;
                }
                let used: i64 = o[..D - 1].iter().map(|&v| gap(v)).sum();
                let last = (0..=reach)
                    .take_while(|&z| used + gap(z) < D as i64)
                    .last()?;
                Some((o, last))
            })
            .collect();
        let neighbours = per_cell(cells.len(), |c| {
            let mut near = Vec::new();
            for (o, last) in &rows {
                let lo: [i64; D] = std::array::from_fn(|i| cells[c][i] + o[i]);
                let mut hi = lo;
                hi[D - 1] += last;
                let mut lo = lo;
                lo[D - 1] -= last;
                let first = cells.partition_point(|k| *k < lo);
                near.extend((first..cells.len()).take_while(|&i| cells[i] <= hi));
            }
            near
        });
        Grid {
            order: keyed.into_iter().map(|(_, i)| i).collect(),
            start,
            neighbours,
        }
    }

    fn len(&self) -> usize {
        self.neighbours.len()
    }

    fn members(&self, c: usize) -> &[usize] {
        &self.order[self.start[c]..self.start[c + 1]]
    }

    /// The occupied cells that can hold points within eps of cell `c`'s, `c` included.
    fn neighbour_cells(&self, c: usize) -> impl Iterator<Item = usize> + '_ {
        self.neighbours[c].iter().copied()
    }
}

/// Union-find with path halving.
struct DisjointSets(Vec<usize>);

impl DisjointSets {
    fn new(n: usize) -> Self {
        DisjointSets((0..n).collect())
    }
    fn find(&mut self, mut a: usize) -> usize {
        while self.0[a] != a {
            self.0[a] = self.0[self.0[a]];
            a = self.0[a];
        }
        a
    }
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra.max(rb)] = ra.min(rb);
        }
    }
}
