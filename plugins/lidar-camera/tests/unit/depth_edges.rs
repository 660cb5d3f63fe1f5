//! Tests of `fusemap_lidar_camera::depth_edges` (src/depth_edges.rs).

use fusemap_core::AttributeColumn;
use fusemap_lidar_camera::depth_edges::*;
use fusemap_lidar_camera::lidar_edges::EdgeKind;
use nalgebra::{Point3, Vector3};

const POLE: (f64, f64, f64) = (5.0, 1.0, 0.15); // centre x, y and radius, metres
const TOP: f64 = 0.3; // the pole's top, metres
const STEP_DEG: f64 = 0.2;

/// A spinning LiDAR's scan (16 lasers at -15..15 deg every 2 deg, 0.2 deg steps, written
/// laser after laser) of a pole in front of a cylindrical wall 20 m away.
fn scan() -> (Vec<Point3<f64>>, Vec<u16>) {
    let (mut points, mut ring) = (Vec::new(), Vec::new());
    for laser in 0..16u16 {
        let el = (-15.0 + 2.0 * f64::from(laser)).to_radians();
        for k in 0..1800 {
            let az = (-180.0 + STEP_DEG * f64::from(k)).to_radians();
            let d = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
            points.push(Point3::from(d * cast(&d)));
            ring.push(laser);
        }
    }
    (points, ring)
}

/// The range along unit ray `d`: the pole's side when the ray meets it below its top,
/// else the wall.
fn cast(d: &Vector3<f64>) -> f64 {
    let (cx, cy, r) = POLE;
    let h = d.xy();
    let (a, b, c) = (
        h.norm_squared(),
        -2.0 * (h.x * cx + h.y * cy),
        cx * cx + cy * cy - r * r,
    );
    let disc = b * b - 4.0 * a * c;
    if disc >= 0.0 {
        let t = (-b - disc.sqrt()) / (2.0 * a);
        if t > 0.0 && t * d.z <= TOP {
            return t;
        }
    }
    20.0 / h.norm()
}

#[test]
fn a_pole_before_a_wall_has_silhouettes_on_its_sides_and_top() {
    let (points, ring) = scan();
    let from_order = scan_rings(&points, None, "scan").unwrap();
    assert_eq!(from_order.len(), 16);
    let from_column = scan_rings(&points, Some(&AttributeColumn::U16(ring)), "scan").unwrap();
    assert_eq!(from_order, from_column);
    let edges = depth_edges(&points, &from_order, &DepthEdgeSettings::default());
    let (cx, cy, r) = POLE;
    let centre_az = cy.atan2(cx);
    let half_width = (r / cx.hypot(cy)).asin();
    let (mut sides, mut tops) = (0, 0);
    for e in &edges {
        let p = e.point;
        let off_axis = (p.coords.xy() - nalgebra::Vector2::new(cx, cy)).norm();
        match e.kind {
            EdgeKind::Silhouette => {
                // A return on the pole's surface (noise-free: to 1 um).
                assert!((off_axis - r).abs() < 1e-6, "{p:?}");
                sides += 1;
                // The last return on the pole: within one step inside its tangent.
                let az = wrap(p.y.atan2(p.x) - centre_az);
                let inside = half_width - az.abs();
                assert!(inside >= 0.0 && inside < STEP_DEG.to_radians(), "{az}");
                // Pointing away from the pole, along the ring.
                assert!(e.direction.z.abs() < 1e-12);
                let towards_centre = Vector3::new(-p.y, p.x, 0.0).dot(&e.direction) * az;
                assert!(towards_centre > 0.0);
            }
            EdgeKind::SilhouetteAcrossRings => {
                tops += 1;
                // Half-way between the top ring on the pole (3 deg: 0.26 m up at 5 m)
                // and the next (5 deg), at the pole's range: at 4 deg, pointing up, and
                // 5 mm nearer the axis than the surface (5 m x (cos 3 - cos 4 deg)).
                let el = p.z.atan2(p.coords.xy().norm()).to_degrees();
                assert!((el - 4.0).abs() < 0.01, "{el}");
                assert!(e.direction.z > 0.99);
                assert!((off_axis - r).abs() < 0.01, "{p:?}");
            }
            EdgeKind::Crease => panic!("a crease among depth edges"),
        }
    }
    // Both sides on the 10 lasers that hit the pole (-15..3 deg), and the top on the
    // pole's returns of the 3 deg ring (its 0.3 m width is 3.4 deg, 17 steps, at 5.1 m).
    assert_eq!(sides, 2 * 10, "{sides}");
    assert!((15..=18).contains(&tops), "{tops}");
}

#[test]
fn a_cloud_not_in_laser_order_has_no_rings() {
    let points: Vec<Point3<f64>> = (0..2000)
        .map(|i| {
            let t = f64::from(i);
            Point3::new(
                (t * 0.37).sin() * 9.0,
                (t * 1.91).cos() * 9.0,
                (t * 0.11).sin(),
            )
        })
        .collect();
    let e = scan_rings(&points, None, "cloud.pcd").unwrap_err();
    assert!(e.to_string().contains("laser rings"), "{e}");
    let bad = AttributeColumn::F32(vec![f32::NAN; 2000]);
    assert!(scan_rings(&points, Some(&bad), "cloud.pcd").is_err());
}
