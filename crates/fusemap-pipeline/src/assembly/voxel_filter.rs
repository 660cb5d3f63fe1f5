//! Voxel-grid filter: every occupied cube of edge `voxel` (aligned to the cloud's lowest
//! corner) becomes one point at the centroid of the points inside it, as PCL's `VoxelGrid` and
//! Open3D's `voxel_down_sample` do. Points are keyed by their integer cell `floor((p - min) /
//! voxel)`, packed into one 64-bit key (21 bits an axis), sorted by key in parallel (rayon) and
//! averaged run by run in f64, so the result does not depend on the input order.

use crate::{PipelineError, Result};
use rayon::prelude::*;

/// Cells an axis can hold in the packed key.
const AXIS_CELLS: f64 = (1u64 << 21) as f64;

/// The filtered cloud: one centroid per occupied voxel, in key order, and for each the index
/// of its first input point (to carry per-point attributes such as the station).
#[derive(Debug, Clone, PartialEq)]
pub struct Voxelised {
    pub centroids: Vec<[f32; 3]>,
    pub representative: Vec<usize>,
}

/// Filters `points` onto voxels of edge `voxel` metres. `what` names the cloud in errors.
/// Fails for a non-positive voxel, a non-finite coordinate, or a cloud so large against the
/// voxel that an axis would need more than 2^21 cells.
pub fn voxel_filter(points: &[[f32; 3]], voxel: f64, what: &str) -> Result<Voxelised> {
    if !(voxel.is_finite() && voxel > 0.0) {
        return Err(PipelineError::Invalid(format!(
            "{what}: the voxel must be a positive length, not {voxel}"
        )));
    }
    if let Some(i) = points.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
        return Err(PipelineError::Invalid(format!(
            "{what}: point {i} has a non-finite coordinate {:?}",
            points[i]
        )));
    }
    let Some(lo) = lowest_corner(points) else {
        return Ok(Voxelised {
            centroids: Vec::new(),
            representative: Vec::new(),
        });
    };
    let cell = |v: f32, axis: usize| ((f64::from(v) - lo[axis]) / voxel).floor();
    let highest = points.iter().fold([0.0f64; 3], |m, p| {
        [0, 1, 2].map(|a| m[a].max(cell(p[a], a)))
    });
    if let Some(a) = (0..3).find(|&a| highest[a] >= AXIS_CELLS) {
        return Err(PipelineError::Invalid(format!(
            "{what}: {} voxels of {voxel} m along axis {a} (at most {AXIS_CELLS}); use a larger voxel",
            highest[a] + 1.0
        )));
    }
    let mut keyed: Vec<(u64, u32)> = points
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let [x, y, z] = [0, 1, 2].map(|a| cell(p[a], a) as u64);
            ((x << 42) | (y << 21) | z, i as u32)
        })
        .collect();
    keyed.par_sort_unstable();
    let runs: Vec<&[(u64, u32)]> = keyed.chunk_by(|a, b| a.0 == b.0).collect();
    let (centroids, representative) = runs
        .par_iter()
        .map(|run| {
            let mut sum = [0.0f64; 3];
            for &(_, i) in run.iter() {
                for a in 0..3 {
                    sum[a] += f64::from(points[i as usize][a]);
                }
            }
            let n = run.len() as f64;
            (sum.map(|s| (s / n) as f32), run[0].1 as usize)
        })
        .unzip();
    Ok(Voxelised {
        centroids,
        representative,
    })
}

fn lowest_corner(points: &[[f32; 3]]) -> Option<[f64; 3]> {
    let first = points.first()?;
    Some(points.iter().fold(first.map(f64::from), |m, p| {
        [0, 1, 2].map(|a| m[a].min(f64::from(p[a])))
    }))
}
