//! 3-D point-to-point ICP weighed against a prior pose, the registration step of the SE(3)
//! radar odometry. Each source point, moved by the current estimate `T`, pairs with its
//! nearest target point (a kiddo 3-D tree) within the pair distance, which shrinks from
//! `max_pair_m` to a third of it over the iterations as in the planar ICP ([`crate::icp`]).
//! A pair's residual is `r = T p - q`; the prior adds six weighted residuals: the translation's
//! deviation in the prior's own axes, `R0^T (t - t0) / sigma`, and the rotation's,
//! `log(R R0^T) / sigma`. Gauss-Newton in the left perturbation `T <- exp(w, d) T`, under which
//! `d(T p)/d(w, d) = [-[T p]x, I]`, `d(t)/d(w, d) = [-[t]x, I]` and `d log(R R0^T)/dw = I` near
//! the prior; it stops when the step is under 1e-8.

use crate::icp::IcpSettings;
use crate::icp3d::target_tree;
use fusemap_core::{CoreError, Pose, Result};
use kiddo::SquaredEuclidean;
use nalgebra::{Matrix3, Matrix6, Point3, SMatrix, Translation3, UnitQuaternion, Vector3, Vector6};

/// A prior pose and its standard deviations: along the prior's x, y and z (metres) and about
/// x, y and z (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prior3 {
    pub pose: Pose,
    pub sigma: [f64; 6],
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The pose taking `source` into the frame of `target`, from `prior.pose`. Fails when fewer
/// than `min_pairs` points pair up, on a non-finite point, or when the normal equations are
/// singular.
pub fn icp_3d_with_prior(
    source: &[Point3<f64>],
    target: &[Point3<f64>],
    prior: Prior3,
    s: &IcpSettings,
) -> Result<Pose> {
    const WHAT: &str = "3-D ICP with a prior";
    let tree = target_tree(source, target, s.min_pairs, WHAT)?;
    let w = prior.sigma.map(|v| 1.0 / v.max(1e-9));
    let r0 = prior.pose.rotation;
    let mut t = prior.pose;
    for it in 0..s.iterations {
        let frac = it as f64 / (s.iterations.max(2) - 1) as f64;
        let max_d = s.max_pair_m * (1.0 - frac * 2.0 / 3.0);
        let mut h = Matrix6::<f64>::zeros();
        let mut g = Vector6::<f64>::zeros();
        let mut pairs = 0;
        for p in source {
            let q = t * p;
            let near = tree
                .query(&[q.x, q.y, q.z])
                .nearest_one::<SquaredEuclidean<f64>>()
                .execute();
            if near.distance > max_d * max_d {
                continue;
            }
            let mut j = SMatrix::<f64, 3, 6>::zeros();
            j.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(-skew(&q.coords)));
            j.fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&Matrix3::identity());
            h += j.transpose() * j;
            g += j.transpose() * (q - target[near.item as usize]);
            pairs += 1;
        }
        if pairs < s.min_pairs {
            return Err(CoreError::invalid(
                WHAT,
                format!(
                    "only {pairs} points pair within {max_d:.2} m (at least {} needed)",
                    s.min_pairs
                ),
            ));
        }
        let tv = t.translation.vector;
        let mut jt = SMatrix::<f64, 3, 6>::zeros();
        jt.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-skew(&tv)));
        jt.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&Matrix3::identity());
        let jt = r0.to_rotation_matrix().matrix().transpose() * jt;
        let et = r0.inverse() * (tv - prior.pose.translation.vector);
        let er = (t.rotation * r0.inverse()).scaled_axis();
        for i in 0..3 {
            let row = jt.row(i) * w[i];
            h += row.transpose() * row;
            g += row.transpose() * (et[i] * w[i]);
            let wr = w[3 + i] * w[3 + i];
            h[(i, i)] += wr;
            g[i] += wr * er[i];
        }
        let step = h
            .lu()
            .solve(&(-g))
            .ok_or_else(|| CoreError::invalid(WHAT, "the normal equations are singular"))?;
        let turn = UnitQuaternion::from_scaled_axis(step.fixed_rows::<3>(0).into_owned());
        t = Pose::from_parts(
            Translation3::from(step.fixed_rows::<3>(3).into_owned()),
            turn,
        ) * t;
        if step.norm() < 1e-8 {
            break;
        }
    }
    Ok(t)
}
