//! Fuzz target `random_scene`: see `umbra_fuzz::targets::random_scene`.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| umbra_fuzz::targets::random_scene(data));
