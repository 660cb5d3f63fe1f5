//! Tests of `fusemap_lidar_camera::refine_quality` (src/refine_quality.rs).

use fusemap_lidar_camera::refine_quality::*;
use nalgebra::{DMatrix, DVector};

/// Residuals `r_i = a_i . p + noise` with known rows: the deviations are those of linear
/// least squares, and an axis no row touches is singular.
#[test]
fn deviations_are_those_of_linear_least_squares() {
    let rows: Vec<[f64; 6]> = (0..40)
        .map(|i| {
            let t = f64::from(i);
            [
                1.0,
                (t * 0.3).sin(),
                (t * 0.7).cos(),
                (t * 0.05).cos(),
                t * 0.01,
                2.0 + (t * 0.2).sin(),
            ]
        })
        .collect();
    let j = DMatrix::from_fn(40, 6, |i, k| rows[i][k]);
    let r = DVector::from_fn(40, |i, _| if i % 2 == 0 { 0.01 } else { -0.01 });
    let u = uncertainty(&j, &r, false).unwrap();
    let c = (j.transpose() * &j).try_inverse().unwrap() * (r.norm_squared() / 34.0);
    assert!((u.translation_m[1] - c[(4, 4)].sqrt()).abs() < 1e-12);
    assert!((u.rotation_deg[0] - c[(0, 0)].sqrt().to_degrees()).abs() < 1e-9);
    assert!(u.outline_deg.is_none());
    // Column 3 a multiple of column 0: translation x and rotation x trade off exactly,
    // so both are unfixed and the others keep finite deviations.
    let degenerate = DMatrix::from_fn(
        40,
        6,
        |i, k| {
            if k == 3 { 0.5 * rows[i][0] } else { rows[i][k] }
        },
    );
    let u = uncertainty(&degenerate, &r, false).unwrap();
    assert!(u.rotation_deg[0].is_infinite() && u.translation_m[0].is_infinite());
    assert!(u.rotation_deg[1].is_finite() && u.translation_m[2].is_finite());
    assert_eq!(unobservable(Some(&u), 3.0, 0.1).len(), 2);
    assert_eq!(unobservable(None, 3.0, 0.1).len(), 6);
}

#[test]
fn only_axes_looser_than_the_start_are_named() {
    let u = Uncertainty {
        rotation_deg: [0.05, 0.1, 4.0],
        translation_m: [0.01, 0.2, f64::NAN],
        outline_deg: None,
    };
    let names = unobservable(Some(&u), 3.0, 0.1);
    assert_eq!(names.len(), 3, "{names:?}");
    assert!(names[0].starts_with("rotation about z"));
    assert!(names[1].starts_with("translation along y"));
    assert!(names[2].starts_with("translation along z"));
}
