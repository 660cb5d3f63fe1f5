//! The first extrinsic on `room-small`'s geometry: 24 LiDAR points of station 0's scan, their
//! pixels in the RGB camera from the true extrinsic plus 0.5 px noise (a careful manual
//! pick), PnP started from the dataset's perturbed initial guess.

use fusemap_core::Pose;
use fusemap_lidar_camera::Pair;
use fusemap_lidar_camera::dlt::dlt;
use fusemap_lidar_camera::pnp::{Ransac, pnp};
use fusemap_lidar_camera::report::reprojection;
use nalgebra::{Point2, Point3};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::path::Path;

fn pose_of(t: &toml::Table, key: &str) -> Pose {
    let rec: fusemap_core::PoseRecord = t[key].clone().try_into().unwrap();
    rec.to_pose().unwrap()
}

/// The dataset, its RGB camera and the true `T_camera_lidar`.
fn station_0() -> (std::path::PathBuf, fusemap_core::camera::CameraModel, Pose) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/room-small");
    let camera =
        fusemap_io::camera_yaml::read_camera_yaml(&root.join("rgb/intrinsics.yaml")).unwrap();
    let truth: toml::Table = std::fs::read_to_string(root.join("truth/extrinsics.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let t = pose_of(&truth, "T_camera_lidar");
    (root, camera, t)
}

/// The dataset's starting `T_camera_lidar`: the RGB camera's hand-measured guess and the
/// LiDAR's known mount.
fn initial_guess(root: &Path) -> Pose {
    let manifest = fusemap_io::manifest::read_manifest(&root.join("dataset.toml")).unwrap();
    let rgb = manifest.sensors.iter().find(|s| s.name == "rgb").unwrap();
    let lidar = manifest.sensors.iter().find(|s| s.name == "lidar").unwrap();
    let guess = lidar.extrinsic.unwrap().to_pose().unwrap();
    rgb.initial_guess.unwrap().to_pose().unwrap().inverse() * guess
}

/// PnP lands within 0.2 deg and 1 cm of the true extrinsic and reprojects 24 independent
/// check points to under 1.5 px mean |U| and |V| (the pick noise is 0.5 px); the DLT from the
/// same pairs, which fits the intrinsics too, is reported beside it.
#[test]
fn pnp_recovers_the_rgb_extrinsic_from_picked_pairs() {
    let (root, camera, t_cam_lidar) = station_0();
    let initial = initial_guess(&root);
    let cloud = fusemap_io::pcd::read_pcd(&root.join("lidar/scan_000.pcd")).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let noise = Normal::new(0.0, 0.5).unwrap();
    let visible: Vec<(Point3<f64>, Point2<f64>)> = cloud
        .positions()
        .iter()
        .map(|p| Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
        .filter_map(|x| {
            let px = camera.project(&(t_cam_lidar * x))?;
            camera.contains(&px).then_some((x, px))
        })
        .collect();
    assert!(visible.len() > 100);
    let step = visible.len() / 48;
    let pairs: Vec<Pair> = visible
        .iter()
        .step_by(step)
        .take(48)
        .map(|&(x, px)| Pair {
            point: x,
            pixel: Point2::new(px.x + noise.sample(&mut rng), px.y + noise.sample(&mut rng)),
        })
        .collect();
    let (fit, check) = pairs.split_at(24);
    let p = pnp(&camera, fit, Some(initial), Ransac::default()).unwrap();
    let angle = p.pose.rotation.angle_to(&t_cam_lidar.rotation).to_degrees();
    let dt = (p.pose.translation.vector - t_cam_lidar.translation.vector).norm();
    let start = initial
        .rotation
        .angle_to(&t_cam_lidar.rotation)
        .to_degrees();
    let r = reprojection(check, |x| camera.project(&(p.pose * x)));
    let d = dlt(fit).unwrap();
    let rd = reprojection(check, |x| d.project(x));
    println!(
        "initial {start:.2} deg; PnP {angle:.3} deg {:.1} mm, U {:.2} V {:.2} px; DLT U {:.2} V {:.2} px",
        dt * 1e3,
        r.mean_abs_u,
        r.mean_abs_v,
        rd.mean_abs_u,
        rd.mean_abs_v
    );
    assert!(angle < 0.2 && dt < 0.01, "{angle} deg, {dt} m");
    assert!(r.mean_abs_u < 1.5 && r.mean_abs_v < 1.5);
}

/// Colourising station 0's scan from the RGB image with the true extrinsic: for every material
/// the points land on (by the simulator's ray cast), the mean chromaticity `(r, g) / (r + g +
/// b)` of its points (sRGB decoded to linear) is nearer that material's own albedo than any
/// other material's of a different chromaticity (shading scales the three channels alike).
#[test]
fn points_take_the_colour_of_the_surface_they_lie_on() {
    use fusemap_core::visibility::Visibility;
    use fusemap_lidar_camera::colourise::colourise;
    use fusemap_sim::bvh::Bvh;
    use fusemap_sim::geometry::Geometry;
    use fusemap_sim::scene::Scene;
    let (root, camera, t_cam_lidar) = station_0();
    let cloud = fusemap_io::pcd::read_pcd(&root.join("lidar/scan_000.pcd")).unwrap();
    let image = fusemap_io::png::read_png(&root.join("rgb/image_000.png")).unwrap();
    let mut points =
        fusemap_core::MapPoints::from_positions(cloud.positions().to_vec(), "scan").unwrap();
    let n = colourise(
        &mut points,
        &t_cam_lidar,
        &camera,
        &image,
        Visibility::default(),
    )
    .unwrap();
    assert!(n > 5000, "{n}");
    let scene = Scene::load(&root.join("scene.toml")).unwrap();
    let bvh = Bvh::new(&Geometry::of_scene(&scene));
    let t_map_lidar = scene.stations[0].head() * scene.lidar.as_ref().unwrap().mount.pose();
    let origin = t_map_lidar * Point3::origin();
    let linear = |v: u8| {
        let v = f64::from(v) / 255.0;
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    let chroma = |c: [f64; 3]| {
        let s = (c[0] + c[1] + c[2]).max(1e-9);
        [c[0] / s, c[1] / s]
    };
    let mut sums: std::collections::BTreeMap<u16, ([f64; 3], usize)> = Default::default();
    for (p, c) in points.positions().iter().zip(points.rgb()) {
        if *c == [128, 128, 128] {
            continue;
        }
        let q = t_map_lidar * Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
        let Some(hit) = bvh.cast(&origin, &(q - origin).normalize(), 100.0) else {
            continue;
        };
        let e = sums.entry(hit.material).or_default();
        for (acc, v) in e.0.iter_mut().zip(c) {
            *acc += linear(*v);
        }
        e.1 += 1;
    }
    // The renderer shades the linear albedo and encodes sRGB; compare in linear RGB.
    let table: Vec<(u16, [f64; 3])> = scene.materials.iter().map(|m| (m.id, m.albedo)).collect();
    let mut checked = 0;
    for (id, (sum, count)) in &sums {
        if *count < 50 {
            continue;
        }
        let mean = chroma(*sum);
        let dist = |c: [f64; 3]| {
            let t = chroma(c);
            (t[0] - mean[0]).hypot(t[1] - mean[1])
        };
        // Greys (cement, paint) share a chromaticity: only materials whose table chromaticity
        // differs from this one's by more than 0.02 compete.
        let own = table.iter().find(|m| m.0 == *id).unwrap().1;
        let apart = |c: [f64; 3]| {
            let (a, b) = (chroma(c), chroma(own));
            (a[0] - b[0]).hypot(a[1] - b[1]) > 0.02
        };
        let rival = table
            .iter()
            .filter(|m| apart(m.1))
            .map(|m| dist(m.1))
            .fold(f64::INFINITY, f64::min);
        println!(
            "material {id}: {count} points, {:.4} from its colour, {rival:.4} from the nearest other",
            dist(own)
        );
        assert!(dist(own) < rival, "material {id}");
        checked += 1;
    }
    assert!(checked >= 2);
}

/// Edge refinement from the dataset's perturbed initial extrinsic (2.7 deg and 79 mm off),
/// on both stations' scans and images at once, with 1 m voxels (the 1 s scans hold too few
/// points per 0.5 m cube at the 2 cm range noise), and from six random starts up to 3 deg and
/// 10 cm off: within 0.2 deg and 1 cm of the truth, as asked (0.12-0.14 deg and 7.0-8.6 mm
/// measured), and 24 check points of the scan (their true pixels exact) under 1.5 px mean |U|
/// and |V|.
#[test]
fn edge_refinement_recovers_the_rgb_extrinsic() {
    use fusemap_lidar_camera::edge_refine::{EdgeScene, RefineSettings, refine, visible_edges};
    use fusemap_lidar_camera::image_edges::{CannySettings, ImageEdges};
    use fusemap_lidar_camera::lidar_edges::{EdgeSettings, lidar_edges};
    let (root, camera, truth) = station_0();
    let initial = initial_guess(&root);
    let settings = EdgeSettings::outdoor();
    let mut data = Vec::new();
    let mut check = Vec::new();
    for k in 0..2 {
        let cloud =
            fusemap_io::pcd::read_pcd(&root.join(format!("lidar/scan_{k:03}.pcd"))).unwrap();
        let image = fusemap_io::png::read_png(&root.join(format!("rgb/image_{k:03}.png"))).unwrap();
        let pts: Vec<Point3<f64>> = cloud
            .positions()
            .iter()
            .map(|p| Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
            .collect();
        if k == 0 {
            let seen: Vec<Pair> = pts
                .iter()
                .filter_map(|&point| {
                    let pixel = camera.project(&(truth * point))?;
                    camera.contains(&pixel).then_some(Pair { point, pixel })
                })
                .collect();
            check = seen
                .iter()
                .step_by(seen.len() / 24)
                .take(24)
                .copied()
                .collect();
        }
        let edges = lidar_edges(&pts, &settings, "scan").unwrap();
        let edges = visible_edges(&edges, cloud.positions(), &initial, &camera);
        let img = ImageEdges::detect(&image, CannySettings::default(), "image").unwrap();
        data.push((edges, img));
    }
    let scenes: Vec<EdgeScene> = data
        .iter()
        .map(|(e, i)| EdgeScene {
            edges: e,
            image: i,
            camera: &camera,
        })
        .collect();
    let err = |p: &Pose| {
        (
            p.rotation.angle_to(&truth.rotation).to_degrees(),
            (p.translation.vector - truth.translation.vector).norm(),
        )
    };
    // Six more starts, each up to 3 deg and 10 cm off in a random direction.
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let mut unit = || {
        use rand::Rng;
        nalgebra::Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0)).normalize() * rng.r#gen::<f64>()
    };
    for _ in 0..6 {
        let (axis, shift) = (unit(), unit());
        let start = Pose::from_parts(
            (truth.translation.vector + shift * 0.1).into(),
            nalgebra::UnitQuaternion::from_scaled_axis(axis * 3f64.to_radians()) * truth.rotation,
        );
        let r = refine(&scenes, start, &RefineSettings::default()).unwrap();
        let (a, t) = err(&r.pose);
        assert!(
            a < 0.2 && t < 0.01,
            "from {:?}: {a} deg, {t} m",
            err(&start)
        );
    }
    let r = refine(&scenes, initial, &RefineSettings::default()).unwrap();
    let (start, start_t) = err(&initial);
    let (angle, dt) = err(&r.pose);
    let before = reprojection(&check, |x| camera.project(&(initial * x)));
    let after = reprojection(&check, |x| camera.project(&(r.pose * x)));
    println!(
        "initial {start:.2} deg {:.1} mm (U {:.2} V {:.2} px); refined {angle:.3} deg {:.1} mm \
         (U {:.2} V {:.2} px); stages {:?}",
        start_t * 1e3,
        before.mean_abs_u,
        before.mean_abs_v,
        dt * 1e3,
        after.mean_abs_u,
        after.mean_abs_v,
        r.stages
    );
    assert!(start > 2.0, "the start is a real perturbation");
    assert!(angle < 0.2 && dt < 0.01, "{angle} deg, {dt} m");
    assert!(
        after.mean_abs_u < 1.5 && after.mean_abs_v < 1.5,
        "{after:?}"
    );
}
