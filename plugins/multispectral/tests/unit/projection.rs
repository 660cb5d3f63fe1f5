//! Tests of `fusemap_multispectral::projection` (src/projection.rs).

use fusemap_core::MapPoint;
use fusemap_core::camera::CameraModel;
use fusemap_core::plugin::MaterialImage;
use fusemap_core::visibility::Visibility;
use fusemap_core::{MapPoints, Pose};
use fusemap_multispectral::projection::*;

#[test]
fn seen_points_take_their_pixel_and_sizes_must_agree() {
    let camera = CameraModel {
        width: 4,
        height: 3,
        fx: 4.0,
        fy: 4.0,
        cx: 2.0,
        cy: 1.5,
        distortion: [0.0; 5],
    };
    let mut points =
        MapPoints::from_positions(vec![[0.0, 0.0, 2.0], [0.0, 0.0, 5.0], [9.0, 0.0, 1.0]], "t")
            .unwrap();
    let labels = MaterialImage {
        width: 4,
        height: 3,
        labels: (0..12).collect(),
        confidence: vec![0.5; 12],
    };
    let label = |points: &mut MapPoints, labels: &MaterialImage| {
        label_points(
            points,
            &Pose::identity(),
            &camera,
            labels,
            Visibility::default(),
            MAX_INCIDENCE_DEG,
        )
    };
    let stats = label(&mut points, &labels).unwrap();
    assert_eq!((stats.labelled, stats.occluded, stats.outside), (1, 1, 1));
    // (0, 0, 2) projects to pixel (2, 1).
    assert_eq!(points.material(), &[6, 0, 0]);
    // With normals: facing the camera (labelled), and turned 80 degrees from the line of
    // sight (kept as it was), whichever way the normal points.
    let (sin, cos) = 80f32.to_radians().sin_cos();
    for (normal, want, oblique) in [
        ([0.0, 0.0, -1.0], 6, 0),
        ([0.0, 0.0, 1.0], 6, 0),
        ([sin, 0.0, -cos], 0, 1),
        ([-sin, 0.0, cos], 0, 1),
    ] {
        let mut p = MapPoints::from_positions(Vec::new(), "t").unwrap();
        for i in 0..points.len() {
            p.push(MapPoint {
                material: 0,
                normal: Some(normal),
                ..points.get(i).unwrap()
            })
            .unwrap();
        }
        let stats = label(&mut p, &labels).unwrap();
        assert_eq!(p.material()[0], want, "{normal:?}");
        assert_eq!((stats.oblique, stats.labelled), (oblique, 1 - oblique));
    }
    let wrong = MaterialImage { width: 3, ..labels };
    assert!(label(&mut points, &wrong).is_err());
}
