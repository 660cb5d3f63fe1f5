//! The room-model job on the bundled `room-small` dataset, against its ground truth, and on
//! broken copies of it.

use fusemap_io::manifest::{read_manifest, write_manifest};
use fusemap_pipeline::room_job::config::RunConfig;
use fusemap_pipeline::room_job::curve_library::CurveLibrary;
use fusemap_pipeline::room_job::{Event, run_room};
use std::path::{Path, PathBuf};

fn room_small() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/room-small")
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// The default configuration on room-small. The LiDAR's range noise is 2 cm (the scene's
/// `range_noise_m`), and the raw merged scans sit 16 mm RMS off the true surfaces; projecting
/// each point onto the plane of its 60 nearest neighbours (or all within 6 cm) averages that
/// noise down (measured 5.3 mm), so the 1 cm holds with room. Labels: the forest scores 0.98 on held-out
/// pixels and the multispectral extrinsic comes from the edge calibration (0.15 deg off the
/// true mount, where the dataset's guess is 1.2 deg off and mislabelled a rim around each
/// region: 97.5 %), and points the camera sees more than 75 degrees off their normal take no
/// label from that view; 99.2 % measured against the 95 % asked. Material areas: the mesh's
/// area per label against the labelled truth's, within 5 % as asked (measured cement 0.0,
/// glass +2.2, metal -4.5, tile +0.2, wood +0.4, paint +0.7 %; paint was +6.4 % while the
/// far edge of the table top, seen at 77 degrees, was labelled paint).
#[test]
fn room_small_model_meets_its_checks() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut started = Vec::new();
    let config = RunConfig::default();
    let m = run_room(&room_small(), &config, &out, |e| {
        if let Event::Started { name, .. } = e {
            started.push(name.to_owned());
        }
    })
    .unwrap();
    let names: Vec<&str> = fusemap_pipeline::room_job::STAGES
        .iter()
        .map(|s| s.0)
        .collect();
    assert_eq!(started, names);
    let truth = m.truth.as_ref().expect("room-small has truth");
    let rms = truth.rms_surface_distance_m.unwrap();
    let raw = truth.rms_surface_distance_raw_m.unwrap();
    println!(
        "RMS {rms:.4} m (raw {raw:.4}), labels {:?}",
        truth.label_accuracy
    );
    assert!(rms < 0.01 && rms < raw, "{rms} against {raw}");
    assert!(truth.label_accuracy.unwrap() >= 0.95, "{truth:?}");
    assert!(truth.labelled_points > m.points.after_outlier_removal / 3);
    assert!(m.points.raw > m.points.after_voxel_filter);
    assert!(m.points.after_voxel_filter > m.points.after_outlier_removal);
    assert!(m.skipped.is_empty(), "{:?}", m.skipped);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    for material in ["cement", "glass", "metal", "tile", "wood", "paint"] {
        let area = m.mesh.area_per_material_m2[material];
        let true_area = truth.true_area_m2[material];
        println!("{material}: {area:.3} m^2 against {true_area:.3} m^2");
        assert!(
            (area / true_area - 1.0).abs() < 0.05,
            "{material}: {area} m^2 against {true_area} m^2"
        );
    }
    // All six radar scans (one at LiDAR station 0, five from radar-only positions) are
    // imaged and reach most of the map.
    let radar = m.radar.as_ref().unwrap();
    assert_eq!(radar.scans.len(), 6);
    assert!(radar.points_with_return > m.points.after_outlier_removal / 2);
    // Seed 002 Fig. 18 on the simulator's backscatter model (R0 exp(-tan^2 t / 2 s^2) /
    // (2 s^2 cos^4 t)): at normal incidence metal is 7.3 dB above glass and 20.4 dB above
    // cement; its lobe (s = 0.08) falls by over 20 dB by 15 degrees, cement's (s = 0.33) by
    // about 2 dB. The image blurs both (`lambda R / 2 L` with a 4 cm stage scan: about 14 cm in elevation at 3.5 m),
    // and speckle moves a bin by 1-3 dB between recordings (measured: metal 8-14 dB above
    // both, falling 5-6 dB per 10 degrees more steeply than cement), so the checks keep 3 dB
    // and 2 dB per 10 degrees of margin. Glass has metal's lobe (s = 0.08) but starts 7 dB
    // lower, nearer the floor the image leaves around a glint (one scan alone does not
    // resolve the lobe across the window; its fall-off comes from the position that sees the
    // window from the side): measured 3.8 dB per 10 degrees steeper than cement here, 0.8
    // and 2.0 on seeds 2 and 3, so 1 dB is asked.
    let shape = |name: &str| {
        m.curve_shapes
            .iter()
            .find(|c| c.material == name)
            .unwrap_or_else(|| panic!("no {name} curve: {:?}", m.curve_shapes))
    };
    let (metal, glass, cement) = (shape("metal"), shape("glass"), shape("cement"));
    let level =
        |c: &fusemap_pipeline::room_job::curve_shape::CurveShape| c.normal_incidence_db.unwrap();
    println!("curves: {:?}", m.curve_shapes);
    assert!(level(metal) > level(glass) + 3.0, "{metal:?} {glass:?}");
    assert!(level(metal) > level(cement) + 3.0, "{metal:?} {cement:?}");
    let falloff =
        |c: &fusemap_pipeline::room_job::curve_shape::CurveShape| c.falloff_db_per_10deg.unwrap();
    assert!(
        falloff(metal) < falloff(cement) - 2.0,
        "{metal:?} {cement:?}"
    );
    assert!(
        falloff(glass) < falloff(cement) - 1.0,
        "{glass:?} {cement:?}"
    );
    // The mesh holds the room's planes; the metal plate (80 x 80 cm, 0.64 m^2) is meshed
    // but for a rim of about one mesh cell (3 cm) and the labels' edge.
    let plate = m.mesh.area_per_material_m2["metal"];
    assert!(
        m.mesh.planes >= 6 && m.mesh.triangles > 10_000,
        "{:?}",
        m.mesh
    );
    assert!((0.5..0.7).contains(&plate), "{plate}");
    for f in ["map.glb", "map.mcap", "map.ply"] {
        let map = fusemap_io::read_map(&out.join(f)).unwrap();
        assert_eq!(map.points.len(), m.points.after_outlier_removal, "{f}");
        if f != "map.ply" {
            // Curves for the materials the radar saw, metal, cement and glass among them (PLY
            // holds the points only).
            let curves: Vec<u16> = map.meta.scattering.iter().map(|c| c.material).collect();
            assert!(
                [1, 2, 4].iter().all(|id| curves.contains(id)),
                "{f}: {curves:?}"
            );
        }
    }
    // The MCAP file carries each scan's kept voxels, as many as the layer kept.
    let mcap = fusemap_io::read_map(&out.join("map.mcap")).unwrap();
    let names: Vec<&str> = mcap.radar_returns.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "scan_000", "scan_001", "scan_002", "scan_003", "scan_004", "scan_005"
        ]
    );
    for (r, s) in mcap.radar_returns.iter().zip(&radar.scans) {
        assert_eq!(r.positions.len(), s.radar_points, "{}", r.name);
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(json["points"]["raw"], m.points.raw);
    // The run's curves become a library another run can match against.
    let library = CurveLibrary::read(&out.join("scattering_library.json")).unwrap();
    let names: Vec<&str> = library.curves.iter().map(|c| c.name.as_str()).collect();
    assert!(
        ["cement", "glass", "metal"]
            .iter()
            .all(|n| names.contains(n)),
        "{names:?}"
    );
    assert!(m.identification.is_empty());
    let glb = fusemap_io::read_map(&out.join("map.glb")).unwrap();
    let run = glb
        .meta
        .provenance
        .iter()
        .find(|p| p.name == "fusemap run")
        .unwrap();
    assert_eq!(
        RunConfig::parse(&run.parameters, "provenance").unwrap(),
        config
    );
    assert!(
        glb.meta
            .provenance
            .iter()
            .any(|p| p.name.starts_with("materials (") && p.name.contains("fusemap-multispectral"))
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for plot in [
        "scattering",
        "confusion",
        "areas",
        "top_colour",
        "top_material",
        "radar_000_mip_xy",
    ] {
        let png = format!("plots/{plot}.png");
        assert!(report.contains(&png) && out.join(&png).is_file(), "{png}");
    }
    let recorded = RunConfig::read(&out.join("pipeline.toml")).unwrap();
    assert_eq!(recorded, config);
    assert!(
        !files_in(&out)
            .iter()
            .any(|f| f.starts_with(".fusemap-staging"))
    );
    // Simulating a second recording and running the job on it takes two thirds of this test
    // binary's time (about 65 of its 118 CPU-seconds), so the plain `cargo test` leaves it to
    // `.ci/run`, which sets FUSEMAP_SLOW_TESTS.
    if std::env::var_os("FUSEMAP_SLOW_TESTS").is_some() {
        identify_in_a_second_recording(&out.join("scattering_library.json"), dir.path());
    } else {
        eprintln!(
            "skipped: matching a second recording against this run's curve library (set \
             FUSEMAP_SLOW_TESTS=1 to run it; .ci/run does)"
        );
    }
}

/// Seed 002 section 7.2: a library collected first, then a new recording's curves matched
/// against it. The second recording is room-small simulated again with another seed (other
/// speckle, LiDAR and camera noise, the same room); its metal and cement curves find their
/// own entries by both measures (seed 2, back projection with the cascade's overlapping
/// channels equalised: metal 1.44 dB RMS from itself against 6.3 dB and more from any other
/// entry, cement 1.22 against 3.44). Glass and cement are not told apart: glass lies 2.54 dB
/// from glass and 2.30 from cement (2.46 against 2.55 before the equalisation), so only its
/// own entry's place among the closest is asserted. Its multispectral calibration fails its
/// checks and falls back to the dataset's extrinsic with a warning.
fn identify_in_a_second_recording(library: &Path, dir: &Path) {
    let data = dir.join("second");
    fusemap_sim::dataset::simulate(&room_small().join("scene.toml"), &data, Some(2), |_| {})
        .unwrap();
    let text = format!("[identify]\nlibrary = {:?}\n", library.to_str().unwrap());
    let config = RunConfig::parse(&text, "test").unwrap();
    let m = run_room(&data, &config, &dir.join("second-out"), |_| {}).unwrap();
    // In this recording the multispectral camera's few edges do not fix its extrinsic: the fit
    // ends 0.08 deg but 139 mm from the truth, its 24 check points further from their true
    // pixels than at the start (measured 12.3 against 9.8 px RMS), which its own checks
    // report; the run says so, goes on with the dataset's extrinsic and still labels the
    // points right.
    println!("second recording: {:?}", m.warnings);
    assert!(
        m.warnings.len() == 1
            && m.warnings[0].starts_with("multispectral: the LiDAR-camera calibration failed")
            && m.warnings[0].ends_with("the dataset's extrinsic is used"),
        "{:?}",
        m.warnings
    );
    let labels = m.truth.as_ref().and_then(|t| t.label_accuracy).unwrap();
    assert!(labels >= 0.95, "{labels}");
    for name in ["metal", "cement"] {
        let id = &m.identification[name];
        println!("{name}: {id:?}");
        assert_eq!(id.by_distance.as_deref(), Some(name), "{id:?}");
        assert_eq!(id.by_ssim.as_deref(), Some(name), "{id:?}");
    }
    // Glass and cement scatter alike here: glass's own entry must be within 0.5 dB RMS of the
    // closest one, as close as the two curves are to each other.
    let glass = &m.identification["glass"];
    println!("glass: {glass:?}");
    let distance = |name: &str| {
        glass
            .matches
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.rms_distance_db)
            .unwrap()
    };
    let best = glass
        .matches
        .iter()
        .map(|c| c.rms_distance_db)
        .fold(f64::MAX, f64::min);
    assert!(distance("glass") - best < 0.5, "{glass:?}");
}

/// A truncated scan aborts the run with its name, and the output directory keeps only what
/// was there before.
#[test]
fn a_corrupt_scan_aborts_and_leaves_no_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("room");
    copy_dir(&room_small(), &data);
    let scan = data.join("lidar/scan_001.pcd");
    let bytes = std::fs::read(&scan).unwrap();
    std::fs::write(&scan, &bytes[..bytes.len() / 2]).unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    let e = run_room(&data, &RunConfig::default(), &out, |_| {}).unwrap_err();
    assert!(e.to_string().contains("scan_001.pcd"), "{e}");
    assert_eq!(files_in(&out), ["notes.txt"]);
}

/// Without the RGB camera the colour stage is skipped with a reason, and the map is still
/// made; a radar voxel raised to bound the grid is a warning of the run. The range-azimuth
/// imager (an FFT per scan, a seventh of back projection's time on the raised 4 M-voxel
/// grids) images the radar here, so the room job runs with a second imager too.
#[test]
fn a_missing_camera_skips_its_stage() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("room");
    copy_dir(&room_small(), &data);
    let mut manifest = read_manifest(&data.join("dataset.toml")).unwrap();
    manifest.sensors.retain(|s| s.name != "rgb");
    for c in &mut manifest.captures {
        c.files.remove("rgb");
    }
    write_manifest(&data.join("dataset.toml"), &manifest).unwrap();
    // A radar voxel too fine for the grid bound is raised, and the run's warnings say so.
    let config = RunConfig::parse(
        "[colour]\nextrinsic = \"dataset\"\n[radar]\nvoxel_m = 0.002\nimager = \"range-azimuth\"\n",
        "test",
    )
    .unwrap();
    let out = dir.path().join("out");
    let mut skipped = Vec::new();
    let m = run_room(&data, &config, &out, |e| {
        if let Event::Skipped { name, .. } = e {
            skipped.push(name.to_owned());
        }
    })
    .unwrap();
    assert_eq!(skipped, ["colour"]);
    assert!(m.skipped[0].contains("rgb"), "{:?}", m.skipped);
    assert!(m.colour.is_none() && m.materials.is_some());
    let radar = m.radar.as_ref().expect("the radar layer ran");
    assert!(
        radar.scans.len() == 6 && radar.points_with_return > m.points.after_outlier_removal / 2,
        "{radar:?}"
    );
    assert!(out.join("map.glb").is_file());
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("radar.voxel_m = 0.002 m raised")),
        "{:?}",
        m.warnings
    );
}

/// Scans that hold no points are an error naming the dataset, not an empty map.
#[test]
fn empty_scans_are_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("room");
    copy_dir(&room_small(), &data);
    let empty = fusemap_core::PointCloud::new(Vec::new(), "lidar", 0);
    for k in 0..2 {
        fusemap_io::pcd::write_pcd(
            &data.join(format!("lidar/scan_{k:03}.pcd")),
            &fusemap_io::CloudView::from(&empty),
            fusemap_io::pcd::PcdEncoding::Binary,
        )
        .unwrap();
    }
    let out = dir.path().join("out");
    let e = run_room(&data, &RunConfig::default(), &out, |_| {}).unwrap_err();
    assert!(e.to_string().contains("no points"), "{e}");
    assert!(files_in(&out).is_empty(), "{:?}", files_in(&out));
}

/// An unknown imager or a bad imager parameter is refused before any stage runs and before the
/// output folder is made, naming the imager and the ones there are.
#[test]
fn a_bad_imager_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut config = RunConfig::default();
    config.radar.imager = "nope".into();
    let mut events = 0;
    let e = run_room(&room_small(), &config, &out, |_| events += 1).unwrap_err();
    assert!(e.to_string().contains("'nope'"), "{e}");
    assert!(e.to_string().contains("backprojection"), "{e}");
    assert_eq!(events, 0, "a stage ran");
    assert!(!out.exists());
    let mut config = RunConfig::default();
    config
        .radar
        .params
        .insert("window".into(), "no-such-window".into());
    let e = run_room(&room_small(), &config, &out, |_| events += 1).unwrap_err();
    assert!(
        e.to_string().contains("window") && e.to_string().contains("hann"),
        "{e}"
    );
    assert_eq!(events, 0, "a stage ran");
}
