//! A simulated dataset's truth extrinsics (`truth/extrinsics.toml`, `T_a_b` tables), which the
//! jobs report their errors against.

use fusemap_core::{Pose, PoseRecord};
use fusemap_io::manifest::DatasetManifest;
use std::path::Path;

/// The pose `key` (e.g. `T_camera_lidar`) of a simulated dataset's truth extrinsics, when it
/// has them.
pub fn truth_extrinsic(root: &Path, m: &DatasetManifest, key: &str) -> Option<Pose> {
    let text = std::fs::read_to_string(root.join(m.truth.get("extrinsics")?)).ok()?;
    let t: toml::Table = text.parse().ok()?;
    let rec: PoseRecord = t.get(key)?.clone().try_into().ok()?;
    rec.to_pose()
}
