//! A small map touching every feature of the schema, for the codec tests and the fuzz seeds.

use fusemap_core::labelled_map::MapMetadata;
use fusemap_core::{
    LabelledMap, MapPoint, MapPoints, Mesh, Pose, Provenance, RadarReturns, ScatteringCurve,
    Trajectory,
};
use nalgebra::Vector3;

/// `n` points on a helix with every column varied, NaN radar values on every third point,
/// normals, a three-triangle mesh of two materials, two sensor frames, a trajectory, a scattering
/// curve and one radar image's returns.
pub fn test_map(n: usize) -> LabelledMap {
    let mut meta = MapMetadata::default();
    meta.materials.add(1, "concrete", [160, 160, 150]).unwrap();
    meta.materials.add(2, "metal", [200, 200, 220]).unwrap();
    meta.frames
        .add_static(
            "map",
            "base",
            Pose::new(Vector3::new(1.0, 2.0, 0.0), Vector3::new(0.0, 0.0, 0.3)),
        )
        .unwrap();
    meta.frames
        .add_static("base", "lidar", Pose::translation(0.0, 0.0, 0.4))
        .unwrap();
    meta.frames
        .add_static(
            "base",
            "radar",
            Pose::new(Vector3::new(0.1, 0.0, 0.2), Vector3::new(0.0, 0.05, 0.0)),
        )
        .unwrap();
    meta.sensors.add(1, "lidar", "lidar").unwrap();
    meta.sensors.add(2, "radar", "radar").unwrap();
    let mut traj = Trajectory::new();
    for k in 0..5u64 {
        traj.push(
            1_000_000_000 + k * 100_000_000,
            Pose::translation(k as f64 * 0.1, 0.0, 0.0),
        )
        .unwrap();
    }
    meta.trajectories.insert("radar".into(), traj);
    meta.scattering.push(
        ScatteringCurve::from_samples(2, vec![0.0, 0.5, 1.0, 1.5], [(0.1, 2.0), (0.7, 1.0)])
            .unwrap(),
    );
    meta.provenance.push(Provenance {
        name: "test".into(),
        version: "0".into(),
        parameters: "voxel = 0.01".into(),
        started_unix_ns: 1,
        duration_s: 0.5,
    });
    let mut points = MapPoints::default();
    for i in 0..n {
        let a = i as f32 * 0.1;
        let (s, c) = a.sin_cos();
        points
            .push(MapPoint {
                position: [c * 2.0, s * 2.0, i as f32 * 0.001],
                rgb: [(i % 256) as u8, (i * 7 % 256) as u8, 255 - (i % 256) as u8],
                material: (i % 3) as u16,
                confidence: (i % 11) as f32 / 10.0,
                intensity: if i % 3 == 0 { f32::NAN } else { i as f32 * 0.5 },
                incidence: if i % 3 == 0 {
                    f32::NAN
                } else {
                    (i % 15) as f32 * 0.1
                },
                sensor: (i % 3) as u8,
                normal: Some([c, s, 0.0]),
            })
            .unwrap();
    }
    let mut map = LabelledMap::new(points, meta, "test map").unwrap();
    map.mesh = Some(Mesh {
        // A concrete quad and a metal triangle, vertices grouped by material as a mesher emits
        // them, so that formats which group triangles by material keep the vertex order.
        vertices: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 0.0, 0.0],
            [3.0, 0.0, 0.0],
            [2.0, 0.0, 1.0],
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3], [4, 5, 6]],
        material: vec![1, 1, 1, 1, 2, 2, 2],
    });
    map.radar_returns = vec![RadarReturns {
        name: "scan_000".into(),
        stamp_ns: 1_000_000_000,
        positions: (0..n / 10).map(|i| [1.0, i as f32 * 0.01, 0.5]).collect(),
        power_db: (0..n / 10).map(|i| -(i as f32) * 0.25).collect(),
    }];
    map.validate("test map").unwrap();
    map
}

/// Asserts two maps hold the same points (NaN equal to NaN), mesh and metadata.
pub fn assert_same_map(a: &LabelledMap, b: &LabelledMap) {
    assert_eq!(a.points.len(), b.points.len());
    for i in 0..a.points.len() {
        let (p, q) = (a.points.get(i).unwrap(), b.points.get(i).unwrap());
        assert_eq!(p.position, q.position, "point {i}");
        assert_eq!(p.rgb, q.rgb, "point {i}");
        assert_eq!((p.material, p.sensor), (q.material, q.sensor), "point {i}");
        assert_eq!(p.confidence, q.confidence, "point {i}");
        assert_eq!(p.intensity.to_bits(), q.intensity.to_bits(), "point {i}");
        assert_eq!(p.incidence.to_bits(), q.incidence.to_bits(), "point {i}");
        assert_eq!(p.normal, q.normal, "point {i}");
    }
    assert_eq!(a.mesh, b.mesh);
    // Through JSON, where NaN (an empty scattering bin) is null and compares equal.
    assert_eq!(
        serde_json::to_value(&a.meta).unwrap(),
        serde_json::to_value(&b.meta).unwrap()
    );
}
