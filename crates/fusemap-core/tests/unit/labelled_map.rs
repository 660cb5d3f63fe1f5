//! Tests of `fusemap_core::labelled_map` (src/labelled_map/mod.rs).

use fusemap_core::Pose;
use fusemap_core::labelled_map::*;

fn small_map() -> LabelledMap {
    let mut meta = MapMetadata::default();
    meta.materials.add(1, "concrete", [150, 150, 150]).unwrap();
    meta.frames
        .add_static("map", "lidar", Pose::identity())
        .unwrap();
    meta.sensors.add(1, "lidar", "lidar").unwrap();
    let mut points = MapPoints::default();
    for i in 0..4 {
        points
            .push(MapPoint {
                position: [i as f32, 0.0, 0.0],
                material: 1,
                sensor: 1,
                ..MapPoint::default()
            })
            .unwrap();
    }
    LabelledMap::new(points, meta, "test").unwrap()
}

#[test]
fn cross_references_are_checked() {
    let mut map = small_map();
    assert_eq!(map.bounds().unwrap().1, [3.0, 0.0, 0.0]);
    map.points.material_mut()[2] = 9;
    let err = map.validate("room.ply").unwrap_err().to_string();
    assert!(err.contains("room.ply") && err.contains("point 2"), "{err}");

    let mut map = small_map();
    map.points.sensor_mut()[0] = 4;
    assert!(map.validate("x").is_err());

    let mut map = small_map();
    map.mesh = Some(Mesh {
        vertices: vec![[0.0; 3]; 3],
        triangles: vec![[0, 1, 3]],
        material: vec![1; 3],
    });
    assert!(map.validate("x").is_err());

    let mut map = small_map();
    map.meta.frame_id = "world".into();
    assert!(map.validate("x").is_err());

    let mut map = small_map();
    let returns = RadarReturns {
        name: "scan_000".into(),
        ..RadarReturns::default()
    };
    map.radar_returns = vec![returns.clone()];
    assert!(map.validate("x").is_ok());
    map.radar_returns.push(returns);
    let err = map.validate("x").unwrap_err().to_string();
    assert!(err.contains("two radar returns"), "{err}");
}

#[test]
fn metadata_serialises_and_reads_back() {
    let map = small_map();
    let text = serde_json::to_string(&map.meta).unwrap();
    let back: MapMetadata = serde_json::from_str(&text).unwrap();
    assert_eq!(back, map.meta);
}
