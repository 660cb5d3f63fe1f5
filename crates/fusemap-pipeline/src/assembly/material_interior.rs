//! Which labelled points lie inside their material rather than near its edge. A radar
//! resolution cell that straddles two materials measures neither: the brighter one's glint
//! and sidelobes spill across the boundary, and the camera's labels themselves blur there. The
//! scattering curves take their samples from the interiors only (seed 002 section 7.1 reads its
//! curves off one 80 x 80 cm patch of each material for the same reason).

use super::neighbours::Neighbours;
use rayon::prelude::*;

/// For each point of `cloud`: `true` when it has a material (not 0) and no point within
/// `guard` metres has a different one (points without a material do not count as a boundary:
/// the camera did not see them).
pub fn material_interior(cloud: &Neighbours, material: &[u16], guard: f32) -> Vec<bool> {
    cloud
        .points()
        .par_iter()
        .zip(material)
        .map(|(p, &m)| {
            m != 0
                && cloud
                    .within(p, guard)
                    .iter()
                    .all(|&(j, _)| material[j] == m || material[j] == 0)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2 cm row: metal up to x = 0.4, cement after, one unlabelled point in the cement. With
    /// a 10 cm guard the five points either side of the boundary are out, the unlabelled one
    /// is out, and its neighbours stay in.
    #[test]
    fn points_near_another_material_are_left_out() {
        let pts: Vec<[f32; 3]> = (0..40).map(|i| [i as f32 * 0.02, 0.0, 0.0]).collect();
        let mut material: Vec<u16> = (0..40).map(|i| if i <= 20 { 4 } else { 1 }).collect();
        material[32] = 0;
        let cloud = Neighbours::new(&pts, "row").unwrap();
        let inside = material_interior(&cloud, &material, 0.101);
        let out: Vec<usize> = (0..40).filter(|&i| !inside[i]).collect();
        assert_eq!(out, [16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 32]);
    }
}
