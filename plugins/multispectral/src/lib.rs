//! fusemap's multispectral material classifier (role `material.classifier`) and the processing
//! around it (seed 002 section 4.2): reflectance calibration of a snapshot mosaic
//! ([`reflectance`]), demosaicking ([`demosaic`]), training samples from LabelMe polygons,
//! masks or CSV spectra ([`training`]), a random forest grown by exact CART ([`forest`]),
//! material regions ([`regions`]), labels carried onto the map's points ([`projection`]) and
//! reports ([`report`]).

pub mod demosaic;
pub mod forest;
#[doc(hidden)]
pub mod forest_walk;
pub mod model;
pub mod mosaic;
pub mod projection;
pub mod reflectance;
pub mod regions;
pub mod report;
pub mod training;
#[doc(hidden)]
pub mod tree_growth;

use fusemap_core::Registry;
use fusemap_core::plugin::MaterialClassifierRole;

/// Registers `random-forest` as a `material.classifier`: parameter `model`, the path of a model
/// file written by `fusemap classify train`.
pub fn register(registry: &mut Registry) {
    registry.register::<MaterialClassifierRole>(
        "random-forest",
        Box::new(|t| {
            let path = t.get("model").and_then(|v| v.as_str()).ok_or_else(|| {
                fusemap_core::CoreError::invalid(
                    "random-forest",
                    "parameter model = \"FILE.json\" is required",
                )
            })?;
            let text =
                fusemap_core::regular_file::read_text(std::path::Path::new(path)).map_err(|e| {
                    fusemap_core::CoreError::invalid("random-forest", format!("{path}: {e}"))
                })?;
            Ok(Box::new(model::MaterialModel::from_json(&text, path)?))
        }),
    );
}
