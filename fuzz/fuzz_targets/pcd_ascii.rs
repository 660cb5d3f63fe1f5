//! libFuzzer target for fusemap-fuzz's `pcd-ascii` reader (`cargo fuzz run --features libfuzzer pcd-ascii`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("pcd-ascii", data));
