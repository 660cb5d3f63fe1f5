//! Tests of `fusemap_pipeline::classify_job` (src/classify_job.rs).

use fusemap_core::image::{PixelData, SpectralImage};
use fusemap_core::plugin::MaterialClassifier;
use fusemap_multispectral::demosaic::{Method, demosaic};
use fusemap_multispectral::forest::ClassWeight;
use fusemap_multispectral::mosaic::Mosaic;
use fusemap_multispectral::reflectance::{CalibrationSettings, calibrate};
use fusemap_multispectral::regions::regularise;
use fusemap_pipeline::classify_job::*;
use nalgebra::{Point3, Vector3};
use std::path::Path;

fn room_small() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/room-small")
}

/// Trained on station 0 (3000 K illuminant, LabelMe squares) and evaluated on station 1
/// (5500 K) against its ground-truth mask.
#[test]
fn room_small_materials_transfer_across_illuminants() {
    let dir = tempfile::tempdir().unwrap();
    let m = eval(&room_small(), 0, 1, &toml::Table::new(), dir.path()).unwrap();
    for c in &m.per_class {
        println!(
            "{}: precision {:.3} recall {:.3} ({} px)",
            c.class, c.precision, c.recall, c.support
        );
    }
    println!(
        "accuracy {:.4}, mean precision {:.4}, recall {:.4}, OOB {:.3}",
        m.accuracy, m.mean_precision, m.mean_recall, m.training.oob_accuracy
    );
    println!("{:?}", m.lidar);
    for f in [
        "labels.png",
        "composite.png",
        "confusion.png",
        "metrics.json",
    ] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    for c in m.per_class.iter().filter(|c| c.support > 0) {
        assert!(c.precision >= 0.95 && c.recall >= 0.95, "{c:?}");
    }
    assert!(m.mean_precision >= 0.98 && m.mean_recall >= 0.98);
    // Every point the camera sees is labelled; the scan's 30,000 points are split three ways.
    let l = m.lidar.unwrap();
    assert_eq!(l.outside + l.occluded + l.labelled, l.points);
    assert!(l.labelled > 1000);
}

/// Station 1 shows mostly cement; so station 0, whose view holds every material, is
/// rendered again by the simulator under the 5500 K illuminant (new noise) and classified
/// with the model trained on the dataset's 3000 K capture of it, against the simulator's
/// per-pixel materials.
#[test]
fn every_material_of_station_0_survives_a_new_illuminant() {
    use fusemap_sim::bvh::Bvh;
    use fusemap_sim::camera::PlacedCamera;
    use fusemap_sim::geometry::Geometry;
    use fusemap_sim::materials::Optics;
    use fusemap_sim::scene::{LightDef, Scene, body_to_optical};
    let root = room_small();
    let settings = ClassifySettings::from_params(&toml::Table::new()).unwrap();
    let model = train_model(&root, &[0], &settings).unwrap();
    let scene = Scene::load(&root.join("scene.toml")).unwrap();
    let geometry = Geometry::of_scene(&scene);
    let bvh = Bvh::new(&geometry);
    let optics = Optics::new(&scene, &geometry, 1);
    let light: LightDef = scene.light.clone().unwrap();
    let def = scene.multispectral.as_ref().unwrap();
    let cam = PlacedCamera {
        model: def.camera.model(),
        t_map_camera: scene.stations[0].head() * def.camera.mount.pose() * body_to_optical(),
    };
    let cap = fusemap_sim::multispectral::capture(&bvh, &optics, &light, &cam, def, 5500.0, 77);
    let (refl, _) = calibrate(
        &cap.raw,
        &cap.dark,
        &cap.white,
        &CalibrationSettings::default(),
    )
    .unwrap();
    let bands = fusemap_sim::multispectral::BANDS_NM.to_vec();
    let cube = SpectralImage::new(
        refl.width,
        refl.height,
        bands,
        demosaic(&refl, &Mosaic::nine_band(), Method::Ppid),
    )
    .unwrap();
    let (labels, _) = regularise(
        &model.classify(&cube).unwrap(),
        settings.radius,
        settings.min_area,
    );
    let PixelData::U8(truth) = cap.labels.data() else {
        panic!("8-bit labels")
    };
    let truth: Vec<u16> = truth.iter().map(|&t| u16::from(t)).collect();
    let (confusion, mixed) = score(&model, &truth, &labels, 3);
    println!(
        "{mixed} mixed pixels left out; confusion {:?}",
        confusion.counts
    );
    let scores = confusion.scores();
    for c in &scores {
        println!(
            "relit {}: precision {:.4} recall {:.4} ({} px)",
            c.class, c.precision, c.recall, c.support
        );
    }
    assert!(scores.len() >= 4);
    for c in &scores {
        assert!(
            c.support > 0 && c.precision >= 0.95 && c.recall >= 0.95,
            "{c:?}"
        );
    }
    let mean_p = scores.iter().map(|c| c.precision).sum::<f64>() / scores.len() as f64;
    let mean_r = scores.iter().map(|c| c.recall).sum::<f64>() / scores.len() as f64;
    assert!(mean_p >= 0.98 && mean_r >= 0.98, "{mean_p} {mean_r}");
}

/// Labels carried onto station 0's LiDAR scan agree with the material the simulator's ray
/// hits for each point, for at least 95 % of the points the camera sees; the points it does
/// not see (outside the image or hidden) stay unknown.
#[test]
fn labels_reach_the_lidar_points_the_camera_sees() {
    use fusemap_sim::bvh::Bvh;
    use fusemap_sim::geometry::Geometry;
    use fusemap_sim::scene::Scene;
    let root = room_small();
    let settings = ClassifySettings::from_params(&toml::Table::new()).unwrap();
    let model = train_model(&root, &[0], &settings).unwrap();
    let (m, capture) = load_capture(&root, 0, settings.demosaic).unwrap();
    let (labels, _) = regularise(
        &model.classify(&capture.cube).unwrap(),
        settings.radius,
        settings.min_area,
    );
    let (points, stats) = lidar_labels(&root, &m, &capture, &labels).unwrap().unwrap();
    let scene = Scene::load(&root.join("scene.toml")).unwrap();
    let bvh = Bvh::new(&Geometry::of_scene(&scene));
    let t_map_lidar = scene.stations[0].head() * scene.lidar.as_ref().unwrap().mount.pose();
    let origin = t_map_lidar * Point3::origin();
    let (mut agree, mut seen) = (0, 0);
    for (p, &label) in points.positions().iter().zip(points.material()) {
        let q = t_map_lidar * Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
        let dir: Vector3<f64> = (q - origin).normalize();
        let truth = bvh.cast(&origin, &dir, 100.0).map(|h| h.material);
        if label == 0 {
            continue;
        }
        seen += 1;
        agree += usize::from(truth == Some(label));
    }
    println!("{stats:?}: {agree} of {seen} labelled points agree with the scene");
    assert!(seen > 5000 && agree as f64 >= 0.95 * seen as f64);
    let unknown = points.material().iter().filter(|&&l| l == 0).count();
    assert!(unknown >= stats.outside + stats.occluded);
}

#[test]
fn model_files_round_trip_and_bad_models_are_refused() {
    let root = room_small();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("model.json");
    let params: toml::Table =
        "trees = 20\nmax_depth = \"none\"\nclass_weight = \"balanced\"\nmin_samples_leaf = 2"
            .parse()
            .unwrap();
    let samples = dir.path().join("samples.csv");
    let model = train(&root, 0, &params, &path, Some(&samples)).unwrap();
    assert_eq!(read_model(&path).unwrap(), model);
    let settings = model.forest.settings;
    assert!(settings.max_depth.is_none() && settings.min_samples_leaf == 2);
    assert_eq!(settings.class_weight, ClassWeight::Balanced);
    // A fifth of the 1,728 balanced LabelMe pixels is held out and scored.
    let s = &model.summary;
    assert!(s.held_out > 300 && s.held_out + s.samples == 1728, "{s:?}");
    assert!(s.held_out_accuracy > 0.99 && s.oob_accuracy > 0.99, "{s:?}");
    // The training spectra as CSV: every balanced pixel, one column per band centre.
    let text = std::fs::read_to_string(&samples).unwrap();
    assert!(text.starts_with("class,") && text.lines().next().unwrap().ends_with("nm"));
    let spectra = fusemap_multispectral::training::from_csv(&text, "samples.csv").unwrap();
    assert_eq!(
        (spectra.len(), spectra.bands),
        (1728, model.band_centres_nm.len())
    );
    for bad in [
        "max_depth = 0",
        "class_weight = \"heavy\"",
        "bootstrap = 1",
        "thresholds = \"low\"",
    ] {
        let e = ClassifySettings::from_params(&bad.parse().unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains(bad.split(' ').next().unwrap()), "{bad}: {e}");
    }
    // Through the registry, as any material.classifier.
    let mut registry = fusemap_core::Registry::new();
    fusemap_multispectral::register(&mut registry);
    let t: toml::Table = format!("model = {:?}", path.display().to_string())
        .parse()
        .unwrap();
    let c = registry
        .build::<fusemap_core::plugin::MaterialClassifierRole>("random-forest", &t)
        .unwrap();
    let (_, capture) = load_capture(&root, 0, Method::Bilinear).unwrap();
    assert_eq!(
        c.classify(&capture.cube).unwrap().labels,
        model.classify(&capture.cube).unwrap().labels
    );
    // Band count mismatch.
    let five = SpectralImage::new(2, 2, vec![500.0; 5], vec![0.5; 20]).unwrap();
    let e = model.classify(&five).unwrap_err().to_string();
    assert!(e.contains("5 bands"), "{e}");
    // An unknown class name.
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("\"cement\"", "\"unobtainium\"");
    std::fs::write(&path, text).unwrap();
    let e = predict(&path, &root, 0, &toml::Table::new(), dir.path())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown class name") && e.contains("unobtainium"),
        "{e}"
    );
    // Spectra from CSV: the training pixels' own spectra come back as labelled.
    std::fs::write(&path, serde_json::to_string(&model).unwrap()).unwrap();
    let (cube, mut csv) = (
        &capture.cube,
        String::from("class,b1,b2,b3,b4,b5,b6,b7,b8,b9\n"),
    );
    for (x, y, name) in [(5, 5, "cement"), (20, 232, "wood")] {
        let s: Vec<String> = cube
            .spectrum(x, y)
            .unwrap()
            .iter()
            .map(|v| v.to_string())
            .collect();
        csv.push_str(&format!("{name},{}\n", s.join(",")));
    }
    let (inp, out) = (dir.path().join("s.csv"), dir.path().join("p.csv"));
    std::fs::write(&inp, csv).unwrap();
    let (n, acc) = predict_spectra(&path, &inp, &out).unwrap();
    assert_eq!((n, acc), (2, Some(1.0)));
    assert!(std::fs::read_to_string(&out).unwrap().contains(",wood,"));
}
