#![no_main]
//! libFuzzer entry of target `scene`: the body and its invariants are `homog_fuzz::scene`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| homog_fuzz::scene(data));
