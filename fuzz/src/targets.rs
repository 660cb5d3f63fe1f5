//! The readers under test, each with its seed and the check of what it accepts.

use crate::{Reading, Target, after, non_finite_number, non_finite_position, seeds};
use fusemap_pipeline::odometry_input::{ReadOptions, load_frames};
use fusemap_radar_odometry::odometry::{OdometrySettings, odometry};
use std::path::Path;

/// A file read as a map, as `fusemap convert` and the jobs read it (a bare cloud's NaN
/// positions, which PCD allows for organised clouds, are refused there).
fn map(path: &Path) -> Reading {
    Reading::of(fusemap_io::read_map(path), |m| {
        non_finite_position(m.points.positions())
    })
}

fn debug_finite<T: std::fmt::Debug>(value: &T) -> Option<String> {
    non_finite_number(&format!("{value:?}"))
}

fn dca1000_bin(path: &Path) -> Reading {
    let json = path.with_file_name("capture.json");
    std::fs::write(&json, seeds::dca1000_json("case.bin")).expect("the description");
    Reading::of(fusemap_io::dca1000::read_dca1000(&json), |(_, cube)| {
        cube.data()
            .iter()
            .any(|c| !c.is_finite())
            .then(|| "a non-finite sample".to_owned())
    })
}

fn dca1000_json(path: &Path) -> Reading {
    std::fs::write(path.with_file_name("capture.bin"), seeds::dca1000_bin()).expect("the .bin");
    Reading::of(fusemap_io::dca1000::read_dca1000(path), |(d, _)| {
        debug_finite(d)
    })
}

/// The detection frames of a folder holding the case as its first frame, read as `fusemap
/// odometry` reads them, and the odometry over them (it must not panic on what the reader
/// lets through: a detection at range 0, -0 or 1e-320, say; it may refuse the frames).
fn frames(path: &Path) -> Reading {
    let dir = path.parent().expect("the case's folder");
    for (k, later) in seeds::later_frames().iter().enumerate() {
        std::fs::copy(later, dir.join(format!("frame_{:04}.csv", k + 1))).expect("a frame");
    }
    Reading::of(load_frames(dir, &ReadOptions::default()), |(frames, _)| {
        debug_finite(frames).or_else(|| {
            let settings = OdometrySettings::default();
            match odometry(frames, &settings) {
                Ok((trajectory, _)) => debug_finite(&trajectory),
                Err(_) => None,
            }
        })
    })
}

/// Every target, in the order of issue 28's list.
pub fn all() -> Vec<Target> {
    let t = |name, file, sized, seed, read| Target {
        name,
        file,
        sized,
        sized_from: |_: &[u8]| 0,
        seed,
        read,
    };
    let after_header = |name, file, marker: fn(&[u8]) -> usize, seed| Target {
        sized_from: marker,
        ..t(name, file, true, seed, map)
    };
    vec![
        after_header(
            "pcd-binary",
            "case.pcd",
            |s| after(s, b"\nDATA binary\n"),
            seeds::pcd_binary,
        ),
        t("pcd-ascii", "case.pcd", false, seeds::pcd_ascii, map),
        after_header(
            "ply-binary",
            "case.ply",
            |s| after(s, b"\nend_header\n"),
            seeds::ply_binary,
        ),
        t("ply-ascii", "case.ply", false, seeds::ply_ascii, map),
        t("glb", "case.glb", true, seeds::glb, map),
        t("mcap", "case.mcap", true, seeds::mcap, map),
        t("npy", "case.npy", true, seeds::npy, |p| {
            Reading::of(fusemap_io::npy::read_npy_complex(p), |_| None)
        }),
        t(
            "dca1000-bin",
            "case.bin",
            false,
            seeds::dca1000_bin,
            dca1000_bin,
        ),
        t(
            "dca1000-json",
            "case.json",
            false,
            || seeds::dca1000_json("capture.bin"),
            dca1000_json,
        ),
        t("labelme", "case.json", false, seeds::labelme, |p| {
            Reading::of(fusemap_io::labelme::read_labelme(p), debug_finite)
        }),
        t("tum", "case.tum", false, seeds::tum, |p| {
            Reading::of(fusemap_io::tum::read_tum_samples(p), debug_finite)
        }),
        t(
            "csv-frames",
            "frame_0000.csv",
            false,
            seeds::frame_csv,
            frames,
        ),
        t("kitti-velodyne", "case.bin", false, seeds::velodyne, |p| {
            Reading::of(fusemap_io::kitti::read_velodyne(p), |c| {
                non_finite_position(c.positions())
            })
        }),
        t("kitti-calib", "case.txt", false, seeds::kitti_calib, |p| {
            Reading::of(fusemap_io::kitti::read_calib(p), debug_finite)
        }),
        t("kitti-poses", "case.txt", false, seeds::kitti_poses, |p| {
            Reading::of(fusemap_io::kitti::read_kitti_poses(p), debug_finite)
        }),
        t("toml-config", "case.toml", false, seeds::config, |p| {
            Reading::of(
                fusemap_pipeline::room_job::config::RunConfig::read(p),
                debug_finite,
            )
        }),
    ]
}
