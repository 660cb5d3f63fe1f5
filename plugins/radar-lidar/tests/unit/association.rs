//! Tests of `fusemap_radar_lidar::association` (src/association.rs).

use fusemap_core::Pose;
use fusemap_radar_lidar::association::*;
use nalgebra::Point3;
use nalgebra::Vector3;

/// seed 002 Fig. 14's layout: two reflectors on a wall, two 30 cm nearer, in the LiDAR
/// frame; the radar 20 cm below, turned by a few degrees.
fn layout() -> (Vec<Point3<f64>>, Pose) {
    let lidar = vec![
        Point3::new(1.54, -0.3, 0.0),
        Point3::new(1.54, 0.3, 0.0),
        Point3::new(1.24, -0.15, -0.3),
        Point3::new(1.24, 0.15, -0.3),
    ];
    let t = Pose::new(
        Vector3::new(0.01, -0.02, -0.2),
        Vector3::new(0.01, -0.02, 0.03),
    );
    (lidar, t)
}

#[test]
fn shuffled_peaks_with_clutter_are_paired_and_the_transform_recovered() {
    let (lidar, t) = layout();
    let to_radar = t.inverse();
    // Radar peaks: the four reflectors out of order, plus two clutter peaks.
    let mut radar: Vec<Point3<f64>> = [2, 0, 3, 1].iter().map(|&i| to_radar * lidar[i]).collect();
    radar.push(Point3::new(1.5, 0.02, 0.21));
    radar.push(Point3::new(2.1, -0.4, 0.0));
    let guess = Pose::new(Vector3::new(0.0, 0.0, -0.25), Vector3::zeros());
    let a = associate(
        &lidar,
        &radar,
        Some(&guess),
        &AssociationSettings::default(),
    )
    .unwrap();
    assert_eq!(a.pairs, vec![(0, 1), (1, 3), (2, 0), (3, 2)]);
    assert!(a.rms_m < 1e-9);
    assert!((a.transform.translation.vector - t.translation.vector).norm() < 1e-9);
    assert!(a.transform.rotation.angle_to(&t.rotation) < 1e-9);
}

#[test]
fn a_symmetric_layout_needs_a_guess_and_too_few_reflectors_are_refused() {
    let (lidar, t) = layout();
    let radar: Vec<Point3<f64>> = lidar.iter().map(|p| t.inverse() * p).collect();
    let e = associate(&lidar, &radar, None, &AssociationSettings::default()).unwrap_err();
    assert!(e.to_string().contains("symmetric"), "{e}");
    let e = associate(&lidar[..2], &radar, None, &AssociationSettings::default()).unwrap_err();
    assert!(e.to_string().contains("at least 3"), "{e}");
    // Distances that disagree: no consistent triple.
    let far: Vec<Point3<f64>> = radar.iter().map(|p| Point3::from(p.coords * 1.5)).collect();
    let e = associate(&lidar, &far, None, &AssociationSettings::default()).unwrap_err();
    assert!(e.to_string().contains("keep their distances"), "{e}");
}
