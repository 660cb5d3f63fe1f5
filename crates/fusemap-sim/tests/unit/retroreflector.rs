//! Tests of `fusemap_sim::retroreflector` (src/retroreflector.rs).

use fusemap_sim::bvh::Bvh;
use fusemap_sim::geometry::Geometry;
use fusemap_sim::retroreflector::*;
use fusemap_sim::scene::Scene;
use nalgebra::{Point3, Vector3};

const SCENE: &str = r#"
name = "retro"
[[materials]]
id = 1
name = "cement"
class = "concrete"
colour = [150, 150, 145]
albedo = [0.45, 0.44, 0.42]
[[materials]]
id = 4
name = "metal"
class = "metal"
colour = [200, 200, 210]
albedo = [0.6, 0.6, 0.62]
[room]
size = [4.0, 3.0, 2.6]
floor = "cement"
ceiling = "cement"
walls = "cement"
[[corner_reflectors]]
material = "metal"
apex = [3.9, 1.5, 1.3]
edge = 0.1
facing = [-1.0, 0.1, 0.05]
"#;

#[test]
fn every_closed_triple_bounce_measures_the_apex_range() {
    let scene: Scene = toml::from_str(SCENE).unwrap();
    let geometry = Geometry::of_scene(&scene);
    let bvh = Bvh::new(&geometry);
    let flags = mirrors(&scene, &geometry);
    assert_eq!(flags.iter().filter(|m| **m).count(), 1);
    let mirror = |o: u32| flags[o as usize];
    let origin = Point3::new(1.0, 1.4, 1.2);
    let apex = Point3::new(3.9, 1.5, 1.3);
    let (mut closed, mut on_faces) = (0, 0);
    // A fan of beams over the reflector's aperture.
    for i in -20..=20 {
        for j in -20..=20 {
            let target = apex + Vector3::new(0.0, i as f64 * 0.004, j as f64 * 0.004);
            let dir = (target - origin).normalize();
            let Some(hit) = bvh.cast(&origin, &dir, 10.0) else {
                continue;
            };
            if !mirror(hit.object) {
                continue;
            }
            on_faces += 1;
            if let Some(r) = retro_range(&bvh, &origin, &dir, &hit, mirror) {
                closed += 1;
                // The apex's range along this beam: its projection on the beam.
                let along = (apex - origin).dot(&dir);
                assert!((r - along).abs() < 1e-9, "{r} vs {along}");
            }
        }
    }
    // Most of a trihedral's aperture retroreflects when seen near its axis.
    assert!(on_faces > 200, "{on_faces}");
    assert!(closed * 10 > on_faces * 5, "{closed} of {on_faces}");
}
