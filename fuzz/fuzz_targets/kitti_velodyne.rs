//! libFuzzer target for fusemap-fuzz's `kitti-velodyne` reader (`cargo fuzz run --features libfuzzer kitti-velodyne`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("kitti-velodyne", data));
