//! Times the 3-D ICP for `bench/icp_vs_open3d.py`:
//! `icp_timing point|plane SOURCE.pcd TARGET.pcd MAX_CORRESPONDENCE_M tx ty tz qx qy qz qw`
//! registers the source onto the target from that initial pose and prints the median seconds
//! over five runs (the tree build and, for `plane`, the normals included), the fitness, the
//! RMSE, the iterations, then the pose as `tx ty tz qx qy qz qw`.

use fusemap_core::{Pose, PoseRecord};
use fusemap_radar_odometry::icp3d::{Icp3dMethod, Icp3dSettings, icp_3d};
use nalgebra::Point3;
use std::path::Path;

fn cloud(path: &str) -> Vec<Point3<f64>> {
    let c = fusemap_io::pcd::read_pcd(Path::new(path)).unwrap_or_else(|e| panic!("{e}"));
    c.positions()
        .iter()
        .map(|p| Point3::new(p[0] as f64, p[1] as f64, p[2] as f64))
        .collect()
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    assert!(
        a.len() == 12,
        "usage: icp_timing point|plane SOURCE.pcd TARGET.pcd MAX_D tx ty tz qx qy qz qw"
    );
    let method = match a[1].as_str() {
        "point" => Icp3dMethod::PointToPoint,
        "plane" => Icp3dMethod::PointToPlane,
        m => panic!("{m}: point or plane"),
    };
    let (source, target) = (cloud(&a[2]), cloud(&a[3]));
    let v: Vec<f64> = a[4..].iter().map(|s| s.parse().unwrap()).collect();
    let initial: Pose = PoseRecord {
        translation: [v[1], v[2], v[3]],
        rotation_xyzw: [v[4], v[5], v[6], v[7]],
    }
    .to_pose()
    .unwrap();
    let s = Icp3dSettings {
        method,
        max_correspondence_m: v[0],
        ..Icp3dSettings::default()
    };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..5 {
        let t = std::time::Instant::now();
        last = Some(icp_3d(&source, &target, initial, &s).unwrap());
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let r = last.unwrap();
    let rec = PoseRecord::from(&r.pose);
    println!(
        "{:.6} {:.6} {:.6} {}",
        times[2], r.fitness, r.rmse_m, r.iterations
    );
    let [x, y, z] = rec.translation;
    let [qx, qy, qz, qw] = rec.rotation_xyzw;
    println!("{x} {y} {z} {qx} {qy} {qz} {qw}");
}
