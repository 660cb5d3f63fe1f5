//! Ego-velocity on `corridor-odometry` (209 frames at 5 Hz, about 60 detections each, with
//! two walking people, multipath ghosts, clutter and misses; range-rate noise 0.02 m/s, angle
//! noise 1.5 deg): against the true radar velocity (central differences of the true poses,
//! rotated into the radar frame), the RMS error over the frames is under 0.05 m/s, as asked.

use fusemap_radar_odometry::ego_velocity::{EgoSettings, ego_velocity};
use fusemap_radar_odometry::frames::read_frames;
use std::path::Path;

#[test]
fn doppler_gives_the_radar_velocity_on_the_corridor() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/corridor-odometry");
    let m = fusemap_io::manifest::read_manifest(&root.join("dataset.toml")).unwrap();
    let files: Vec<_> = m
        .files
        .iter()
        .filter(|(k, _)| k.starts_with("radar_frame_"))
        .map(|(_, v)| root.join(v))
        .collect();
    let frames = read_frames(&files).unwrap();
    let truth = fusemap_io::tum::read_tum(&root.join("truth/radar_odometry_poses.tum")).unwrap();
    let poses = truth.samples();
    assert_eq!(frames.len(), poses.len());
    let mut sq = Vec::new();
    let mut moving = 0;
    for k in 1..frames.len() - 1 {
        let (a, b) = (&poses[k - 1], &poses[k + 1]);
        let dt = (b.stamp_ns - a.stamp_ns) as f64 * 1e-9;
        let v_map = (b.pose.translation.vector - a.pose.translation.vector) / dt;
        let v_radar = poses[k].pose.rotation.inverse() * v_map;
        let e = ego_velocity(
            &frames[k].detections,
            &EgoSettings::default(),
            frames[k].stamp_ns,
        )
        .unwrap();
        moving += e.is_static.iter().filter(|s| !**s).count();
        sq.push((e.velocity - v_radar).norm_squared());
    }
    let rms = (sq.iter().sum::<f64>() / sq.len() as f64).sqrt();
    let worst = sq.iter().cloned().fold(0.0, f64::max).sqrt();
    println!(
        "ego-velocity RMS error {rms:.4} m/s, worst {worst:.4} m/s, {moving} detections rejected"
    );
    assert!(rms < 0.05, "{rms}");
}
