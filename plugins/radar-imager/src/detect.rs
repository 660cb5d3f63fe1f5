//! From a volume to points: the CFAR peaks of its power ([`crate::cfar`]) at their sub-voxel
//! positions, with their intensity in linear power and dB.

use crate::cfar::{Threshold, find_peaks};
use fusemap_core::plugin::RadarVolume;
use fusemap_core::{AttributeColumn, PointCloud, Result};

/// Detections of a volume as a cloud in the volume's frame, columns `intensity` (linear power)
/// and `intensity_db`, strongest first; at most `max_points`.
pub fn detect(volume: &RadarVolume, threshold: Threshold, max_points: usize) -> Result<PointCloud> {
    let g = volume.grid;
    let power: Vec<f32> = volume.data().iter().map(|v| v.norm_sqr()).collect();
    let mut found = find_peaks(&power, g.dims, threshold)?;
    found.truncate(max_points);
    let positions = found
        .iter()
        .map(|f| std::array::from_fn(|a| (g.origin[a] + f.index[a] * g.voxel) as f32))
        .collect();
    let intensity: Vec<f32> = found.iter().map(|f| f.power).collect();
    let db = intensity
        .iter()
        .map(|p| 10.0 * p.max(1e-30).log10())
        .collect();
    PointCloud::new(positions, "radar", 0)
        .with_column("intensity", AttributeColumn::F32(intensity))?
        .with_column("intensity_db", AttributeColumn::F32(db))
}
