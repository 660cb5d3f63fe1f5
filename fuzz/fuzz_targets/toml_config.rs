//! libFuzzer target for fusemap-fuzz's `toml-config` reader (`cargo fuzz run --features libfuzzer toml-config`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("toml-config", data));
