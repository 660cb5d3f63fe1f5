//! libFuzzer target for fusemap-fuzz's `npy` reader (`cargo fuzz run --features libfuzzer npy`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fusemap_fuzz::fuzz_one("npy", data));
