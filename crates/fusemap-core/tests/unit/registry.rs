//! Tests of `fusemap_core::registry` (src/registry.rs).

use fusemap_core::Result;
use fusemap_core::image::SpectralImage;
use fusemap_core::plugin::{
    MaterialClassifier, MaterialClassifierRole, MaterialImage, OdometryRole,
};
use fusemap_core::registry::*;
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ThresholdParams {
    threshold: f32,
}

/// Labels pixels whose first band exceeds a threshold as material 1.
struct Threshold(f32);

impl MaterialClassifier for Threshold {
    fn classify(&self, img: &SpectralImage) -> Result<MaterialImage> {
        let mut labels = Vec::new();
        for y in 0..img.height() {
            for x in 0..img.width() {
                let v = img.spectrum(x, y).map_or(0.0, |s| s[0]);
                labels.push(u16::from(v > self.0));
            }
        }
        let n = labels.len();
        Ok(MaterialImage {
            width: img.width(),
            height: img.height(),
            labels,
            confidence: vec![1.0; n],
        })
    }
}

fn registry() -> Registry {
    let mut reg = Registry::new();
    reg.register::<MaterialClassifierRole>(
        "threshold",
        Box::new(|t| {
            let p: ThresholdParams = parse_params::<MaterialClassifierRole, _>("threshold", t)?;
            Ok(Box::new(Threshold(p.threshold)))
        }),
    );
    reg
}

#[test]
fn builds_by_name_with_parameters() {
    let table: toml::Table = toml::from_str("threshold = 0.5").unwrap();
    let c = registry()
        .build::<MaterialClassifierRole>("threshold", &table)
        .unwrap();
    let img = SpectralImage::new(2, 1, vec![633.0], vec![0.2, 0.8]).unwrap();
    assert_eq!(c.classify(&img).unwrap().labels, [0, 1]);
}

#[test]
fn unknown_names_and_bad_parameters_are_clear_errors() {
    let reg = registry();
    let e = reg
        .build::<MaterialClassifierRole>("forest", &toml::Table::new())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("forest") && e.contains("threshold"), "{e}");
    let e = reg
        .build::<OdometryRole>("threshold", &toml::Table::new())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("radar.odometry") && e.contains("none"), "{e}");
    let bad: toml::Table = toml::from_str("treshold = 0.5").unwrap();
    let e = reg
        .build::<MaterialClassifierRole>("threshold", &bad)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("bad parameters") && e.contains("treshold"),
        "{e}"
    );
}
