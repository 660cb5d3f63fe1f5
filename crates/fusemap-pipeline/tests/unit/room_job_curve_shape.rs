//! Tests of `fusemap_pipeline::room_job::curve_shape` (src/room_job/curve_shape.rs).

use fusemap_pipeline::room_job::curve_library::LibraryCurve;
use fusemap_pipeline::room_job::curve_shape::*;

fn curve(values: &[Option<f64>]) -> LibraryCurve {
    LibraryCurve {
        name: "m".into(),
        bin_edges_rad: (0..=values.len())
            .map(|k| (5.0 * k as f64).to_radians())
            .collect(),
        intensity_db: values.to_vec(),
    }
}

/// A line of -2 dB per 5 degrees is a fall-off of -4 dB per 10 degrees; bins past the
/// limit and empty bins stay out of the fit.
#[test]
fn level_and_slope_of_a_straight_falling_curve() {
    let c = curve(&[
        Some(10.0),
        Some(8.0),
        None,
        Some(4.0),
        Some(2.0),
        Some(0.0),
        Some(50.0),
    ]);
    let s = curve_shape(&c, 30f64.to_radians());
    assert_eq!(s.normal_incidence_db, Some(10.0));
    assert_eq!(s.bins, 5);
    assert!(
        (s.falloff_db_per_10deg.unwrap() + 4.0).abs() < 1e-9,
        "{s:?}"
    );
    let short = curve_shape(&c, 10f64.to_radians());
    assert_eq!((short.bins, short.falloff_db_per_10deg), (2, None));
    assert_eq!(
        curve_shape(&curve(&[None, Some(1.0)]), 1.0).normal_incidence_db,
        None
    );
}
