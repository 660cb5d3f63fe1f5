//! Tests of `fusemap_sim::multispectral` (src/multispectral.rs).

use fusemap_core::Pose;
use fusemap_core::camera::CameraModel;
use fusemap_core::image::PixelData;
use fusemap_sim::bvh::Bvh;
use fusemap_sim::camera::PlacedCamera;
use fusemap_sim::geometry::Geometry;
use fusemap_sim::materials::Optics;
use fusemap_sim::multispectral::*;
use fusemap_sim::scene::{CameraDef, PoseDef, Scene, body_to_optical};
use fusemap_sim::scene::{LightDef, MultispectralDef};
use fusemap_sim::spectra::band_reflectance;
use fusemap_sim::spectra::blackbody;

#[test]
fn the_filter_pattern_has_every_band_once_per_cell() {
    let mut seen = [0; 9];
    for r in 0..3 {
        for c in 0..3 {
            seen[band_at(r + 30, c + 6)] += 1;
        }
    }
    assert_eq!(seen, [1; 9]);
    assert_eq!(
        (band_at(0, 0), band_at(0, 2), band_at(1, 0), band_at(2, 2)),
        (0, 2, 3, 8)
    );
}

#[test]
fn a_uniform_wall_calibrates_to_its_band_integrated_reflectance() {
    let text = r#"
name = "wood wall"
[[materials]]
id = 1
name = "oak"
class = "wood"
colour = [1, 1, 1]
albedo = [0.3, 0.2, 0.1]
[room]
size = [8.0, 8.0, 8.0]
floor = "oak"
ceiling = "oak"
walls = "oak"
"#;
    let scene = Scene::parse(text, "t").unwrap();
    let g = Geometry::of_scene(&scene);
    let bvh = Bvh::new(&g);
    let optics = Optics::new(&scene, &g, 5);
    let def = MultispectralDef {
        camera: CameraDef {
            mount: PoseDef::default(),
            width: 60,
            height: 48,
            fx: Some(60.0),
            fy: None,
            cx: Some(30.0),
            cy: Some(24.0),
            distortion: [0.0; 5],
            noise_dn: 0.0,
        },
        fwhm_nm: 15.0,
        white_electrons: 40_000.0,
        read_noise_e: 6.0,
        dark_dn: 1_000.0,
    };
    let light = LightDef {
        position: [4.0, 4.0, 4.0],
        ambient: 0.3,
    };
    // Facing the x+ wall (object 5) from the room centre; the view holds only that wall.
    let cam = PlacedCamera {
        model: CameraModel {
            width: 60,
            height: 48,
            fx: 60.0,
            fy: 60.0,
            cx: 30.0,
            cy: 24.0,
            distortion: [0.0; 5],
        },
        t_map_camera: Pose::translation(4.0, 4.0, 4.0) * body_to_optical(),
    };
    let kelvin = 3_200.0;
    let cap = capture(&bvh, &optics, &light, &cam, &def, kelvin, 11);
    let (PixelData::U16(raw), PixelData::U16(dark), PixelData::U16(white)) =
        (cap.raw.data(), cap.dark.data(), cap.white.data())
    else {
        panic!("16-bit frames expected");
    };
    let truth = optics.spectrum(5);
    for (b, &centre) in BANDS_NM.iter().enumerate() {
        let vals: Vec<f64> = (0..48 * 60)
            .filter(|i| band_at(i / 60, i % 60) == b)
            .map(|i| calibrate(raw[i], dark[i], white[i]))
            .collect();
        let n = vals.len() as f64;
        let mean = vals.iter().sum::<f64>() / n;
        let sd = (vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
        let want = band_reflectance(truth, |nm| blackbody(nm, kelvin), centre, 15.0);
        // Within 4 standard errors of the mean of the shot- and read-noise-limited pixels.
        assert!(
            (mean - want).abs() < 4.0 * sd / n.sqrt(),
            "band {b}: {mean} vs {want} (sd {sd})"
        );
    }
}
