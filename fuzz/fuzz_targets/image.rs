#![no_main]
//! libFuzzer entry of target `image`: the body and its invariants are `homog_fuzz::image`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| homog_fuzz::image(data));
