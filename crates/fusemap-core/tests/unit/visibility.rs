//! Tests of `fusemap_core::visibility` (src/visibility.rs).

use fusemap_core::Pose;
use fusemap_core::camera::CameraModel;
use fusemap_core::visibility::*;

#[test]
fn a_wall_hides_what_is_behind_it() {
    let camera = CameraModel {
        width: 40,
        height: 30,
        fx: 40.0,
        fy: 40.0,
        cx: 20.0,
        cy: 15.0,
        distortion: [0.0; 5],
    };
    // A plate at 2 m, and one at 4 m twice its size exactly behind it (same pixels).
    let mut pos = Vec::new();
    for i in 0..60 {
        for j in 0..40 {
            let (x, y) = (-0.6 + i as f32 * 0.02, -0.4 + j as f32 * 0.02);
            pos.push([x, y, 2.0]);
            pos.push([2.0 * x, 2.0 * y, 4.0]);
        }
    }
    pos.push([100.0, 0.0, 1.0]);
    let seen = visible_pixels(&pos, &Pose::identity(), &camera, Visibility::default());
    assert_eq!(seen[pos.len() - 1], Seen::Outside);
    for (p, s) in pos.iter().zip(&seen).take(pos.len() - 1) {
        if p[2] == 2.0 {
            assert!(matches!(s, Seen::At(..)));
        } else {
            assert_eq!(*s, Seen::Hidden);
        }
    }
}
