//! `fusemap simulate`: renders every recording a scene asks for and writes the dataset
//! directory — sensor files in their real formats, `dataset.toml`, ground truth under `truth/`
//! and `checksums.sha256`.

use crate::bvh::Bvh;
use crate::camera::{PlacedCamera, render_rgb};
use crate::error::{Result, SimError};
use crate::geometry::Geometry;
use crate::materials::Optics;
use crate::multispectral::{BANDS_NM, capture};
use crate::radar::calibration_capture::{CALIBRATION_EDGE_M, calibration_capture};
use crate::scene::{LightDef, Scene, body_to_optical};
use crate::{labels, lidar, workbench};
use fusemap_core::image::PixelData;
use fusemap_core::{Pose, PoseRecord, Trajectory};
use fusemap_io::manifest::{CaptureEntry, DatasetManifest, SensorEntry, write_manifest};
use fusemap_io::{CloudView, atomic::write_atomic};
use nalgebra::{UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::Distribution;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Time of the first station; stations follow one second apart.
const T0_NS: u64 = 1_700_000_000_000_000_000;
/// Used when a scene has no light: above the middle of the room.
const DEFAULT_LIGHT: LightDef = LightDef {
    position: [0.0, 0.0, 2.5],
    ambient: 0.3,
};

/// What a run wrote.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    pub files: Vec<PathBuf>,
    /// Scatterer-samples synthesised (scatterers x channels x samples x positions) and the time.
    pub radar_samples: usize,
    pub radar_seconds: f64,
    pub lidar_rays: usize,
    pub lidar_seconds: f64,
    pub camera_pixels: usize,
    pub camera_seconds: f64,
}

/// Writes a SAR capture as `radar/NAME.json` and `radar/NAME.bin` (TI DCA1000 with fusemap's
/// description); returns both paths relative to the dataset.
fn write_capture(
    out: &Path,
    name: &str,
    def: &crate::scene::RadarDef,
    scan: &crate::radar::sar::Scan,
    stamp_ns: u64,
) -> Result<(String, String)> {
    let dir = out.join("radar");
    std::fs::create_dir_all(&dir).map_err(|error| SimError::Os {
        path: dir.clone(),
        error,
    })?;
    let json = format!("radar/{name}.json");
    let desc = fusemap_io::dca1000::CaptureDescription {
        device: def.array.clone(),
        chirp: def.chirp,
        array: scan.array.clone(),
        aperture: scan.aperture.clone(),
        layout: scan.cube.layout(),
        data: format!("{name}.bin"),
        stamp_ns,
        frame_period_s: None,
    };
    fusemap_io::dca1000::write_dca1000(&out.join(&json), &desc, &scan.cube)?;
    Ok((json, format!("radar/{name}.bin")))
}

fn text_file(path: &Path, text: &str) -> Result<()> {
    Ok(write_atomic(path, |w| {
        w.write_all(text.as_bytes())
            .map_err(|e| fusemap_io::IoError::os(path, e))
    })?)
}

/// A hand measurement of a pose: the truth moved by at most `max = [m, deg]`. Each of the
/// translation and the rotation vector takes the direction of three standard normal draws `g`
/// and the length `max (1 - exp(-|g|^2 / 2))`, below `max` and near `0.7 max` on average.
fn perturb(p: &Pose, max: [f64; 2], rng: &mut StdRng) -> Pose {
    let g = crate::noise::gaussian(1.0);
    let mut bounded = |max: f64| {
        let v = Vector3::new(g.sample(rng), g.sample(rng), g.sample(rng));
        v.try_normalize(1e-12).unwrap_or_else(Vector3::x)
            * max
            * (1.0 - (-v.norm_squared() / 2.0).exp())
    };
    let dt = bounded(max[0]);
    let dr = UnitQuaternion::from_scaled_axis(bounded(max[1].to_radians()));
    Pose::from_parts((p.translation.vector + dt).into(), dr * p.rotation)
}

/// Writes the dataset of `scene` (read from `scene_path`, copied in) into `out` with `seed`;
/// `progress` hears each step.
pub fn simulate(
    scene_path: &Path,
    out: &Path,
    seed: Option<u64>,
    mut progress: impl FnMut(&str),
) -> Result<Summary> {
    simulate_reporting_to(scene_path, out, seed, &mut progress)
}

/// [`simulate`] with its callback behind a pointer, so that the simulator is compiled once,
/// here, rather than once per caller's closure in the caller's crate (where a debug build
/// would cast every ray unoptimised).
fn simulate_reporting_to(
    scene_path: &Path,
    out: &Path,
    seed: Option<u64>,
    progress: &mut dyn FnMut(&str),
) -> Result<Summary> {
    let scene = Scene::load(scene_path)?;
    let seed = seed.unwrap_or(scene.seed);
    let os = |path: &Path| {
        let path = path.to_owned();
        move |error| SimError::Os {
            path: path.clone(),
            error,
        }
    };
    for d in ["", "truth", "lidar", "rgb", "multispectral", "workbench"] {
        std::fs::create_dir_all(out.join(d)).map_err(os(&out.join(d)))?;
    }
    let geometry = Geometry::of_scene(&scene);
    let bvh = Bvh::new(&geometry);
    let optics = Optics::new(&scene, &geometry, seed);
    let mirrors = crate::retroreflector::mirrors(&scene, &geometry);
    let light = scene.light.clone().unwrap_or(DEFAULT_LIGHT);
    let mut rng = StdRng::seed_from_u64(seed);
    let mut summary = Summary::default();
    let mut manifest = DatasetManifest {
        name: scene.name.clone(),
        seed: Some(seed),
        scene: Some("scene.toml".into()),
        generator: format!("fusemap-sim {}", env!("CARGO_PKG_VERSION")),
        sensors: Vec::new(),
        captures: Vec::new(),
        files: BTreeMap::new(),
        truth: BTreeMap::new(),
    };
    let mut truth_poses: BTreeMap<&str, Trajectory> = BTreeMap::new();
    let mut extrinsics: BTreeMap<String, PoseRecord> = BTreeMap::new();
    // Sensors and their mounts: T_head_sensor (cameras in their optical frames).
    let lidar_mount = scene.lidar.as_ref().map(|l| l.mount.pose());
    let camera_mount = scene
        .camera
        .as_ref()
        .map(|c| c.mount.pose() * body_to_optical());
    let ms_mount = scene
        .multispectral
        .as_ref()
        .map(|m| m.camera.mount.pose() * body_to_optical());
    if let Some(m) = lidar_mount {
        extrinsics.insert("T_head_lidar".into(), PoseRecord::from(&m));
        manifest.sensors.push(SensorEntry {
            name: "lidar".into(),
            kind: "lidar".into(),
            frame: "lidar".into(),
            parent: "head".into(),
            intrinsics: None,
            extrinsic: Some(PoseRecord::from(&m)),
            initial_guess: None,
            bands_nm: None,
            fwhm_nm: None,
            mosaic: None,
        });
    }
    if let (Some(def), Some(m)) = (&scene.camera, camera_mount) {
        fusemap_io::camera_yaml::write_camera_yaml(
            &out.join("rgb/intrinsics.yaml"),
            "rgb",
            &def.model(),
        )?;
        extrinsics.insert("T_head_camera".into(), PoseRecord::from(&m));
        manifest.sensors.push(SensorEntry {
            name: "rgb".into(),
            kind: "camera".into(),
            frame: "camera".into(),
            parent: "head".into(),
            intrinsics: Some("rgb/intrinsics.yaml".into()),
            extrinsic: None,
            initial_guess: Some(PoseRecord::from(&perturb(&m, scene.guess_max, &mut rng))),
            bands_nm: None,
            fwhm_nm: None,
            mosaic: None,
        });
    }
    if let (Some(def), Some(m)) = (&scene.multispectral, ms_mount) {
        fusemap_io::camera_yaml::write_camera_yaml(
            &out.join("multispectral/intrinsics.yaml"),
            "multispectral",
            &def.camera.model(),
        )?;
        extrinsics.insert("T_head_multispectral".into(), PoseRecord::from(&m));
        manifest.sensors.push(SensorEntry {
            name: "multispectral".into(),
            kind: "multispectral".into(),
            frame: "multispectral".into(),
            parent: "head".into(),
            intrinsics: Some("multispectral/intrinsics.yaml".into()),
            extrinsic: None,
            initial_guess: Some(PoseRecord::from(&perturb(&m, scene.guess_max, &mut rng))),
            bands_nm: Some(BANDS_NM.to_vec()),
            fwhm_nm: Some(def.fwhm_nm),
            mosaic: Some((0..9).collect()),
        });
    }
    let radar_mount = scene.radar.as_ref().map(|r| r.mount.pose());
    let radar_errors = scene.radar.as_ref().map(|r| {
        let n = r.array().map_or(0, |a| a.tx.len() * a.rx.len());
        let [g, p, d] = r.channel_errors;
        crate::radar::signal::ChannelErrors::random(n, g, p, d, &mut rng)
    });
    if let Some(m) = radar_mount {
        extrinsics.insert("T_head_radar".into(), PoseRecord::from(&m));
        if let Some(l) = lidar_mount {
            extrinsics.insert("T_lidar_radar".into(), PoseRecord::from(&(l.inverse() * m)));
        }
        // A calibration of its own generator, so that the other sensors' draws stay as they were.
        let calibrated = scene
            .radar
            .as_ref()
            .and_then(|r| r.calibrated_extrinsic_error)
            .map(|e| PoseRecord::from(&perturb(&m, e, &mut StdRng::seed_from_u64(seed ^ 0xE7))));
        manifest.sensors.push(SensorEntry {
            name: "radar".into(),
            kind: "radar".into(),
            frame: "radar".into(),
            parent: "head".into(),
            intrinsics: None,
            extrinsic: calibrated,
            initial_guess: Some(PoseRecord::from(&perturb(&m, scene.guess_max, &mut rng))),
            bands_nm: None,
            fwhm_nm: None,
            mosaic: None,
        });
    }
    if let (Some(l), Some(c)) = (lidar_mount, camera_mount) {
        extrinsics.insert(
            "T_camera_lidar".into(),
            PoseRecord::from(&(c.inverse() * l)),
        );
    }
    for (i, station) in scene.stations.iter().enumerate() {
        progress(&format!("station {}/{}", i + 1, scene.stations.len()));
        let stamp = T0_NS + i as u64 * 1_000_000_000;
        let head = station.head();
        truth_poses.entry("head").or_default().push(stamp, head)?;
        let mut files = BTreeMap::new();
        if let (true, Some(def), Some(m)) = (station.lidar, &scene.lidar, lidar_mount) {
            let pose = head * m;
            let t = std::time::Instant::now();
            let cloud = lidar::scan(&bvh, &optics, &mirrors, def, &pose, stamp, &mut rng);
            summary.lidar_seconds += t.elapsed().as_secs_f64();
            summary.lidar_rays += (def.points_per_second * def.scan_seconds).round() as usize;
            let name = format!("lidar/scan_{i:03}.pcd");
            fusemap_io::pcd::write_pcd(
                &out.join(&name),
                &CloudView::from(&cloud),
                fusemap_io::pcd::PcdEncoding::Binary,
            )?;
            truth_poses.entry("lidar").or_default().push(stamp, pose)?;
            files.insert("lidar".to_string(), name);
        }
        if let (true, Some(def), Some(m)) = (station.camera, &scene.camera, camera_mount) {
            let cam = PlacedCamera {
                model: def.model(),
                t_map_camera: head * m,
            };
            let t = std::time::Instant::now();
            let img = render_rgb(
                &bvh,
                &optics,
                &light,
                &cam,
                def.noise_dn,
                seed ^ (i as u64 + 1) << 32,
            );
            summary.camera_seconds += t.elapsed().as_secs_f64();
            summary.camera_pixels += img.width() * img.height();
            let name = format!("rgb/image_{i:03}.png");
            fusemap_io::png::write_png(&out.join(&name), &img)?;
            truth_poses
                .entry("camera")
                .or_default()
                .push(stamp, cam.t_map_camera)?;
            files.insert("rgb".to_string(), name);
        }
        if let (true, Some(def), Some(m)) = (station.multispectral, &scene.multispectral, ms_mount)
        {
            let cam = PlacedCamera {
                model: def.camera.model(),
                t_map_camera: head * m,
            };
            let cap = capture(
                &bvh,
                &optics,
                &light,
                &cam,
                def,
                station.illuminant_k,
                seed ^ (i as u64 + 1) << 48,
            );
            for (role, img) in [
                ("raw", &cap.raw),
                ("dark", &cap.dark),
                ("white", &cap.white),
            ] {
                let name = format!("multispectral/{role}_{i:03}.png");
                fusemap_io::png::write_png(&out.join(&name), img)?;
                files.insert(format!("multispectral_{role}"), name);
            }
            let mask_name = format!("truth/material_mask_{i:03}.png");
            fusemap_io::png::write_png(&out.join(&mask_name), &cap.labels)?;
            manifest
                .truth
                .insert(format!("material_mask_{i:03}"), mask_name);
            if let PixelData::U8(mask) = cap.labels.data() {
                let raw = format!("raw_{i:03}.png");
                let ann =
                    labels::annotate(mask, cap.labels.width(), cap.labels.height(), &raw, |id| {
                        scene
                            .materials
                            .iter()
                            .find(|m| m.id == u16::from(id))
                            .map(|m| m.name.clone())
                    });
                let name = format!("multispectral/labels_{i:03}.json");
                fusemap_io::labelme::write_labelme(&out.join(&name), &ann)?;
                files.insert("labelme".to_string(), name);
            }
            truth_poses
                .entry("multispectral")
                .or_default()
                .push(stamp, cam.t_map_camera)?;
        }
        for (k, sc) in scene
            .radar_scans
            .iter()
            .enumerate()
            .filter(|(_, sc)| sc.station == i)
        {
            let (Some(def), Some(errors)) = (&scene.radar, &radar_errors) else {
                continue;
            };
            // The scan reads the radar settings from the scene; `def` names the device below.
            progress(&format!("radar scan {}", k + 1));
            let t = std::time::Instant::now();
            let Some(scan) = crate::radar::sar::scan(
                &scene,
                &geometry,
                &bvh,
                sc,
                &head,
                errors,
                seed ^ ((k as u64 + 1) << 56),
            ) else {
                continue;
            };
            summary.radar_seconds += t.elapsed().as_secs_f64();
            summary.radar_samples += scan.echo_samples;
            let (json, bin) = write_capture(out, &format!("scan_{k:03}"), def, &scan, stamp)?;
            files.insert(format!("radar_scan_{k:03}"), json);
            files.insert(format!("radar_scan_{k:03}_bin"), bin);
            let mut traj = Trajectory::new();
            for (j, p) in scan.poses.iter().enumerate() {
                traj.push(stamp + j as u64 * 1_000_000, *p)?;
            }
            let file = format!("truth/radar_scan_{k:03}_poses.tum");
            fusemap_io::tum::write_tum(&out.join(&file), &traj)?;
            manifest
                .truth
                .insert(format!("radar_scan_{k:03}_poses"), file);
        }
        manifest.captures.push(CaptureEntry {
            station: i,
            stamp_ns: stamp,
            turntable_deg: station.turntable_deg,
            illuminant_k: station.multispectral.then_some(station.illuminant_k),
            files,
        });
    }
    for (name, traj) in &truth_poses {
        let file = format!("truth/{name}_poses.tum");
        fusemap_io::tum::write_tum(&out.join(&file), traj)?;
        manifest.truth.insert(format!("{name}_poses"), file);
    }
    // LiDAR stations on a platform that moves between them need surveying (the turntable
    // angle alone no longer places them): the head poses are written as the dataset's survey.
    let moved = scene.stations.iter().any(|s| s.lidar)
        && scene
            .stations
            .windows(2)
            .any(|w| w[0].platform != w[1].platform);
    if let (true, Some(heads)) = (moved, truth_poses.get("head")) {
        let file = "station_poses.tum".to_string();
        fusemap_io::tum::write_tum(&out.join(&file), heads)?;
        manifest.files.insert("station_poses".into(), file);
    }
    if let (Some(def), Some(errors), Some(apex)) = (
        &scene.radar,
        &radar_errors,
        scene.radar.as_ref().and_then(|r| r.calibration_reflector),
    ) {
        progress("radar calibration capture");
        let seed = seed ^ 0xCA1B_0000_0000_0000;
        if let Some(scan) = calibration_capture(&scene, apex, errors, seed) {
            let (json, bin) = write_capture(out, "calibration", def, &scan, T0_NS)?;
            let reflector = "radar/calibration_reflector.toml";
            text_file(
                &out.join(reflector),
                &format!(
                    "# The lone corner reflector of radar/calibration.json, radar frame (x boresight, y left, z up)\n\
                     apex_m = [{}, {}, {}]\nedge_m = {CALIBRATION_EDGE_M}\n",
                    apex[0], apex[1], apex[2]
                ),
            )?;
            manifest.files.insert("radar_calibration".into(), json);
            manifest.files.insert("radar_calibration_bin".into(), bin);
            manifest
                .files
                .insert("radar_calibration_reflector".into(), reflector.into());
        }
    }
    if let Some(e) = &radar_errors {
        let mut text = String::from(
            "# per-channel errors injected into the radar data (TX-major): gain, phase rad, range m\nchannel,gain,phase_rad,range_m\n",
        );
        for c in 0..e.gain.len() {
            text += &format!("{c},{:.6},{:.6},{:.6}\n", e.gain[c], e.phase[c], e.range[c]);
        }
        text_file(&out.join("truth/radar_channel_errors.csv"), &text)?;
        manifest.truth.insert(
            "radar_channel_errors".into(),
            "truth/radar_channel_errors.csv".into(),
        );
    }
    if !extrinsics.is_empty() {
        let text = toml::to_string(&extrinsics)
            .map_err(|e| SimError::scene(&out.display().to_string(), e.to_string()))?;
        text_file(
            &out.join("truth/extrinsics.toml"),
            &format!(
                "# T_a_b maps b coordinates into a; cameras in OpenCV optical frames.\n{text}"
            ),
        )?;
        manifest
            .truth
            .insert("extrinsics".into(), "truth/extrinsics.toml".into());
    }
    if let Some(def) = &scene.odometry {
        progress("radar odometry run");
        write_odometry(out, &scene, &geometry, &bvh, def, seed, &mut manifest)?;
    }
    if let Some(def) = &scene.workbench {
        progress("workbench");
        write_workbench(out, &workbench::generate(def, &mut rng), &mut manifest)?;
    }
    write_truth_tables(out, &scene, &geometry, &mut manifest)?;
    // The scene travels with its dataset (unless the dataset is being written beside it).
    let copy = out.join("scene.toml");
    let same = match (scene_path.canonicalize(), copy.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if !same {
        std::fs::copy(scene_path, &copy).map_err(os(&copy))?;
    }
    write_manifest(&out.join("dataset.toml"), &manifest)?;
    // Leave empty folders out of the dataset.
    for d in [
        "lidar",
        "rgb",
        "multispectral",
        "workbench",
        "radar",
        "detections",
    ] {
        let _ = std::fs::remove_dir(out.join(d));
    }
    summary.files = write_checksums(out)?;
    Ok(summary)
}

/// Detection frames (CSV per frame and one MCAP), raw cubes of the first frames, and the true
/// radar trajectory.
fn write_odometry(
    out: &Path,
    scene: &Scene,
    geometry: &Geometry,
    bvh: &Bvh,
    def: &crate::radar::detections::OdometryDef,
    seed: u64,
    manifest: &mut DatasetManifest,
) -> Result<()> {
    let Some(run) = crate::radar::detections::run(scene, geometry, bvh, def, T0_NS, seed ^ 0x0d0e)
    else {
        return Err(SimError::scene(
            &scene.name,
            "odometry: the radar array or chirp is unusable",
        ));
    };
    let dir = out.join("detections");
    std::fs::create_dir_all(&dir).map_err(|error| SimError::Os {
        path: dir.clone(),
        error,
    })?;
    for (k, scan) in run.scans.iter().enumerate() {
        let file = format!("detections/frame_{k:04}.csv");
        fusemap_io::radar_scans::write_scan_csv(&out.join(&file), scan)?;
        manifest.files.insert(format!("radar_frame_{k:04}"), file);
    }
    fusemap_io::radar_scans::write_scans_mcap(&out.join("detections/detections.mcap"), &run.scans)?;
    manifest.files.insert(
        "radar_detections_mcap".into(),
        "detections/detections.mcap".into(),
    );
    if let Some(radar) = &scene.radar {
        for (k, (stamp, cube)) in run.raw.iter().enumerate() {
            let json = format!("detections/raw_{k:03}.json");
            let desc = fusemap_io::dca1000::CaptureDescription {
                device: radar.array.clone(),
                chirp: radar.chirp,
                array: run.array.clone(),
                aperture: fusemap_core::radar::Aperture {
                    positions: Vec::new(),
                },
                layout: cube.layout(),
                data: format!("raw_{k:03}.bin"),
                stamp_ns: *stamp,
                frame_period_s: None,
            };
            fusemap_io::dca1000::write_dca1000(&out.join(&json), &desc, cube)?;
            manifest.files.insert(format!("radar_raw_{k:03}"), json);
            manifest.files.insert(
                format!("radar_raw_{k:03}_bin"),
                format!("detections/raw_{k:03}.bin"),
            );
        }
    }
    fusemap_io::tum::write_tum(&out.join("truth/radar_odometry_poses.tum"), &run.truth)?;
    manifest.truth.insert(
        "radar_odometry_poses".into(),
        "truth/radar_odometry_poses.tum".into(),
    );
    Ok(())
}

fn write_workbench(
    out: &Path,
    set: &workbench::Workbench,
    manifest: &mut DatasetManifest,
) -> Result<()> {
    let mut radar = String::from(
        "# radar location estimates, radar frame (x forward, y left), metres\nid,x_m,y_m\n",
    );
    let mut camera = String::from(
        "# marker on each target top, overhead camera optical frame, metres\nid,x_m,y_m,z_m\n",
    );
    let mut truth = String::from(
        "# target centres, table frame (z up, table surface z = 0), metres\nid,x_m,y_m,z_m\n",
    );
    for (i, t) in set.targets.iter().enumerate() {
        radar += &format!("{i},{:.6},{:.6}\n", t.radar.x, t.radar.y);
        camera += &format!(
            "{i},{:.6},{:.6},{:.6}\n",
            t.camera_marker.x, t.camera_marker.y, t.camera_marker.z
        );
        truth += &format!("{i},{:.6},{:.6},{:.6}\n", t.truth.x, t.truth.y, t.truth.z);
    }
    let mut surface = String::from(
        "# fixed markers on the table, overhead camera optical frame, metres\nid,x_m,y_m,z_m\n",
    );
    let mut surface_truth = String::from("# fixed markers, table frame, metres\nid,x_m,y_m,z_m\n");
    for (i, (t, c)) in set.surface_markers.iter().enumerate() {
        surface += &format!("{i},{:.6},{:.6},{:.6}\n", c.x, c.y, c.z);
        surface_truth += &format!("{i},{:.6},{:.6},{:.6}\n", t.x, t.y, t.z);
    }
    let ext = BTreeMap::from([
        ("T_table_radar", PoseRecord::from(&set.t_table_radar)),
        ("T_table_camera", PoseRecord::from(&set.t_table_camera)),
    ]);
    let ext = toml::to_string(&ext).map_err(|e| SimError::scene("workbench", e.to_string()))?;
    for (role, file, text, is_truth) in [
        (
            "workbench_radar_estimates",
            "workbench/radar_estimates.csv",
            radar,
            false,
        ),
        (
            "workbench_camera_markers",
            "workbench/camera_markers.csv",
            camera,
            false,
        ),
        (
            "workbench_surface_markers",
            "workbench/surface_markers.csv",
            surface,
            false,
        ),
        (
            "workbench_targets",
            "truth/workbench_targets.csv",
            truth,
            true,
        ),
        (
            "workbench_surface_markers",
            "truth/workbench_surface_markers.csv",
            surface_truth,
            true,
        ),
        (
            "workbench_extrinsics",
            "truth/workbench_extrinsics.toml",
            ext,
            true,
        ),
    ] {
        text_file(&out.join(file), &text)?;
        let table = if is_truth {
            &mut manifest.truth
        } else {
            &mut manifest.files
        };
        table.insert(role.into(), file.into());
    }
    Ok(())
}

/// `truth/materials.csv`, `truth/objects.csv` and, when the scene has them,
/// `truth/corner_reflectors.csv`.
fn write_truth_tables(
    out: &Path,
    scene: &Scene,
    geometry: &Geometry,
    manifest: &mut DatasetManifest,
) -> Result<()> {
    let mut materials = String::from("id,name,class,red,green,blue\n");
    for m in &scene.materials {
        materials += &format!(
            "{},{},{},{},{},{}\n",
            m.id, m.name, m.class, m.colour[0], m.colour[1], m.colour[2]
        );
    }
    text_file(&out.join("truth/materials.csv"), &materials)?;
    manifest
        .truth
        .insert("materials".into(), "truth/materials.csv".into());
    let mut objects = String::from("object,kind,material\n");
    for (i, o) in geometry.objects.iter().enumerate() {
        objects += &format!("{i},{},{}\n", o.kind, o.material);
    }
    text_file(&out.join("truth/objects.csv"), &objects)?;
    manifest
        .truth
        .insert("objects".into(), "truth/objects.csv".into());
    if !scene.corner_reflectors.is_empty() {
        let mut text = String::from(
            "# trihedral corner reflectors, map frame: apex, edge length, opening direction (unit)\nid,apex_x_m,apex_y_m,apex_z_m,edge_m,facing_x,facing_y,facing_z\n",
        );
        for (i, r) in scene.corner_reflectors.iter().enumerate() {
            let f = Vector3::from(r.facing).normalize();
            text += &format!(
                "{i},{},{},{},{},{:.6},{:.6},{:.6}\n",
                r.apex[0], r.apex[1], r.apex[2], r.edge, f.x, f.y, f.z
            );
        }
        text_file(&out.join("truth/corner_reflectors.csv"), &text)?;
        manifest.truth.insert(
            "corner_reflectors".into(),
            "truth/corner_reflectors.csv".into(),
        );
    }
    Ok(())
}

/// `checksums.sha256` (as `sha256sum` writes it) over every file of the dataset; returns them.
fn write_checksums(out: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let mut stack = vec![out.to_owned()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).map_err(|error| SimError::Os {
            path: dir.clone(),
            error,
        })? {
            let path = entry
                .map_err(|error| SimError::Os {
                    path: dir.clone(),
                    error,
                })?
                .path();
            if path.is_dir() {
                stack.push(path);
            } else if path.file_name().is_some_and(|n| n != "checksums.sha256") {
                files.push(path);
            }
        }
    }
    files.sort();
    let mut text = String::new();
    for f in &files {
        let data = std::fs::read(f).map_err(|error| SimError::Os {
            path: f.clone(),
            error,
        })?;
        let rel = f
            .strip_prefix(out)
            .unwrap_or(f)
            .to_string_lossy()
            .replace('\\', "/");
        text += &format!("{:x}  {rel}\n", Sha256::digest(&data));
    }
    text_file(&out.join("checksums.sha256"), &text)?;
    Ok(files)
}

/// Checks a dataset against its `checksums.sha256`; returns the files that differ or are missing.
pub fn verify_checksums(dir: &Path) -> Result<Vec<String>> {
    let list = dir.join("checksums.sha256");
    let text = std::fs::read_to_string(&list).map_err(|error| SimError::Os {
        path: list.clone(),
        error,
    })?;
    let mut bad = Vec::new();
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let Some((hash, rel)) = line.split_once("  ") else {
            bad.push(line.to_owned());
            continue;
        };
        match std::fs::read(dir.join(rel)) {
            Ok(data) if format!("{:x}", Sha256::digest(&data)) == hash => {}
            _ => bad.push(rel.to_owned()),
        }
    }
    Ok(bad)
}
