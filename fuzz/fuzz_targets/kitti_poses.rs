//! libFuzzer target for fusemap-fuzz's `kitti-poses` reader (`cargo fuzz run --features libfuzzer kitti-poses`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("kitti-poses", data));
