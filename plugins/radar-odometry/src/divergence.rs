//! Divergence of an odometry from the recording's own Doppler dead reckoning. Over every
//! stretch of the last `window_m` metres of Doppler path ending at a frame, the estimate's
//! path length `L_e` and heading change `dpsi_e` are held against the Doppler's `L_d` and
//! `dpsi_d`; the frame is flagged when
//!
//! `|L_e - L_d| > path_fraction L_d + path_slack_m`  or
//! `|dpsi_e - dpsi_d| > heading_rad + heading_fraction |dpsi_d|`.
//!
//! The Doppler measures speed directly (its path length errs by the range-rate noise and
//! the mounts' calibration, a few per cent) and its heading drifts slowly (its yaw rate is
//! a least-squares fit over hundreds of detections a scan, seen through lever arms of a few
//! metres, so a tenth of a degree of mount yaw or a little side slip scales a sharp turn by
//! some per cent: 11 % too little in the development drive's sharpest turns), so over 50 m
//! the two agree to well inside 10 % + 1 m and 3 degrees + 15 % of the turn when the
//! estimate follows the vehicle. A method that
//! stalls (ICP locked onto a moving truck), slides or spins departs from it: those frames
//! are reported, not hidden. Agreement is not proof of accuracy (the Doppler drifts too);
//! a flag says the two disagree beyond what either should.

use fusemap_core::Pose;
use serde::Serialize;

/// The bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DivergenceSettings {
    pub window_m: f64,
    pub path_fraction: f64,
    pub path_slack_m: f64,
    pub heading_rad: f64,
    pub heading_fraction: f64,
}

impl Default for DivergenceSettings {
    fn default() -> Self {
        DivergenceSettings {
            window_m: 50.0,
            path_fraction: 0.1,
            path_slack_m: 1.0,
            heading_rad: 3f64.to_radians(),
            heading_fraction: 0.15,
        }
    }
}

/// What the check found: the flagged frames (indices) and the worst departures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Divergence {
    pub settings: DivergenceSettings,
    pub flagged_frames: Vec<usize>,
    /// The largest `|L_e - L_d|` (metres) and `|dpsi_e - dpsi_d|` (degrees) seen.
    pub worst_path_m: f64,
    pub worst_heading_deg: f64,
}

fn heading(p: &Pose) -> f64 {
    let r = p.rotation.to_rotation_matrix();
    r[(1, 0)].atan2(r[(0, 0)])
}

/// Unwrapped headings and cumulative path lengths of `poses`.
fn profile(poses: &[Pose]) -> (Vec<f64>, Vec<f64>) {
    let mut psi = Vec::with_capacity(poses.len());
    let mut len = Vec::with_capacity(poses.len());
    for (k, p) in poses.iter().enumerate() {
        if k == 0 {
            psi.push(heading(p));
            len.push(0.0);
            continue;
        }
        let d = heading(p) - heading(&poses[k - 1]);
        let d = (d + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        psi.push(psi[k - 1] + d);
        len.push(len[k - 1] + (p.translation.vector - poses[k - 1].translation.vector).norm());
    }
    (psi, len)
}

/// Checks `estimate` against `doppler` (the same frames' poses).
pub fn divergence(estimate: &[Pose], doppler: &[Pose], s: &DivergenceSettings) -> Divergence {
    let n = estimate.len().min(doppler.len());
    let (pe, le) = profile(&estimate[..n]);
    let (pd, ld) = profile(&doppler[..n]);
    let mut out = Divergence {
        settings: *s,
        flagged_frames: Vec::new(),
        worst_path_m: 0.0,
        worst_heading_deg: 0.0,
    };
    let mut j = 0;
    for k in 0..n {
        while ld[k] - ld[j] > s.window_m {
            j += 1;
        }
        let (de, dd) = (le[k] - le[j], ld[k] - ld[j]);
        let path = (de - dd).abs();
        let doppler_turn = pd[k] - pd[j];
        let turn = ((pe[k] - pe[j]) - doppler_turn).abs();
        out.worst_path_m = out.worst_path_m.max(path);
        out.worst_heading_deg = out.worst_heading_deg.max(turn.to_degrees());
        if path > s.path_fraction * dd + s.path_slack_m
            || turn > s.heading_rad + s.heading_fraction * doppler_turn.abs()
        {
            out.flagged_frames.push(k);
        }
    }
    out
}
