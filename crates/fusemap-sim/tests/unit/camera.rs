//! Tests of `fusemap_sim::camera` (src/camera.rs).

use fusemap_core::Pose;
use fusemap_core::camera::CameraModel;
use fusemap_sim::bvh::Bvh;
use fusemap_sim::camera::*;
use fusemap_sim::geometry::Geometry;
use fusemap_sim::materials::Optics;
use fusemap_sim::scene::LightDef;
use fusemap_sim::scene::{Scene, body_to_optical};
use nalgebra::{Point3, Vector3};

const BOARD: &str = r#"
name = "board"
[[materials]]
id = 1
name = "paint"
class = "paint"
colour = [1, 1, 1]
albedo = [0.6, 0.6, 0.6]
[[chessboards]]
squares = [8, 6]
square = 0.05
pose = { translation = [2.0, 0.2, 0.85], rpy_deg = [0.0, -90.0, 0.0] }
"#;

#[test]
fn a_known_point_lands_on_the_pixel_the_camera_model_predicts() {
    let scene = Scene::parse(BOARD, "t").unwrap();
    let g = Geometry::of_scene(&scene);
    let bvh = Bvh::new(&g);
    let optics = Optics::new(&scene, &g, 1);
    let light = LightDef {
        position: [0.0, 0.0, 2.0],
        ambient: 0.3,
    };
    let model = CameraModel {
        width: 320,
        height: 240,
        fx: 260.0,
        fy: 258.0,
        cx: 161.3,
        cy: 119.1,
        distortion: [-0.2, 0.05, 0.001, -0.001, 0.0],
    };
    // Camera 2 m in front of the board, slightly turned, body x towards the board.
    let body = Pose::new(Vector3::new(0.0, 0.3, 0.7), Vector3::new(0.02, -0.05, 0.03));
    let cam = PlacedCamera {
        model,
        t_map_camera: body * body_to_optical(),
    };
    let img = render_rgb(&bvh, &optics, &light, &cam, 0.0, 9);
    // Inner corners of the board: the squares around each alternate dark and light.
    // Pitch -90 deg turns the board x axis onto map +z; its y axis stays map +y.
    let t_cam_map = cam.t_map_camera.inverse();
    let mut checked = 0;
    for i in 1..8 {
        for j in 1..6 {
            let corner = Point3::new(2.0, 0.2 + 0.05 * j as f64, 0.85 + 0.05 * i as f64);
            let Some(uv) = model.project(&(t_cam_map * corner)) else {
                continue;
            };
            let at = |du: f64, dv: f64| {
                img.get((uv.x + du) as usize, (uv.y + dv) as usize, 0)
                    .unwrap_or(0.0)
            };
            let (a, b, c, d) = (at(3.0, 3.0), at(-3.0, -3.0), at(3.0, -3.0), at(-3.0, 3.0));
            assert!(
                (a > 100.0) == (b > 100.0)
                    && (c > 100.0) == (d > 100.0)
                    && (a > 100.0) != (c > 100.0),
                "corner {i},{j} at {uv}: {a} {b} {c} {d}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 30, "{checked}");
}
