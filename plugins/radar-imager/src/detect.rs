//! From a volume to points: local maxima that pass a CFAR test (cell averaging or ordered
//! statistic) or a dynamic threshold below the strongest voxel, refined to sub-voxel positions,
//! with their intensity in linear power and dB.
//!
//! CFAR compares a candidate's power `|v|^2` with `alpha` times the noise estimated from the
//! training cells of a cube around it (outside a guard cube): their mean (CA) or their `k`-th
//! smallest (OS, `k = 3/4` of them). For CA with `n` training cells and false-alarm rate `P_fa`
//! on exponentially distributed noise power, `alpha = n (P_fa^(-1/n) - 1)`. Sub-voxel positions
//! come from a parabola through the log magnitudes along each axis.

use fusemap_core::plugin::RadarVolume;
use fusemap_core::{AttributeColumn, CoreError, PointCloud, Result};

/// How a candidate is accepted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Threshold {
    CellAveraging {
        guard: usize,
        train: usize,
        pfa: f64,
    },
    OrderedStatistic {
        guard: usize,
        train: usize,
        scale_db: f64,
    },
    /// Within this many dB of the strongest voxel.
    Dynamic { below_peak_db: f64 },
}

impl Default for Threshold {
    fn default() -> Self {
        Threshold::CellAveraging {
            guard: 2,
            train: 3,
            pfa: 1e-4,
        }
    }
}

/// Detections of a volume as a cloud in the volume's frame, columns `intensity` (linear power)
/// and `intensity_db`, strongest first; at most `max_points`.
pub fn detect(volume: &RadarVolume, threshold: Threshold, max_points: usize) -> Result<PointCloud> {
    let g = volume.grid;
    let [nx, ny, nz] = g.dims;
    let power: Vec<f32> = volume.data().iter().map(|v| v.norm_sqr()).collect();
    if power.iter().any(|p| !p.is_finite()) {
        return Err(CoreError::invalid(
            "radar volume",
            "holds non-finite values",
        ));
    }
    let peak = power.iter().cloned().fold(0.0f32, f32::max);
    let at = |i: isize, j: isize, k: isize| -> Option<f32> {
        (i >= 0 && j >= 0 && k >= 0 && (i as usize) < nx && (j as usize) < ny && (k as usize) < nz)
            .then(|| power[((k as usize) * ny + j as usize) * nx + i as usize])
    };
    let mut found: Vec<(f32, [f32; 3])> = Vec::new();
    for k in 0..nz as isize {
        for j in 0..ny as isize {
            for i in 0..nx as isize {
                let p = at(i, j, k).unwrap_or(0.0);
                if p <= 0.0 {
                    continue;
                }
                let mut is_max = true;
                'n: for dk in -1..=1 {
                    for dj in -1..=1 {
                        for di in -1..=1 {
                            if (di, dj, dk) != (0, 0, 0)
                                && at(i + di, j + dj, k + dk).is_some_and(|q| q > p)
                            {
                                is_max = false;
                                break 'n;
                            }
                        }
                    }
                }
                if !is_max || !passes(&at, [i, j, k], p, peak, threshold, [nx, ny, nz]) {
                    continue;
                }
                let mut pos = [0f32; 3];
                let c = g.centre(i as usize, j as usize, k as usize);
                for a in 0..3 {
                    let mut o = [0isize; 3];
                    o[a] = 1;
                    let (l, r) = (
                        at(i - o[0], j - o[1], k - o[2]),
                        at(i + o[0], j + o[1], k + o[2]),
                    );
                    let d = match (l, r) {
                        (Some(l), Some(r)) if l > 0.0 && r > 0.0 => {
                            let (l, m, r) =
                                (f64::from(l).ln(), f64::from(p).ln(), f64::from(r).ln());
                            let den = l - 2.0 * m + r;
                            if den < 0.0 {
                                (0.5 * (l - r) / den).clamp(-0.5, 0.5)
                            } else {
                                0.0
                            }
                        }
                        _ => 0.0,
                    };
                    pos[a] = (c[a] + d * g.voxel) as f32;
                }
                found.push((p, pos));
            }
        }
    }
    found.sort_by(|a, b| b.0.total_cmp(&a.0));
    found.truncate(max_points);
    let positions = found.iter().map(|f| f.1).collect();
    let intensity: Vec<f32> = found.iter().map(|f| f.0).collect();
    let db = intensity
        .iter()
        .map(|p| 10.0 * p.max(1e-30).log10())
        .collect();
    PointCloud::new(positions, "radar", 0)
        .with_column("intensity", AttributeColumn::F32(intensity))?
        .with_column("intensity_db", AttributeColumn::F32(db))
}

fn passes(
    at: &impl Fn(isize, isize, isize) -> Option<f32>,
    c: [isize; 3],
    p: f32,
    peak: f32,
    threshold: Threshold,
    dims: [usize; 3],
) -> bool {
    let (guard, train) = match threshold {
        Threshold::Dynamic { below_peak_db } => {
            return 10.0 * (peak / p).log10() <= below_peak_db as f32;
        }
        Threshold::CellAveraging { guard, train, .. }
        | Threshold::OrderedStatistic { guard, train, .. } => (guard as isize, train as isize),
    };
    let reach = guard + train;
    // Axes of one sample (a single slice) take no training cells.
    let span = |a: usize| if dims[a] > 1 { reach } else { 0 };
    let mut cells = Vec::new();
    for dk in -span(2)..=span(2) {
        for dj in -span(1)..=span(1) {
            for di in -span(0)..=span(0) {
                if di.abs().max(dj.abs()).max(dk.abs()) <= guard {
                    continue;
                }
                if let Some(q) = at(c[0] + di, c[1] + dj, c[2] + dk) {
                    cells.push(q);
                }
            }
        }
    }
    if cells.is_empty() {
        return false;
    }
    let n = cells.len() as f64;
    let noise_times_alpha = match threshold {
        Threshold::CellAveraging { pfa, .. } => {
            let mean = cells.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
            mean * n * (pfa.powf(-1.0 / n) - 1.0)
        }
        Threshold::OrderedStatistic { scale_db, .. } => {
            let k = ((0.75 * n) as usize).min(cells.len() - 1);
            cells.select_nth_unstable_by(k, f32::total_cmp);
            f64::from(cells[k]) * 10f64.powf(scale_db / 10.0)
        }
        Threshold::Dynamic { .. } => 0.0,
    };
    f64::from(p) > noise_times_alpha
}

#[cfg(test)]
mod tests {
    use super::*;
    use fusemap_core::plugin::VoxelGrid;
    use nalgebra::Point3;
    use num_complex::Complex32;

    #[test]
    fn a_blob_in_noise_is_found_at_its_sub_voxel_centre() {
        let grid = VoxelGrid {
            origin: Point3::origin(),
            voxel: 0.01,
            dims: [30, 30, 5],
        };
        let centre = Point3::new(0.1234, 0.2043, 0.02);
        let mut seed = 1u32;
        let data = (0..30 * 30 * 5)
            .map(|n| {
                let p = grid.centre(n % 30, (n / 30) % 30, n / 900);
                seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let noise = (seed >> 8) as f32 / (1 << 24) as f32 * 0.1;
                let blob = (-(p - centre).norm_squared() / (2.0 * 0.01f64.powi(2))).exp() as f32;
                Complex32::new(blob * 10.0 + noise, 0.0)
            })
            .collect();
        let v = RadarVolume::new(grid, data).unwrap();
        for t in [
            Threshold::default(),
            Threshold::OrderedStatistic {
                guard: 2,
                train: 3,
                scale_db: 13.0,
            },
            Threshold::Dynamic {
                below_peak_db: 20.0,
            },
        ] {
            let cloud = detect(&v, t, 10).unwrap();
            assert_eq!(cloud.len(), 1, "{t:?}");
            let p = cloud.positions()[0];
            let d = Point3::new(p[0] as f64, p[1] as f64, p[2] as f64) - centre;
            assert!(d.norm() < 0.002, "{t:?}: {d:?}");
        }
    }
}
