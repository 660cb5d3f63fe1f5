//! Nearest-neighbour queries that skip the tree while the query point moves little, for the
//! ICP loops that ask for each source point's nearest target point at every iteration.
//!
//! A query keeps the point's [`CANDIDATES`] nearest target points and `b`, the distance to the
//! farthest of them. When the point has since moved by `m`, no target point outside the
//! candidates can be nearer than `b - m` (triangle inequality), so while the nearest candidate
//! lies within `b - m` it is the nearest of all, and while both it and `b - m` lie beyond the
//! pair distance nothing pairs. Only otherwise is the tree asked again. Once the motion
//! settles most points skip their query, and the answers are exactly a full search's.

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::Point;

/// Nearest target points remembered per source point: fewer make each query cheaper, more let
/// a point skip more of them (with the accelerated steps on the Open3D benchmark's scans: 4
/// took 0.47-0.55 s, 8 took 0.54 s, 2 and 3 were slower).
pub const CANDIDATES: usize = 4;

/// A point's nearest target points at its last tree query (`count` of them), the distance to
/// the farthest of them then, and where the point was.
#[derive(Debug, Clone, Copy)]
pub struct Memory<const D: usize> {
    items: [u32; CANDIDATES],
    count: usize,
    bound: f64,
    /// Where the point was at that query.
    pub at: Point<f64, D>,
}

/// The index of the target point nearest `q` and its squared distance, when it lies within
/// `max_d`. `target(i)` is the target point `i` of `tree`, which holds `len` points;
/// `memory` is this query point's last answer, used when it still decides and refreshed
/// when it does not.
pub fn nearest_within<const D: usize>(
    tree: &ImmutableKdTree<f64, D>,
    len: usize,
    target: impl Fn(usize) -> Point<f64, D>,
    q: &Point<f64, D>,
    max_d: f64,
    memory: &mut Option<Memory<D>>,
) -> Option<(usize, f64)> {
    // `Some(Some(..))`: the candidates decide the nearest; `Some(None)`: they decide that
    // nothing is within `max_d`; `None`: ask the tree.
    let known = memory.as_ref().and_then(|m| {
        let (item, squared) = m.items[..m.count]
            .iter()
            .map(|&i| (i as usize, (q - target(i as usize)).norm_squared()))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        let (nearest, others) = (squared.sqrt(), m.bound - (q - m.at).norm());
        if nearest <= others {
            Some(Some((item, squared)))
        } else if nearest.min(others) > max_d {
            Some(None)
        } else {
            None
        }
    });
    let (item, squared) = match known {
        Some(decided) => decided?,
        None => {
            let k = std::num::NonZero::new(CANDIDATES.min(len))?;
            let coords: [f64; D] = std::array::from_fn(|i| q[i]);
            let found = tree
                .query(&coords)
                .nearest_n::<SquaredEuclidean<f64>>(k)
                .execute();
            let first = found.first()?;
            let mut items = [0u32; CANDIDATES];
            for (slot, f) in items.iter_mut().zip(&found) {
                *slot = f.item;
            }
            // With every target point among the candidates nothing else can be nearer.
            let bound = if found.len() == len {
                f64::INFINITY
            } else {
                found.last().map_or(0.0, |f| f.distance.sqrt())
            };
            *memory = Some(Memory {
                items,
                count: found.len(),
                bound,
                at: *q,
            });
            (first.item as usize, first.distance)
        }
    };
    (squared <= max_d * max_d).then_some((item, squared))
}
