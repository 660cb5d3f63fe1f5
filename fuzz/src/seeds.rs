//! Valid seed files, written by fusemap's own writers (maps, clouds, npy) or by hand in the
//! format's published layout (TUM, KITTI, LabelMe, detection CSV), small enough that a case
//! reads in milliseconds.

use fusemap_io::cloud_view::CloudView;
use fusemap_io::pcd::{PcdEncoding, write_pcd};
use fusemap_io::ply::{write_ply, write_ply_ascii};
use fusemap_io::test_map::test_map;
use num_complex::Complex32;
use std::path::{Path, PathBuf};

/// The bytes a writer puts in a file called `name`.
fn written(name: &str, write: impl FnOnce(&Path)) -> Vec<u8> {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join(name);
    write(&path);
    std::fs::read(&path).expect("the seed was written")
}

fn map_as(name: &str) -> Vec<u8> {
    written(name, |p| {
        fusemap_io::write_map(p, &test_map(24), Some("[seed]\n")).expect("seed map")
    })
}

fn cloud_as(name: &str, write: impl FnOnce(&Path, &CloudView<'_>)) -> Vec<u8> {
    let map = test_map(24);
    written(name, |p| {
        write(p, &CloudView::of_map(&map.points, "map", 0))
    })
}

pub fn glb() -> Vec<u8> {
    map_as("seed.glb")
}

pub fn mcap() -> Vec<u8> {
    map_as("seed.mcap")
}

pub fn ply_binary() -> Vec<u8> {
    cloud_as("seed.ply", |p, v| write_ply(p, v).expect("seed ply"))
}

pub fn ply_ascii() -> Vec<u8> {
    cloud_as("seed.ply", |p, v| write_ply_ascii(p, v).expect("seed ply"))
}

pub fn pcd_binary() -> Vec<u8> {
    cloud_as("seed.pcd", |p, v| {
        write_pcd(p, v, PcdEncoding::Binary).expect("seed pcd")
    })
}

pub fn pcd_ascii() -> Vec<u8> {
    cloud_as("seed.pcd", |p, v| {
        write_pcd(p, v, PcdEncoding::Ascii).expect("seed pcd")
    })
}

/// The shape of the seed radar cube: frames, chirps, TX, RX, samples.
pub const CUBE: [usize; 5] = [2, 2, 3, 4, 8];

pub fn npy() -> Vec<u8> {
    let n: usize = CUBE.iter().product();
    let data: Vec<Complex32> = (0..n)
        .map(|i| Complex32::new((i % 17) as f32 - 8.0, (i % 5) as f32))
        .collect();
    written("seed.npy", |p| {
        fusemap_io::npy::write_npy_complex(p, &CUBE, &data).expect("seed npy")
    })
}

/// A DCA1000 `.bin` of the seed cube: complex int16, I and Q in LVDS lane order.
pub fn dca1000_bin() -> Vec<u8> {
    let n: usize = CUBE.iter().product();
    (0..2 * n)
        .flat_map(|i| (((i * 37) % 200) as i16 - 100).to_le_bytes())
        .collect()
}

/// The corridor's raw-frame description, reshaped to the seed cube and pointing at `data`.
pub fn dca1000_json(data: &str) -> Vec<u8> {
    let path = datasets().join("corridor-odometry/detections/raw_000.json");
    let text = std::fs::read_to_string(&path).expect("the corridor's raw frame description");
    let mut d: serde_json::Value = serde_json::from_str(&text).expect("its JSON");
    let [frames, chirps, tx, rx, samples] = CUBE;
    d["layout"]["Frames"] = serde_json::json!({"frames": frames, "chirps": chirps, "tx": tx, "rx": rx, "samples": samples});
    d["chirp"]["samples"] = samples.into();
    d["data"] = data.into();
    serde_json::to_vec_pretty(&d).expect("JSON")
}

pub fn labelme() -> Vec<u8> {
    br#"{
  "version": "5.2.1",
  "flags": {},
  "shapes": [
    {"label": "cement", "points": [[10.5, 12.0], [60.0, 12.0], [60.0, 48.25], [10.5, 48.25]],
     "group_id": null, "shape_type": "polygon", "flags": {}},
    {"label": "metal", "points": [[70.0, 20.0], [90.0, 40.0]],
     "group_id": 2, "shape_type": "rectangle", "flags": {}}
  ],
  "imagePath": "capture.png",
  "imageData": null,
  "imageHeight": 64,
  "imageWidth": 100
}
"#
    .to_vec()
}

pub fn tum() -> Vec<u8> {
    b"# timestamp tx ty tz qx qy qz qw\n\
      1700000000.000000 0.0 0.0 0.0 0.0 0.0 0.0 1.0\n\
      1700000000.100000 0.12 0.01 0.0 0.0 0.0 0.0499792 0.9987503\n\
      1700000000.200000 0.25 0.03 0.0 0.0 0.0 0.0998334 0.9950042\n"
        .to_vec()
}

/// The corridor's first detection frame.
pub fn frame_csv() -> Vec<u8> {
    std::fs::read(datasets().join("corridor-odometry/detections/frame_0000.csv"))
        .expect("the corridor's first frame")
}

/// The corridor's frames after the first, which the CSV target reads beside its case.
pub fn later_frames() -> Vec<PathBuf> {
    (1..4)
        .map(|k| datasets().join(format!("corridor-odometry/detections/frame_{k:04}.csv")))
        .collect()
}

pub fn velodyne() -> Vec<u8> {
    (0..40)
        .flat_map(|i| {
            let a = i as f32 * 0.3;
            [5.0 * a.cos(), 5.0 * a.sin(), -1.5 + 0.01 * i as f32, 0.5]
        })
        .flat_map(f32::to_le_bytes)
        .collect()
}

pub fn kitti_calib() -> Vec<u8> {
    b"P0: 7.070493e+02 0.0 6.040814e+02 0.0 0.0 7.070493e+02 1.805066e+02 0.0 0.0 0.0 1.0 0.0\n\
      P2: 7.070493e+02 0.0 6.040814e+02 4.575831e+01 0.0 7.070493e+02 1.805066e+02 -3.454157e-01 0.0 0.0 1.0 4.981016e-03\n\
      R0_rect: 0.9999128 0.01009263 -0.00851193 -0.01012729 0.9999406 -0.00403767 0.00847068 0.00412352 0.9999556\n\
      Tr_velo_to_cam: 0.00069247 -0.9999722 -0.00275776 -0.02457729 -0.00216411 0.00275071 -0.9999938 -0.06127237 0.9999974 0.00069842 -0.00216218 -0.3321029\n"
        .to_vec()
}

pub fn kitti_poses() -> Vec<u8> {
    b"1 0 0 0 0 1 0 0 0 0 1 0\n\
      0.9998 -0.0199 0 0.5 0.0199 0.9998 0 0.01 0 0 1 0\n\
      0.9992 -0.0399 0 1.0 0.0399 0.9992 0 0.03 0 0 1 0\n"
        .to_vec()
}

pub fn config() -> Vec<u8> {
    fusemap_pipeline::room_job::config::RunConfig::default()
        .to_toml()
        .expect("the default configuration as TOML")
        .into_bytes()
}

fn datasets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../datasets")
}
