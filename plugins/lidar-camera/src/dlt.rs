//! The normalised direct linear transform (Hartley and Zisserman, algorithm 7.1; seed 002's
//! equations): each pair `x ~ P X` gives two rows of `A p = 0` for the 12 entries of the
//! 3 x 4 projection matrix `P`; after moving the points' centroids to the origin and scaling
//! them to mean distance `sqrt 3` (3D) and `sqrt 2` (2D), `p` is the right singular vector of
//! the smallest singular value, and the normalisation is undone. `P = K [R | t]` follows from
//! the RQ decomposition of its left 3 x 3 block (`K` upper triangular with a positive
//! diagonal, `R` a rotation) and `t = K^-1 p_4`.

use crate::Pair;
use crate::least_squares::{normaliser, null_vector};
use fusemap_core::{CoreError, Pose, Result};
use nalgebra::{
    DMatrix, Matrix3, Matrix3x4, Point2, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};

/// A projection matrix and its decomposition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dlt {
    pub p: Matrix3x4<f64>,
    /// Intrinsics, `K[2][2] = 1`.
    pub k: Matrix3<f64>,
    /// `T_camera_lidar`.
    pub pose: Pose,
}

impl Dlt {
    /// Projects a LiDAR point with `P` (`None` behind the camera).
    pub fn project(&self, x: &Point3<f64>) -> Option<Point2<f64>> {
        let h = self.p * x.to_homogeneous();
        (h.z > 0.0).then(|| Point2::new(h.x / h.z, h.y / h.z))
    }
}

/// Fits `P` to at least 6 pairs. Fails with fewer, on non-finite input, and when the 3D points
/// are coplanar or collinear (the DLT is then degenerate: a plane fixes only a homography).
pub fn dlt(pairs: &[Pair]) -> Result<Dlt> {
    if pairs.len() < 6 {
        return Err(CoreError::invalid(
            "DLT",
            format!("{} point pairs; at least 6 are needed", pairs.len()),
        ));
    }
    let finite = |p: &Pair| {
        p.point
            .coords
            .iter()
            .chain(p.pixel.coords.iter())
            .all(|v| v.is_finite())
    };
    if let Some(i) = pairs.iter().position(|p| !finite(p)) {
        return Err(CoreError::invalid("DLT", format!("pair {i} is not finite")));
    }
    let xs: Vec<[f64; 3]> = pairs.iter().map(|p| p.point.coords.into()).collect();
    let us: Vec<[f64; 2]> = pairs.iter().map(|p| p.pixel.coords.into()).collect();
    let (c3, s3) = normaliser(&xs, 3f64.sqrt(), "DLT")?;
    let (c2, s2) = normaliser(&us, 2f64.sqrt(), "DLT")?;
    // Planarity: the smallest spread of the centred 3D points against the largest.
    let mut cov = Matrix3::zeros();
    for x in &xs {
        let d = Vector3::new(x[0] - c3[0], x[1] - c3[1], x[2] - c3[2]);
        cov += d * d.transpose();
    }
    let ev = cov.symmetric_eigenvalues();
    let (lo, hi) = (ev.min(), ev.max());
    if lo.is_nan() || lo <= 1e-6 * hi {
        return Err(CoreError::invalid(
            "DLT",
            "the 3D points are coplanar (or collinear): use PnP with known intrinsics",
        ));
    }
    let mut a = DMatrix::<f64>::zeros(2 * pairs.len(), 12);
    for (i, (x, u)) in xs.iter().zip(&us).enumerate() {
        let xn = [
            (x[0] - c3[0]) * s3,
            (x[1] - c3[1]) * s3,
            (x[2] - c3[2]) * s3,
            1.0,
        ];
        let (un, vn) = ((u[0] - c2[0]) * s2, (u[1] - c2[1]) * s2);
        for k in 0..4 {
            a[(2 * i, 4 + k)] = -xn[k];
            a[(2 * i, 8 + k)] = vn * xn[k];
            a[(2 * i + 1, k)] = xn[k];
            a[(2 * i + 1, 8 + k)] = -un * xn[k];
        }
    }
    let pn = Matrix3x4::from_row_slice(&null_vector(a, "DLT")?);
    // Undo the normalisations: P = T2^-1 Pn T3.
    let t2_inv = Matrix3::new(1.0 / s2, 0.0, c2[0], 0.0, 1.0 / s2, c2[1], 0.0, 0.0, 1.0);
    let mut t3 = nalgebra::Matrix4::identity() * s3;
    t3[(3, 3)] = 1.0;
    for k in 0..3 {
        t3[(k, 3)] = -c3[k] * s3;
    }
    let mut p = t2_inv * pn * t3;
    // The sign that puts the points in front of the camera.
    let depth = |p: &Matrix3x4<f64>| {
        pairs
            .iter()
            .filter(|q| (p * q.point.to_homogeneous()).z > 0.0)
            .count()
    };
    if depth(&p) * 2 < pairs.len() {
        p = -p;
    }
    let m = p.fixed_view::<3, 3>(0, 0).into_owned();
    let (mut k, r) = rq(&m);
    if r.determinant() < 0.0 {
        // The scale's sign is fixed by the depths; a reflection means the fit is not a camera.
        return Err(CoreError::invalid(
            "DLT",
            "the fitted matrix is not a camera (its rotation part is a reflection)",
        ));
    }
    let scale = k[(2, 2)];
    let p4 = p.column(3) / scale;
    k /= scale;
    let t = k
        .try_inverse()
        .ok_or_else(|| CoreError::invalid("DLT", "singular intrinsics"))?
        * p4;
    Ok(Dlt {
        p: p / scale,
        k,
        pose: Pose::from_parts(
            Translation3::from(t),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
        ),
    })
}

/// `M = K R` with `K` upper triangular, positive diagonal, `R` orthonormal (by QR of the
/// row-reversed transpose).
pub fn rq(m: &Matrix3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
    let flip = Matrix3::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0);
    let qr = (flip * m).transpose().qr();
    let (q, r) = (qr.q(), qr.r());
    let mut k = flip * r.transpose() * flip;
    let mut rot = flip * q.transpose();
    for i in 0..3 {
        if k[(i, i)] < 0.0 {
            for row in 0..3 {
                k[(row, i)] = -k[(row, i)];
            }
            for col in 0..3 {
                rot[(i, col)] = -rot[(i, col)];
            }
        }
    }
    (k, rot)
}
