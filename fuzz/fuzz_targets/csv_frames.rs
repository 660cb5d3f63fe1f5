//! libFuzzer target for fusemap-fuzz's `csv-frames` reader (`cargo fuzz run --features libfuzzer csv-frames`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("csv-frames", data));
