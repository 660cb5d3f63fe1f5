//! Extrinsic refinement on edges (Yuan et al. 2021, as FUSEN's section 5.1 uses it).
//!
//! A coarse search first: grids of small rotations about the camera centre around the
//! starting `T_camera_lidar`, each pose scored by how many projected LiDAR edge points land
//! near an image edge pixel, `sum max(0, 1 - d^2 / tau^2)`, with a tolerance `tau` that
//! halves from grid to grid. Then the fine fit: each projected LiDAR edge point takes the
//! line through its nearest Canny edge pixels that run its way (a crease's pixels along its
//! projected direction, a silhouette's across its projected laser ring); Levenberg-Marquardt
//! moves the pose (rotation vector and translation) and the silhouettes' outline offset a few
//! steps to minimise the Huber-weighted point-to-line distances, and matching and fitting
//! alternate at a shrinking search radius. A matched point also pays for sliding along its
//! line beyond the search radius, so the fit cannot shrink the whole projection onto a point
//! where the lines cross. Any number of scenes (a scan and an image taken together, each
//! with its own camera) count at once.
//!
//! The result carries what it can be trusted for ([`crate::refine_quality`]): each axis's
//! standard deviation, the axes the edges do not fix, and whether the projected edge points
//! ended further from the image's edges than they started.

use crate::image_edges::{EdgeLine, ImageEdges, Orientation};
use crate::lidar_edges::{EdgeKind, EdgePoint};
use crate::refine_quality::{self, Uncertainty};
use fusemap_core::camera::CameraModel;
use fusemap_core::least_squares::{jacobian, levenberg_marquardt_steps};
use fusemap_core::pose_vector::{params_of, pose_of};
use fusemap_core::visibility::{Seen, Visibility, visible_pixels};
use fusemap_core::{CoreError, Pose, Result};
use nalgebra::{DMatrix, DVector, Point2, Point3, Translation3, UnitQuaternion, Vector3};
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
    /// The starting extrinsic's expected translation error, metres: the scale of the
    /// translation prior and of the region the result must stay in.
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
    /// Smallest angle between a silhouette point's projected laser ring and its image edge,
    /// degrees (the outline crosses the ring; an image edge along the ring is another one).
    pub min_crossing_deg: f64,
    /// Residuals beyond this many pixels count linearly (Huber).
    pub huber_px: f64,
    /// Fewest matches a fit needs.
    pub min_matches: usize,
    /// Starts the coarse search hands the fine fit (besides the starting extrinsic itself).
    pub candidates: usize,
    /// Prior width of the silhouettes' outline offset, degrees of azimuth: of the order of a
    /// spinning LiDAR's beam width (0.1-0.2 deg).
    pub outline_prior_deg: f64,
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
            min_crossing_deg: 30.0,
            huber_px: 1.0,
            min_matches: 30,
            candidates: 3,
            outline_prior_deg: 0.2,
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
    /// How far silhouettes lie beyond their near returns, degrees of azimuth (estimated with
    /// the pose; 0 when the scenes have no silhouettes).
    pub outline_offset_deg: f64,
    pub stages: Vec<Stage>,
    /// Standard deviations from the fit's Hessian (`None`: singular, some motion leaves
    /// every edge point where it is).
    pub uncertainty: Option<Uncertainty>,
    /// The axes the edges do not fix better than the start was known
    /// ([`crate::refine_quality::unobservable`]); a warning belongs with each.
    pub unobservable: Vec<String>,
    /// Median distance of the projected edge points from the nearest image edge running
    /// their way, pixels: at the start and at the result.
    pub edge_distance_px: [f64; 2],
    /// The result puts the edge points further from the image's edges than the start did:
    /// the fit moved away from what it was fitting, whatever its own residual says.
    pub moved_away: bool,
}

/// A LiDAR edge point matched to an image edge line.
struct Match<'a> {
    point: Point3<f64>,
    /// A silhouette point's ring direction, across its outline.
    outward: Option<Vector3<f64>>,
    line: EdgeLine,
    camera: &'a CameraModel,
}

/// Refines `initial` (`T_camera_lidar`) on the edges of `scenes`: the fine fit from each of
/// the coarse search's starts, keeping the one that matches the most edge points. Fails when
/// no start's fit holds (too few edge points match, or the result lies further from the start
/// than 1.5 times the coarse half-width or the expected translation error: the edges did not
/// hold the fit), with the reason of the last.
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
    // The fine fit from each of the coarse search's best separate rotations (and from the
    // start itself); the one whose edge points match the most image edges at the finest
    // radius wins.
    let mut best: Option<(usize, FineFit)> = None;
    let mut failure = None;
    for start in coarse_candidates(scenes, initial, s) {
        match fine_fit(scenes, start, &initial, s) {
            Ok((fit, matched)) => {
                if best.as_ref().is_none_or(|(m, _)| matched > *m) {
                    best = Some((matched, fit));
                }
            }
            Err(e) => failure = Some(e),
        }
    }
    let Some((
        _,
        FineFit {
            pose,
            outline,
            stages,
        },
    )) = best
    else {
        return Err(failure.unwrap_or_else(|| CoreError::invalid("edge refinement", "no start")));
    };
    let radius = s.radii_px.last().copied().unwrap_or(1.0);
    let matches: Vec<Match> = scenes
        .iter()
        .flat_map(|sc| match_scene(sc, &pose, radius, s))
        .collect();
    let silhouettes = matches.iter().any(|m| m.outward.is_some());
    let uncertainty = local_jacobian(&matches, &pose, outline, radius, s.huber_px)
        .and_then(|(j, r)| refine_quality::uncertainty(&j, &r, silhouettes));
    let unobservable = refine_quality::unobservable(uncertainty.as_ref(), s.coarse_deg, s.coarse_m);
    let edge_distance_px = [
        edge_distance(scenes, &initial, s),
        edge_distance(scenes, &pose, s),
    ];
    Ok(Refinement {
        pose,
        outline_offset_deg: outline.to_degrees(),
        stages,
        uncertainty,
        unobservable,
        // Unless no further than at the start (NaN, nothing in view, counts as further).
        moved_away: !matches!(
            edge_distance_px[1].partial_cmp(&edge_distance_px[0]),
            Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
        ),
        edge_distance_px,
    })
}

/// A fine fit's pose, outline offset (radians) and stages.
struct FineFit {
    pose: Pose,
    outline: f64,
    stages: Vec<Stage>,
}

/// The fine fit from `pose` (matching and Levenberg-Marquardt at each radius in turn), held
/// to `initial` by the prior, and the number of edge points matched at the last radius.
/// Fails when too few match, or when the fit leaves the search region (further from the
/// start than 1.5 times the coarse half-width and the expected translation error).
fn fine_fit(
    scenes: &[EdgeScene],
    mut pose: Pose,
    initial: &Pose,
    s: &RefineSettings,
) -> Result<(FineFit, usize)> {
    let mut stages = Vec::new();
    let mut outline = 0.0;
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
                params_of(&pose).push(outline),
                |p| {
                    let at = pose_of(p);
                    let mut r = residuals(&matches, &at, p[6], radius, s.huber_px);
                    let prior = prior(&at, initial, s);
                    r.extend(prior.iter().copied());
                    r.extend([p[6] / s.outline_prior_deg.to_radians()]);
                    r
                },
                s.steps,
            );
            let next = pose_of(&p);
            let moved = (
                next.rotation.angle_to(&pose.rotation),
                (next.translation.vector - pose.translation.vector).norm(),
            );
            (pose, outline) = (next, p[6]);
            let d: Vec<f64> = matches
                .iter()
                .map(|m| m.offsets(&pose, outline, radius).0)
                .collect();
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
    // The coarse search alone reaches 1.25 times its rotation half-width.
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
    let matched = stages.last().map_or(0, |st| st.matches);
    Ok((
        FineFit {
            pose,
            outline,
            stages,
        },
        matched,
    ))
}

/// The Jacobian of the matches' residuals (no prior) at `pose` in the result's local frame:
/// `[dr, dt, d_outline]` moving the pose to `(exp(dr) R, t + dt)`; and the residuals.
fn local_jacobian(
    matches: &[Match],
    pose: &Pose,
    outline: f64,
    radius: f64,
    huber: f64,
) -> Option<(DMatrix<f64>, DVector<f64>)> {
    let at = |d: &DVector<f64>| {
        Pose::from_parts(
            Translation3::from(pose.translation.vector + Vector3::new(d[3], d[4], d[5])),
            UnitQuaternion::from_scaled_axis(Vector3::new(d[0], d[1], d[2])) * pose.rotation,
        )
    };
    let f = |d: &DVector<f64>| residuals(matches, &at(d), outline + d[6], radius, huber);
    let zero = DVector::zeros(7);
    let r = f(&zero);
    (!matches.is_empty()).then(|| (jacobian(&zero, &r, &f), r))
}

/// The median distance of the scenes' projected edge points (those in view at `pose`) from
/// the nearest image edge pixel running their way, pixels (infinite when none is in view).
fn edge_distance(scenes: &[EdgeScene], pose: &Pose, s: &RefineSettings) -> f64 {
    let mut d: Vec<f64> = scenes
        .iter()
        .flat_map(|sc| {
            sc.edges
                .par_iter()
                .filter_map(move |e| {
                    let (q, o) = projected(sc, pose, e, s)?;
                    Some(sc.image.nearest_oriented_squared(&q, &o).sqrt())
                })
                .collect::<Vec<f64>>()
        })
        .collect();
    if d.is_empty() {
        return f64::INFINITY;
    }
    let mid = d.len() / 2;
    *d.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The edge points of one scene that find an image edge within `radius` of their projection
/// running within `max_angle_deg` of their own projected direction (a crease), or at least
/// `min_crossing_deg` across their projected laser ring (a silhouette).
fn match_scene<'a>(
    sc: &EdgeScene<'a>,
    pose: &Pose,
    radius: f64,
    s: &RefineSettings,
) -> Vec<Match<'a>> {
    sc.edges
        .par_iter()
        .filter_map(|e| {
            let (q, o) = projected(sc, pose, e, s)?;
            let line = sc.image.line_near(&q, radius, s.neighbours, &o)?;
            o.accepts_line(&line.direction).then_some(Match {
                point: e.point,
                outward: (e.kind == EdgeKind::Silhouette).then_some(e.direction),
                line,
                camera: sc.camera,
            })
        })
        .collect()
}

/// Where edge point `e` projects at `pose` (inside the image) and the image edges it may
/// take there: within `max_angle_deg` of its projected direction (a crease), or at least
/// `min_crossing_deg` across its projected laser ring (a silhouette).
fn projected(
    sc: &EdgeScene,
    pose: &Pose,
    e: &EdgePoint,
    s: &RefineSettings,
) -> Option<(Point2<f64>, Orientation)> {
    let q = sc.camera.project(&(pose * e.point))?;
    if !sc.camera.contains(&q) {
        return None;
    }
    let ahead = sc
        .camera
        .project(&(pose * (e.point + e.direction * 0.05)))?;
    let direction = (ahead - q).try_normalize(1e-3)?;
    let o = match e.kind {
        EdgeKind::Crease => Orientation::Along {
            direction,
            max_rad: s.max_angle_deg.to_radians(),
        },
        EdgeKind::Silhouette | EdgeKind::SilhouetteAcrossRings => Orientation::Across {
            direction,
            min_rad: s.min_crossing_deg.to_radians(),
        },
    };
    Some((q, o))
}

impl Match<'_> {
    /// The point's distance from its line at `pose` and how far it has slid along the line
    /// beyond `radius` of the line's centre, pixels (`radius` both when it falls behind the
    /// camera). A silhouette point first moves `outline` radians of azimuth across its
    /// outline: `x + outline * |x_xy| * outward`.
    fn offsets(&self, pose: &Pose, outline: f64, radius: f64) -> (f64, f64) {
        let x = self.outward.map_or(self.point, |d| {
            self.point + d * (outline * self.point.coords.xy().norm())
        });
        self.camera
            .project(&(pose * x))
            .map_or((radius, radius), |q: Point2<f64>| {
                let along = self.line.direction.dot(&(q - self.line.point)).abs();
                (self.line.distance(&q), (along - radius).max(0.0))
            })
    }
}

/// Huber residuals of the matches' offsets: `r` inside `delta`,
/// `sign(r) sqrt(2 delta |r| - delta^2)` beyond, whose squares are Huber's loss.
fn residuals(
    matches: &[Match],
    pose: &Pose,
    outline: f64,
    radius: f64,
    delta: f64,
) -> DVector<f64> {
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
            let (d, slide) = m.offsets(pose, outline, radius);
            [huber(d), huber(slide)]
        }),
    )
}

/// The starting extrinsic as a weak prior: the rotation and translation away from it, in
/// units of the coarse half-width (`coarse_deg`) and the expected translation error
/// (`coarse_m`). It keeps the fit from sliding along directions
/// the scene's edges do not fix (a view of parallel edges alone fixes no motion along them).
fn prior(at: &Pose, initial: &Pose, s: &RefineSettings) -> [f64; 6] {
    let r = (at.rotation * initial.rotation.inverse()).scaled_axis() / s.coarse_deg.to_radians();
    let t = (at.translation.vector - initial.translation.vector) / s.coarse_m;
    [r.x, r.y, r.z, t.x, t.y, t.z]
}

/// The coarse search: a grid of 13^3 rotations about the camera centre over the coarse
/// half-width, then, around each of its best `candidates` poses (each at least two steps
/// from a better one), a grid over one and a half of its steps with half the tolerance; the
/// best of each second grid is a start for the fine fit, and so is `initial` itself. Only
/// rotations: the pixel error of a start is mostly its rotation's (1 deg is 12 px at a focal
/// length of 700 px; 5 cm is 4 px at 8 m), and on a textured real image a translation grid
/// mostly finds texture that happens to line up (measured on the KITTI development frame: 4
/// of 10 starts 1.5 deg / 5 cm off left the search region with it, 1 of 10 without). The
/// fine fit moves the translation. Several starts, since on a textured image the grid's best
/// score is not always the right rotation.
fn coarse_candidates(scenes: &[EdgeScene], initial: Pose, s: &RefineSettings) -> Vec<Pose> {
    let step = (s.coarse_deg / 6.0).to_radians();
    let first = top_on_grid(scenes, initial, s.coarse_px, step, s.candidates.max(1), s);
    let mut starts = vec![initial];
    starts.extend(first.into_iter().map(|p| {
        top_on_grid(scenes, p, s.coarse_px / 2.0, step / 4.0, 1, s)
            .into_iter()
            .next()
            .unwrap_or(p)
    }));
    starts
}

/// The best `keep` of `exp(step v) * pose` over the rotation grid `v` in `{-6..6}^3`, best
/// first, each at least two grid steps (in every axis' index) from every better one kept.
fn top_on_grid(
    scenes: &[EdgeScene],
    pose: Pose,
    tau: f64,
    step: f64,
    keep: usize,
    s: &RefineSettings,
) -> Vec<Pose> {
    let n = 6;
    let grid: Vec<[i32; 3]> = (-n..=n)
        .flat_map(|i| (-n..=n).flat_map(move |j| (-n..=n).map(move |k| [i, j, k])))
        .collect();
    let at = |v: &[i32; 3]| {
        let v = Vector3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]));
        Pose::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_scaled_axis(v * step),
        ) * pose
    };
    let mut scored: Vec<(f64, [i32; 3])> = grid
        .par_iter()
        .map(|v| {
            let p = at(v);
            (scenes.iter().map(|sc| overlap(sc, &p, tau, s)).sum(), *v)
        })
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut kept: Vec<[i32; 3]> = Vec::new();
    for (_, v) in scored {
        if kept.len() >= keep {
            break;
        }
        if kept
            .iter()
            .all(|k| (0..3).any(|a| (k[a] - v[a]).abs() >= 2))
        {
            kept.push(v);
        }
    }
    kept.iter().map(at).collect()
}

/// How well the scene's LiDAR edges land on image edges at `pose`:
/// `sum max(0, 1 - d^2 / tau^2)` over (at most 2000, evenly taken) edge points, `d` the
/// distance to the nearest edge pixel running the way the point's edge may (on the pixel
/// grid: [`ImageEdges::grid_oriented_squared`]).
fn overlap(sc: &EdgeScene, pose: &Pose, tau: f64, s: &RefineSettings) -> f64 {
    let stride = sc.edges.len().div_ceil(2000).max(1);
    sc.edges
        .iter()
        .step_by(stride)
        .filter_map(|e| {
            let (q, o) = projected(sc, pose, e, s)?;
            let d2 = sc.image.grid_oriented_squared(&q, &o);
            Some((1.0 - d2 / (tau * tau)).max(0.0))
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
