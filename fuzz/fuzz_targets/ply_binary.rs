//! libFuzzer target for fusemap-fuzz's `ply-binary` reader (`cargo fuzz run --features libfuzzer ply-binary`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("ply-binary", data));
