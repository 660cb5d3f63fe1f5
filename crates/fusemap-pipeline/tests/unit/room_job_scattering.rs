//! Tests of `fusemap_pipeline::room_job::scattering` (src/room_job/scattering.rs).

use fusemap_pipeline::room_job::radar_layer::Sample;
use fusemap_pipeline::room_job::scattering::*;

#[test]
fn samples_average_per_material_and_bin() {
    let s = |point, deg: f64, intensity| Sample {
        point,
        incidence: deg.to_radians(),
        intensity,
    };
    let samples = [
        s(0, 2.0, 1.0),
        s(1, 4.0, 3.0),
        s(2, 40.0, 5.0),
        s(3, 1.0, 9.0),
        s(4, 3.0, 100.0),
    ];
    let interior = [true, true, true, true, false];
    let curves = scattering_curves(&samples, &[4, 4, 4, 0, 4], &interior, 10.0).unwrap();
    assert_eq!(curves.len(), 1);
    let c = &curves[0];
    assert_eq!((c.material, c.count[0], c.count[4]), (4, 2, 1));
    assert_eq!((c.mean_intensity[0], c.mean_intensity[4]), (2.0, 5.0));
    assert!(c.mean_intensity[1].is_nan());
    assert_eq!(bin_edges(5.0).len(), 19);
}
