//! The unit tests of fusemap_multispectral's modules, one file each, built against the compiled
//! library: `#[cfg(test)]` modules inside the crate would compile the whole crate a second time
//! for `cargo test` (docs/benchmarks.md, issue 35).

mod demosaic;
mod forest;
mod mosaic;
mod projection;
mod reflectance;
mod regions;
mod report;
mod training;
