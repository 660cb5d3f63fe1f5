//! libFuzzer target for fusemap-fuzz's `tum` reader (`cargo fuzz run --features libfuzzer tum`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("tum", data));
