//! A pose as the six parameters the least-squares fits move: the rotation vector (axis times
//! angle, radians) and the translation (metres).

use crate::Pose;
use nalgebra::{DVector, Translation3, UnitQuaternion, Vector3};

/// `[rx, ry, rz, tx, ty, tz]` of `pose`.
pub fn params_of(pose: &Pose) -> DVector<f64> {
    let r = pose.rotation.scaled_axis();
    let t = pose.translation.vector;
    DVector::from_vec(vec![r.x, r.y, r.z, t.x, t.y, t.z])
}

/// The pose of `[rx, ry, rz, tx, ty, tz]`.
pub fn pose_of(p: &DVector<f64>) -> Pose {
    Pose::from_parts(
        Translation3::new(p[3], p[4], p[5]),
        UnitQuaternion::from_scaled_axis(Vector3::new(p[0], p[1], p[2])),
    )
}
