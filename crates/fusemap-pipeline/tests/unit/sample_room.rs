//! Tests of `fusemap_pipeline::sample_room` (src/sample_room.rs).

use fusemap_pipeline::sample_room::*;
use nalgebra::Vector3;

#[test]
fn points_lie_on_the_room_surfaces_within_the_noise() {
    let map = generate(5_000, 7).unwrap();
    let [w, d, h] = ROOM;
    // Every point is within 6 sigma of one of the six planes.
    let tol = 6.0 * RANGE_NOISE_M;
    for p in map.points.positions() {
        let [x, y, z] = p.map(f64::from);
        let dist = [x, w - x, y, d - y, z, h - z]
            .into_iter()
            .map(f64::abs)
            .fold(f64::MAX, f64::min);
        assert!(dist < tol, "{p:?} is {dist} m from every wall");
    }
}

#[test]
fn labels_and_radar_follow_the_model() {
    let map = generate(20_000, 7).unwrap();
    let pts = &map.points;
    let mut count = [0usize; 7];
    for &m in pts.material() {
        count[m as usize] += 1;
    }
    // The metal plate is 0.64 m^2 of the 108 m^2 of surface: expect 118 +- 3 sigma.
    let expected = 20_000.0 * 0.64 / 108.0;
    assert!(
        (count[4] as f64 - expected).abs() < 3.0 * expected.sqrt(),
        "{}",
        count[4]
    );
    // Every return follows I r^2 / (R0 cos^2) = speckle in [0.9, 1.1]; r and theta are
    // recomputed from the noisy position, which moves them by ~1e-3 relative at most.
    let sensor = Vector3::from(SENSOR_POSITION);
    for i in (0..pts.len()).step_by(37) {
        let (v, inc) = (f64::from(pts.intensity()[i]), f64::from(pts.incidence()[i]));
        if v.is_nan() {
            continue;
        }
        let r = (Vector3::from(pts.positions()[i].map(f64::from)) - sensor).norm();
        let r0 = material(pts.material()[i])
            .radar
            .normal_reflectance(RADAR_GHZ);
        let speckle = v * r * r / (r0 * inc.cos().powi(2));
        assert!((0.89..=1.11).contains(&speckle), "point {i}: {speckle}");
    }
    let grazing = pts
        .incidence()
        .iter()
        .zip(pts.intensity())
        .filter(|(i, _)| i.to_degrees() > 65.1);
    assert!(grazing.clone().count() > 0 && grazing.into_iter().all(|(_, v)| v.is_nan()));
}

#[test]
fn the_same_seed_gives_the_same_map() {
    let bits = |seed| {
        let m = generate(1_000, seed).unwrap();
        let p = &m.points;
        (
            p.positions().to_vec(),
            p.rgb().to_vec(),
            p.intensity()
                .iter()
                .map(|v| v.to_bits())
                .collect::<Vec<_>>(),
        )
    };
    assert_eq!(bits(3), bits(3));
    assert_ne!(bits(3).0, bits(4).0);
}
