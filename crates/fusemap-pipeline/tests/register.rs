//! `register` on a built scene and on the real KITTI development frame: a cloud moved by a
//! known 2 deg / 50 cm comes back, and what it cannot do is refused or flagged.

use fusemap_core::Pose;
use fusemap_io::kitti::write_velodyne;
use fusemap_pipeline::register_job::{RegisterJob, method_named, read_transform, run_register};
use fusemap_radar_odometry::icp3d::Icp3dMethod;
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::path::Path;

/// A corner of a room, 8 x 6 m: floor, two 3 m walls and a 1 m box on the floor, 12,000
/// points scattered at random over them (a regular grid would let ICP lock onto a grid
/// step).
fn room() -> Vec<[f32; 3]> {
    let mut rng = StdRng::seed_from_u64(7);
    let mut u = |lo: f32, hi: f32| rng.gen_range(lo..hi);
    let mut p = Vec::new();
    for _ in 0..3000 {
        p.push([u(0.0, 8.0), u(0.0, 6.0), 0.0]);
        p.push([u(0.0, 8.0), 0.0, u(0.0, 3.0)]);
        p.push([0.0, u(0.0, 6.0), u(0.0, 3.0)]);
        let (x, y) = (u(2.0, 3.0), u(3.0, 4.0));
        p.push([x, y, 1.0]);
        p.push([x, 3.0, u(0.0, 1.0)]);
        p.push([3.0, y, u(0.0, 1.0)]);
    }
    p
}

/// 2 deg about a tilted axis and 50 cm.
fn motion() -> Pose {
    Pose::from_parts(
        Translation3::new(0.3, -0.4, 0.0),
        UnitQuaternion::from_scaled_axis(
            Vector3::new(0.2, -0.3, 1.0).normalize() * 2f64.to_radians(),
        ),
    )
}

/// Writes `points` moved by `m` as a KITTI scan.
fn write_moved(path: &Path, points: &[[f32; 3]], m: &Pose) {
    let moved: Vec<[f32; 3]> = points
        .iter()
        .map(|p| {
            let q = m * nalgebra::Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            [q.x as f32, q.y as f32, q.z as f32]
        })
        .collect();
    write_velodyne(path, &moved, &vec![0.0; moved.len()]).unwrap();
}

fn job(method: Icp3dMethod) -> RegisterJob {
    RegisterJob {
        method,
        voxel_m: None,
        max_correspondence_m: 1.0,
        max_iterations: 60,
        initial: Pose::identity(),
    }
}

/// The source is the target moved by `motion()`, so `T_target_source` is its inverse: back
/// to 1 mm and 0.01 deg (the points are the same up to float32 rounding, about 1e-6 m).
fn assert_recovered(found: &Pose, m: &Pose) {
    let err = (m * found).to_homogeneous();
    let t = Vector3::new(err[(0, 3)], err[(1, 3)], err[(2, 3)]).norm();
    let angle = ((err.fixed_view::<3, 3>(0, 0).trace() - 1.0) / 2.0)
        .clamp(-1.0, 1.0)
        .acos();
    assert!(
        t < 1e-3 && angle.to_degrees() < 0.01,
        "{t} m, {} deg",
        angle.to_degrees()
    );
}

#[test]
fn a_moved_room_corner_comes_back() {
    let dir = tempfile::tempdir().unwrap();
    let pts = room();
    let target = dir.path().join("target.bin");
    let source = dir.path().join("source.bin");
    write_moved(&target, &pts, &Pose::identity());
    write_moved(&source, &pts, &motion());
    for method in [
        Icp3dMethod::PointToPoint,
        Icp3dMethod::PointToPlane,
        Icp3dMethod::Gicp,
    ] {
        let out = dir.path().join(format!("{method:?}"));
        let m = run_register(&source, &target, &job(method), &out).unwrap();
        assert_recovered(&pose_of(&m.transform), &motion());
        assert_eq!(m.stopped, "converged");
        assert!(m.fitness > 0.99 && m.warnings.is_empty(), "{m:?}");
        // The written matrix reads back as the same pose, and chains as a start.
        let back = read_transform(&out.join("transform.txt")).unwrap();
        assert_recovered(&back, &motion());
        let tum = fusemap_io::tum::read_tum(&out.join("transform.tum")).unwrap();
        assert_eq!(tum.len(), 1);
        assert_recovered(&tum.samples()[0].pose, &motion());
    }
    // A start far off with a short reach pairs few points: said, not hidden.
    let far = RegisterJob {
        max_correspondence_m: 0.05,
        max_iterations: 3,
        ..job(Icp3dMethod::PointToPoint)
    };
    let m = run_register(&source, &target, &far, &dir.path().join("far")).unwrap();
    assert_eq!(m.stopped, "iteration cap");
    assert!(
        m.warnings.len() == 2 && m.warnings[1].contains("pair within"),
        "{m:?}"
    );
}

#[test]
fn what_register_cannot_do_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("a.bin");
    write_moved(&f, &room(), &Pose::identity());
    assert!(
        method_named("ndt")
            .unwrap_err()
            .to_string()
            .contains("gicp")
    );
    for bad in [
        RegisterJob {
            max_correspondence_m: 0.0,
            ..job(Icp3dMethod::PointToPoint)
        },
        RegisterJob {
            max_iterations: 0,
            ..job(Icp3dMethod::PointToPoint)
        },
        RegisterJob {
            voxel_m: Some(-1.0),
            ..job(Icp3dMethod::PointToPoint)
        },
    ] {
        assert!(run_register(&f, &f, &bad, &dir.path().join("o")).is_err());
    }
    let missing = dir.path().join("missing.pcd");
    let e = run_register(
        &missing,
        &f,
        &job(Icp3dMethod::PointToPoint),
        &dir.path().join("o"),
    );
    assert!(e.unwrap_err().to_string().contains("missing.pcd"));
    let m = dir.path().join("m.txt");
    std::fs::write(&m, "1 0 0 0\n0 2 0 0\n0 0 1 0\n0 0 0 1\n").unwrap();
    assert!(
        read_transform(&m)
            .unwrap_err()
            .to_string()
            .contains("rotation")
    );
    std::fs::write(&m, "1 0 0\n").unwrap();
    assert!(read_transform(&m).unwrap_err().to_string().contains("16"));
}

/// The real KITTI frame (115,384 points of a 64-beam LiDAR in a street) against itself moved
/// by 2 deg and 50 cm, as the issue asks.
#[test]
fn the_kitti_frame_moved_comes_back() {
    let frame = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/real/kitti-object-000000/000000.bin");
    if !frame.is_file() {
        eprintln!(
            "skipped: {} is absent (the real development frame lives in shared/, beside the \
             checkout; .ci/run has it)",
            frame.display()
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let cloud = fusemap_io::read_cloud(&frame).unwrap();
    let source = dir.path().join("moved.bin");
    write_moved(&source, cloud.positions(), &motion());
    for method in [Icp3dMethod::PointToPlane, Icp3dMethod::Gicp] {
        let out = dir.path().join(format!("{method:?}"));
        let m = run_register(&source, &frame, &job(method), &out).unwrap();
        assert_recovered(&pose_of(&m.transform), &motion());
    }
}

/// The pose of a row-major 4 x 4 matrix (`metrics.json`'s `transform`).
fn pose_of(rows: &[[f64; 4]; 4]) -> Pose {
    let m = nalgebra::Matrix4::from_fn(|r, c| rows[r][c]);
    Pose::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        UnitQuaternion::from_matrix(&m.fixed_view::<3, 3>(0, 0).into_owned()),
    )
}
