//! Corner reflectors in a radar image (seed 002 section 6): the strongest local maxima of the
//! volume's magnitude, each refined below the voxel by a parabola through its neighbours
//! along each axis, `delta = (m_- - m_+) / (2 (m_- - 2 m_0 + m_+))` voxels, on the
//! magnitude in dB (near the top of a main lobe the log-magnitude of a point response is
//! close to a parabola, so the vertex sits on the true peak more closely than on the
//! linear magnitude). The image should keep the echoes' own amplitudes: an imager that
//! multiplies each voxel by its range (back projection's spreading compensation) tilts the
//! broad range lobe and moves its top outwards by centimetres.

use fusemap_core::plugin::RadarVolume;
use fusemap_core::{CoreError, Result};
use nalgebra::{Point3, Vector3};
use serde::Serialize;

/// A peak of the volume.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RadarPeak {
    /// Refined position, the volume's frame.
    pub position: Point3<f64>,
    /// Magnitude at the peak voxel, dB (20 log10).
    pub level_db: f64,
}

/// How peaks are picked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakSettings {
    /// At most this many peaks, strongest first.
    pub max_peaks: usize,
    /// Peaks more than this far below the strongest are dropped, dB.
    pub dynamic_range_db: f64,
    /// Of two peaks closer than this, only the stronger is kept, metres (past a point
    /// response's main lobe and its first sidelobes, so they are not taken for targets).
    pub separation_m: f64,
}

impl Default for PeakSettings {
    fn default() -> Self {
        PeakSettings {
            max_peaks: 16,
            dynamic_range_db: 30.0,
            separation_m: 0.1,
        }
    }
}

/// The strongest local maxima of `volume` (over their 26 neighbours; voxels on the grid's
/// border are not peaks), refined below the voxel.
pub fn radar_peaks(volume: &RadarVolume, settings: &PeakSettings) -> Result<Vec<RadarPeak>> {
    let g = volume.grid;
    let [nx, ny, nz] = g.dims;
    if nx < 3 || ny < 3 || nz < 3 {
        return Err(CoreError::invalid(
            "radar peaks",
            format!("a {nx} x {ny} x {nz} grid has no interior voxel"),
        ));
    }
    if volume
        .data()
        .iter()
        .any(|v| !(v.re.is_finite() && v.im.is_finite()))
    {
        return Err(CoreError::invalid(
            "radar peaks",
            "the volume holds NaN or infinite values",
        ));
    }
    let db: Vec<f64> = volume
        .data()
        .iter()
        .map(|v| 20.0 * f64::from(v.norm()).max(1e-30).log10())
        .collect();
    let at = |i: usize, j: usize, k: usize| db[(k * ny + j) * nx + i];
    let mut found = Vec::new();
    for k in 1..nz - 1 {
        for j in 1..ny - 1 {
            for i in 1..nx - 1 {
                let v = at(i, j, k);
                let top = (0..27).filter(|&n| n != 13).all(|n| {
                    let (di, dj, dk) = (n % 3, n / 3 % 3, n / 9);
                    at(i + di - 1, j + dj - 1, k + dk - 1) < v
                });
                if top {
                    let vertex = |m: f64, p: f64| {
                        let curve = m - 2.0 * v + p;
                        if curve < 0.0 {
                            0.5 * (m - p) / curve
                        } else {
                            0.0
                        }
                    };
                    let offset = Vector3::new(
                        vertex(at(i - 1, j, k), at(i + 1, j, k)),
                        vertex(at(i, j - 1, k), at(i, j + 1, k)),
                        vertex(at(i, j, k - 1), at(i, j, k + 1)),
                    );
                    found.push(RadarPeak {
                        position: g.centre(i, j, k) + offset * g.voxel,
                        level_db: v,
                    });
                }
            }
        }
    }
    found.sort_by(|a, b| b.level_db.total_cmp(&a.level_db));
    let floor = found.first().map_or(0.0, |p| p.level_db) - settings.dynamic_range_db;
    let mut kept: Vec<RadarPeak> = Vec::new();
    for p in found.into_iter().take_while(|p| p.level_db >= floor) {
        if kept.len() == settings.max_peaks {
            break;
        }
        if kept
            .iter()
            .all(|q| (q.position - p.position).norm() >= settings.separation_m)
        {
            kept.push(p);
        }
    }
    Ok(kept)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fusemap_core::plugin::VoxelGrid;
    use num_complex::Complex32;

    /// A volume of Gaussian blobs `(centre, amplitude, width)`.
    fn blobs(grid: VoxelGrid, blobs: &[(Point3<f64>, f64, f64)]) -> RadarVolume {
        let [nx, ny, nz] = grid.dims;
        let data = (0..nx * ny * nz)
            .map(|n| {
                let p = grid.centre(n % nx, n / nx % ny, n / (nx * ny));
                let v: f64 = blobs
                    .iter()
                    .map(|(c, a, w)| a * (-(p - c).norm_squared() / (2.0 * w * w)).exp())
                    .sum();
                Complex32::new(v as f32 + 1e-6, 0.0)
            })
            .collect();
        RadarVolume::new(grid, data).unwrap()
    }

    #[test]
    fn peaks_are_found_strongest_first_and_refined_below_the_voxel() {
        let grid = VoxelGrid {
            origin: Point3::new(1.0, -0.3, -0.2),
            voxel: 0.01,
            dims: [40, 60, 40],
        };
        let a = Point3::new(1.2037, -0.1012, 0.0044);
        let b = Point3::new(1.3121, 0.1568, -0.0533);
        let v = blobs(grid, &[(a, 1.0, 0.02), (b, 0.5, 0.015)]);
        let p = radar_peaks(&v, &PeakSettings::default()).unwrap();
        assert_eq!(p.len(), 2);
        // A Gaussian's log is a parabola: the vertex is exact up to float rounding.
        assert!((p[0].position - a).norm() < 1e-4, "{:?}", p[0]);
        assert!((p[1].position - b).norm() < 1e-4, "{:?}", p[1]);
        assert!((p[0].level_db - p[1].level_db - 6.0).abs() < 0.5);
    }

    #[test]
    fn weak_and_crowded_peaks_are_dropped_and_bad_volumes_refused() {
        let grid = VoxelGrid {
            origin: Point3::origin(),
            voxel: 0.01,
            dims: [30, 30, 30],
        };
        let v = blobs(
            grid,
            &[
                (Point3::new(0.1, 0.1, 0.1), 1.0, 0.01),
                // 40 dB down: below the dynamic range.
                (Point3::new(0.2, 0.2, 0.2), 0.01, 0.01),
                // 3 cm from the first: within the separation.
                (Point3::new(0.13, 0.1, 0.1), 0.5, 0.005),
            ],
        );
        let p = radar_peaks(&v, &PeakSettings::default()).unwrap();
        assert_eq!(p.len(), 1, "{p:?}");
        let flat = VoxelGrid {
            dims: [30, 30, 2],
            ..grid
        };
        let v = RadarVolume::new(flat, vec![Complex32::new(1.0, 0.0); 1800]).unwrap();
        assert!(radar_peaks(&v, &PeakSettings::default()).is_err());
        let mut data = vec![Complex32::new(1.0, 0.0); 27_000];
        data[5] = Complex32::new(f32::NAN, 0.0);
        let v = RadarVolume::new(grid, data).unwrap();
        assert!(radar_peaks(&v, &PeakSettings::default()).is_err());
    }
}
