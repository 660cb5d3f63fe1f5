//! Tests of `fusemap_radar_odometry::sliding_window` (src/sliding_window.rs).

use fusemap_radar_odometry::frames::{Detection, Frame};
use fusemap_radar_odometry::odometry::FrameReport;
use fusemap_radar_odometry::sliding_window::*;
use nalgebra::Point3;
use nalgebra::{Isometry2, Matrix3, Point2, Vector2, Vector3};

/// A car driving straight at 10 m/s for 8 s between two rows of posts, its Doppler yaw
/// rate biased by 0.02 rad/s (a mount's yaw error): dead reckoning would end 0.16 rad
/// off; the scan-to-map factors hold the heading to what the (exact) posts allow.
#[test]
fn the_map_corrects_a_biased_doppler_yaw_rate() {
    let posts: Vec<Point2<f64>> = (-10..70)
        .flat_map(|i| {
            [
                Point2::new(2.0 * i as f64, 8.0),
                Point2::new(2.0 * i as f64, -8.0),
            ]
        })
        .collect();
    let frames: Vec<Frame> = (0..81)
        .map(|k| {
            let car = Isometry2::new(Vector2::new(k as f64, 0.0), 0.0);
            Frame {
                stamp_ns: k * 100_000_000,
                detections: posts
                    .iter()
                    .map(|p| car.inverse() * p)
                    .filter(|p| p.coords.norm() < 40.0)
                    .map(|p| Detection::new(Point3::new(p.x, p.y, 0.0), 0.0, 1.0))
                    .collect(),
            }
        })
        .collect();
    let detections: Vec<Vec<Detection>> = frames.iter().map(|f| f.detections.clone()).collect();
    let mut reports: Vec<FrameReport> = frames
        .iter()
        .map(|f| FrameReport {
            stamp_ns: f.stamp_ns,
            velocity: Some(Vector3::new(10.0, 0.0, 0.0)),
            yaw_rate: Some(0.02),
            covariance: Some(Matrix3::from_diagonal(&Vector3::new(1e-4, 1e-4, 1e-6))),
            doppler_sigma_mps: Some(0.05),
            is_static: None,
            static_points: f.detections.len(),
            landmarks: Vec::new(),
            matches: 0,
            skipped: None,
        })
        .collect();
    let poses = sliding_window(
        &frames,
        &detections,
        &mut reports,
        &WindowSettings::default(),
    )
    .unwrap();
    let end = poses[80];
    assert!(
        end.rotation.angle().abs() < 0.01,
        "{}",
        end.rotation.angle()
    );
    assert!(
        (end.translation.vector - Vector2::new(80.0, 0.0)).norm() < 0.2,
        "{end}"
    );
    assert!(reports[40].matches > 50, "{}", reports[40].matches);
    // Frames out of time order are an error, not a panic.
    let mut shuffled = frames.clone();
    shuffled.swap(3, 4);
    let e = sliding_window(
        &shuffled,
        &detections,
        &mut reports,
        &WindowSettings::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("time order"), "{e}");
}
