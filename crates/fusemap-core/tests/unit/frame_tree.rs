//! Tests of `fusemap_core::frame_tree` (src/frame_tree.rs).

use fusemap_core::frame_tree::*;
use fusemap_core::{CoreError, Pose, Trajectory};
use nalgebra::{Point3, Vector3};

fn tree() -> FrameTree {
    let mut t = FrameTree::new();
    t.add_static(
        "map",
        "base",
        Pose::new(Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 0.5)),
    )
    .unwrap();
    t.add_static("base", "lidar", Pose::translation(0.0, 0.0, 0.3))
        .unwrap();
    t.add_static(
        "base",
        "radar",
        Pose::new(Vector3::new(0.2, 0.1, 0.0), Vector3::new(0.0, 0.1, 0.0)),
    )
    .unwrap();
    t
}

#[test]
fn lookup_between_siblings_composes_through_the_parent() {
    let t = tree();
    let p_radar = Point3::new(0.5, -0.2, 1.0);
    let expected = t.lookup("base", "lidar").unwrap().inverse()
        * (t.lookup("base", "radar").unwrap() * p_radar);
    let got = t.lookup("lidar", "radar").unwrap() * p_radar;
    assert!((got - expected).norm() < 1e-12);
    let round = t.lookup("radar", "map").unwrap() * t.lookup("map", "radar").unwrap();
    assert!(round.translation.vector.norm() < 1e-12 && round.rotation.angle() < 1e-12);
}

#[test]
fn unknown_frames_cycles_and_second_parents_are_refused() {
    let mut t = tree();
    assert!(matches!(
        t.lookup("map", "camera"),
        Err(CoreError::UnknownFrame(f)) if f == "camera"
    ));
    assert!(t.add_static("lidar", "map", Pose::identity()).is_err());
    assert!(t.add_static("map", "lidar", Pose::identity()).is_err());
    assert!(t.add_static("x", "x", Pose::identity()).is_err());
    t.add_root("elsewhere");
    assert!(t.lookup("map", "elsewhere").is_err());
}

#[test]
fn deserialisation_refuses_cycles() {
    let text = serde_json::to_string(&tree()).unwrap();
    let back: FrameTree = serde_json::from_str(&text).unwrap();
    assert_eq!(back, tree());
    let identity = r#"{"static": {"translation": [0, 0, 0], "rotation_xyzw": [0, 0, 0, 1]}}"#;
    let cycle = format!(
        r#"{{"a": {{"parent": "b", "transform": {identity}}}, "b": {{"parent": "a", "transform": {identity}}}}}"#
    );
    let err = serde_json::from_str::<FrameTree>(&cycle)
        .unwrap_err()
        .to_string();
    assert!(err.contains("cycle"), "{err}");
}

#[test]
fn timed_transforms_need_a_time_and_are_interpolated() {
    let mut t = FrameTree::new();
    let mut traj = Trajectory::new();
    traj.push(0, Pose::translation(0.0, 0.0, 0.0)).unwrap();
    traj.push(10, Pose::translation(2.0, 0.0, 0.0)).unwrap();
    t.add("map", "base", FrameTransform::Timed(traj)).unwrap();
    t.add_static("base", "radar", Pose::translation(0.0, 1.0, 0.0))
        .unwrap();
    assert!(t.lookup("map", "radar").is_err());
    let p = t.lookup_at("map", "radar", Some(5)).unwrap();
    assert!((p.translation.vector - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-12);
    assert!(t.lookup_at("map", "radar", Some(11)).is_err());
}
