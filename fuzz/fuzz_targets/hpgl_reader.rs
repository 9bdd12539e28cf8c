//! Fuzz target `hpgl_reader`: see `umbra_fuzz::targets::hpgl_reader`.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| umbra_fuzz::targets::hpgl_reader(data));
