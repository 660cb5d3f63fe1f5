//! libFuzzer target for fusemap-fuzz's `glb` reader (`cargo fuzz run --features libfuzzer glb`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("glb", data));
