//! Tests of `fusemap_sim::radar_material` (src/radar_material.rs).

use fusemap_sim::radar_material::*;

#[test]
fn reflectance_matches_hand_values() {
    // Concrete at 77 GHz: eps' = 5.24, sigma = 0.0462 * 77^0.7822 = 1.3812 S/m,
    // eps'' = 17.98 * 1.3812 / 77 = 0.3225; sqrt(eps) = 2.2902 - 0.0704j,
    // |(1 - n) / (1 + n)|^2 = 0.15415.
    let r = P2040::CONCRETE.normal_reflectance(77.0);
    assert!((r - 0.154_15).abs() < 1e-5, "{r}");
    // A conductor: sqrt(eps) ~ 1080 (1 - j), so R ~ 1 - 4 Re(n) / |n|^2 = 0.998.
    assert!((P2040::METAL.normal_reflectance(77.0) - 0.998).abs() < 5e-4);
    assert!(P2040::WOOD.normal_reflectance(77.0) < r);
}
