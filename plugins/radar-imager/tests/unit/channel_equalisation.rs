//! Tests of `fusemap_radar_imager::channel_equalisation` (src/channel_equalisation.rs).

use fusemap_radar_imager::channel_equalisation::*;

#[test]
fn the_cascade_weighs_each_of_its_134_places_once() {
    let array = fusemap_core::radar_arrays::mmwcas();
    let v = array.virtual_channels();
    let w = equalisation_weights(&v, 1e-5);
    let total: f32 = w.iter().sum();
    assert!((total - 134.0).abs() < 1e-3, "{total}");
    assert!(w.iter().any(|&x| x < 1.0) && w.contains(&1.0));
}
