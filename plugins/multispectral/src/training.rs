//! Training samples: pixels inside LabelMe polygons, pixels of a ground-truth material mask,
//! or spectra from a CSV file (one sample a row: a class name, then one reflectance per band),
//! balanced across classes and split into training and held-out parts.

use fusemap_core::csv_fields::csv_fields;
use fusemap_core::image::SpectralImage;
use fusemap_core::{CoreError, Result};
use rand::SeedableRng;
use rand::seq::SliceRandom;

/// Labelled spectra: `values` rows of `bands` reflectances, `labels` class names.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LabelledSpectra {
    pub bands: usize,
    pub values: Vec<f32>,
    pub labels: Vec<String>,
}

impl LabelledSpectra {
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    fn push(&mut self, spectrum: &[f32], label: &str) {
        self.values.extend_from_slice(spectrum);
        self.labels.push(label.to_owned());
    }

    /// Sample `i`'s spectrum.
    pub fn spectrum(&self, i: usize) -> &[f32] {
        &self.values[i * self.bands..(i + 1) * self.bands]
    }

    /// Keeps at most as many samples of each class as the rarest class has (chosen at random
    /// with `seed`), so no class dominates the Gini splits.
    pub fn balanced(&self, seed: u64) -> Self {
        let mut by_class: std::collections::BTreeMap<&str, Vec<usize>> = Default::default();
        for (i, l) in self.labels.iter().enumerate() {
            by_class.entry(l).or_default().push(i);
        }
        let keep = by_class.values().map(Vec::len).min().unwrap_or(0);
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let mut out = LabelledSpectra {
            bands: self.bands,
            ..Default::default()
        };
        for idx in by_class.values_mut() {
            idx.shuffle(&mut rng);
            for &i in &idx[..keep] {
                out.push(self.spectrum(i), &self.labels[i]);
            }
        }
        out
    }

    /// Splits into (training, held out) with `held_out` of each class's samples held out.
    pub fn split(&self, held_out: f64, seed: u64) -> (Self, Self) {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.shuffle(&mut rng);
        let mut seen: std::collections::BTreeMap<&str, (usize, usize)> = Default::default();
        for l in &self.labels {
            seen.entry(l).or_default().1 += 1;
        }
        let empty = || LabelledSpectra {
            bands: self.bands,
            ..Default::default()
        };
        let (mut train, mut test) = (empty(), empty());
        for i in order {
            let e = seen.entry(&self.labels[i]).or_default();
            let quota = (e.1 as f64 * held_out).round() as usize;
            if e.0 < quota {
                e.0 += 1;
                test.push(self.spectrum(i), &self.labels[i]);
            } else {
                train.push(self.spectrum(i), &self.labels[i]);
            }
        }
        (train, test)
    }
}

/// The spectra of the cube's pixels whose centres lie inside each polygon (`[x, y]` vertices
/// in pixels, origin at the top-left corner of the image, as LabelMe writes them). Fails on a
/// polygon with fewer than three vertices or any vertex outside the image; pixels with an
/// unknown (NaN) band are skipped.
pub fn from_polygons(
    cube: &SpectralImage,
    shapes: &[(String, Vec<[f64; 2]>)],
) -> Result<LabelledSpectra> {
    let (w, h) = (cube.width(), cube.height());
    let mut out = LabelledSpectra {
        bands: cube.band_centres_nm().len(),
        ..Default::default()
    };
    for (k, (label, poly)) in shapes.iter().enumerate() {
        if poly.len() < 3 {
            return Err(CoreError::invalid(
                "LabelMe shape",
                format!(
                    "shape {k} ({label}) has {} vertices; a polygon needs 3",
                    poly.len()
                ),
            ));
        }
        if let Some(p) = poly
            .iter()
            .find(|p| !(p[0] >= 0.0 && p[1] >= 0.0 && p[0] <= w as f64 && p[1] <= h as f64))
        {
            return Err(CoreError::invalid(
                "LabelMe shape",
                format!("shape {k} ({label}) has the vertex {p:?} outside the {w} x {h} image"),
            ));
        }
        let (y0, y1) = poly
            .iter()
            .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p[1]), a.1.max(p[1])));
        let (x0, x1) = poly
            .iter()
            .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p[0]), a.1.max(p[0])));
        for y in (y0.floor() as usize)..(y1.ceil() as usize).min(h) {
            for x in (x0.floor() as usize)..(x1.ceil() as usize).min(w) {
                if !inside(poly, x as f64 + 0.5, y as f64 + 0.5) {
                    continue;
                }
                if let Some(s) = cube
                    .spectrum(x, y)
                    .filter(|s| s.iter().all(|v| v.is_finite()))
                {
                    out.push(s, label);
                }
            }
        }
    }
    Ok(out)
}

/// Even-odd rule: whether `(x, y)` is inside the polygon.
fn inside(poly: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut c = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + n - 1) % n]);
        if (a[1] > y) != (b[1] > y) && x < (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]) + a[0] {
            c = !c;
        }
    }
    c
}

/// The spectra of every pixel of `mask` (one material id a pixel, 0 = none) whose id has a
/// name in `names`, at most `per_class` of each (every `k`-th, spread over the image).
pub fn from_mask(
    cube: &SpectralImage,
    mask: &[u16],
    names: &dyn Fn(u16) -> Option<String>,
    per_class: usize,
) -> Result<LabelledSpectra> {
    let (w, h) = (cube.width(), cube.height());
    if mask.len() != w * h {
        return Err(CoreError::length("material mask", mask.len(), w * h));
    }
    let mut count: std::collections::BTreeMap<u16, usize> = Default::default();
    for &m in mask.iter().filter(|&&m| m != 0) {
        *count.entry(m).or_default() += 1;
    }
    let mut out = LabelledSpectra {
        bands: cube.band_centres_nm().len(),
        ..Default::default()
    };
    let mut seen: std::collections::BTreeMap<u16, usize> = Default::default();
    for (i, &m) in mask.iter().enumerate() {
        let (Some(name), Some(&n)) = (names(m), count.get(&m)) else {
            continue;
        };
        let k = seen.entry(m).or_default();
        *k += 1;
        if !(*k - 1).is_multiple_of(n.div_ceil(per_class.max(1))) {
            continue;
        }
        if let Some(s) = cube
            .spectrum(i % w, i / w)
            .filter(|s| s.iter().all(|v| v.is_finite()))
        {
            out.push(s, &name);
        }
    }
    Ok(out)
}

/// The spectra as CSV text that [`from_csv`] reads back to the bit: a header `class` then one
/// column per band (`band_names`, or `b1..bB` where they are not as many as the bands), then
/// `class,r1,...,rB` rows, each value in its shortest exact decimal form.
pub fn to_csv(spectra: &LabelledSpectra, band_names: &[String]) -> String {
    let mut text = String::from("class");
    for b in 0..spectra.bands {
        match band_names
            .get(b)
            .filter(|_| band_names.len() == spectra.bands)
        {
            Some(name) => text.push_str(&format!(",{name}")),
            None => text.push_str(&format!(",b{}", b + 1)),
        }
    }
    text.push('\n');
    for i in 0..spectra.len() {
        text.push_str(&spectra.labels[i]);
        for v in spectra.spectrum(i) {
            text.push_str(&format!(",{v}"));
        }
        text.push('\n');
    }
    text
}

/// Spectra from CSV text: a header line, then `class,r1,...,rB` rows. `source` names the file
/// in errors.
pub fn from_csv(text: &str, source: &str) -> Result<LabelledSpectra> {
    let mut lines = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
    let header = lines
        .next()
        .ok_or_else(|| CoreError::invalid(source, "empty CSV: a header and rows are needed"))?;
    let bands = csv_fields(header).len().saturating_sub(1);
    if bands == 0 {
        return Err(CoreError::invalid(
            source,
            "the header names no band columns",
        ));
    }
    let mut out = LabelledSpectra {
        bands,
        ..Default::default()
    };
    for (k, line) in lines.enumerate() {
        let cells = csv_fields(line);
        if cells.len() != bands + 1 {
            return Err(CoreError::invalid(
                source,
                format!(
                    "row {}: {} columns, the header has {}",
                    k + 1,
                    cells.len(),
                    bands + 1
                ),
            ));
        }
        let values: Vec<f32> = cells[1..]
            .iter()
            .map(|c| c.parse::<f32>().ok().filter(|v| v.is_finite()))
            .collect::<Option<_>>()
            .ok_or_else(|| {
                CoreError::invalid(
                    source,
                    format!("row {}: a band value is not a finite number", k + 1),
                )
            })?;
        out.push(&values, &cells[0]);
    }
    Ok(out)
}
