//! End-to-end tests of `umbra plot`.
