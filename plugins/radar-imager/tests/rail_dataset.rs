//! The committed `rail-iwr6843` dataset: a corner reflector, an aluminium can, and a metal
//! plate inside a cardboard box, imaged through the box (seed 001 Fig. 6.2).

use fusemap_core::plugin::{RadarImager, RadarVolume, VoxelGrid};
use fusemap_core::radar::SarCapture;
use fusemap_radar_imager::backprojection::BackProjection;
use fusemap_radar_imager::rma::Rma;
use nalgebra::Point3;
use std::path::Path;

fn load() -> SarCapture {
    let json = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../datasets/rail-iwr6843/radar/scan_000.json");
    let (desc, cube) = fusemap_io::dca1000::read_dca1000(&json).unwrap();
    SarCapture {
        chirp: desc.chirp,
        array: desc.array,
        aperture: desc.aperture,
        cube,
    }
}

/// Strongest voxel (magnitude and position) inside the radar-frame box `lo..hi` (x, y).
fn strongest(v: &RadarVolume, lo: [f64; 2], hi: [f64; 2]) -> (f32, Point3<f64>) {
    let [nx, ny, _] = v.grid.dims;
    let mut best = (0f32, Point3::origin());
    for j in 0..ny {
        for i in 0..nx {
            let p = v.grid.centre(i, j, 0);
            if p.x >= lo[0] && p.x <= hi[0] && p.y >= lo[1] && p.y <= hi[1] {
                let m = v.data()[j * nx + i].norm();
                if m > best.0 {
                    best = (m, p);
                }
            }
        }
    }
    best
}

/// The rail starts at map y = -0.2, so radar-frame y is map y + 0.2. Objects (map frame, from
/// scene.toml): reflector apex (1.2, -0.10), can front (0.767, 0.15), plate front face x = 1.2
/// for y 0.32..0.48 behind the box's front at x = 1.0. Each must stand 20 dB over the scene's
/// median within a range resolution (3.8 cm) and 2 cm across of where it is; the plate must
/// outshine the cardboard in front of it.
#[test]
fn objects_behind_cardboard_appear_where_they_are() {
    let cap = load();
    let grid = VoxelGrid {
        origin: Point3::new(0.6, -0.1, -0.0012),
        voxel: 0.004,
        dims: [220, 250, 1],
    };
    let to_radar = |x: f64, y: f64| Point3::new(x, y + 0.2, 0.0);
    for (name, imager) in [
        (
            "backprojection",
            Box::new(BackProjection::default()) as Box<dyn RadarImager>,
        ),
        ("rma", Box::new(Rma::default())),
    ] {
        let v = imager.image(&cap, &grid).unwrap();
        let mut mags = v.magnitudes();
        mags.sort_by(f32::total_cmp);
        let median = mags[mags.len() / 2];
        let near = |c: Point3<f64>, dy: f64| {
            strongest(&v, [c.x - 0.038, c.y - dy], [c.x + 0.038, c.y + dy])
        };
        let checks = [
            ("reflector", to_radar(1.2, -0.10), 0.02),
            ("can", to_radar(0.767, 0.15), 0.02),
            ("plate", to_radar(1.2, 0.40), 0.08),
        ];
        for (what, at, dy) in checks {
            let (m, p) = near(at, dy);
            let db = 20.0 * (m / median).log10();
            println!(
                "{name}: {what} at {:.3} {:.3} ({db:.1} dB over the median)",
                p.x, p.y
            );
            assert!(db > 20.0, "{name}: {what} only {db} dB");
            assert!(
                (p.x - at.x).abs() < 0.038,
                "{name}: {what} at x {} not {}",
                p.x,
                at.x
            );
        }
        let (plate, _) = near(to_radar(1.2, 0.40), 0.08);
        let (cardboard, _) = near(to_radar(1.0, 0.40), 0.15);
        assert!(
            plate > cardboard,
            "{name}: plate {plate} under the cardboard {cardboard}"
        );
    }
}
