//! End-to-end tests of `umbra print`.
