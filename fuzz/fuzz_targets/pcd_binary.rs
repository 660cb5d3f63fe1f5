//! libFuzzer target for fusemap-fuzz's `pcd-binary` reader (`cargo fuzz run --features libfuzzer pcd-binary`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("pcd-binary", data));
