#![no_main]
//! libFuzzer entry of target `h_file`: the body and its invariants are `homog_fuzz::h_file`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| homog_fuzz::h_file(data));
