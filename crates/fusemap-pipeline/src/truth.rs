//! A simulated dataset's truth extrinsics (`truth/extrinsics.toml`, `T_a_b` tables), which the
//! jobs report their errors against.

use fusemap_core::{Pose, PoseRecord};
use fusemap_io::manifest::DatasetManifest;
use serde::Serialize;
use std::path::Path;

/// Errors of an extrinsic against the truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseError {
    pub rotation_deg: f64,
    pub translation_m: f64,
}

impl PoseError {
    /// The rotation angle and translation distance between `estimate` and `truth`.
    pub fn between(estimate: &Pose, truth: &Pose) -> Self {
        PoseError {
            rotation_deg: estimate.rotation.angle_to(&truth.rotation).to_degrees(),
            translation_m: (estimate.translation.vector - truth.translation.vector).norm(),
        }
    }
}

/// The pose `key` (e.g. `T_camera_lidar`) of a simulated dataset's truth extrinsics, when it
/// has them.
pub fn truth_extrinsic(root: &Path, m: &DatasetManifest, key: &str) -> Option<Pose> {
    let text = std::fs::read_to_string(root.join(m.truth.get("extrinsics")?)).ok()?;
    let t: toml::Table = text.parse().ok()?;
    let rec: PoseRecord = t.get(key)?.clone().try_into().ok()?;
    rec.to_pose()
}
