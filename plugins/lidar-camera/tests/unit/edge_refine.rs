//! Tests of `fusemap_lidar_camera::edge_refine` (src/edge_refine.rs).

use fusemap_core::Pose;
use fusemap_core::camera::CameraModel;
use fusemap_lidar_camera::edge_refine::*;
use fusemap_lidar_camera::image_edges::ImageEdges;
use fusemap_lidar_camera::lidar_edges::{EdgeKind, EdgePoint};
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};

fn camera() -> CameraModel {
    CameraModel {
        width: 640,
        height: 480,
        fx: 520.0,
        fy: 520.0,
        cx: 319.5,
        cy: 239.5,
        distortion: [-0.12, 0.05, 0.0008, -0.0005, 0.0],
    }
}

/// The edges of a room corner, a box and a doorway, at 1.5-4 m in front of the camera
/// (LiDAR frame: x forward, y left, z up), as segments from, to.
fn segments() -> Vec<(Vector3<f64>, Vector3<f64>)> {
    let v = Vector3::new;
    vec![
        (v(4.0, 1.2, -1.2), v(4.0, 1.2, 1.5)),   // corner, vertical
        (v(4.0, 1.2, -1.2), v(4.0, -2.0, -1.2)), // floor edge
        (v(4.0, 1.2, 1.5), v(4.0, -2.0, 1.5)),   // ceiling edge
        (v(4.0, 1.2, -1.2), v(2.0, 1.2, -1.2)),  // floor, side wall
        (v(1.8, 0.3, -0.4), v(1.8, -0.5, -0.4)), // box top front
        (v(1.8, 0.3, -0.4), v(1.8, 0.3, -1.2)),  // box vertical
        (v(1.8, -0.5, -0.4), v(1.8, -0.5, -1.2)),
        (v(1.8, 0.3, -0.4), v(2.4, 0.3, -0.4)), // box top side
        (v(3.0, -0.8, -1.2), v(3.0, -0.8, 0.8)), // door post
        (v(3.0, -1.6, 0.8), v(3.0, -0.8, 0.8)), // door lintel
    ]
}

/// LiDAR edge points every 2 cm and the image's edge pixels (the segments drawn at the
/// true pose, every 0.2 px, rounded to whole pixels as Canny reports them).
fn scene(truth: &Pose) -> (Vec<EdgePoint>, ImageEdges) {
    scene_of(truth, &segments(), &camera())
}

fn scene_of(
    truth: &Pose,
    segments: &[(Vector3<f64>, Vector3<f64>)],
    cam: &CameraModel,
) -> (Vec<EdgePoint>, ImageEdges) {
    let (mut points, mut pixels) = (Vec::new(), std::collections::BTreeSet::new());
    for &(a, b) in segments {
        let d = (b - a).normalize();
        let n = ((b - a).norm() / 0.002) as usize;
        for k in 0..=n {
            let p = Point3::from(a + d * (k as f64 * 0.002));
            if k % 10 == 0 {
                points.push(EdgePoint {
                    point: p,
                    direction: d,
                    kind: EdgeKind::Crease,
                });
            }
            if let Some(q) = cam.project(&(truth * p)).filter(|q| cam.contains(q)) {
                pixels.insert((q.x.round() as i32, q.y.round() as i32));
            }
        }
    }
    let pixels = pixels
        .into_iter()
        .map(|(x, y)| [f64::from(x), f64::from(y)])
        .collect();
    (points, ImageEdges::from_pixels(pixels, "drawn").unwrap())
}

fn truth() -> Pose {
    // LiDAR x forward, y left, z up into the optical frame, 6 cm to the side.
    let r = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(
        nalgebra::Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0),
    ));
    Pose::from_parts(Translation3::new(-0.06, 0.06, -0.05), r)
}

#[test]
fn edges_pull_a_perturbed_extrinsic_back_to_the_truth() {
    let truth = truth();
    let (points, image) = scene(&truth);
    let cam = camera();
    let initial = Pose::from_parts(
        Translation3::from(truth.translation.vector + Vector3::new(0.06, -0.05, 0.04)),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.02, -0.025, 0.03)) * truth.rotation,
    );
    let start = initial.rotation.angle_to(&truth.rotation).to_degrees();
    assert!(start > 2.0);
    let sc = [EdgeScene {
        edges: &points,
        image: &image,
        camera: &cam,
    }];
    let r = refine(&sc, initial, &RefineSettings::default()).unwrap();
    let angle = r.pose.rotation.angle_to(&truth.rotation).to_degrees();
    let dt = (r.pose.translation.vector - truth.translation.vector).norm();
    // Pixel rounding is the only noise: uniform +-0.5 px, 0.29 px RMS, on thousands of
    // edge pixels, so the pose ends far inside a pixel's worth (0.11 deg at 520 px focal
    // length): within 0.05 deg and 2 mm (0.021 deg and 0.8 mm measured), the fit's RMS at
    // most the rounding's 0.29 px plus a little (0.27 measured).
    assert!(angle < 0.05 && dt < 0.002, "{angle} deg, {dt} m");
    assert!(r.stages.last().unwrap().rms_px < 0.35);
}

/// A start further off than the search allows (1.5 x a 1 deg half-width) is not trusted
/// even where the edges pull it back: the result is refused as outside the search region.
#[test]
fn a_fit_that_leaves_the_search_region_is_refused() {
    let truth = truth();
    let (points, image) = scene(&truth);
    let cam = camera();
    let start = Pose::from_parts(
        truth.translation,
        UnitQuaternion::from_scaled_axis(Vector3::new(2.0f64.to_radians(), 0.0, 0.0))
            * truth.rotation,
    );
    let narrow = RefineSettings {
        coarse_deg: 1.0,
        ..RefineSettings::default()
    };
    let sc = [EdgeScene {
        edges: &points,
        image: &image,
        camera: &cam,
    }];
    let e = refine(&sc, start, &narrow).unwrap_err();
    assert!(e.to_string().contains("left the search region"), "{e}");
}

/// Posts seen as silhouettes whose returns lie 0.15 deg of azimuth inside their outlines
/// (as a beam narrower than its step would leave them), with the room's creases: the fit
/// finds the offset with the pose.
#[test]
fn silhouettes_give_the_pose_and_their_outline_offset() {
    let truth = truth();
    let cam = camera();
    let (mut points, _) = scene(&truth);
    let v = Vector3::new;
    let inside = 0.15f64.to_radians();
    let mut segments = segments();
    for &(x, left, right) in &[(2.5, 0.9, 0.6), (3.2, -0.2, -0.45), (2.2, -0.9, -1.3)] {
        for (y, sign) in [(left, -1.0), (right, 1.0)] {
            let (a, b) = (v(x, y, -1.2), v(x, y, 1.3));
            segments.push((a, b));
            let turn = UnitQuaternion::from_scaled_axis(Vector3::z() * (sign * inside));
            for k in 0..=125 {
                let p = a + (b - a) * (f64::from(k) / 125.0);
                let outward = Vector3::new(-p.y, p.x, 0.0).normalize() * -sign;
                points.push(EdgePoint {
                    point: Point3::from(turn * p),
                    direction: turn * outward,
                    kind: EdgeKind::Silhouette,
                });
            }
        }
    }
    let (_, image) = scene_of(&truth, &segments, &cam);
    let start = Pose::from_parts(
        Translation3::from(truth.translation.vector + Vector3::new(0.03, -0.02, 0.02)),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.01, -0.015, 0.01)) * truth.rotation,
    );
    let sc = [EdgeScene {
        edges: &points,
        image: &image,
        camera: &cam,
    }];
    let r = refine(&sc, start, &RefineSettings::default()).unwrap();
    let angle = r.pose.rotation.angle_to(&truth.rotation).to_degrees();
    let dt = (r.pose.translation.vector - truth.translation.vector).norm();
    // Pixel rounding (0.29 px RMS) is the only noise, as in the test above: the same
    // bounds (0.020 deg and 0.8 mm measured); the offset, 1.4 px at 520 px focal length,
    // within 0.02 deg, 0.18 px (0.153 deg measured).
    assert!(angle < 0.05 && dt < 0.002, "{angle} deg, {dt} m");
    assert!(
        (r.outline_offset_deg - 0.15).abs() < 0.02,
        "{}",
        r.outline_offset_deg
    );
    assert!(r.unobservable.is_empty(), "{:?}", r.unobservable);
    assert!(!r.moved_away && r.edge_distance_px[1] < r.edge_distance_px[0]);
}

/// Vertical edges only, running past the top and bottom of the image of a camera without
/// distortion (which would bend them, and so fix a shift along them a little): nothing
/// fixes a shift along them, and the result says so instead of reporting that axis as
/// fitted.
#[test]
fn edges_all_one_way_leave_an_axis_unobservable() {
    let truth = truth();
    let v = Vector3::new;
    let posts: Vec<_> = [
        (4.0, 1.2),
        (3.0, 0.4),
        (2.5, -0.3),
        (3.5, -1.1),
        (4.0, -1.9),
    ]
    .iter()
    .map(|&(x, y)| (v(x, y, -3.0), v(x, y, 3.0)))
    .collect();
    let cam = CameraModel {
        distortion: [0.0; 5],
        ..camera()
    };
    let (points, image) = scene_of(&truth, &posts, &cam);
    let start = Pose::from_parts(
        truth.translation,
        UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.01, 0.0)) * truth.rotation,
    );
    let sc = [EdgeScene {
        edges: &points,
        image: &image,
        camera: &cam,
    }];
    let r = refine(&sc, start, &RefineSettings::default()).unwrap();
    let u = r.uncertainty.unwrap();
    // Infinite measured: no residual responds to it. The rotation about x still moves the
    // posts sideways a little off the image centre (0.005 deg measured).
    assert!(u.translation_m[1] > 0.1, "{u:?}");
    assert!(
        r.unobservable
            .iter()
            .any(|a| a.starts_with("translation along y")),
        "{:?}",
        r.unobservable
    );
    // The horizontal placement is fixed: sideways translation and the rotation about the
    // vertical axis (camera y) are not named.
    assert!(
        !r.unobservable
            .iter()
            .any(|a| a.starts_with("translation along x"))
    );
    assert!(
        !r.unobservable
            .iter()
            .any(|a| a.starts_with("rotation about y"))
    );
}

#[test]
fn an_image_far_from_every_projected_edge_is_an_error() {
    let (points, _) = scene(&truth());
    let image = ImageEdges::from_pixels(vec![[5.0, 5.0], [6.0, 5.0]], "corner").unwrap();
    let cam = camera();
    let sc = [EdgeScene {
        edges: &points,
        image: &image,
        camera: &cam,
    }];
    let e = refine(&sc, truth(), &RefineSettings::default()).unwrap_err();
    assert!(
        e.to_string().contains("LiDAR edge points lie within"),
        "{e}"
    );
    assert!(refine(&[], truth(), &RefineSettings::default()).is_err());
}
