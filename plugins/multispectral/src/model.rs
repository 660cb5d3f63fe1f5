//! The material model file: a [`Forest`] with the band centres it was trained on, its classes
//! (name and material id), the fusemap version and a training summary; JSON through serde. As a
//! `material.classifier` plug-in it labels every pixel of a reflectance cube.

use crate::forest::{Forest, ForestSettings, Samples};
use crate::training::LabelledSpectra;
use fusemap_core::image::SpectralImage;
use fusemap_core::plugin::{MaterialClassifier, MaterialImage};
use fusemap_core::{CoreError, Result};
use serde::{Deserialize, Serialize};

/// A class of the model.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct MaterialClass {
    pub name: String,
    /// Id in the map's material table.
    pub material: u16,
}

/// What training saw.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingSummary {
    /// Samples trained on, and per class.
    pub samples: usize,
    pub per_class: Vec<usize>,
    pub oob_accuracy: f64,
    /// Samples held out of training, and the accuracy on them (NaN when none were).
    pub held_out: usize,
    pub held_out_accuracy: f64,
    pub seconds: f64,
}

/// A trained material model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MaterialModel {
    /// fusemap version that wrote the model.
    pub version: String,
    pub band_centres_nm: Vec<f64>,
    pub classes: Vec<MaterialClass>,
    pub summary: TrainingSummary,
    pub forest: Forest,
}

impl MaterialModel {
    /// Trains on `spectra`, whose class names must all appear in `classes`, holding out the
    /// fraction `held_out` of each class to score the model on.
    pub fn train(
        all: &LabelledSpectra,
        band_centres_nm: &[f64],
        classes: &[MaterialClass],
        settings: ForestSettings,
        held_out: f64,
    ) -> Result<Self> {
        let (train, test) = all.split(held_out.clamp(0.0, 0.9), settings.seed);
        let spectra = &train;
        if spectra.bands != band_centres_nm.len() {
            return Err(CoreError::invalid(
                "material model",
                format!(
                    "the samples have {} bands but {} band centres were given",
                    spectra.bands,
                    band_centres_nm.len()
                ),
            ));
        }
        let index = |l: &String| {
            classes.iter().position(|c| &c.name == l).ok_or_else(|| {
                CoreError::invalid(
                    "material model",
                    format!(
                        "class {l:?} is not among the materials {:?}",
                        names(classes)
                    ),
                )
            })
        };
        let labels = spectra
            .labels
            .iter()
            .map(|l| index(l).map(|c| c as u16))
            .collect::<Result<Vec<u16>>>()?;
        let start = std::time::Instant::now();
        let forest = Forest::train(
            &Samples {
                features: spectra.bands,
                values: &spectra.values,
                labels: &labels,
            },
            settings,
        )?;
        let mut per_class = vec![0; classes.len()];
        for &l in &labels {
            per_class[l as usize] += 1;
        }
        let seconds = start.elapsed().as_secs_f64();
        let mut right = 0;
        for i in 0..test.len() {
            let (c, _) = forest.predict(test.spectrum(i));
            right += usize::from(Some(c as usize) == index(&test.labels[i]).ok());
        }
        Ok(MaterialModel {
            version: env!("CARGO_PKG_VERSION").to_owned(),
            band_centres_nm: band_centres_nm.to_vec(),
            classes: classes.to_vec(),
            summary: TrainingSummary {
                samples: labels.len(),
                per_class,
                oob_accuracy: forest.oob_accuracy,
                held_out: test.len(),
                held_out_accuracy: right as f64 / test.len() as f64,
                seconds,
            },
            forest,
        })
    }

    /// Reads a model from JSON text; `source` names the file in errors. Checks that the forest
    /// agrees with the classes and bands.
    pub fn from_json(text: &str, source: &str) -> Result<Self> {
        let m: MaterialModel = serde_json::from_str(text)
            .map_err(|e| CoreError::invalid(source, format!("not a material model: {e}")))?;
        if m.forest.classes > m.classes.len() || m.forest.features != m.band_centres_nm.len() {
            return Err(CoreError::invalid(
                source,
                format!(
                    "the forest has {} classes and {} features, the model {} classes and {} bands",
                    m.forest.classes,
                    m.forest.features,
                    m.classes.len(),
                    m.band_centres_nm.len()
                ),
            ));
        }
        m.forest.check(source)?;
        Ok(m)
    }

    /// Checks every class against the dataset's material table (`known` gives a name's id):
    /// fails on a name the table lacks (a model trained for other materials) or an id that
    /// differs.
    pub fn check_materials(&self, known: &dyn Fn(&str) -> Option<u16>) -> Result<()> {
        for c in &self.classes {
            match known(&c.name) {
                Some(id) if id == c.material => {}
                Some(id) => {
                    return Err(CoreError::invalid(
                        "material model",
                        format!(
                            "class {:?} is material {} in the model but {id} here",
                            c.name, c.material
                        ),
                    ));
                }
                None => {
                    return Err(CoreError::invalid(
                        "material model",
                        format!(
                            "unknown class name {:?}: this dataset has no such material",
                            c.name
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Material id and confidence of one spectrum.
    pub fn predict(&self, spectrum: &[f32]) -> (u16, f32) {
        let (c, conf) = self.forest.predict(spectrum);
        (self.classes[c as usize].material, conf)
    }
}

fn names(classes: &[MaterialClass]) -> Vec<&str> {
    classes.iter().map(|c| c.name.as_str()).collect()
}

impl MaterialClassifier for MaterialModel {
    /// Labels every pixel; pixels with an unknown (NaN) band get material 0, confidence 0.
    fn classify(&self, image: &SpectralImage) -> Result<MaterialImage> {
        let b = image.band_centres_nm().len();
        if b != self.band_centres_nm.len() {
            return Err(CoreError::invalid(
                "material model",
                format!(
                    "the image has {b} bands, the model was trained on {}",
                    self.band_centres_nm.len()
                ),
            ));
        }
        let (w, h) = (image.width(), image.height());
        let mut values = Vec::with_capacity(w * h * b);
        for y in 0..h {
            for x in 0..w {
                values.extend_from_slice(image.spectrum(x, y).unwrap_or(&[]));
            }
        }
        let pred = self.forest.predict_rows(&values);
        Ok(MaterialImage {
            width: w,
            height: h,
            labels: pred
                .iter()
                .map(|p| p.map_or(0, |(c, _)| self.classes[c as usize].material))
                .collect(),
            confidence: pred.iter().map(|p| p.map_or(0.0, |(_, f)| f)).collect(),
        })
    }
}
