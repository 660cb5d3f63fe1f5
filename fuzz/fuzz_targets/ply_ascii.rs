//! libFuzzer target for fusemap-fuzz's `ply-ascii` reader (`cargo fuzz run --features libfuzzer ply-ascii`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("ply-ascii", data));
