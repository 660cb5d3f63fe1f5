//! Extrinsic refinement on edges (Yuan et al. 2021, as FUSEN's section 5.1 uses it).
//!
//! A coarse search first: grids of small rotations (about the camera centre) and
//! translations around the starting `T_camera_lidar`, each pose scored by how many projected
//! LiDAR edge points land near an image edge pixel, `sum max(0, 1 - d^2 / tau^2)`, with a
//! tolerance `tau` that shrinks from grid to grid. Then the fine fit: each projected LiDAR
//! edge point takes the line through its nearest Canny edge pixels, kept only when the line
//! runs the way the projected LiDAR edge runs; Levenberg-Marquardt moves the pose (rotation
//! vector and translation) a few steps to minimise the Huber-weighted point-to-line
//! distances, and matching and fitting alternate at a shrinking search radius. A matched
//! point also pays for sliding along its line beyond the search radius, so the fit cannot
//! shrink the whole projection onto a point where the lines cross. Any number of scenes (a
//! scan and an image taken together) count at once.

use crate::image_edges::{EdgeLine, ImageEdges};
use crate::lidar_edges::EdgePoint;
use fusemap_core::camera::CameraModel;
use fusemap_core::least_squares::levenberg_marquardt_steps;
use fusemap_core::pose_vector::{params_of, pose_of};
use fusemap_core::visibility::{Seen, Visibility, visible_pixels};
use fusemap_core::{CoreError, Pose, Result};
use nalgebra::{DVector, Point2, Point3, Translation3, UnitQuaternion, Vector3};
use rayon::prelude::*;
use serde::Serialize;
use std::num::NonZero;

/// One scene: the LiDAR edges of a scan, the edges of the image taken with it, the camera.
pub struct EdgeScene<'a> {
    pub edges: &'a [EdgePoint],
    pub image: &'a ImageEdges,
    pub camera: &'a CameraModel,
}

/// How the refinement searches.
#[derive(Debug, Clone, PartialEq)]
pub struct RefineSettings {
    /// Half-width of the first rotation grid, degrees (the starting extrinsic's expected
    /// error); its step is a sixth of it.
    pub coarse_deg: f64,
    /// Half-width of the first translation grid, metres; its step is a quarter of it.
    pub coarse_m: f64,
    /// Score tolerance of the first grid, pixels (halved for each later grid).
    pub coarse_px: f64,
    /// Search radii of the fine fit, pixels, coarse to fine (the smallest must hold
    /// `neighbours` pixels of a diagonal edge: 4 px for 5).
    pub radii_px: Vec<f64>,
    /// Match and fit this many times at each radius (fewer when the pose stops moving).
    pub rounds: usize,
    /// Levenberg-Marquardt steps between matchings.
    pub steps: usize,
    /// Edge pixels a line is fitted to.
    pub neighbours: NonZero<usize>,
    /// Largest angle between a projected LiDAR edge and its image edge, degrees.
    pub max_angle_deg: f64,
    /// Residuals beyond this many pixels count linearly (Huber).
    pub huber_px: f64,
    /// Fewest matches a fit needs.
    pub min_matches: usize,
}

impl Default for RefineSettings {
    fn default() -> Self {
        RefineSettings {
            coarse_deg: 4.5,
            coarse_m: 0.1,
            coarse_px: 12.0,
            radii_px: vec![12.0, 6.0, 4.0],
            rounds: 8,
            steps: 10,
            neighbours: NonZero::new(5).unwrap_or(NonZero::<usize>::MIN),
            max_angle_deg: 10.0,
            huber_px: 1.0,
            min_matches: 30,
        }
    }
}

/// One radius of the search: how many edge points matched and their RMS distance after the
/// fit, pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stage {
    pub radius_px: f64,
    pub matches: usize,
    pub rms_px: f64,
}

/// The refined `T_camera_lidar` and how each radius went.
#[derive(Debug, Clone, PartialEq)]
pub struct Refinement {
    pub pose: Pose,
    pub stages: Vec<Stage>,
}

/// A LiDAR edge point matched to an image edge line.
struct Match<'a> {
    point: Point3<f64>,
    line: EdgeLine,
    camera: &'a CameraModel,
}

/// Refines `initial` (`T_camera_lidar`) on the edges of `scenes`. Fails when too few edge
/// points match, or when the result lies further from the start than 1.5 times the coarse
/// search's half-widths (the edges did not hold the fit).
pub fn refine(scenes: &[EdgeScene], initial: Pose, s: &RefineSettings) -> Result<Refinement> {
    if scenes.is_empty() {
        return Err(CoreError::invalid("edge refinement", "no scenes"));
    }
    let positive = |x: f64| x > 0.0;
    if s.radii_px.is_empty() || !s.radii_px.iter().all(|r| positive(*r)) || !positive(s.huber_px) {
        return Err(CoreError::invalid(
            "edge refinement",
            "search radii and the Huber width must be positive",
        ));
    }
    if ![s.coarse_deg, s.coarse_m, s.coarse_px]
        .into_iter()
        .all(positive)
    {
        return Err(CoreError::invalid(
            "edge refinement",
            "the coarse search's half-widths and tolerance must be positive",
        ));
    }
    let mut pose = coarse_search(scenes, initial, s);
    let mut stages = Vec::new();
    for &radius in &s.radii_px {
        let mut stage = Stage {
            radius_px: radius,
            matches: 0,
            rms_px: 0.0,
        };
        for _ in 0..s.rounds.max(1) {
            let matches: Vec<Match> = scenes
                .iter()
                .flat_map(|sc| match_scene(sc, &pose, radius, s))
                .collect();
            if matches.len() < s.min_matches {
                return Err(CoreError::invalid(
                    "edge refinement",
                    format!(
                        "only {} LiDAR edge points lie within {radius} px of a matching image \
                         edge (at least {} needed): the starting extrinsic may be too far off, \
                         or the scene has too few edges",
                        matches.len(),
                        s.min_matches
                    ),
                ));
            }
            let p = levenberg_marquardt_steps(
                params_of(&pose),
                |p| {
                    let at = pose_of(p);
                    let mut r = residuals(&matches, &at, radius, s.huber_px);
                    let prior = prior(&at, &initial, s);
                    r.extend(prior.iter().copied());
                    r
                },
                s.steps,
            );
            let next = pose_of(&p);
            let moved = (
                next.rotation.angle_to(&pose.rotation),
                (next.translation.vector - pose.translation.vector).norm(),
            );
            pose = next;
            let d: Vec<f64> = matches.iter().map(|m| m.offsets(&pose, radius).0).collect();
            stage.matches = matches.len();
            stage.rms_px = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
            if moved.0 < 1e-5 && moved.1 < 1e-5 {
                break;
            }
        }
        stages.push(stage);
    }
    let (turn, shift) = (
        pose.rotation.angle_to(&initial.rotation).to_degrees(),
        (pose.translation.vector - initial.translation.vector).norm(),
    );
    // The coarse search alone reaches 1.25 (rotation) and 1.375 (translation) times its
    // half-widths.
    if turn > 1.5 * s.coarse_deg || shift > 1.5 * s.coarse_m {
        return Err(CoreError::invalid(
            "edge refinement",
            format!(
                "the fit left the search region ({turn:.1} deg and {:.0} mm from the start, \
                 {:.1} deg and {:.0} mm allowed): the scenes' edges do not fix the extrinsic \
                 (too few or all alike; larger voxels find more in sparse scans)",
                shift * 1e3,
                1.5 * s.coarse_deg,
                1.5 * s.coarse_m * 1e3
            ),
        ));
    }
    Ok(Refinement { pose, stages })
}

/// The edge points of one scene that find an image edge within `radius` of their projection
/// running within `max_angle_deg` of their own projected direction.
fn match_scene<'a>(
    sc: &EdgeScene<'a>,
    pose: &Pose,
    radius: f64,
    s: &RefineSettings,
) -> Vec<Match<'a>> {
    let cos_max = s.max_angle_deg.to_radians().cos();
    sc.edges
        .par_iter()
        .filter_map(|e| {
            let q = sc.camera.project(&(pose * e.point))?;
            if !sc.camera.contains(&q) {
                return None;
            }
            let ahead = sc
                .camera
                .project(&(pose * (e.point + e.direction * 0.05)))?;
            let dir = (ahead - q).try_normalize(1e-3)?;
            let line = sc.image.line_near(&q, radius, s.neighbours)?;
            (line.direction.dot(&dir).abs() >= cos_max).then_some(Match {
                point: e.point,
                line,
                camera: sc.camera,
            })
        })
        .collect()
}

impl Match<'_> {
    /// The point's distance from its line at `pose` and how far it has slid along the line
    /// beyond `radius` of the line's centre, pixels (`radius` both when it falls behind the
    /// camera).
    fn offsets(&self, pose: &Pose, radius: f64) -> (f64, f64) {
        self.camera
            .project(&(pose * self.point))
            .map_or((radius, radius), |q: Point2<f64>| {
                let along = self.line.direction.dot(&(q - self.line.point)).abs();
                (self.line.distance(&q), (along - radius).max(0.0))
            })
    }
}

/// Huber residuals of the matches' offsets: `r` inside `delta`,
/// `sign(r) sqrt(2 delta |r| - delta^2)` beyond, whose squares are Huber's loss.
fn residuals(matches: &[Match], pose: &Pose, radius: f64, delta: f64) -> DVector<f64> {
    let huber = |r: f64| {
        if r.abs() <= delta {
            r
        } else {
            r.signum() * (2.0 * delta * r.abs() - delta * delta).sqrt()
        }
    };
    DVector::from_iterator(
        2 * matches.len(),
        matches.iter().flat_map(|m| {
            let (d, slide) = m.offsets(pose, radius);
            [huber(d), huber(slide)]
        }),
    )
}

/// The starting extrinsic as a weak prior: the rotation and translation away from it, in
/// units of the coarse search's half-widths. It keeps the fit from sliding along directions
/// the scene's edges do not fix (a view of parallel edges alone fixes no motion along them).
fn prior(at: &Pose, initial: &Pose, s: &RefineSettings) -> [f64; 6] {
    let r = (at.rotation * initial.rotation.inverse()).scaled_axis() / s.coarse_deg.to_radians();
    let t = (at.translation.vector - initial.translation.vector) / s.coarse_m;
    [r.x, r.y, r.z, t.x, t.y, t.z]
}

/// The coarse search: a rotation grid, a translation grid, then both again over one and a half
/// of the first steps (a quarter of the rotation step, three-eighths of the translation step)
/// with half the tolerance; each grid keeps its best-scoring pose.
fn coarse_search(scenes: &[EdgeScene], initial: Pose, s: &RefineSettings) -> Pose {
    let mut pose = initial;
    let (mut deg, mut metres, mut tau) = (s.coarse_deg, s.coarse_m, s.coarse_px);
    for _ in 0..2 {
        {
            pose = best_on_grid(scenes, pose, tau, |v| {
                Pose::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_scaled_axis(v * (deg / 6.0).to_radians()),
                )
            });
        }
        {
            pose = best_on_grid(scenes, pose, tau / 2.0f64.sqrt(), |v| {
                Pose::from_parts(
                    Translation3::from(v * (metres / 4.0)),
                    UnitQuaternion::identity(),
                )
            });
        }
        (deg, metres, tau) = (deg / 6.0 * 1.5, metres / 4.0 * 1.5, tau / 2.0);
    }
    pose
}

/// The best of `delta(v) * pose` over the grid `v` in `{-6..6}^3` for rotations
/// (`{-4..4}^3` when `delta` is a translation: the grid's extent follows its step count).
fn best_on_grid(
    scenes: &[EdgeScene],
    pose: Pose,
    tau: f64,
    delta: impl Fn(Vector3<f64>) -> Pose + Sync,
) -> Pose {
    let n = if delta(Vector3::x()).translation.vector.norm() > 0.0 {
        4
    } else {
        6
    };
    let grid: Vec<Vector3<f64>> = (-n..=n)
        .flat_map(|i| (-n..=n).flat_map(move |j| (-n..=n).map(move |k| (i, j, k))))
        .map(|(i, j, k)| Vector3::new(f64::from(i), f64::from(j), f64::from(k)))
        .collect();
    let score = |p: &Pose| -> f64 { scenes.iter().map(|sc| overlap(sc, p, tau)).sum() };
    let start = score(&pose);
    grid.par_iter()
        .map(|v| {
            let p = delta(*v) * pose;
            (score(&p), p)
        })
        .reduce(|| (start, pose), |a, b| if b.0 > a.0 { b } else { a })
        .1
}

/// How well the scene's LiDAR edges land on image edges at `pose`:
/// `sum max(0, 1 - d^2 / tau^2)` over (at most 2000, evenly taken) edge points, `d` the
/// distance to the nearest edge pixel.
fn overlap(sc: &EdgeScene, pose: &Pose, tau: f64) -> f64 {
    let stride = sc.edges.len().div_ceil(2000).max(1);
    sc.edges
        .iter()
        .step_by(stride)
        .filter_map(|e| {
            let q = sc.camera.project(&(pose * e.point))?;
            sc.camera.contains(&q).then(|| {
                let d2 = sc.image.nearest_squared(&q);
                (1.0 - d2 / (tau * tau)).max(0.0)
            })
        })
        .sum()
}

/// The edge points the camera sees at `t_camera_lidar`, judged against the z-buffer of the
/// scan `cloud` itself (points behind a nearer surface are dropped: their image edge is
/// hidden).
pub fn visible_edges(
    edges: &[EdgePoint],
    cloud: &[[f32; 3]],
    t_camera_lidar: &Pose,
    camera: &CameraModel,
) -> Vec<EdgePoint> {
    let mut all: Vec<[f32; 3]> = edges
        .iter()
        .map(|e| e.point.coords.map(|v| v as f32).into())
        .collect();
    all.extend_from_slice(cloud);
    // An edge point lies where two seen surfaces meet, so the nearest depth around its pixel
    // is often a little nearer (the nearer of the two surfaces): only a surface well in front
    // (20 cm and 5 %) hides it.
    let loose = Visibility {
        tolerance_m: 0.2,
        relative: 0.05,
    };
    let seen = visible_pixels(&all, t_camera_lidar, camera, loose);
    edges
        .iter()
        .zip(&seen)
        .filter(|(_, s)| matches!(s, Seen::At(..)))
        .map(|(e, _)| *e)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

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
        let cam = camera();
        let (mut points, mut pixels) = (Vec::new(), std::collections::BTreeSet::new());
        for (a, b) in segments() {
            let d = (b - a).normalize();
            let n = ((b - a).norm() / 0.002) as usize;
            for k in 0..=n {
                let p = Point3::from(a + d * (k as f64 * 0.002));
                if k % 10 == 0 {
                    points.push(EdgePoint {
                        point: p,
                        direction: d,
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
}
