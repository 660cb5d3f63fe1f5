//! fusemap's radar spatial calibration (seed 000 sections III-V, seed 002 section 6): the
//! mappings from radar estimates to true positions in 2-D and 3-D, rigid and similarity
//! ([`procrustes`]), affine ([`affine`]) and thin-plate spline ([`tps`]) behind one
//! [`mapping::SpatialMapping`]; the choice of the spline's weight by cross-validation and the
//! break point of seed 000's eq 30 ([`p_choice`]); the plane projection of 3-D marker points
//! (eqs 9-17, [`plane_projection`]); the random-split evaluation of Table II
//! ([`evaluation`]); and the 6-DoF extrinsic of a radar without elevation from reflectors'
//! range and azimuth ([`range_azimuth`]).

/// Runs the function body `$body` compiled for AVX2 with FMA when the processor has them
/// (detected at run time), for the baseline instruction set otherwise: the small dense loops of
/// the spline then run four `f64` lanes to an instruction instead of two.
macro_rules! simd_dispatch {
    (($($arg:ident: $ty:ty),*) -> $ret:ty $body:block) => {{
        #[inline(always)]
        fn portable($($arg: $ty),*) -> $ret $body
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2,fma")]
            unsafe fn wide($($arg: $ty),*) -> $ret {
                portable($($arg),*)
            }
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                // SAFETY: the processor has the features `wide` is compiled for.
                return unsafe { wide($($arg),*) };
            }
        }
        portable($($arg),*)
    }};
}

pub mod affine;
pub mod association;
pub mod board_extrinsic;
pub mod cholesky;
pub mod evaluation;
pub mod fitted_transform;
pub mod lidar_reflectors;
pub mod mapping;
pub mod p_choice;
pub mod plane_projection;
pub mod procrustes;
pub mod radar_peaks;
pub mod range_azimuth;
pub mod tps;
pub mod tps_basis;
pub mod weighted_fit;

use fusemap_core::{CoreError, Result};
use nalgebra::SVector;

/// Checks a fit's pairs: as many of each, at least `min`, all finite (`what` names the fit).
pub fn check_pairs<const D: usize>(
    x: &[SVector<f64, D>],
    y: &[SVector<f64, D>],
    min: usize,
    what: &str,
) -> Result<()> {
    if x.len() != y.len() {
        return Err(CoreError::invalid(
            what,
            format!("{} source points but {} targets", x.len(), y.len()),
        ));
    }
    if x.len() < min {
        return Err(CoreError::invalid(
            what,
            format!("{} point pairs, at least {min} needed", x.len()),
        ));
    }
    if x.iter().chain(y).any(|p| p.iter().any(|v| !v.is_finite())) {
        return Err(CoreError::invalid(what, "a coordinate is not finite"));
    }
    Ok(())
}
