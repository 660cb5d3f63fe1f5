//! Tests of `fusemap_sim::geometry` (src/geometry.rs).

use fusemap_sim::geometry::*;
use nalgebra::Vector3;

#[test]
fn reflector_axes_are_orthonormal_and_open_along_facing() {
    let f = Vector3::new(-1.0, 0.2, 0.1);
    let a = reflector_axes(f);
    for i in 0..3 {
        assert!((a[i].norm() - 1.0).abs() < 1e-12);
        assert!(a[i].dot(&a[(i + 1) % 3]).abs() < 1e-12);
    }
    let sum = (a[0] + a[1] + a[2]).normalize();
    assert!((sum - f.normalize()).norm() < 1e-12);
}
