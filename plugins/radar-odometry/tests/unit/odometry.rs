//! Tests of `fusemap_radar_odometry::odometry` (src/odometry.rs).

use fusemap_radar_odometry::frames::{Detection, Frame};
use fusemap_radar_odometry::odometry::*;
use nalgebra::Point3;

#[test]
fn one_frame_or_frames_out_of_order_are_errors() {
    let f = |stamp_ns| Frame {
        stamp_ns,
        detections: Vec::new(),
    };
    let s = OdometrySettings::default();
    assert!(odometry(&[f(0)], &s).is_err());
    let e = odometry(&[f(10), f(5)], &s).unwrap_err();
    assert!(e.to_string().contains("time order"), "{e}");
    // Two empty frames: the ego-velocity fails, both are reported, no panic.
    let (t, r) = odometry(&[f(0), f(200_000_000)], &s).unwrap();
    assert_eq!(t.len(), 2);
    assert!(r.iter().all(|r| r.skipped.is_some()));
}

/// Static walls seen from a radar driving at 1 m/s; at one frame every detection moves
/// with a passing vehicle (their range rates say 3 m/s), which RANSAC takes as a
/// consistent velocity: the frame is refused and keeps the prior, so no jump.
#[test]
fn a_frame_of_moving_points_is_refused() {
    let frame = |k: u64, speed: f64| {
        let detections = (0..40)
            .map(|i| {
                let p = Point3::new(1.0 + 0.2 * i as f64 - 0.2 * k as f64, 1.5, 0.0);
                let u = p.coords.normalize();
                Detection::new(p, -u.x * speed, 10.0)
            })
            .collect();
        Frame {
            stamp_ns: k * 200_000_000,
            detections,
        }
    };
    let frames: Vec<Frame> = (0..6)
        .map(|k| frame(k, if k == 3 { 3.0 } else { 1.0 }))
        .collect();
    let s = OdometrySettings {
        method: Method::Doppler,
        ..OdometrySettings::default()
    };
    let (t, r) = odometry(&frames, &s).unwrap();
    let skipped: Vec<usize> = (0..6).filter(|&k| r[k].skipped.is_some()).collect();
    assert_eq!(skipped, vec![3], "{r:?}");
    assert!(r[3].skipped.as_ref().unwrap().contains("jumps"));
    // 1 m/s throughout: 1 m in five steps of 0.2 s.
    let end = t.samples()[5].pose.translation.x;
    assert!((end - 1.0).abs() < 1e-6, "{end}");
}
