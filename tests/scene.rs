//! End-to-end tests of `umbra scene`.
