//! Tests of `fusemap_pipeline::assembly::plane_segments` (src/assembly/plane_segments.rs).

use fusemap_pipeline::assembly::neighbours::Neighbours;
use fusemap_pipeline::assembly::normals::estimate_normals;
use fusemap_pipeline::assembly::plane_segments::*;

/// A floor and a wall meeting at a right angle, 2 cm grids: two regions, each with its
/// own plane to 1e-6, and every point in one of them but for a strip at the fold.
#[test]
fn a_floor_and_a_wall_are_two_planes() {
    let mut pts = Vec::new();
    for i in 0..50 {
        for j in 0..50 {
            let (u, v) = (i as f32 * 0.02, j as f32 * 0.02 + 0.02);
            pts.push([u, v, 0.0]);
            pts.push([u, 0.0, v]);
        }
    }
    let cloud = Neighbours::new(&pts, "corner").unwrap();
    let normals = estimate_normals(&cloud, 10, 0.0, |_| [0.5, 0.5, 0.5]);
    let regions = segment_planes(&cloud, &normals, &PlaneSettings::default());
    assert_eq!(
        regions.len(),
        2,
        "{:?}",
        regions.iter().map(|r| r.points.len()).collect::<Vec<_>>()
    );
    let mut axes: Vec<usize> = regions.iter().map(|r| r.normal.iamax()).collect();
    axes.sort_unstable();
    assert_eq!(axes, [1, 2]);
    for r in &regions {
        assert!(r.offset.abs() < 1e-6 && (r.normal.amax() - 1.0).abs() < 1e-6);
    }
    let grouped: usize = regions.iter().map(|r| r.points.len()).sum();
    assert!(grouped >= pts.len() - 150, "{grouped}");
}

/// A wall sampled every 2 cm with 2 cm of range noise (room-small's LiDAR): the PCA
/// normals of 60 neighbours scatter by degrees, the adopted plane normal is within 0.2
/// degrees of the truth at every point, on the side each point's own normal faced.
#[test]
fn points_take_their_planes_normal() {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let noise = Normal::new(0.0f32, 0.02).unwrap();
    let mut pts = Vec::new();
    for i in 0..80 {
        for j in 0..80 {
            pts.push([noise.sample(&mut rng), i as f32 * 0.02, j as f32 * 0.02]);
        }
    }
    let cloud = Neighbours::new(&pts, "wall").unwrap();
    let normals = estimate_normals(&cloud, 60, 0.0, |_| [-3.0, 0.8, 0.8]);
    let settings = PlaneSettings {
        max_angle_deg: 20.0,
        max_distance_m: 0.08,
        ..PlaneSettings::default()
    };
    let regions = segment_planes(&cloud, &normals, &settings);
    let mut n: Vec<[f32; 3]> = normals.iter().map(|n| n.normal).collect();
    let off = |n: &[f32; 3]| (-n[0]).clamp(-1.0, 1.0).acos().to_degrees();
    let worst_pca = n.iter().map(off).fold(0.0f32, f32::max);
    adopt_plane_normals(&regions, &mut n);
    let in_plane = &regions[0].points;
    assert!(in_plane.len() > pts.len() * 9 / 10, "{}", in_plane.len());
    let worst = in_plane.iter().map(|&i| off(&n[i])).fold(0.0f32, f32::max);
    assert!(
        worst < 0.2 && worst_pca > 2.0,
        "{worst} against PCA {worst_pca}"
    );
}
