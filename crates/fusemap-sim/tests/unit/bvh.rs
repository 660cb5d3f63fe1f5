//! Tests of `fusemap_sim::bvh` (src/bvh.rs).

use fusemap_sim::bvh::*;
use fusemap_sim::geometry::Geometry;
use fusemap_sim::scene::Scene;
use nalgebra::{Point3, Vector3};

fn room_geometry() -> Geometry {
    let text = r#"
name = "box room"
[[materials]]
id = 1
name = "cement"
class = "concrete"
colour = [1, 1, 1]
albedo = [0.5, 0.5, 0.5]
[[materials]]
id = 2
name = "oak"
class = "wood"
colour = [1, 1, 1]
albedo = [0.4, 0.3, 0.2]
[room]
size = [6.0, 4.0, 3.0]
floor = "cement"
ceiling = "cement"
walls = "cement"
[[room.regions]]
wall = "x-"
material = "oak"
u = [1.0, 2.0]
v = [0.0, 2.0]
[[boxes]]
material = "oak"
min = [4.0, 1.0, 0.0]
max = [5.0, 2.0, 0.8]
"#;
    Geometry::of_scene(&Scene::parse(text, "t").unwrap())
}

fn room() -> Bvh {
    Bvh::new(&room_geometry())
}

#[test]
fn rays_hit_the_nearest_surface() {
    let bvh = room();
    let o = Point3::new(3.0, 1.5, 1.0);
    let hit = bvh.cast(&o, &Vector3::new(-1.0, 0.0, 0.0), 100.0).unwrap();
    // The oak door region sits 1 mm in front of the x = 0 wall.
    assert!((hit.t - 2.999).abs() < 1e-9 && hit.material == 2);
    assert!((hit.normal - Vector3::x()).norm() < 1e-12);
    let up = bvh.cast(&o, &Vector3::z(), 100.0).unwrap();
    assert!((up.t - 2.0).abs() < 1e-9 && up.material == 1);
    // Towards the box top from above.
    let down = bvh
        .cast(&Point3::new(4.5, 1.5, 2.0), &-Vector3::z(), 100.0)
        .unwrap();
    assert!((down.t - 1.2).abs() < 1e-9 && down.material == 2);
    assert!(bvh.cast(&o, &Vector3::z(), 1.5).is_none());
}

#[test]
fn brute_force_agrees() {
    let geometry = room_geometry();
    let bvh = Bvh::new(&geometry);
    let o = Point3::new(2.0, 2.0, 1.5);
    for k in 0..500 {
        let a = k as f64 * 0.37;
        let b = (k as f64 * 0.11).sin();
        let d = Vector3::new(
            a.cos() * (1.0 - b * b).sqrt(),
            a.sin() * (1.0 - b * b).sqrt(),
            b,
        );
        let fast = bvh.cast(&o, &d, 100.0).map(|h| h.t);
        let slow = geometry
            .triangles
            .iter()
            .filter_map(|t| intersect(t, &o, &d))
            .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.min(t))));
        assert_eq!(fast, slow, "ray {k}");
    }
}
