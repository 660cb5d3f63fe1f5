//! The unit tests of fusemap_radar_imager's modules, one file each, built against the compiled
//! library: `#[cfg(test)]` modules inside the crate would compile the whole crate a second time
//! for `cargo test` (docs/benchmarks.md, issue 35).

mod aperture_taper;
mod axis_fft;
mod backprojection;
#[cfg(target_arch = "x86_64")]
mod backprojection_x86;
mod bicubic;
mod channel_equalisation;
mod detect;
mod fastmath;
mod frame_angle;
mod grid;
mod grid_band;
mod interp;
mod mip;
mod monostatic;
mod params;
mod range;
mod rma;
mod stolt;
mod window;
