//! libFuzzer target for fusemap-fuzz's `mcap` reader (`cargo fuzz run --features libfuzzer mcap`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("mcap", data));
