//! Nearest-neighbour searches over a map cloud: a kiddo k-d tree of the points, queried for the
//! `k` nearest or for everything within a radius. The filters, the normal estimation and the
//! radar attachment share it.

use crate::{PipelineError, Result};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use std::num::NonZeroUsize;

/// A searchable cloud.
pub struct Neighbours<'a> {
    points: &'a [[f32; 3]],
    tree: ImmutableKdTree<f32, 3>,
}

impl<'a> Neighbours<'a> {
    /// Indexes `points` (which must be finite; `what` names them in errors).
    pub fn new(points: &'a [[f32; 3]], what: &str) -> Result<Self> {
        if points.len() > u32::MAX as usize {
            return Err(PipelineError::Invalid(format!(
                "{what}: {} points are more than a search index holds",
                points.len()
            )));
        }
        let tree = ImmutableKdTree::<f32, 3>::new_from_slice(points)
            .map_err(|e| PipelineError::Invalid(format!("{what}: search index: {e}")))?;
        Ok(Neighbours { points, tree })
    }

    /// The indexed points.
    pub fn points(&self) -> &'a [[f32; 3]] {
        self.points
    }

    /// The `k` nearest points to `q` (nearest first) as `(index, squared distance)`.
    pub fn nearest(&self, q: &[f32; 3], k: usize) -> Vec<(usize, f32)> {
        let Some(k) = NonZeroUsize::new(k.min(self.points.len())) else {
            return Vec::new();
        };
        self.tree
            .query(q)
            .nearest_n::<SquaredEuclidean<f32>>(k)
            .execute()
            .iter()
            .map(|n| (n.item as usize, n.distance))
            .collect()
    }

    /// Every point within `radius` of `q` as `(index, squared distance)`, in no set order.
    pub fn within(&self, q: &[f32; 3], radius: f32) -> Vec<(usize, f32)> {
        if self.points.is_empty() {
            return Vec::new();
        }
        self.tree
            .query(q)
            .within::<SquaredEuclidean<f32>>(radius * radius)
            .unsorted()
            .execute()
            .iter()
            .map(|n| (n.item as usize, n.distance))
            .collect()
    }
}
