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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_names_lengths_and_values_are_refused() {
        let ok = RadarReturns {
            name: "scan_000".into(),
            stamp_ns: 1,
            positions: vec![[1.0, 2.0, 3.0]],
            power_db: vec![-3.0],
        };
        assert!(ok.validate("t").is_ok());
        let named = |name: &str| RadarReturns {
            name: name.into(),
            ..ok.clone()
        };
        assert!(named("").validate("t").is_err());
        assert!(named("a/b").validate("t").is_err());
        let short = RadarReturns {
            power_db: vec![],
            ..ok.clone()
        };
        assert!(
            short
                .validate("t")
                .unwrap_err()
                .to_string()
                .contains("1 positions but 0")
        );
        let nan = RadarReturns {
            power_db: vec![f32::NAN],
            ..ok.clone()
        };
        assert!(nan.validate("t").is_err());
        let inf = RadarReturns {
            positions: vec![[f32::INFINITY, 0.0, 0.0]],
            ..ok
        };
        assert!(inf.validate("t").is_err());
    }
}
