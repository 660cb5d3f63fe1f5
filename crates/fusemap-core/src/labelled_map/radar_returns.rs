//! The returns of one radar image, placed in the map frame: the voxels a run kept as radar
//! points, each with its power.

use crate::{CoreError, Result};

/// One radar image's kept voxels (e.g. those within a run's dynamic range of the map's
/// strongest return), in the map frame, with their power in dB: `10 log10` of the linear
/// intensity in the units the map points' `intensity` column uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RadarReturns {
    /// A name for the image, unique in the map: letters, digits, `_`, `-` and `.` (it becomes
    /// part of an MCAP topic, `/radar/<name>`).
    pub name: String,
    /// When the capture began, nanoseconds.
    pub stamp_ns: u64,
    pub positions: Vec<[f32; 3]>,
    pub power_db: Vec<f32>,
}

impl RadarReturns {
    /// Checks the name, that there is one power per position, and that every value is finite.
    pub fn validate(&self, source: &str) -> Result<()> {
        let bad = |problem: String| Err(CoreError::invalid(source, problem));
        let name_ok = !self.name.is_empty()
            && self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
        if !name_ok {
            return bad(format!(
                "radar returns name '{}' is empty or has characters other than letters, digits, '_', '-' and '.'",
                self.name
            ));
        }
        if self.positions.len() != self.power_db.len() {
            return bad(format!(
                "radar returns '{}': {} positions but {} power values",
                self.name,
                self.positions.len(),
                self.power_db.len()
            ));
        }
        if let Some(i) = self
            .positions
            .iter()
            .position(|p| !p.iter().all(|v| v.is_finite()))
        {
            return bad(format!(
                "radar returns '{}': position {i} is not finite",
                self.name
            ));
        }
        if let Some(i) = self.power_db.iter().position(|v| !v.is_finite()) {
            return bad(format!(
                "radar returns '{}': power {i} is not finite",
                self.name
            ));
        }
        Ok(())
    }
}
