//! Which radar peak is which LiDAR reflector, when the order is unknown, and the rigid
//! transform between them. A rigid motion keeps distances, so a correct pairing has
//! `| |l_i - l_j| - |r_a - r_b| |` within the detection errors for every two pairs: a
//! backtracking search finds the largest pairing consistent in that sense (ties: the one whose
//! Kabsch rotation is nearest the initial guess, else the smaller residual). The fit it
//! gives is the first alignment; the final pairs are the mutual nearest neighbours under it,
//! within the gate, and the transform is refitted on them (Kabsch, [`crate::procrustes`]).

use crate::procrustes::rigid;
use fusemap_core::{CoreError, Pose, Result};
use nalgebra::{Point3, Rotation3, SVector, Translation3, UnitQuaternion};
use serde::Serialize;

/// `(lidar index, radar index)` pairs.
type Pairing = Vec<(usize, usize)>;

/// A pairing of reflectors and the transform it gives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Association {
    /// `(lidar index, radar index)`, by LiDAR index.
    pub pairs: Vec<(usize, usize)>,
    /// `T_lidar_radar`: radar coordinates into the LiDAR frame.
    pub transform: Pose,
    /// RMS distance of the paired reflectors after the fit, metres.
    pub rms_m: f64,
}

/// How pairs are searched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AssociationSettings {
    /// Largest disagreement of two distances in a consistent pairing, metres (twice the
    /// larger sensor's position error: a coarse radar image's peaks are centimetres off). The
    /// final pairs are mutual nearest neighbours within twice this.
    pub tolerance_m: f64,
    /// Fewest pairs accepted (3 fix a rigid transform).
    pub min_pairs: usize,
    /// Pairings whose rotations differ by more than this are different solutions, degrees:
    /// without a guess, two of them equally good mean a symmetric layout.
    pub distinct_deg: f64,
}

impl Default for AssociationSettings {
    fn default() -> Self {
        AssociationSettings {
            tolerance_m: 0.06,
            min_pairs: 3,
            distinct_deg: 10.0,
        }
    }
}

/// The Kabsch transform taking the radar points of `pairs` onto their LiDAR points, and the
/// RMS of what is left.
pub fn fit_pairs(
    lidar: &[Point3<f64>],
    radar: &[Point3<f64>],
    pairs: &[(usize, usize)],
) -> Result<(Pose, f64)> {
    let (x, y): (Vec<SVector<f64, 3>>, Vec<SVector<f64, 3>>) = pairs
        .iter()
        .map(|&(l, r)| (radar[r].coords, lidar[l].coords))
        .unzip();
    let fit = rigid(&x, &y)?;
    let rotation =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(fit.rotation));
    let pose = Pose::from_parts(Translation3::from(fit.translation), rotation);
    let rms = (pairs
        .iter()
        .map(|&(l, r)| (pose * radar[r] - lidar[l]).norm_squared())
        .sum::<f64>()
        / pairs.len() as f64)
        .sqrt();
    Ok((pose, rms))
}

/// Pairs `lidar` reflectors with `radar` peaks and fits `T_lidar_radar`; `guess` (the same
/// transform, roughly) breaks ties between pairings, as a symmetric layout has several.
pub fn associate(
    lidar: &[Point3<f64>],
    radar: &[Point3<f64>],
    guess: Option<&Pose>,
    settings: &AssociationSettings,
) -> Result<Association> {
    const WHAT: &str = "reflector association";
    if lidar.len() < settings.min_pairs || radar.len() < settings.min_pairs {
        return Err(CoreError::invalid(
            WHAT,
            format!(
                "{} LiDAR reflectors and {} radar peaks, at least {} of each needed",
                lidar.len(),
                radar.len(),
                settings.min_pairs
            ),
        ));
    }
    let mut candidates = Vec::new();
    let mut budget = 2_000_000usize;
    search(
        lidar,
        radar,
        settings.tolerance_m,
        0,
        &mut Vec::new(),
        &mut candidates,
        &mut budget,
    );
    if budget == 0 {
        return Err(CoreError::invalid(
            WHAT,
            "too many consistent pairings to search: fewer radar peaks are needed",
        ));
    }
    let most = candidates.iter().map(Vec::len).max().unwrap_or(0);
    if most < settings.min_pairs {
        return Err(CoreError::invalid(
            WHAT,
            format!(
                "no {} reflectors keep their distances within {:.0} mm in both sensors",
                settings.min_pairs,
                settings.tolerance_m * 1e3
            ),
        ));
    }
    let mut fits: Vec<(Pairing, Pose, f64)> = candidates
        .into_iter()
        .filter_map(|c| fit_pairs(lidar, radar, &c).ok().map(|(p, r)| (c, p, r)))
        .collect();
    let off_guess = |p: &Pose| guess.map_or(0.0, |g| p.rotation.angle_to(&g.rotation));
    fits.sort_by(|a, b| {
        off_guess(&a.1)
            .total_cmp(&off_guess(&b.1))
            .then(a.2.total_cmp(&b.2))
    });
    let Some((_, first, _)) = fits.first().cloned() else {
        return Err(CoreError::invalid(WHAT, "no pairing could be fitted"));
    };
    if guess.is_none() {
        let rms_best = fits[0].2;
        if fits.iter().skip(1).any(|(_, p, r)| {
            *r < 2.0 * rms_best.max(1e-4)
                && p.rotation.angle_to(&first.rotation).to_degrees() > settings.distinct_deg
        }) {
            return Err(CoreError::invalid(
                WHAT,
                "the reflector layout is symmetric: two pairings fit equally well; give an \
                 initial guess of the extrinsic",
            ));
        }
    }
    let pairs = mutual_nearest(lidar, radar, &first, 2.0 * settings.tolerance_m);
    if pairs.len() < settings.min_pairs {
        return Err(CoreError::invalid(
            WHAT,
            format!(
                "only {} mutual nearest pairs after the first alignment",
                pairs.len()
            ),
        ));
    }
    let (transform, rms_m) = fit_pairs(lidar, radar, &pairs)?;
    Ok(Association {
        pairs,
        transform,
        rms_m,
    })
}

/// The largest pairings consistent in distance, grown LiDAR reflector by reflector from
/// `i` (each paired with an unused radar peak, or left out); `out` keeps those of the largest
/// size found so far. `budget` bounds the nodes visited.
fn search(
    lidar: &[Point3<f64>],
    radar: &[Point3<f64>],
    tol: f64,
    i: usize,
    current: &mut Vec<(usize, usize)>,
    out: &mut Vec<Vec<(usize, usize)>>,
    budget: &mut usize,
) {
    if *budget == 0 {
        return;
    }
    *budget -= 1;
    let best = out.first().map_or(0, Vec::len);
    // Even pairing every reflector left cannot reach the best: stop.
    if current.len() + (lidar.len() - i) < best {
        return;
    }
    if i == lidar.len() {
        if current.len() > best {
            out.clear();
        }
        out.push(current.clone());
        return;
    }
    for a in 0..radar.len() {
        let consistent = current.iter().all(|&(j, b)| {
            b != a && ((lidar[i] - lidar[j]).norm() - (radar[a] - radar[b]).norm()).abs() <= tol
        });
        if consistent {
            current.push((i, a));
            search(lidar, radar, tol, i + 1, current, out, budget);
            current.pop();
        }
    }
    search(lidar, radar, tol, i + 1, current, out, budget);
}

/// Pairs whose points are each other's nearest under `t` (radar into LiDAR) within `gate`.
fn mutual_nearest(
    lidar: &[Point3<f64>],
    radar: &[Point3<f64>],
    t: &Pose,
    gate: f64,
) -> Vec<(usize, usize)> {
    let moved: Vec<Point3<f64>> = radar.iter().map(|r| t * r).collect();
    let nearest = |p: &Point3<f64>, set: &[Point3<f64>]| {
        (0..set.len()).min_by(|&a, &b| (set[a] - p).norm().total_cmp(&(set[b] - p).norm()))
    };
    (0..lidar.len())
        .filter_map(|l| {
            let r = nearest(&lidar[l], &moved)?;
            (nearest(&moved[r], lidar) == Some(l) && (moved[r] - lidar[l]).norm() <= gate)
                .then_some((l, r))
        })
        .collect()
}
