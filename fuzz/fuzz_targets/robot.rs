#![no_main]
//! libFuzzer entry of target `robot`: the body and its invariants are `homog_fuzz::robot`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| homog_fuzz::robot(data));
