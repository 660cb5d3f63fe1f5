//! Tests of `fusemap_pipeline::room_job::stations` (src/room_job/stations.rs).

use fusemap_core::Pose;
use fusemap_core::{PointCloud, Trajectory};
use fusemap_io::manifest::DatasetManifest;
use fusemap_pipeline::room_job::stations::*;
use nalgebra::Translation3;
use nalgebra::{UnitQuaternion, Vector3};
use std::path::Path;

/// Two captures, their scans and a manifest naming `station_poses` when `surveyed`.
fn dataset(dir: &Path, surveyed: Option<&Trajectory>) -> DatasetManifest {
    let mut text = String::from(
        "name = \"t\"\ngenerator = \"test\"\n[[sensors]]\nname = \"lidar\"\nkind = \"lidar\"\n\
         frame = \"lidar\"\nparent = \"head\"\n[sensors.extrinsic]\ntranslation = [0.0, 0.0, 0.3]\n\
         rotation_xyzw = [0.0, 0.0, 0.0, 1.0]\n",
    );
    for (k, deg) in [(0, 0.0), (1, 90.0)] {
        let cloud = PointCloud::new(vec![[1.0, 0.0, 0.0]], "lidar", 0);
        let file = format!("scan_{k}.pcd");
        fusemap_io::pcd::write_pcd(
            &dir.join(&file),
            &fusemap_io::CloudView::from(&cloud),
            fusemap_io::pcd::PcdEncoding::Binary,
        )
        .unwrap();
        text += &format!(
            "[[captures]]\nstation = {k}\nstamp_ns = {}\nturntable_deg = {deg}\n[captures.files]\nlidar = \"{file}\"\n",
            (k + 1) * 1_000_000_000u64
        );
    }
    if let Some(t) = surveyed {
        fusemap_io::tum::write_tum(&dir.join("poses.tum"), t).unwrap();
        text += "[files]\nstation_poses = \"poses.tum\"\n";
    }
    std::fs::write(dir.join("dataset.toml"), text).unwrap();
    fusemap_io::manifest::read_manifest(&dir.join("dataset.toml")).unwrap()
}

/// Without a survey the turntable angle turns the second station by 90 degrees about the
/// head's z axis; with one, the surveyed poses place it, relative to the first, and a
/// capture without a scan as well.
#[test]
fn station_poses_from_the_turntable_or_the_survey() {
    let dir = tempfile::tempdir().unwrap();
    let m = dataset(dir.path(), None);
    let s = load_stations(dir.path(), &m).unwrap();
    let (points, station) = s.merged();
    assert_eq!(station, [0, 1]);
    assert!(
        (points[1][1] - 1.0).abs() < 1e-6 && points[1][0].abs() < 1e-6,
        "{points:?}"
    );
    let mut survey = Trajectory::new();
    survey
        .push(
            1_000_000_000,
            Pose::from_parts(Translation3::new(5.0, 0.0, 0.0), UnitQuaternion::identity()),
        )
        .unwrap();
    survey
        .push(
            2_000_000_000,
            Pose::from_parts(Translation3::new(5.0, 2.0, 0.0), UnitQuaternion::identity()),
        )
        .unwrap();
    let mut m = dataset(dir.path(), Some(&survey));
    // A radar-only capture half way between the two is placed by the survey too.
    m.captures.push(fusemap_io::manifest::CaptureEntry {
        station: 2,
        stamp_ns: 1_500_000_000,
        turntable_deg: 0.0,
        illuminant_k: None,
        files: Default::default(),
    });
    let s = load_stations(dir.path(), &m).unwrap();
    let moved = s.stations[1].t_map_head.translation.vector;
    assert!(
        (moved - Vector3::new(0.0, 2.0, 0.0)).norm() < 1e-9,
        "{moved}"
    );
    assert_eq!(s.stations.len(), 2);
    let radar_only = s.t_map_head_of(2).unwrap().translation.vector;
    assert!(
        (radar_only - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-9,
        "{radar_only}"
    );
    assert!(s.t_map_head_of(3).is_none());
}
