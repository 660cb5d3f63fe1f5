//! Equalisation of overlapping virtual channels (seed 002 section 4.1): a MIMO array such as
//! the 12 TX x 16 RX cascade places several TX-RX pairs at one virtual position (192 pairs on
//! 134 places), and a scan adds more where positions overlap. Summed as they are, the
//! coincident pairs weigh their place several times, an uneven taper across the aperture; the
//! weight `1 / W` of each pair, `W` the pairs sharing its place, makes every place count once,
//! as the range-migration path's averaging on its aperture grid does.

use nalgebra::Point3;
use std::collections::HashMap;

/// `1 / W` for each virtual element, `W` the elements within the same `tol`-sized cell (the
/// places are snapped to a lattice of `tol`; exact duplicates always share a cell).
pub fn equalisation_weights(elements: &[Point3<f64>], tol: f64) -> Vec<f32> {
    let key = |p: &Point3<f64>| [p.x, p.y, p.z].map(|c| (c / tol).round() as i64);
    let mut count: HashMap<[i64; 3], u32> = HashMap::with_capacity(elements.len());
    for p in elements {
        *count.entry(key(p)).or_default() += 1;
    }
    elements
        .iter()
        .map(|p| 1.0 / count[&key(p)] as f32)
        .collect()
}
