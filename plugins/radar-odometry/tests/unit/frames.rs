//! Tests of `fusemap_radar_odometry::frames` (src/frames.rs).

use fusemap_core::radar::RadarScan;
use fusemap_radar_odometry::frames::*;

#[test]
fn scans_become_frames_in_time_order_or_are_refused() {
    let scan = |stamp_ns| RadarScan {
        stamp_ns,
        frame_id: "radar".into(),
        detections: vec![fusemap_core::radar::Detection {
            range: 2.0,
            azimuth: 0.5,
            elevation: 0.0,
            radial_velocity: -0.3,
            intensity: 4.0,
        }],
    };
    let f = frames_of_scans(&[scan(10), scan(20)]).unwrap();
    let p = f[1].detections[0].position;
    assert!((p.x - 2.0 * 0.5f64.cos()).abs() < 1e-12 && (p.y - 2.0 * 0.5f64.sin()).abs() < 1e-12);
    let e = frames_of_scans(&[scan(20), scan(10)])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("message 1") && e.contains("does not follow"),
        "{e}"
    );
}
