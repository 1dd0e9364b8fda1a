#![no_main]
//! libFuzzer entry of target `point_file`: the body and its invariants are `homog_fuzz::point_file`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| homog_fuzz::point_file(data));
