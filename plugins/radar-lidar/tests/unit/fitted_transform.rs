//! Tests of `fusemap_radar_lidar::fitted_transform` (src/fitted_transform.rs).

use fusemap_radar_lidar::fitted_transform::*;
use fusemap_radar_lidar::mapping::Model;
use nalgebra::{Rotation3, Vector2, Vector3};

/// A known 3-D similarity comes back as its 4 x 4 matrix, exactly for noiseless pairs;
/// the affine fit gives the same matrix and the spline's affine part too, with no bending.
#[test]
fn a_known_similarity_comes_back_as_its_matrix() {
    let r = Rotation3::from_euler_angles(0.1, -0.2, 0.3);
    let t = Vector3::new(0.5, -1.0, 2.0);
    let x: Vec<Vector3<f64>> = (0..20)
        .map(|i| {
            let f = i as f64;
            Vector3::new(f.sin() * 2.0, (f * 0.7).cos(), 0.1 * f - 1.0)
        })
        .collect();
    let y: Vec<Vector3<f64>> = x.iter().map(|v| r * v * 1.05 + t).collect();
    for model in [Model::Similarity, Model::Affine, Model::Tps(1.0)] {
        let f = FittedTransform::fit(model, &x, &y).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (f.matrix_4x4[i][j] - 1.05 * r[(i, j)]).abs() < 1e-6,
                    "{f:?}"
                );
            }
            assert!((f.matrix_4x4[i][3] - t[i]).abs() < 1e-6, "{f:?}");
        }
        assert_eq!(f.matrix_4x4[3], [0.0, 0.0, 0.0, 1.0]);
        assert!(f.rms_on_fitted_pairs_m < 1e-6, "{f:?}");
        assert!(f.bending_rms_m.is_none_or(|b| b < 1e-6), "{f:?}");
    }
    let s = FittedTransform::fit(Model::Similarity, &x, &y).unwrap();
    assert!((s.scale.unwrap() - 1.05).abs() < 1e-9);
}

/// 2-D pairs fill the x-y block; z passes through. A spline fitted on a bent map bends.
#[test]
fn two_dimensional_maps_fill_the_xy_block() {
    let x: Vec<Vector2<f64>> = (0..40)
        .map(|i| Vector2::new((i % 8) as f64 * 0.3, (i / 8) as f64 * 0.4))
        .collect();
    let y: Vec<Vector2<f64>> = x
        .iter()
        .map(|v| Vector2::new(v.x + 0.2, v.y - 0.1 + 0.05 * (3.0 * v.x).sin()))
        .collect();
    let f = FittedTransform::fit(Model::Affine, &x, &y).unwrap();
    assert_eq!(f.matrix_4x4[2], [0.0, 0.0, 1.0, 0.0]);
    assert!((f.matrix_4x4[0][3] - 0.2).abs() < 0.05, "{f:?}");
    let spline = FittedTransform::fit(Model::Tps(0.99), &x, &y).unwrap();
    assert!(spline.bending_rms_m.unwrap() > 0.01, "{spline:?}");
    assert!(spline.rms_on_fitted_pairs_m < f.rms_on_fitted_pairs_m);
    assert!(FittedTransform::fit(Model::Tps(1.5), &x, &y).is_err());
}
