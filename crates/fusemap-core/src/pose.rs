//! Rigid poses and their plain, serialisable record form.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// A rigid transform `T_parent_child`: `p_parent = T * p_child`.
pub type Pose = Isometry3<f64>;

/// A pose as it appears in manifests and file metadata: translation in metres and a unit
/// quaternion in `[x, y, z, w]` order (the order of TUM files, ROS and Foxglove).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseRecord {
    pub translation: [f64; 3],
    pub rotation_xyzw: [f64; 4],
}

impl From<&Pose> for PoseRecord {
    fn from(p: &Pose) -> Self {
        let t = p.translation.vector;
        let q = p.rotation.quaternion();
        PoseRecord {
            translation: [t.x, t.y, t.z],
            rotation_xyzw: [q.i, q.j, q.k, q.w],
        }
    }
}

impl PoseRecord {
    /// The pose; the quaternion is normalised, and a zero or non-finite one is refused.
    pub fn to_pose(&self) -> Option<Pose> {
        let [x, y, z, w] = self.rotation_xyzw;
        let q = Quaternion::new(w, x, y, z);
        let norm = q.norm();
        if !(norm.is_finite() && norm > 1e-9) || self.translation.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let [tx, ty, tz] = self.translation;
        Some(Isometry3::from_parts(
            Translation3::new(tx, ty, tz),
            UnitQuaternion::from_quaternion(q),
        ))
    }
}

/// A pose as people write it in scene and rig files: translation in metres, roll-pitch-yaw in
/// degrees (applied as `Rz(yaw) Ry(pitch) Rx(roll)`).
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PoseDef {
    pub translation: [f64; 3],
    #[serde(default)]
    pub rpy_deg: [f64; 3],
}

impl PoseDef {
    /// The pose.
    pub fn pose(&self) -> Pose {
        let [r, p, y] = self.rpy_deg.map(f64::to_radians);
        Pose::from_parts(
            Vector3::from(self.translation).into(),
            UnitQuaternion::from_euler_angles(r, p, y),
        )
    }
}
