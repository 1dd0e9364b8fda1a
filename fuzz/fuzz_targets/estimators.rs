#![no_main]
//! libFuzzer entry of target `estimators`: the body and its invariants are `homog_fuzz::estimators`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| homog_fuzz::estimators(data));
