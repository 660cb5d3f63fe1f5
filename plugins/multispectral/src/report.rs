//! Reports: the confusion matrix of predicted against true materials, per-class precision
//! `TP / (TP + FP)` and recall `TP / (TP + FN)`, and pictures of the label map, of a
//! pseudo-colour composite of three bands and of the confusion matrix.

use fusemap_core::image::{Image, PixelData, SpectralImage};
use fusemap_core::plugin::MaterialImage;
use fusemap_core::{CoreError, Result};
use serde::Serialize;

/// Counts of `(true class, predicted class)` over the classes of a model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Confusion {
    pub classes: Vec<String>,
    /// `counts[truth][predicted]`.
    pub counts: Vec<Vec<u64>>,
}

/// Precision and recall of one class.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassScore {
    pub class: String,
    pub precision: f64,
    pub recall: f64,
    pub support: u64,
}

impl Confusion {
    pub fn new(classes: Vec<String>) -> Self {
        let n = classes.len();
        Confusion {
            classes,
            counts: vec![vec![0; n]; n],
        }
    }

    pub fn add(&mut self, truth: usize, predicted: usize) {
        self.counts[truth][predicted] += 1;
    }

    /// Per-class scores (classes never seen nor predicted score NaN).
    pub fn scores(&self) -> Vec<ClassScore> {
        let n = self.classes.len();
        (0..n)
            .map(|c| {
                let tp = self.counts[c][c] as f64;
                let predicted: u64 = (0..n).map(|t| self.counts[t][c]).sum();
                let support: u64 = self.counts[c].iter().sum();
                ClassScore {
                    class: self.classes[c].clone(),
                    precision: tp / predicted as f64,
                    recall: tp / support as f64,
                    support,
                }
            })
            .collect()
    }

    /// Fraction of all samples on the diagonal.
    pub fn accuracy(&self) -> f64 {
        let total: u64 = self.counts.iter().flatten().sum();
        let right: u64 = (0..self.classes.len()).map(|c| self.counts[c][c]).sum();
        right as f64 / total as f64
    }

    /// The matrix as a picture: one 24-pixel cell per entry, row-normalised, white to dark blue.
    pub fn picture(&self) -> Result<Image> {
        let n = self.classes.len().max(1);
        let cell = 24;
        let side = n * cell;
        let mut rgb = vec![255u8; side * side * 3];
        for (t, row) in self.counts.iter().enumerate() {
            let total: u64 = row.iter().sum::<u64>().max(1);
            for (p, &c) in row.iter().enumerate() {
                let f = c as f32 / total as f32;
                let colour = [
                    (255.0 * (1.0 - 0.9 * f)) as u8,
                    (255.0 * (1.0 - 0.7 * f)) as u8,
                    (255.0 * (1.0 - 0.3 * f)) as u8,
                ];
                for y in t * cell + 1..(t + 1) * cell - 1 {
                    for x in p * cell + 1..(p + 1) * cell - 1 {
                        rgb[(y * side + x) * 3..(y * side + x) * 3 + 3].copy_from_slice(&colour);
                    }
                }
            }
        }
        Image::new(side, side, 3, PixelData::U8(rgb))
    }
}

/// The label map in the materials' colours (black where unknown).
pub fn label_picture(labels: &MaterialImage, colour: &dyn Fn(u16) -> [u8; 3]) -> Result<Image> {
    let rgb = labels
        .labels
        .iter()
        .flat_map(|&l| if l == 0 { [0, 0, 0] } else { colour(l) })
        .collect();
    Image::new(labels.width, labels.height, 3, PixelData::U8(rgb))
}

/// Three bands of a cube as red, green and blue, each scaled so that its 99th percentile is
/// full brightness (unknown values black).
pub fn composite(cube: &SpectralImage, rgb: [usize; 3]) -> Result<Image> {
    let bands = cube.band_centres_nm().len();
    if rgb.iter().any(|&b| b >= bands) {
        return Err(CoreError::invalid(
            "pseudo-colour composite",
            format!("bands {rgb:?} of a {bands}-band cube"),
        ));
    }
    let (w, h) = (cube.width(), cube.height());
    let pixels = || (0..w * h).filter_map(|i| cube.spectrum(i % w, i / w));
    let scale: Vec<f32> = rgb
        .iter()
        .map(|&b| {
            let mut v: Vec<f32> = pixels().map(|s| s[b]).filter(|v| v.is_finite()).collect();
            v.sort_by(f32::total_cmp);
            v.get(v.len() * 99 / 100)
                .copied()
                .filter(|s| *s > 0.0)
                .unwrap_or(1.0)
        })
        .collect();
    let data = pixels()
        .flat_map(|px| {
            let mut c = [0u8; 3];
            for k in 0..3 {
                let v = px[rgb[k]] / scale[k];
                c[k] = if v.is_finite() {
                    (v.clamp(0.0, 1.0) * 255.0) as u8
                } else {
                    0
                };
            }
            c
        })
        .collect();
    Image::new(w, h, 3, PixelData::U8(data))
}
