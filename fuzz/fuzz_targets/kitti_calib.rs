//! libFuzzer target for fusemap-fuzz's `kitti-calib` reader (`cargo fuzz run --features libfuzzer kitti-calib`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("kitti-calib", data));
