//! Writing a plug-in outside fusemap: an extrinsic calibrator that fits a pure translation,
//! registered by name and built from a TOML table, as a pipeline config would pick it.
//!
//! ```sh
//! cargo run -p fusemap-examples --example custom_plugin
//! ```

use fusemap_core::plugin::{ExtrinsicCalibrator, ExtrinsicCalibratorRole, SpatialMapping};
use fusemap_core::registry::parse_params;
use fusemap_core::{CoreError, Registry, Result};
use nalgebra::{Point3, Vector3};
use serde::Deserialize;

/// Parameters of the plug-in; unknown keys are refused.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Fewest correspondences accepted.
    min_points: usize,
}

/// `p -> p + t`.
struct Translation(Vector3<f64>);

impl SpatialMapping for Translation {
    fn apply(&self, p: &Point3<f64>) -> Point3<f64> {
        p + self.0
    }
    fn kind(&self) -> &str {
        "translation"
    }
}

/// Least-squares translation: the mean of `to - from`.
struct TranslationFit(Params);

impl ExtrinsicCalibrator for TranslationFit {
    fn fit(&self, from: &[Point3<f64>], to: &[Point3<f64>]) -> Result<Box<dyn SpatialMapping>> {
        if from.len() != to.len() || from.len() < self.0.min_points.max(1) {
            return Err(CoreError::invalid(
                "translation fit",
                format!(
                    "{} and {} points; need equal counts of at least {}",
                    from.len(),
                    to.len(),
                    self.0.min_points
                ),
            ));
        }
        let sum: Vector3<f64> = from.iter().zip(to).map(|(a, b)| b - a).sum();
        Ok(Box::new(Translation(sum / from.len() as f64)))
    }
}

fn main() -> anyhow::Result<()> {
    let mut registry = Registry::new();
    registry.register::<ExtrinsicCalibratorRole>(
        "translation",
        Box::new(|table| {
            Ok(Box::new(TranslationFit(parse_params::<
                ExtrinsicCalibratorRole,
                _,
            >(
                "translation", table
            )?)))
        }),
    );
    let config: toml::Table = toml::from_str("min_points = 3")?;
    let fitter = registry.build::<ExtrinsicCalibratorRole>("translation", &config)?;
    let from = [
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(0.0, 1.0, 0.0),
    ];
    let to = from.map(|p| p + Vector3::new(0.1, -0.2, 0.3));
    let mapping = fitter.fit(&from, &to)?;
    println!(
        "{} maps {} to {}",
        mapping.kind(),
        from[1],
        mapping.apply(&from[1])
    );
    match registry.build::<ExtrinsicCalibratorRole>("tps", &config) {
        Err(e) => println!("as expected: {e}"),
        Ok(_) => anyhow::bail!("an unknown plug-in name was accepted"),
    }
    Ok(())
}
