//! Tests of `fusemap_sim::radar::scatterers` (src/radar/scatterers.rs).

use fusemap_sim::radar::scatterers::*;
use nalgebra::{Point3, Vector3};

#[test]
fn rough_surfaces_fade_more_slowly_with_incidence_than_smooth_ones() {
    let base = Scatterer {
        position: Point3::origin(),
        normal: Vector3::x(),
        rcs: 1.0,
        slope: 0.0,
        phase: 0.0,
        velocity: Vector3::zeros(),
        material: 1,
        boresight: None,
    };
    let smooth = Scatterer {
        slope: slope(0.0, 3.9e-3),
        ..base
    };
    let rough = Scatterer {
        slope: slope(1e-3, 3.9e-3),
        ..base
    };
    let at = |s: &Scatterer, deg: f64| {
        let a = f64::to_radians(deg);
        s.rcs_towards(&Point3::new(a.cos(), a.sin(), 0.0))
    };
    let fall = |s: &Scatterer| at(s, 30.0) / at(s, 0.0);
    assert!(
        fall(&rough) > 10.0 * fall(&smooth),
        "{} vs {}",
        fall(&rough),
        fall(&smooth)
    );
    // A 5 cm trihedral at 77 GHz: 4 pi (0.05)^4 / (3 (3.893 mm)^2) = 1.73 m^2.
    assert!((trihedral_rcs(0.05, 3.893e-3) - 1.727).abs() < 0.01);
}
