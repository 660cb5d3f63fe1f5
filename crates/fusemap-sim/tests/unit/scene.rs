//! Tests of `fusemap_sim::scene` (src/scene.rs).

use fusemap_sim::scene::*;
use nalgebra::Vector3;

const BASE: &str = r#"
name = "t"
[[materials]]
id = 1
name = "cement"
class = "concrete"
colour = [150, 150, 150]
albedo = [0.5, 0.5, 0.5]
[room]
size = [4.0, 3.0, 2.5]
floor = "cement"
ceiling = "cement"
walls = "cement"
[camera]
mount = { translation = [0.0, 0.0, 0.0] }
width = 64
height = 48
fx = 50.0
fy = 50.0
cx = 32.0
cy = 24.0
[[stations]]
platform = { translation = [2.0, 1.5, 1.0] }
camera = true
"#;

#[test]
fn a_good_scene_parses() {
    let s = Scene::parse(BASE, "t.toml").unwrap();
    assert_eq!(s.stations.len(), 1);
    // The optical frame looks along body x: optical z maps to body x.
    let z = body_to_optical() * Vector3::z();
    assert!((z - Vector3::x()).norm() < 1e-12);
}

#[test]
fn bad_scenes_are_refused_with_a_reason() {
    let cases = [
        (
            BASE.replace("walls = \"cement\"", "walls = \"marble\""),
            "unknown material 'marble'",
        ),
        (
            BASE.replace("class = \"concrete\"", "class = \"unobtainium\""),
            "unknown spectral class",
        ),
        (
            BASE.replace("size = [4.0, 3.0, 2.5]", "size = [4.0, -3.0, 2.5]"),
            "sizes must be positive",
        ),
        (
            BASE.replace("[2.0, 1.5, 1.0]", "[2.0, 3.5, 1.0]"),
            "inside a wall",
        ),
        (
            format!(
                "{BASE}\n[[materials]]\nid = 1\nname = \"x\"\nclass = \"wood\"\ncolour = [0, 0, 0]\nalbedo = [0.1, 0.1, 0.1]\n"
            ),
            "id 1 is 0 or used twice",
        ),
        (
            format!(
                "{BASE}\n[[boxes]]\nmaterial = \"cement\"\nmin = [1.5, 1.0, 0.0]\nmax = [2.5, 2.0, 1.5]\n"
            ),
            "inside a 'cement' box",
        ),
        (BASE.replace("width = 64", "widht = 64"), "unknown field"),
    ];
    for (text, want) in cases {
        let e = Scene::parse(&text, "t.toml").unwrap_err().to_string();
        assert!(e.contains("t.toml") && e.contains(want), "{want}: {e}");
    }
}
