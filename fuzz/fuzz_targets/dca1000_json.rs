//! libFuzzer target for fusemap-fuzz's `dca1000-json` reader (`cargo fuzz run --features libfuzzer dca1000-json`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("dca1000-json", data));
