//! Fuzz target `scene_parser`: see `umbra_fuzz::targets::scene_parser`.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| umbra_fuzz::targets::scene_parser(data));
