//! The material jobs behind `fusemap classify train | predict | eval`: read a dataset's
//! multispectral capture (raw mosaic, dark and white references, the camera's bands and filter
//! layout), calibrate and demosaic it into a reflectance cube, train the random forest on its
//! LabelMe polygons, classify and regularise a capture, carry the labels onto the LiDAR points
//! of the same station, and report precision and recall against the ground-truth mask.

use crate::outputs::write_json;
use crate::{PipelineError, Result};
use fusemap_core::csv_fields::csv_fields;
use fusemap_core::image::{Image, PixelData, SpectralImage};
use fusemap_core::plugin::{MaterialClassifier, MaterialImage};
use fusemap_core::visibility::Visibility;
use fusemap_core::{AttributeColumn, MapPoints, Pose};
use fusemap_io::atomic::{os_err, write_atomic};
use fusemap_io::manifest::{CaptureEntry, DatasetManifest, read_manifest};
use fusemap_multispectral::demosaic::{Method, demosaic, pseudo_panchromatic};
use fusemap_multispectral::forest::{ClassWeight, ForestSettings, Thresholds};
use fusemap_multispectral::model::{MaterialClass, MaterialModel};
use fusemap_multispectral::mosaic::Mosaic;
use fusemap_multispectral::projection::{LabelStats, MAX_INCIDENCE_DEG, label_points};
use fusemap_multispectral::reflectance::{
    CalibrationSettings, ExposureReport, ReflectanceMosaic, calibrate,
};
use fusemap_multispectral::regions::regularise;
use fusemap_multispectral::report::{ClassScore, Confusion, composite, label_picture};
use fusemap_multispectral::training::{LabelledSpectra, from_polygons};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// The job's settings (`--params` TOML): the forest's `trees` (100), `max_depth` (12, or
/// `"none"` for no limit), `min_samples_split` (2), `min_samples_leaf` (1), `max_features` (0:
/// `sqrt` of the bands), `bootstrap` (true), `class_weight` (`"none"`, `"balanced"` or
/// `"balanced_subsample"`) and `seed` (1), as scikit-learn names them, and `thresholds`
/// (`"left_value"`, or scikit-learn's `"midway"`); `demosaic` (`ppid` or
/// `bilinear`), `radius` (2: a 5 x 5 majority window) and `min_area` (16 pixels) of the
/// regularisation, `held_out` (0.2 of the training pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassifySettings {
    pub forest: ForestSettings,
    pub demosaic: Method,
    pub radius: usize,
    pub min_area: usize,
    /// Fraction of each class's training pixels held out to score the model.
    pub held_out: f64,
}

impl ClassifySettings {
    pub fn from_params(t: &toml::Table) -> Result<Self> {
        let int = |k: &str, d: usize| -> Result<usize> {
            match t.get(k) {
                None => Ok(d),
                Some(v) => v
                    .as_integer()
                    .filter(|i| *i >= 0)
                    .map(|i| i as usize)
                    .ok_or_else(|| {
                        PipelineError::Invalid(format!("{k} must be a non-negative integer"))
                    }),
            }
        };
        let max_depth = match t.get("max_depth") {
            Some(toml::Value::String(s)) if s == "none" => None,
            Some(toml::Value::Integer(d)) if *d >= 1 => Some(*d as usize),
            None => Some(12),
            Some(v) => {
                return Err(PipelineError::Invalid(format!(
                    "max_depth = {v}: a depth of at least 1, or \"none\" for no limit"
                )));
            }
        };
        let class_weight = named(
            t,
            "class_weight",
            ClassWeight::None,
            ClassWeight::parse,
            "\"none\", \"balanced\" or \"balanced_subsample\"",
        )?;
        let bootstrap = match t.get("bootstrap") {
            None => true,
            Some(v) => v
                .as_bool()
                .ok_or_else(|| PipelineError::Invalid(format!("bootstrap = {v}: true or false")))?,
        };
        let thresholds = named(
            t,
            "thresholds",
            Thresholds::LeftValue,
            Thresholds::parse,
            "\"left_value\" or \"midway\" (scikit-learn's)",
        )?;
        let forest = ForestSettings {
            trees: int("trees", 100)?,
            max_depth,
            min_samples_split: int("min_samples_split", 2)?,
            min_samples_leaf: int("min_samples_leaf", 1)?,
            mtry: int("max_features", 0)?,
            bootstrap,
            class_weight,
            thresholds,
            seed: int("seed", 1)? as u64,
        };
        let demosaic = match t.get("demosaic").map(|v| v.as_str().unwrap_or("?")) {
            None => Method::Ppid,
            Some(name) => Method::parse(name).ok_or_else(|| {
                PipelineError::Invalid(format!("demosaic {name:?}: use \"ppid\" or \"bilinear\""))
            })?,
        };
        Ok(ClassifySettings {
            forest,
            demosaic,
            radius: int("radius", 2)?,
            min_area: int("min_area", 16)?,
            held_out: match t.get("held_out") {
                None => 0.2,
                Some(v) => v
                    .as_float()
                    .filter(|f| (0.0..0.9).contains(f))
                    .ok_or_else(|| PipelineError::Invalid("held_out must be in [0, 0.9)".into()))?,
            },
        })
    }
}

/// The setting `key` of `t`, a name `parse` knows (`options` lists them for the error), or
/// `default` when absent.
fn named<T>(
    t: &toml::Table,
    key: &str,
    default: T,
    parse: fn(&str) -> Option<T>,
    options: &str,
) -> Result<T> {
    match t.get(key) {
        None => Ok(default),
        Some(v) => v
            .as_str()
            .and_then(parse)
            .ok_or_else(|| PipelineError::Invalid(format!("{key} = {v}: use {options}"))),
    }
}

/// A dataset's material table (`materials.csv`: id, name, class, red, green, blue).
#[derive(Debug, Clone, PartialEq)]
pub struct Materials(pub Vec<(u16, String, [u8; 3])>);

impl Materials {
    pub fn read(root: &Path, m: &DatasetManifest) -> Result<Self> {
        let rel = m
            .truth
            .get("materials")
            .or(m.files.get("materials"))
            .ok_or_else(|| {
                PipelineError::Invalid(format!(
                    "{}: the dataset names no materials.csv",
                    root.display()
                ))
            })?;
        let path = root.join(rel);
        let text = fusemap_io::input_file::read_text(&path)?;
        let mut out = Vec::new();
        for (k, line) in text
            .lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .enumerate()
        {
            let c = csv_fields(line);
            let id = c.first().and_then(|v| v.parse::<u16>().ok());
            let byte = |i: usize| c.get(i).and_then(|v| v.parse::<u8>().ok());
            match (id, c.get(1), byte(3), byte(4), byte(5)) {
                (Some(id), Some(name), Some(r), Some(g), Some(b)) => {
                    out.push((id, name.to_string(), [r, g, b]))
                }
                _ => {
                    return Err(PipelineError::Invalid(format!(
                        "{}: row {} is not id,name,class,red,green,blue",
                        path.display(),
                        k + 1
                    )));
                }
            }
        }
        Ok(Materials(out))
    }

    pub fn id(&self, name: &str) -> Option<u16> {
        self.0.iter().find(|m| m.1 == name).map(|m| m.0)
    }

    pub fn colour(&self, id: u16) -> [u8; 3] {
        self.0
            .iter()
            .find(|m| m.0 == id)
            .map_or([255, 0, 255], |m| m.2)
    }

    pub fn classes(&self) -> Vec<MaterialClass> {
        self.0
            .iter()
            .map(|(id, name, _)| MaterialClass {
                name: name.clone(),
                material: *id,
            })
            .collect()
    }
}

/// One multispectral capture, calibrated and demosaicked.
pub struct Capture {
    pub cube: SpectralImage,
    pub exposure: ExposureReport,
    pub files: std::collections::BTreeMap<String, String>,
    pub station: usize,
}

fn image(root: &Path, rel: Option<&String>, what: &str) -> Result<Image> {
    let rel =
        rel.ok_or_else(|| PipelineError::Invalid(format!("the capture has no {what} file")))?;
    Ok(fusemap_io::png::read_png(&root.join(rel))?)
}

/// Reads capture `index` (counting only the captures with a multispectral frame) of the
/// dataset at `root`.
pub fn load_capture(
    root: &Path,
    index: usize,
    method: Method,
) -> Result<(DatasetManifest, Capture)> {
    let m = read_manifest(&root.join("dataset.toml"))?;
    let c = m
        .captures
        .iter()
        .filter(|c| c.files.contains_key("multispectral_raw"))
        .nth(index)
        .ok_or_else(|| {
            PipelineError::Invalid(format!(
                "{}: no multispectral capture {index}",
                root.display()
            ))
        })?;
    let capture = read_capture(root, &m, c, method)?;
    Ok((m, capture))
}

/// Calibrates and demosaicks capture `c` of manifest `m` (the dataset at `root`).
pub fn read_capture(
    root: &Path,
    m: &DatasetManifest,
    c: &CaptureEntry,
    method: Method,
) -> Result<Capture> {
    let (refl, mosaic, bands, exposure) = read_reflectance(root, m, c)?;
    let data = demosaic(&refl, &mosaic, method);
    let cube = SpectralImage::new(refl.width, refl.height, bands, data)?;
    Ok(Capture {
        cube,
        exposure,
        files: c.files.clone(),
        station: c.station,
    })
}

/// The reflectance mosaic of capture `c` (raw, dark and white frames, seed 002 section 4.2),
/// with the mosaic layout and band centres of the dataset's multispectral sensor.
fn read_reflectance(
    root: &Path,
    m: &DatasetManifest,
    c: &CaptureEntry,
) -> Result<(ReflectanceMosaic, Mosaic, Vec<f64>, ExposureReport)> {
    let sensor = m
        .sensors
        .iter()
        .find(|s| s.kind == "multispectral")
        .ok_or_else(|| {
            PipelineError::Invalid(format!("{}: no multispectral sensor", root.display()))
        })?;
    let bands = sensor.bands_nm.clone().unwrap_or_default();
    let mosaic = Mosaic::new(sensor.mosaic.as_deref().unwrap_or(&[]))?;
    if mosaic.bands() != bands.len() {
        return Err(PipelineError::Invalid(format!(
            "{}: the mosaic has {} bands but bands_nm lists {}",
            root.display(),
            mosaic.bands(),
            bands.len()
        )));
    }
    let frame = |role: &str| image(root, c.files.get(role), role);
    let (raw, dark, white) = (
        frame("multispectral_raw")?,
        frame("multispectral_dark")?,
        frame("multispectral_white")?,
    );
    let (refl, exposure) = calibrate(&raw, &dark, &white, &CalibrationSettings::default())?;
    Ok((refl, mosaic, bands, exposure))
}

/// The pseudo-panchromatic image of capture `c` (every band weighed equally at full
/// resolution, [`pseudo_panchromatic`]) as a one-channel reflectance image, masked pixels
/// black: the grey picture an edge detector sees through the multispectral camera.
pub fn panchromatic_image(root: &Path, m: &DatasetManifest, c: &CaptureEntry) -> Result<Image> {
    let (refl, mosaic, _, _) = read_reflectance(root, m, c)?;
    let ppi: Vec<f32> = pseudo_panchromatic(&refl, &mosaic)
        .into_iter()
        .map(|v| if v.is_finite() { v } else { 0.0 })
        .collect();
    Ok(Image::new(refl.width, refl.height, 1, PixelData::F32(ppi))?)
}

/// The LabelMe polygons of a capture as (label, vertices); rectangles become four corners.
/// The spectra inside the LabelMe polygons of `capture` (rectangles as four corners), whose
/// labels must be names of the dataset's `materials`; an error names the LabelMe file.
fn polygon_spectra(
    root: &Path,
    index: usize,
    capture: &Capture,
    materials: &Materials,
) -> Result<LabelledSpectra> {
    let rel = capture.files.get("labelme").ok_or_else(|| {
        PipelineError::Invalid(format!(
            "{}: capture {index} has no LabelMe file",
            root.display()
        ))
    })?;
    let path = root.join(rel);
    let a = fusemap_io::labelme::read_labelme(&path)?;
    if let Some((k, s)) = a
        .shapes
        .iter()
        .enumerate()
        .find(|(_, s)| materials.id(&s.label).is_none())
    {
        let known: Vec<String> = materials.classes().into_iter().map(|c| c.name).collect();
        return Err(PipelineError::Invalid(format!(
            "{}: shape {k} is labelled {:?}, which is none of the dataset's materials {known:?}",
            path.display(),
            s.label
        )));
    }
    let shapes: Vec<_> = a
        .shapes
        .into_iter()
        .map(|s| {
            let pts = if s.shape_type == "rectangle" && s.points.len() == 2 {
                let [a, b] = [s.points[0], s.points[1]];
                vec![a, [b[0], a[1]], b, [a[0], b[1]]]
            } else {
                s.points
            };
            (s.label, pts)
        })
        .collect();
    from_polygons(&capture.cube, &shapes)
        .map_err(|e| PipelineError::Invalid(format!("{}: {e}", path.display())))
}

/// The training set of the given captures: the reflectance spectra inside their LabelMe
/// polygons, balanced across classes, with the cube's band centres and the classes the
/// polygons name (in the material table's order).
pub struct TrainingSet {
    pub spectra: LabelledSpectra,
    pub bands_nm: Vec<f64>,
    pub classes: Vec<MaterialClass>,
}

impl TrainingSet {
    /// A model trained on this set with `settings`' forest and held-out fraction.
    pub fn train(&self, settings: &ClassifySettings) -> Result<MaterialModel> {
        Ok(MaterialModel::train(
            &self.spectra,
            &self.bands_nm,
            &self.classes,
            settings.forest,
            settings.held_out,
        )?)
    }
}

/// Trains a model on the LabelMe polygons of the given captures, balanced across classes.
pub fn train_model(
    root: &Path,
    captures: &[usize],
    settings: &ClassifySettings,
) -> Result<MaterialModel> {
    training_set(root, captures, settings)?.train(settings)
}

/// Collects the [`TrainingSet`] of the given captures.
pub fn training_set(
    root: &Path,
    captures: &[usize],
    settings: &ClassifySettings,
) -> Result<TrainingSet> {
    let mut samples: Option<LabelledSpectra> = None;
    let mut bands_nm = Vec::new();
    let mut materials = None;
    for &index in captures {
        let (m, capture) = load_capture(root, index, settings.demosaic)?;
        let table = Materials::read(root, &m)?;
        let found = polygon_spectra(root, index, &capture, &table)?;
        match &mut samples {
            Some(all) if all.bands != found.bands => {
                return Err(PipelineError::Invalid(format!(
                    "{}: capture {index} has {} bands, the captures before it {}",
                    root.display(),
                    found.bands,
                    all.bands
                )));
            }
            Some(all) => {
                all.values.extend(found.values);
                all.labels.extend(found.labels);
            }
            None => samples = Some(found),
        }
        bands_nm = capture.cube.band_centres_nm().to_vec();
        materials = Some(table);
    }
    let (Some(samples), Some(materials)) = (samples.filter(|s| !s.is_empty()), materials) else {
        return Err(PipelineError::Invalid(format!(
            "{}: the LabelMe polygons of captures {captures:?} hold no valid pixel",
            root.display()
        )));
    };
    let balanced = samples.balanced(settings.forest.seed);
    // Only the classes the polygons name, in the material table's order.
    let classes: Vec<MaterialClass> = materials
        .classes()
        .into_iter()
        .filter(|c| balanced.labels.contains(&c.name))
        .collect();
    Ok(TrainingSet {
        spectra: balanced,
        bands_nm,
        classes,
    })
}

/// `classify train`: writes the model as JSON and, when `samples_out` names a file, the
/// training spectra as CSV (for another classifier, or `classify predict --spectra`).
pub fn train(
    root: &Path,
    index: usize,
    params: &toml::Table,
    out: &Path,
    samples_out: Option<&Path>,
) -> Result<MaterialModel> {
    let settings = ClassifySettings::from_params(params)?;
    let set = training_set(root, &[index], &settings)?;
    let model = set.train(&settings)?;
    if let Some(path) = samples_out {
        let names: Vec<String> = set.bands_nm.iter().map(|nm| format!("{nm}nm")).collect();
        let csv = fusemap_multispectral::training::to_csv(&set.spectra, &names);
        write_atomic(path, |w| w.write_all(csv.as_bytes()).map_err(os_err(path)))?;
    }
    write_json(out, &model)?;
    Ok(model)
}

/// Reads a model file.
pub fn read_model(path: &Path) -> Result<MaterialModel> {
    let text = fusemap_io::input_file::read_text(path)?;
    Ok(MaterialModel::from_json(
        &text,
        &path.display().to_string(),
    )?)
}

/// What `classify predict` wrote.
#[derive(Debug, Clone, Serialize)]
pub struct PredictMetrics {
    pub width: usize,
    pub height: usize,
    pub exposure: ExposureReport,
    pub classify_seconds: f64,
    pub regions: usize,
    pub pixels_per_material: Vec<(String, usize)>,
    pub outputs: Vec<String>,
}

/// The regularised material image of a capture (the forest's per-pixel labels, then the
/// majority window and small-region merge of the settings) and its region count.
pub fn classify_capture(
    model: &MaterialModel,
    capture: &Capture,
    settings: &ClassifySettings,
) -> Result<(MaterialImage, usize)> {
    let raw = model.classify(&capture.cube)?;
    let (labels, regions) = regularise(&raw, settings.radius, settings.min_area);
    Ok((labels, regions.len()))
}

/// Classifies and regularises a cube, and writes `labels.png`, `composite.png` into `out`
/// (an existing directory).
fn classify_into(
    model: &MaterialModel,
    capture: &Capture,
    materials: &Materials,
    settings: &ClassifySettings,
    out: &Path,
) -> Result<(MaterialImage, PredictMetrics)> {
    let start = std::time::Instant::now();
    let (labels, regions) = classify_capture(model, capture, settings)?;
    let classify_seconds = start.elapsed().as_secs_f64();
    fusemap_io::png::write_png(
        &out.join("labels.png"),
        &label_picture(&labels, &|id| materials.colour(id))?,
    )?;
    let bands = capture.cube.band_centres_nm().len();
    fusemap_io::png::write_png(
        &out.join("composite.png"),
        &composite(&capture.cube, [bands - 1, bands / 2, 0])?,
    )?;
    let pixels_per_material = model
        .classes
        .iter()
        .map(|c| {
            (
                c.name.clone(),
                labels.labels.iter().filter(|&&l| l == c.material).count(),
            )
        })
        .collect();
    let metrics = PredictMetrics {
        width: labels.width,
        height: labels.height,
        exposure: capture.exposure,
        classify_seconds,
        regions,
        pixels_per_material,
        outputs: vec![
            "labels.png".into(),
            "composite.png".into(),
            "metrics.json".into(),
        ],
    };
    Ok((labels, metrics))
}

/// `classify predict`: labels capture `index` with the model at `model`.
pub fn predict(
    model: &Path,
    root: &Path,
    index: usize,
    params: &toml::Table,
    out: &Path,
) -> Result<PredictMetrics> {
    let settings = ClassifySettings::from_params(params)?;
    let model_path = model;
    let model = read_model(model_path)?;
    let (m, capture) = load_capture(root, index, settings.demosaic)?;
    let materials = Materials::read(root, &m)?;
    let in_model = |e: String| PipelineError::Invalid(format!("{}: {e}", model_path.display()));
    model
        .check_materials(&|name| materials.id(name))
        .map_err(|e| in_model(e.to_string()))?;
    let bands = capture.cube.band_centres_nm().len();
    if bands != model.band_centres_nm.len() {
        return Err(in_model(format!(
            "trained on {} bands, capture {index} of {} has {bands}",
            model.band_centres_nm.len(),
            root.display()
        )));
    }
    let staging = crate::staging::Staging::new(out, "classify predict")?;
    let out = &staging.dir().to_path_buf();
    let (_, metrics) = classify_into(&model, &capture, &materials, &settings, out)?;
    write_json(&out.join("metrics.json"), &metrics)?;
    staging.commit()?;
    Ok(metrics)
}

/// `classify predict --spectra`: classifies the rows of a spectra CSV (`class,b1,...,bB`; the
/// class column may be empty) and writes them back with `predicted,confidence` appended.
/// Returns the number of rows and, where classes were given, the fraction predicted right.
pub fn predict_spectra(model: &Path, csv: &Path, out: &Path) -> Result<(usize, Option<f64>)> {
    let model = read_model(model)?;
    let text = fusemap_io::input_file::read_text(csv)?;
    let spectra = fusemap_multispectral::training::from_csv(&text, &csv.display().to_string())?;
    if spectra.bands != model.band_centres_nm.len() {
        return Err(PipelineError::Invalid(format!(
            "{}: {} band columns, the model has {} bands",
            csv.display(),
            spectra.bands,
            model.band_centres_nm.len()
        )));
    }
    let mut body = String::from("class");
    for nm in &model.band_centres_nm {
        body.push_str(&format!(",r{nm}"));
    }
    body.push_str(",predicted,confidence\n");
    let (mut right, mut labelled) = (0usize, 0usize);
    for i in 0..spectra.len() {
        let (id, conf) = model.predict(spectra.spectrum(i));
        let name = model
            .classes
            .iter()
            .find(|c| c.material == id)
            .map_or("", |c| c.name.as_str());
        let given = &spectra.labels[i];
        if !given.is_empty() {
            labelled += 1;
            right += usize::from(given == name);
        }
        body.push_str(given);
        for v in spectra.spectrum(i) {
            body.push_str(&format!(",{v}"));
        }
        body.push_str(&format!(",{name},{conf:.3}\n"));
    }
    write_atomic(out, |w| w.write_all(body.as_bytes()).map_err(os_err(out)))?;
    Ok((
        spectra.len(),
        (labelled > 0).then(|| right as f64 / labelled as f64),
    ))
}

/// What `classify eval` measured.
#[derive(Debug, Clone, Serialize)]
pub struct EvalMetrics {
    pub train_capture: usize,
    pub test_capture: usize,
    pub training: fusemap_multispectral::model::TrainingSummary,
    /// Pixels at material boundaries, left out of the scores (see [`pure`]).
    pub mixed_pixels: usize,
    pub accuracy: f64,
    pub mean_precision: f64,
    pub mean_recall: f64,
    pub per_class: Vec<ClassScore>,
    pub confusion: Confusion,
    pub lidar: Option<LabelStats>,
    pub predict: PredictMetrics,
}

/// Whether the `(2p - 1)`-square window of pixel `i` holds a single material in `mask`: only
/// such pixels are scored, since demosaicking mixes the spectra of the `p - 1` pixels around
/// each pixel, so a pixel at a material boundary has no single true material.
pub fn pure(mask: &[u16], w: usize, h: usize, i: usize, p: usize) -> bool {
    let r = p.saturating_sub(1);
    let (x, y) = (i % w, i / w);
    let m = mask[i];
    (y.saturating_sub(r)..(y + r + 1).min(h))
        .all(|yy| (x.saturating_sub(r)..(x + r + 1).min(w)).all(|xx| mask[yy * w + xx] == m))
}

/// The confusion of `labels` against `truth` over pure pixels of the model's classes, and how
/// many mixed pixels were left out.
pub fn score(
    model: &MaterialModel,
    truth: &[u16],
    labels: &MaterialImage,
    period: usize,
) -> (Confusion, usize) {
    let names: Vec<String> = model.classes.iter().map(|c| c.name.clone()).collect();
    let mut confusion = Confusion::new(names);
    let index = |id: u16| model.classes.iter().position(|c| c.material == id);
    let mut mixed = 0;
    for (i, (&t, &p)) in truth.iter().zip(&labels.labels).enumerate() {
        let (Some(t), Some(p)) = (index(t), index(p)) else {
            continue;
        };
        if pure(truth, labels.width, labels.height, i, period) {
            confusion.add(t, p);
        } else {
            mixed += 1;
        }
    }
    (confusion, mixed)
}

/// The pose of a truth extrinsic `T_head_<sensor>`, or the manifest's.
fn extrinsic(root: &Path, m: &DatasetManifest, sensor: &str) -> Option<Pose> {
    crate::truth::truth_extrinsic(root, m, &format!("T_head_{sensor}")).or_else(|| {
        let s = m.sensors.iter().find(|s| s.name == sensor)?;
        s.extrinsic.or(s.initial_guess)?.to_pose()
    })
}

/// `classify eval`: trains on capture `train` and evaluates capture `test` against its
/// ground-truth mask; labels that station's LiDAR scan and writes the confusion matrix,
/// pictures, the labelled scan (`lidar_labelled.ply`, columns `material` and `confidence`) and
/// `metrics.json` into `out`.
pub fn eval(
    root: &Path,
    train_capture: usize,
    test_capture: usize,
    params: &toml::Table,
    out: &Path,
) -> Result<EvalMetrics> {
    let settings = ClassifySettings::from_params(params)?;
    let model = train_model(root, &[train_capture], &settings)?;
    let (m, capture) = load_capture(root, test_capture, settings.demosaic)?;
    let materials = Materials::read(root, &m)?;
    let staging = crate::staging::Staging::new(out, "classify eval")?;
    let out = &staging.dir().to_path_buf();
    let (labels, predict) = classify_into(&model, &capture, &materials, &settings, out)?;
    let mask_key = format!("material_mask_{:03}", capture.station);
    let mask_img = image(root, m.truth.get(&mask_key), &mask_key)?;
    let mask: Vec<u16> = match mask_img.data() {
        PixelData::U8(v) => v.iter().map(|&x| u16::from(x)).collect(),
        PixelData::U16(v) => v.clone(),
        _ => {
            return Err(PipelineError::Invalid(format!(
                "{mask_key}: not an integer mask"
            )));
        }
    };
    if mask.len() != labels.labels.len() {
        return Err(PipelineError::Invalid(format!(
            "{mask_key}: not the size of the capture"
        )));
    }
    let (confusion, mixed_pixels) = score(&model, &mask, &labels, 3);
    fusemap_io::png::write_png(&out.join("confusion.png"), &confusion.picture()?)?;
    let per_class = confusion.scores();
    // Means over the classes the test capture shows; predictions of an absent class still
    // count against the recall of the class they were taken from.
    let mean = |f: fn(&ClassScore) -> f64| {
        let v: Vec<f64> = per_class.iter().filter(|c| c.support > 0).map(f).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let lidar = match lidar_labels(root, &m, &capture, &labels)? {
        Some((points, stats)) => {
            // The labelled scan, in the LiDAR frame, with material id and confidence columns.
            let cloud = fusemap_core::PointCloud::new(points.positions().to_vec(), "lidar", 0)
                .with_column("material", AttributeColumn::U16(points.material().to_vec()))?
                .with_column(
                    "confidence",
                    AttributeColumn::F32(points.confidence().to_vec()),
                )?;
            fusemap_io::ply::write_ply(
                &out.join("lidar_labelled.ply"),
                &fusemap_io::CloudView::from(&cloud),
            )?;
            Some(stats)
        }
        None => None,
    };
    let metrics = EvalMetrics {
        train_capture,
        test_capture,
        training: model.summary.clone(),
        mixed_pixels,
        accuracy: confusion.accuracy(),
        mean_precision: mean(|c| c.precision),
        mean_recall: mean(|c| c.recall),
        per_class,
        confusion,
        lidar,
        predict,
    };
    write_json(&out.join("metrics.json"), &metrics)?;
    staging.commit()?;
    Ok(metrics)
}

/// Labels the capture's LiDAR scan (points in the LiDAR frame) through `T_camera_lidar` from
/// the extrinsics; `None` when the capture has no scan or the extrinsics are unknown.
pub fn lidar_labels(
    root: &Path,
    m: &DatasetManifest,
    capture: &Capture,
    labels: &MaterialImage,
) -> Result<Option<(MapPoints, LabelStats)>> {
    let Some(rel) = capture.files.get("lidar") else {
        return Ok(None);
    };
    let cloud = fusemap_io::read_cloud(&root.join(rel))?;
    let (Some(t_head_ms), Some(t_head_lidar)) = (
        extrinsic(root, m, "multispectral"),
        extrinsic(root, m, "lidar"),
    ) else {
        return Ok(None);
    };
    let sensor = m.sensors.iter().find(|s| s.kind == "multispectral");
    let yaml = sensor.and_then(|s| s.intrinsics.as_ref()).ok_or_else(|| {
        PipelineError::Invalid("the multispectral sensor has no intrinsics file".into())
    })?;
    let camera = fusemap_io::camera_yaml::read_camera_yaml(&root.join(yaml))?;
    let mut points = MapPoints::from_positions(cloud.positions().to_vec(), "lidar scan")?;
    let t_camera_lidar = t_head_ms.inverse() * t_head_lidar;
    let stats = label_points(
        &mut points,
        &t_camera_lidar,
        &camera,
        labels,
        Visibility::default(),
        MAX_INCIDENCE_DEG,
    )?;
    Ok(Some((points, stats)))
}
