//! `calibrate radar-board` on fixtures in a calibration toolbox's layout (one line a board
//! pose: the radar's x, y of it, the LiDAR's x, y, z), written here with a known
//! `T_radar_lidar` and noise.

use fusemap_core::Pose;
use fusemap_pipeline::radar_board_job::{
    Axis, AxisPrior, MeasurementNoise, RadarBoardJob, radar_board,
};
use nalgebra::{Point3, Translation3, UnitQuaternion};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::path::{Path, PathBuf};

fn truth() -> Pose {
    Pose::from_parts(
        Translation3::new(0.15, 0.05, -0.2),
        UnitQuaternion::from_euler_angles(-0.015, 0.025, -0.08),
    )
}

/// 29 board poses 2-9 m out over +-55 deg at heights `spread` about the LiDAR's plane, seen
/// by the radar with 3 cm of range and 0.6 deg of azimuth noise, written as the toolbox's
/// CSV (a comment line first).
fn fixture(dir: &Path, spread: f64, seed: u64) -> PathBuf {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let (nr, na) = (
        Normal::new(0.0, 0.03).unwrap(),
        Normal::new(0.0, 0.6f64.to_radians()).unwrap(),
    );
    let mut text = String::from(
        "# board centres: radar x, y from range and azimuth; LiDAR x, y, z\n\
         id,radar_x_m,radar_y_m,lidar_x_m,lidar_y_m,lidar_z_m\n",
    );
    for i in 0..29 {
        let t = i as f64;
        let (r, az) = (2.0 + 0.25 * t, (-55.0 + 3.9 * t).to_radians());
        let l = Point3::new(r * az.cos(), r * az.sin(), spread * (2.3 * t).sin());
        let p = truth() * l;
        let range = p.coords.norm() + nr.sample(&mut rng);
        let azimuth = p.y.atan2(p.x) + na.sample(&mut rng);
        text += &format!(
            "{i},{},{},{},{},{}\n",
            range * azimuth.cos(),
            range * azimuth.sin(),
            l.x,
            l.y,
            l.z
        );
    }
    let path = dir.join(format!("boards_{seed}.csv"));
    std::fs::write(&path, text).unwrap();
    path
}

fn job() -> RadarBoardJob {
    RadarBoardJob {
        noise: MeasurementNoise {
            range_m: 0.03,
            azimuth_rad: 0.6f64.to_radians(),
        },
        ..RadarBoardJob::default()
    }
}

/// Boards over +-0.9 m of height: from the identity (15-20 cm and 5 deg off) the extrinsic
/// comes back with each axis within 3.5 of its reported deviations (a 1-in-2000 miss for a
/// Gaussian), the transform and metrics written, no warning.
#[test]
fn a_spread_layout_is_recovered_within_its_deviations() {
    let dir = tempfile::tempdir().unwrap();
    for seed in 0..5 {
        let out = dir.path().join(format!("out_{seed}"));
        let m = radar_board(&fixture(dir.path(), 0.9, seed), &job(), &out).unwrap();
        let (roll, pitch, yaw) = truth().rotation.euler_angles();
        let t = truth().translation.vector;
        let want = [t.x, t.y, t.z];
        for (k, w) in want.iter().enumerate() {
            let e = m.translation_m[k] - w;
            assert!(
                e.abs() < 3.5 * m.sd.translation_m[k],
                "seed {seed} axis {k}: {e} m against {:?}",
                m.sd
            );
        }
        for (k, w) in [roll, pitch, yaw].iter().enumerate() {
            let e = m.rotation_deg[k] - w.to_degrees();
            assert!(
                e.abs() < 3.5 * m.sd.rotation_deg[k],
                "seed {seed} rotation {k}: {e} deg against {:?}",
                m.sd
            );
        }
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        assert!(out.join("transform.txt").is_file() && out.join("metrics.json").is_file());
    }
}

/// Boards within 3 cm of one height: roll, pitch and z are warned as unfixed; a prior of the
/// measured height and a level mount holds them, and the warning then says so.
#[test]
fn a_flat_layout_is_warned_and_a_prior_holds_it() {
    let dir = tempfile::tempdir().unwrap();
    let pairs = fixture(dir.path(), 0.015, 7);
    let m = radar_board(&pairs, &job(), &dir.path().join("flat")).unwrap();
    for axis in [Axis::Z, Axis::Roll, Axis::Pitch] {
        assert!(m.unfixed.contains(&axis), "{:?}", m.unfixed);
        assert!(
            m.warnings
                .iter()
                .any(|w| w.starts_with(axis.name()) && w.contains("not fixed")),
            "{:?}",
            m.warnings
        );
    }
    let (roll, pitch, _) = truth().rotation.euler_angles();
    let priors = vec![
        AxisPrior {
            axis: Axis::Z,
            value: -0.2,
            sigma: 0.005,
        },
        AxisPrior {
            axis: Axis::Roll,
            value: roll,
            sigma: 0.2f64.to_radians(),
        },
        AxisPrior {
            axis: Axis::Pitch,
            value: pitch,
            sigma: 0.2f64.to_radians(),
        },
    ];
    let held = radar_board(
        &pairs,
        &RadarBoardJob { priors, ..job() },
        &dir.path().join("held"),
    )
    .unwrap();
    assert!((held.translation_m[2] + 0.2).abs() < 3.5 * held.sd.translation_m[2]);
    assert!(held.sd.translation_m[2] < 0.006, "{:?}", held.sd);
    assert!(
        held.warnings
            .iter()
            .any(|w| w.contains("held by its prior")),
        "{:?}",
        held.warnings
    );
}

#[test]
fn malformed_pose_files_are_refused_with_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "id,x,y\n0,1,2\n").unwrap();
    let e = radar_board(&bad, &job(), &dir.path().join("o")).unwrap_err();
    assert!(
        e.to_string().contains("line 1") && e.to_string().contains("header"),
        "{e}"
    );
    std::fs::write(
        &bad,
        "id,radar_x_m,radar_y_m,lidar_x_m,lidar_y_m,lidar_z_m\n0,1,2,3,4,nan\n",
    )
    .unwrap();
    let e = radar_board(&bad, &job(), &dir.path().join("o")).unwrap_err();
    assert!(e.to_string().contains("line 2"), "{e}");
    let few = fixture(dir.path(), 0.5, 1);
    let text = std::fs::read_to_string(&few).unwrap();
    let short: String = text.lines().take(5).map(|l| format!("{l}\n")).collect();
    std::fs::write(&bad, short).unwrap();
    let e = radar_board(&bad, &job(), &dir.path().join("o")).unwrap_err();
    assert!(e.to_string().contains("at least 4"), "{e}");
}
