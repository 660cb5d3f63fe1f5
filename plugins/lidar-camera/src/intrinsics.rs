//! Camera intrinsics from views of a planar target with known corner positions (Zhang 2000):
//! a homography per view by the normalised DLT; Zhang's closed form for `K` from the
//! constraints `h1^T B h2 = 0`, `h1^T B h1 = h2^T B h2` on `B = K^-T K^-1`; each view's pose from
//! its homography; then Levenberg-Marquardt over `fx, fy, cx, cy`, Brown-Conrady
//! `k1 k2 p1 p2 k3` and every view's pose on the pixel reprojection error. Corner detection is
//! not part of this module: it takes the detected corners.

use crate::least_squares::{normaliser, null_vector};
use fusemap_core::camera::CameraModel;
use fusemap_core::least_squares::{jacobian, levenberg_marquardt};
use fusemap_core::{CoreError, Pose, Result};
use nalgebra::{
    DMatrix, DVector, Matrix3, Point2, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};

/// One view: the target's corners (target frame, z = 0) and where they were detected.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    pub target: Vec<Point2<f64>>,
    pub image: Vec<Point2<f64>>,
}

/// The calibration result.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    pub camera: CameraModel,
    /// `T_camera_target` per view.
    pub poses: Vec<Pose>,
    /// RMS reprojection error per view and over all corners, pixels.
    pub view_rms: Vec<f64>,
    pub rms: f64,
    /// Standard deviations of `fx, fy, cx, cy, k1, k2, p1, p2, k3` from the residual variance
    /// and `(J^T J)^-1` at the solution (as OpenCV's `stdDeviationsIntrinsics`).
    pub std_dev: [f64; 9],
}

/// The homography `x ~ H X` of a view (normalised DLT, at least 4 corners).
pub fn homography(from: &[Point2<f64>], to: &[Point2<f64>]) -> Result<Matrix3<f64>> {
    if from.len() != to.len() || from.len() < 4 {
        return Err(CoreError::invalid(
            "homography",
            format!(
                "{} and {} points; at least 4 pairs are needed",
                from.len(),
                to.len()
            ),
        ));
    }
    // Hartley's normalisation of each side, as a matrix.
    let norm = |p: &[Point2<f64>]| -> Result<Matrix3<f64>> {
        let pts: Vec<[f64; 2]> = p.iter().map(|q| [q.x, q.y]).collect();
        let (c, s) = normaliser(&pts, 2f64.sqrt(), "homography")?;
        Ok(Matrix3::new(
            s,
            0.0,
            -s * c[0],
            0.0,
            s,
            -s * c[1],
            0.0,
            0.0,
            1.0,
        ))
    };
    let (ta, tb) = (norm(from)?, norm(to)?);
    let mut a = DMatrix::<f64>::zeros(2 * from.len(), 9);
    for (i, (p, q)) in from.iter().zip(to).enumerate() {
        let x = ta * p.to_homogeneous();
        let u = tb * q.to_homogeneous();
        for k in 0..3 {
            a[(2 * i, 3 + k)] = -x[k];
            a[(2 * i, 6 + k)] = u.y * x[k];
            a[(2 * i + 1, k)] = x[k];
            a[(2 * i + 1, 6 + k)] = -u.x * x[k];
        }
    }
    let null = null_vector(a, "homography")?;
    let h = Matrix3::from_row_slice(&null);
    let inv = tb
        .try_inverse()
        .ok_or_else(|| CoreError::invalid("homography", "singular normalisation"))?;
    Ok(inv * h * ta)
}

/// Zhang's closed-form `K` (zero skew) from at least three homographies.
fn closed_form(hs: &[Matrix3<f64>]) -> Result<Matrix3<f64>> {
    let v = |h: &Matrix3<f64>, i: usize, j: usize| {
        let (a, b) = (h.column(i), h.column(j));
        [
            a[0] * b[0],
            a[0] * b[1] + a[1] * b[0],
            a[1] * b[1],
            a[2] * b[0] + a[0] * b[2],
            a[2] * b[1] + a[1] * b[2],
            a[2] * b[2],
        ]
    };
    // Rows: v12, v11 - v22 per view, and zero skew (B12 = 0).
    let mut m = DMatrix::<f64>::zeros(2 * hs.len() + 1, 6);
    for (k, h) in hs.iter().enumerate() {
        let (v12, v11, v22) = (v(h, 0, 1), v(h, 0, 0), v(h, 1, 1));
        for c in 0..6 {
            m[(2 * k, c)] = v12[c];
            m[(2 * k + 1, c)] = v11[c] - v22[c];
        }
    }
    m[(2 * hs.len(), 1)] = 1.0;
    let null = null_vector(m, "intrinsics")?;
    let b = null;
    let (b11, b12, b22, b13, b23, b33) = (b[0], b[1], b[2], b[3], b[4], b[5]);
    let v0 = (b12 * b13 - b11 * b23) / (b11 * b22 - b12 * b12);
    let lambda = b33 - (b13 * b13 + v0 * (b12 * b13 - b11 * b23)) / b11;
    let alpha = (lambda / b11).sqrt();
    let beta = (lambda * b11 / (b11 * b22 - b12 * b12)).sqrt();
    let u0 = -b13 * alpha * alpha / lambda;
    if ![alpha, beta, u0, v0].iter().all(|x| x.is_finite()) || alpha <= 0.0 || beta <= 0.0 {
        return Err(CoreError::invalid(
            "intrinsics",
            "the views do not constrain the camera (too few, or all parallel to each other)",
        ));
    }
    Ok(Matrix3::new(alpha, 0.0, u0, 0.0, beta, v0, 0.0, 0.0, 1.0))
}

/// A view's pose from its homography and `K`: `[r1 r2 t] ~ K^-1 H`, `r3 = r1 x r2`, projected
/// onto SO(3).
fn pose_from_homography(k: &Matrix3<f64>, h: &Matrix3<f64>) -> Option<Pose> {
    let m = k.try_inverse()? * h;
    let s = 1.0 / m.column(0).norm();
    let (r1, r2, t) = (m.column(0) * s, m.column(1) * s, m.column(2) * s);
    let (r1, r2, t) = if t.z < 0.0 {
        (-r1, -r2, -t)
    } else {
        (r1, r2, t)
    };
    let r = Matrix3::from_columns(&[r1, r2, r1.cross(&r2)]);
    let svd = r.svd(true, true);
    let rot = svd.u? * svd.v_t?;
    Some(Pose::from_parts(
        Translation3::from(t),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rot)),
    ))
}

/// Parameters: `[fx, fy, cx, cy, k1, k2, p1, p2, k3]`, then 6 per view (rotation vector,
/// translation).
fn unpack(p: &DVector<f64>, width: u32, height: u32, views: usize) -> (CameraModel, Vec<Pose>) {
    let camera = CameraModel {
        width,
        height,
        fx: p[0],
        fy: p[1],
        cx: p[2],
        cy: p[3],
        distortion: [p[4], p[5], p[6], p[7], p[8]],
    };
    let poses = (0..views)
        .map(|v| {
            let o = 9 + 6 * v;
            Pose::from_parts(
                Translation3::new(p[o + 3], p[o + 4], p[o + 5]),
                UnitQuaternion::from_scaled_axis(Vector3::new(p[o], p[o + 1], p[o + 2])),
            )
        })
        .collect();
    (camera, poses)
}

fn residuals(p: &DVector<f64>, views: &[View], width: u32, height: u32) -> DVector<f64> {
    let (camera, poses) = unpack(p, width, height, views.len());
    let n: usize = views.iter().map(|v| v.target.len()).sum();
    let mut r = DVector::zeros(2 * n);
    let mut i = 0;
    for (view, pose) in views.iter().zip(&poses) {
        for (t, u) in view.target.iter().zip(&view.image) {
            let px = camera
                .project(&(pose * Point3::new(t.x, t.y, 0.0)))
                .unwrap_or(Point2::new(1e6, 1e6));
            r[i] = px.x - u.x;
            r[i + 1] = px.y - u.y;
            i += 2;
        }
    }
    r
}

/// Calibrates a `width x height` camera from at least three views of at least 6 corners.
pub fn calibrate(views: &[View], width: u32, height: u32) -> Result<Calibration> {
    if views.len() < 3 {
        return Err(CoreError::invalid(
            "intrinsics",
            format!("{} views; at least 3 are needed", views.len()),
        ));
    }
    if let Some(i) = views
        .iter()
        .position(|v| v.target.len() != v.image.len() || v.target.len() < 6)
    {
        return Err(CoreError::invalid(
            "intrinsics",
            format!("view {i} has fewer than 6 corners or a count mismatch"),
        ));
    }
    let hs = views
        .iter()
        .map(|v| homography(&v.target, &v.image))
        .collect::<Result<Vec<_>>>()?;
    let k = closed_form(&hs)?;
    let mut p = DVector::zeros(9 + 6 * views.len());
    p[0] = k[(0, 0)];
    p[1] = k[(1, 1)];
    p[2] = k[(0, 2)];
    p[3] = k[(1, 2)];
    for (v, h) in hs.iter().enumerate() {
        let pose = pose_from_homography(&k, h)
            .ok_or_else(|| CoreError::invalid("intrinsics", format!("view {v}: no pose")))?;
        let o = 9 + 6 * v;
        let rv = pose.rotation.scaled_axis();
        for c in 0..3 {
            p[o + c] = rv[c];
            p[o + 3 + c] = pose.translation.vector[c];
        }
    }
    let f = |q: &DVector<f64>| residuals(q, views, width, height);
    p = levenberg_marquardt(p, f);
    let r = f(&p);
    let j = jacobian(&p, &r, &f);
    let dof = (r.len() as f64 - p.len() as f64).max(1.0);
    let variance = r.norm_squared() / dof;
    let cov = (j.transpose() * &j)
        .try_inverse()
        .unwrap_or_else(|| DMatrix::from_element(p.len(), p.len(), f64::NAN));
    let std_dev = std::array::from_fn(|k| (cov[(k, k)] * variance).sqrt());
    let (camera, poses) = unpack(&p, width, height, views.len());
    let mut view_rms = Vec::new();
    let mut at = 0;
    for v in views {
        let n = v.target.len();
        let se: f64 = r.rows(at, 2 * n).norm_squared();
        view_rms.push((se / n as f64).sqrt());
        at += 2 * n;
    }
    let total: usize = views.iter().map(|v| v.target.len()).sum();
    Ok(Calibration {
        camera,
        poses,
        view_rms,
        rms: (r.norm_squared() / total as f64).sqrt(),
        std_dev,
    })
}
