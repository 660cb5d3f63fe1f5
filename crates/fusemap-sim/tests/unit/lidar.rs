//! Tests of `fusemap_sim::lidar` (src/lidar.rs).

use fusemap_core::Pose;
use fusemap_sim::bvh::Bvh;
use fusemap_sim::geometry::Geometry;
use fusemap_sim::lidar::*;
use fusemap_sim::materials::Optics;
use fusemap_sim::scene::LidarDef;
use fusemap_sim::scene::Scene;
use nalgebra::Vector3;
use rand::SeedableRng;

#[test]
fn the_rosette_fills_the_circle_and_stays_inside_it() {
    let half = 35.2f64.to_radians();
    let mut max = 0.0f64;
    let mut hist = [0usize; 4];
    for i in 0..100_000 {
        let d = rosette(i as f64 * 1e-5, half);
        let theta = d.x.acos();
        max = max.max(theta);
        hist[((theta / half) * 4.0).min(3.999) as usize] += 1;
    }
    assert!(max <= half + 1e-12 && max > 0.99 * half, "{max}");
    assert!(hist.iter().all(|&h| h > 5_000), "{hist:?}");
}

#[test]
fn ranges_to_a_wall_scatter_with_the_simulated_noise() {
    let text = r#"
name = "wall"
[[materials]]
id = 1
name = "cement"
class = "concrete"
colour = [1, 1, 1]
albedo = [0.5, 0.5, 0.5]
[room]
size = [10.0, 10.0, 10.0]
floor = "cement"
ceiling = "cement"
walls = "cement"
"#;
    let scene = Scene::parse(text, "t").unwrap();
    let g = Geometry::of_scene(&scene);
    let bvh = Bvh::new(&g);
    let optics = Optics::new(&scene, &g, 1);
    let def = LidarDef {
        mount: Default::default(),
        fov_deg: 20.0,
        points_per_second: 100_000.0,
        scan_seconds: 0.05,
        range_noise_m: 0.02,
        max_range_m: 90.0,
    };
    // 4 m from the x+ wall, looking at it: along the normal a point lies at d + n cos(a).
    let pose = Pose::translation(6.0, 5.0, 5.0);
    let cloud = scan(
        &bvh,
        &optics,
        &[],
        &def,
        &pose,
        0,
        &mut rand::rngs::StdRng::seed_from_u64(3),
    );
    let err: Vec<f64> = cloud
        .positions()
        .iter()
        .map(|p| {
            let d = Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64);
            (d.x - 4.0) / (d.x / d.norm())
        })
        .collect();
    let n = err.len() as f64;
    assert!(n > 4_000.0, "{n} points");
    let mean = err.iter().sum::<f64>() / n;
    let sd = (err.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
    // Mean within 4 standard errors of 0, spread within 5 % of the 2 cm simulated.
    assert!(mean.abs() < 4.0 * 0.02 / n.sqrt(), "{mean}");
    assert!((sd - 0.02).abs() < 0.001, "{sd}");
}
