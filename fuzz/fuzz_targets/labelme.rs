//! libFuzzer target for fusemap-fuzz's `labelme` reader (`cargo fuzz run --features libfuzzer labelme`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("labelme", data));
