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
