//! Tests of `fusemap_core::labelled_map::points` (src/labelled_map/points.rs).

use fusemap_core::labelled_map::*;
use fusemap_core::{AttributeColumn, PointCloud};

fn point(i: usize) -> MapPoint {
    MapPoint {
        position: [i as f32, 1.0, 2.0],
        rgb: [i as u8, 20, 30],
        material: 2,
        confidence: 0.5,
        intensity: if i.is_multiple_of(2) { 1.5 } else { f32::NAN },
        incidence: 0.3,
        sensor: 1,
        normal: Some([0.0, 0.0, 1.0]),
    }
}

#[test]
fn bad_values_are_refused_with_their_index() {
    let mut pts = MapPoints::default();
    pts.push(point(0)).unwrap();
    for bad in [
        MapPoint {
            position: [f32::NAN, 0.0, 0.0],
            ..point(1)
        },
        MapPoint {
            confidence: 1.5,
            ..point(1)
        },
        MapPoint {
            intensity: -1.0,
            ..point(1)
        },
        MapPoint {
            incidence: 2.0,
            ..point(1)
        },
        MapPoint {
            normal: Some([0.0, 0.0, 2.0]),
            ..point(1)
        },
        MapPoint {
            normal: None,
            ..point(1)
        },
    ] {
        let err = pts.push(bad).unwrap_err().to_string();
        assert!(err.contains("point 1"), "{err}");
    }
    assert_eq!(pts.len(), 1);
}

#[test]
fn point_cloud_round_trip_is_exact() {
    let mut pts = MapPoints::default();
    for i in 0..5 {
        pts.push(point(i)).unwrap();
    }
    let cloud = pts.to_point_cloud("map", 7);
    assert_eq!(cloud.columns().len(), 11);
    let back = MapPoints::from_point_cloud(&cloud, "t").unwrap();
    assert_eq!(back.len(), 5);
    for i in 0..5 {
        let (a, b) = (pts.get(i).unwrap(), back.get(i).unwrap());
        assert_eq!(a.position, b.position);
        assert_eq!(a.rgb, b.rgb);
        assert_eq!(a.intensity.to_bits(), b.intensity.to_bits());
        assert_eq!(a.normal, b.normal);
    }
}

#[test]
fn missing_columns_take_defaults_and_bad_integers_are_refused() {
    let cloud = PointCloud::new(vec![[0.0; 3]], "lidar", 0);
    let pts = MapPoints::from_point_cloud(&cloud, "t").unwrap();
    assert_eq!(pts.rgb()[0], [128; 3]);
    assert!(pts.intensity()[0].is_nan());
    let bad = PointCloud::new(vec![[0.0; 3]], "lidar", 0)
        .with_column("material", AttributeColumn::F32(vec![1.5]))
        .unwrap();
    assert!(MapPoints::from_point_cloud(&bad, "t").is_err());
}
