//! Detection frames for radar odometry (filled in below).

use serde::Deserialize;

/// Settings of a detection-level run.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OdometryDef {}

impl OdometryDef {
    pub(crate) fn check(&self, _scene: &crate::scene::Scene, _file: &str) -> crate::Result<()> {
        Ok(())
    }
}
