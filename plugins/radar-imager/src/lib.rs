//! fusemap's radar imager plug-ins (role `radar.imager`) and the radar processing around them.
//!
//! A capture (a [`fusemap_core::radar::SarCapture`]) goes through optional channel calibration
//! ([`calibration`]), then one of the imagers: near-field range migration ([`rma`], seed 001
//! eq 4.31), time-domain back projection ([`backprojection`], seed 002 section 4.1), the
//! single-snapshot range-azimuth FFT with bicubic peaks ([`range_azimuth`], seed 000 eqs 1-8) or
//! compressed-sensing angle super-resolution ([`cs_amp`], seed 003 eqs 3-5). Volumes become point
//! clouds by CFAR ([`detect`]) and pictures by maximum-intensity projection ([`mip`]).

// The modules hidden from the docs are the imagers' internals (FFT passes, SIMD kernels and
// their dispatch, parameter parsing): public only so that tests/unit/ reaches them, not a
// stable API.
pub mod aperture_taper;
#[doc(hidden)]
pub mod axis_fft;
pub mod backprojection;
#[cfg(target_arch = "x86_64")]
#[doc(hidden)]
pub mod backprojection_x86;
pub mod bicubic;
pub mod calibration;
pub mod cfar;
pub mod channel_equalisation;
#[doc(hidden)]
pub mod cpu;
pub mod cs_amp;
pub mod detect;
#[doc(hidden)]
pub mod fastmath;
#[doc(hidden)]
pub mod font;
pub mod frame_angle;
pub mod frame_detect;
pub mod grid;
#[doc(hidden)]
pub mod grid_band;
pub mod interp;
pub mod mip;
pub mod monostatic;
#[doc(hidden)]
pub mod params;
pub mod range;
pub mod range_azimuth;
pub mod range_azimuth_peaks;
pub mod range_doppler;
pub mod rma;
#[doc(hidden)]
pub mod stolt;
pub mod window;

use fusemap_core::Registry;
use fusemap_core::plugin::RadarImagerRole;

/// Registers `rma`, `backprojection`, `range-azimuth` and `cs-amp` as `radar.imager` plug-ins.
pub fn register(registry: &mut Registry) {
    registry
        .register::<RadarImagerRole>("rma", Box::new(|t| Ok(Box::new(rma::Rma::from_params(t)?))));
    registry.register::<RadarImagerRole>(
        "backprojection",
        Box::new(|t| Ok(Box::new(backprojection::BackProjection::from_params(t)?))),
    );
    registry.register::<RadarImagerRole>(
        "range-azimuth",
        Box::new(|t| Ok(Box::new(range_azimuth::RangeAzimuth::from_params(t)?))),
    );
    registry.register::<RadarImagerRole>(
        "cs-amp",
        Box::new(|t| Ok(Box::new(cs_amp::CsAmpImager::from_params(t)?))),
    );
}
