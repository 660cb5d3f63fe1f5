//! The KITTI benchmark's formats, so users can try registration and odometry on public data:
//! velodyne scans (`.bin`: little-endian `float32` x, y, z, reflectance per point, metres in
//! the LiDAR frame), the object benchmark's calibration text (`P0..P3` 3 x 4 projection
//! matrices, `R0_rect` 3 x 3, `Tr_velo_to_cam` 3 x 4, one `KEY: values` line each), and the
//! odometry benchmark's poses (one row-major 3 x 4 `[R | t]` of twelve numbers per line, no
//! time stamps).

use crate::atomic::write_atomic;
use crate::{IoError, Result};
use fusemap_core::{AttributeColumn, PointCloud, Pose, Trajectory, TrajectorySample};
use nalgebra::{Matrix3, Matrix3x4, Matrix4, Rotation3, Translation3, UnitQuaternion};
use std::io::Write;
use std::path::Path;

/// Reads a velodyne scan: positions and a `reflectance` column, in frame `velodyne`.
pub fn read_velodyne(path: &Path) -> Result<PointCloud> {
    let bytes = crate::input_file::read_bytes(path)?;
    if bytes.len() % 16 != 0 {
        return Err(IoError::format(
            path,
            format!(
                "{} bytes is not a whole number of 16-byte points (x, y, z, reflectance as float32)",
                bytes.len()
            ),
        ));
    }
    let f = |c: &[u8]| f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    let mut positions = Vec::with_capacity(bytes.len() / 16);
    let mut reflectance = Vec::with_capacity(bytes.len() / 16);
    for (i, p) in bytes.chunks_exact(16).enumerate() {
        let v = [f(&p[0..4]), f(&p[4..8]), f(&p[8..12]), f(&p[12..16])];
        if v.iter().any(|x| !x.is_finite()) {
            return Err(IoError::format(path, format!("point {i} is not finite")));
        }
        positions.push([v[0], v[1], v[2]]);
        reflectance.push(v[3]);
    }
    PointCloud::new(positions, "velodyne", 0)
        .with_column("reflectance", AttributeColumn::F32(reflectance))
        .map_err(|e| IoError::format(path, e.to_string()))
}

/// Writes a velodyne scan: each point's x, y, z and `reflectance` as little-endian float32,
/// to a temporary file renamed into place.
pub fn write_velodyne(path: &Path, positions: &[[f32; 3]], reflectance: &[f32]) -> Result<()> {
    if positions.len() != reflectance.len() {
        return Err(IoError::format(
            path,
            format!(
                "{} positions but {} reflectances",
                positions.len(),
                reflectance.len()
            ),
        ));
    }
    write_atomic(path, |w| {
        for (p, r) in positions.iter().zip(reflectance) {
            for v in [p[0], p[1], p[2], *r] {
                w.write_all(&v.to_le_bytes())
                    .map_err(|e| IoError::os(path, e))?;
            }
        }
        Ok(())
    })
}

/// The calibration of one KITTI frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KittiCalib {
    /// Left colour camera's rectified projection matrix.
    pub p2: Matrix3x4<f64>,
    pub r0_rect: Matrix3<f64>,
    pub tr_velo_to_cam: Matrix3x4<f64>,
}

impl KittiCalib {
    /// Camera 2's intrinsic matrix `K`: the left 3 x 3 of `P2`.
    pub fn camera_matrix(&self) -> Matrix3<f64> {
        self.p2.fixed_view::<3, 3>(0, 0).into_owned()
    }

    /// `T_camera2_velodyne = [I | t2] R0_rect Tr_velo_to_cam`: LiDAR points into camera 2's
    /// own frame, so that `K T x` is the devkit's `P2 R0_rect Tr_velo_to_cam x`. `P2 = K [I |
    /// t2]` in the rectified reference camera's frame, so `t2 = K^-1 P2[:, 3]`: camera 2 sits
    /// about 6 cm beside the reference camera 0, an offset that leaving out the fourth
    /// column would put into the extrinsic. Fails when `K` is singular.
    pub fn t_camera_lidar(&self) -> Result<Pose> {
        let k = self.camera_matrix();
        let t2 = k.try_inverse().ok_or_else(|| {
            IoError::format(
                Path::new("KITTI calibration"),
                "P2's camera matrix is singular",
            )
        })? * self.p2.column(3);
        let mut offset = Matrix4::identity();
        offset.fixed_view_mut::<3, 1>(0, 3).copy_from(&t2);
        let mut r0 = Matrix4::identity();
        r0.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.r0_rect);
        let mut tr = Matrix4::identity();
        tr.fixed_view_mut::<3, 4>(0, 0)
            .copy_from(&self.tr_velo_to_cam);
        let m = offset * r0 * tr;
        Ok(Pose::from_parts(
            Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
            nearest_rotation(&m.fixed_view::<3, 3>(0, 0).into_owned()),
        ))
    }
}

/// Parses an object-benchmark calibration file (`P2`, `R0_rect` and `Tr_velo_to_cam` are
/// required).
pub fn read_calib(path: &Path) -> Result<KittiCalib> {
    let text = crate::input_file::read_text(path)?;
    let get = |key: &str, n: usize| keyed_values(&text, path, key, n);
    checked(
        KittiCalib {
            p2: Matrix3x4::from_row_slice(&get("P2", 12)?),
            r0_rect: Matrix3::from_row_slice(&get("R0_rect", 9)?),
            tr_velo_to_cam: Matrix3x4::from_row_slice(&get("Tr_velo_to_cam", 12)?),
        },
        path,
    )
}

/// Parses a raw recording's calibration: `calib_cam_to_cam.txt` (`P_rect_02`, `R_rect_00`)
/// and `calib_velo_to_cam.txt` (`R`, `T`), into the object benchmark's terms.
pub fn read_raw_calib(cam_to_cam: &Path, velo_to_cam: &Path) -> Result<KittiCalib> {
    let cam = crate::input_file::read_text(cam_to_cam)?;
    let velo = crate::input_file::read_text(velo_to_cam)?;
    let r = keyed_values(&velo, velo_to_cam, "R", 9)?;
    let t = keyed_values(&velo, velo_to_cam, "T", 3)?;
    let mut tr = Matrix3x4::zeros();
    tr.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&Matrix3::from_row_slice(&r));
    tr.set_column(3, &nalgebra::Vector3::from_row_slice(&t));
    checked(
        KittiCalib {
            p2: Matrix3x4::from_row_slice(&keyed_values(&cam, cam_to_cam, "P_rect_02", 12)?),
            r0_rect: Matrix3::from_row_slice(&keyed_values(&cam, cam_to_cam, "R_rect_00", 9)?),
            tr_velo_to_cam: tr,
        },
        cam_to_cam,
    )
}

/// The `n` numbers of the `key: values` line of `text` (read from `path`).
fn keyed_values(text: &str, path: &Path, key: &str, n: usize) -> Result<Vec<f64>> {
    let (number, at, line) = crate::text_lines::numbered_lines(text)
        .find(|(_, _, l)| l.split_once(':').is_some_and(|(k, _)| k.trim() == key))
        .ok_or_else(|| IoError::format(path, format!("no {key} line")))?;
    let bad = |what: String| IoError::at(path, at, format!("line {}: {key}: {what}", number + 1));
    let values: Vec<f64> = line
        .split_once(':')
        .map(|(_, v)| v)
        .unwrap_or("")
        .split_whitespace()
        .map(|v| v.parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| bad(e.to_string()))?;
    if values.len() != n || values.iter().any(|v| !v.is_finite()) {
        return Err(bad(format!(
            "{} values, {n} finite ones expected",
            values.len()
        )));
    }
    Ok(values)
}

/// `calib` once its camera matrix is known to be invertible.
fn checked(calib: KittiCalib, path: &Path) -> Result<KittiCalib> {
    if calib.camera_matrix().try_inverse().is_none() {
        return Err(IoError::format(path, "P2's camera matrix is singular"));
    }
    let tr = calib.tr_velo_to_cam.fixed_view::<3, 3>(0, 0).into_owned();
    for (name, r) in [
        ("R0_rect", calib.r0_rect),
        ("Tr_velo_to_cam's 3 x 3 part", tr),
    ] {
        if !is_rotation(&r) {
            return Err(IoError::format(path, format!("{name} is not a rotation")));
        }
    }
    Ok(calib)
}

/// Whether `r` is a rotation to the precision KITTI's files print (`R R^T` within 1e-4 of the
/// identity, determinant positive).
fn is_rotation(r: &Matrix3<f64>) -> bool {
    ((r * r.transpose()) - Matrix3::identity()).amax() <= 1e-4 && r.determinant() > 0.0
}

/// The rotation nearest `m` (at most 100 iterations: `m` is already a rotation to 1e-4, or
/// nearly, where this is called).
fn nearest_rotation(m: &Matrix3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_eps(
        m,
        1e-12,
        100,
        Rotation3::identity(),
    ))
}

/// Reads a KITTI odometry pose file. Line `k` gets the stamp `k` seconds (the format has
/// none), so two such files pair pose by pose.
pub fn read_kitti_poses(path: &Path) -> Result<Trajectory> {
    let text = crate::input_file::read_text(path)?;
    let mut samples = Vec::new();
    for (n, at, line) in crate::text_lines::numbered_lines(&text) {
        if line.trim().is_empty() {
            continue;
        }
        let bad = |what: String| IoError::at(path, at, format!("line {}: {what}", n + 1));
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|w| {
                w.parse::<f64>()
                    .map_err(|_| bad(format!("'{w}' is not a number")))
            })
            .collect::<Result<_>>()?;
        if v.len() != 12 || v.iter().any(|x| !x.is_finite()) {
            return Err(bad(format!("{} values, 12 finite ones expected", v.len())));
        }
        let m = Matrix3x4::from_row_slice(&v);
        let r = m.fixed_view::<3, 3>(0, 0).into_owned();
        if !is_rotation(&r) {
            return Err(bad("the 3 x 3 part is not a rotation".into()));
        }
        let rotation = nearest_rotation(&r);
        samples.push(TrajectorySample {
            stamp_ns: samples.len() as u64 * 1_000_000_000,
            pose: Pose::from_parts(Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]), rotation),
        });
    }
    Trajectory::from_samples(samples).map_err(|e| IoError::content(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scan_and_a_calibration_file_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let bin = dir.path().join("000000.bin");
        let pts = [[1.0f32, 2.0, 3.0, 0.5], [-4.0, 5.5, 0.25, 0.0]];
        let bytes: Vec<u8> = pts.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        std::fs::write(&bin, &bytes).unwrap();
        let c = read_velodyne(&bin).unwrap();
        assert_eq!(c.positions(), &[[1.0, 2.0, 3.0], [-4.0, 5.5, 0.25]]);
        std::fs::write(&bin, &bytes[..30]).unwrap();
        assert!(
            read_velodyne(&bin)
                .unwrap_err()
                .to_string()
                .contains("30 bytes")
        );
        let calib = dir.path().join("000000.txt");
        std::fs::write(
            &calib,
            "P0: 7.07e2 0 6.04e2 0 0 7.07e2 1.8e2 0 0 0 1 0\n\
             P2: 7.07e2 0 6.04e2 4.5e1 0 7.07e2 1.8e2 -0.3 0 0 1 4.9e-3\n\
             R0_rect: 1 0 0 0 1 0 0 0 1\n\
             Tr_velo_to_cam: 0 -1 0 0.1 0 0 -1 -0.2 1 0 0 -0.3\n",
        )
        .unwrap();
        let k = read_calib(&calib).unwrap();
        assert_eq!(k.p2[(0, 3)], 45.0);
        // The LiDAR's forward axis (x) is the camera's optical axis (z); camera 2's frame is
        // the reference camera's moved by t2 = K^-1 P2[:, 3].
        let t = k.t_camera_lidar().unwrap();
        let fwd = t * nalgebra::Point3::new(1.0, 0.0, 0.0);
        let t2 = nalgebra::Vector3::new(
            (45.0 - 604.0 * 4.9e-3) / 707.0,
            (-0.3 - 180.0 * 4.9e-3) / 707.0,
            4.9e-3,
        );
        assert!((fwd.coords - nalgebra::Vector3::new(0.1, -0.2, 0.7) - t2).norm() < 1e-12);
        // K T x projects where the devkit's P2 R0_rect Tr_velo_to_cam x does.
        let x = nalgebra::Point3::new(12.0, -3.0, 0.5);
        let ours = k.camera_matrix() * (t * x).coords;
        let devkit = k.p2 * (k.r0_rect * k.tr_velo_to_cam * x.to_homogeneous()).push(1.0);
        assert!(
            (ours / ours.z - devkit / devkit.z).norm() < 1e-9,
            "{ours} {devkit}"
        );
        let refused = |text: &str| {
            std::fs::write(&calib, text).unwrap();
            read_calib(&calib).unwrap_err().to_string()
        };
        let e = refused(
            "P2: 0 0 0 0 0 0 0 0 0 0 0 0\nR0_rect: 1 0 0 0 1 0 0 0 1\n\
             Tr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n",
        );
        assert!(e.contains("000000.txt") && e.contains("singular"), "{e}");
        // An R0_rect that is no rotation (found by the CLI fuzz campaign: nalgebra's unbounded
        // nearest-rotation iteration hung on it) is refused by name.
        let e = refused(
            "P2: 700 0 600 0 0 700 180 0 0 0 1 0\nR0_rect: 1 4294967295 0 0 1 0 0 0 1\n\
             Tr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n",
        );
        assert!(e.contains("R0_rect is not a rotation"), "{e}");
        let e = refused("P0: 1\nP2: 1 2 3\n");
        assert!(
            e.contains("at byte 6: line 2: P2: 3 values, 12 finite ones expected"),
            "{e}"
        );
    }

    #[test]
    fn odometry_poses_read_back_and_bad_rows_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("00.txt");
        std::fs::write(
            &f,
            "1 0 0 0 0 1 0 0 0 0 1 0\n0 -1 0 1.5 1 0 0 2 0 0 1 -0.5\n",
        )
        .unwrap();
        let t = read_kitti_poses(&f).unwrap();
        assert_eq!(t.len(), 2);
        let p = t.samples()[1];
        assert_eq!(p.stamp_ns, 1_000_000_000);
        assert!(
            (p.pose.translation.vector - nalgebra::Vector3::new(1.5, 2.0, -0.5)).norm() < 1e-12
        );
        assert!((p.pose.rotation.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        std::fs::write(&f, "1 0 0 0 0 1 0 0 0 0 2 0\n").unwrap();
        let e = read_kitti_poses(&f).unwrap_err().to_string();
        assert!(e.contains("line 1") && e.contains("rotation"), "{e}");
        std::fs::write(&f, "1 0 0 0\n").unwrap();
        assert!(
            read_kitti_poses(&f)
                .unwrap_err()
                .to_string()
                .contains("4 values")
        );
    }

    /// A raw recording's two calibration files say what an object frame's one file says.
    #[test]
    fn raw_calibration_files_match_the_object_layout() {
        let dir = tempfile::tempdir().unwrap();
        let (cam, velo, obj) = (
            dir.path().join("calib_cam_to_cam.txt"),
            dir.path().join("calib_velo_to_cam.txt"),
            dir.path().join("000000.txt"),
        );
        std::fs::write(
            &cam,
            "calib_time: 09-Jan-2012 13:57:47\ncorner_dist: 9.950000e-02\n\
             S_rect_02: 1.242000e+03 3.750000e+02\n\
             R_rect_00: 0.9999 0.0098 -0.0074 -0.0099 0.9999 -0.0043 0.0074 0.0044 1.0\n\
             P_rect_02: 7.2e2 0 6.1e2 4.5e1 0 7.2e2 1.7e2 0.2 0 0 1 2.7e-3\n",
        )
        .unwrap();
        std::fs::write(
            &velo,
            "calib_time: 15-Mar-2012 11:37:16\n\
             R: 7.5e-3 -0.99997 -6.2e-4 1.5e-2 7.3e-4 -0.99989 0.99986 7.5e-3 1.5e-2\n\
             T: -4.1e-3 -7.6e-2 -2.7e-1\ndelta_f: 0 0\ndelta_c: 0 0\n",
        )
        .unwrap();
        std::fs::write(
            &obj,
            "P2: 7.2e2 0 6.1e2 4.5e1 0 7.2e2 1.7e2 0.2 0 0 1 2.7e-3\n\
             R0_rect: 0.9999 0.0098 -0.0074 -0.0099 0.9999 -0.0043 0.0074 0.0044 1.0\n\
             Tr_velo_to_cam: 7.5e-3 -0.99997 -6.2e-4 -4.1e-3 1.5e-2 7.3e-4 -0.99989 -7.6e-2 \
             0.99986 7.5e-3 1.5e-2 -2.7e-1\n",
        )
        .unwrap();
        let raw = read_raw_calib(&cam, &velo).unwrap();
        assert_eq!(raw, read_calib(&obj).unwrap());
        std::fs::write(&velo, "R: 1 0 0 0 1 0 0 0 1\n").unwrap();
        let e = read_raw_calib(&cam, &velo).unwrap_err().to_string();
        assert!(
            e.contains("no T line") && e.contains("calib_velo_to_cam"),
            "{e}"
        );
    }
}
