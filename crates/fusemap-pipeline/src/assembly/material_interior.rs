//! Which labelled points lie inside their material rather than near its edge. A radar
//! resolution cell that straddles two materials measures neither: the brighter one's glint
//! and sidelobes spill across the boundary, and the camera's labels themselves blur there. The
//! scattering curves take their samples from the interiors only (seed 002 section 7.1 reads its
//! curves off one 80 x 80 cm patch of each material for the same reason).

use super::neighbours::Neighbours;
use crate::Result;
use rayon::prelude::*;
use std::collections::{BTreeSet, HashMap, HashSet};

/// The labelled points of one `guard`-sized cube: all of one material, or of several.
#[derive(Clone, Copy, PartialEq)]
enum Cell {
    One(u16),
    Mixed,
}

/// The cube of edge `guard` that holds `p`.
fn cell_of(p: &[f32; 3], guard: f32) -> [i64; 3] {
    p.map(|v| (v / guard).floor() as i64)
}

/// The cells whose labelled points, and those of the 26 cells around them, are all of the
/// cell's own material: every point within `guard` of a point in such a cell lies in those 27
/// cells, so the cell's points are interior without a search.
fn pure_cells(points: &[[f32; 3]], material: &[u16], guard: f32) -> HashSet<[i64; 3]> {
    let mut cells: HashMap<[i64; 3], Cell> = HashMap::new();
    for (p, &m) in points.iter().zip(material).filter(|&(_, &m)| m != 0) {
        let cell = cells.entry(cell_of(p, guard)).or_insert(Cell::One(m));
        if *cell != Cell::One(m) {
            *cell = Cell::Mixed;
        }
    }
    let around = |c: [i64; 3]| {
        (-1..=1).flat_map(move |i| {
            (-1..=1).flat_map(move |j| (-1..=1).map(move |k| [c[0] + i, c[1] + j, c[2] + k]))
        })
    };
    cells
        .iter()
        .filter(|&(&c, &cell)| {
            cell != Cell::Mixed
                && around(c).all(|n| cells.get(&n).is_none_or(|&other| other == cell))
        })
        .map(|(&c, _)| c)
        .collect()
}

/// For each point of `points`: `true` when it has a material (not 0) and no point within
/// `guard` metres has a different one (points without a material do not count as a boundary:
/// the camera did not see them). Points in [`pure_cells`] are interior at once; the others ask
/// each other material's k-d tree for its nearest point. A dense map holds hundreds of points
/// within a 15 cm guard, which a radius search would visit one by one.
pub fn material_interior(points: &[[f32; 3]], material: &[u16], guard: f32) -> Result<Vec<bool>> {
    let pure = pure_cells(points, material, guard);
    let ids: BTreeSet<u16> = material.iter().copied().filter(|&m| m != 0).collect();
    let own: Vec<(u16, Vec<[f32; 3]>)> = ids
        .into_iter()
        .map(|m| {
            let of_m = points.iter().zip(material).filter(|&(_, &k)| k == m);
            (m, of_m.map(|(p, _)| *p).collect())
        })
        .collect();
    let trees = own
        .iter()
        .map(|(m, pts)| {
            Ok((
                *m,
                Neighbours::new(pts, &format!("the points of material {m}"))?,
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(points
        .par_iter()
        .zip(material)
        .map(|(p, &m)| {
            m != 0
                && (pure.contains(&cell_of(p, guard))
                    || trees.iter().filter(|(k, _)| *k != m).all(|(_, tree)| {
                        tree.nearest(p, 1)
                            .first()
                            .is_none_or(|&(_, d2)| d2 > guard * guard)
                    }))
        })
        .collect())
}
