//! libFuzzer target for fusemap-fuzz's `dca1000-bin` reader (`cargo fuzz run --features libfuzzer dca1000-bin`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("dca1000-bin", data));
