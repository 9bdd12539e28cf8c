//! The bodies of umbra's fuzz targets ([`targets`]) and the checks they
//! assert ([`check`], the stability suite's, shared by `#[path]`).

#![forbid(unsafe_code)]

#[path = "../../tests/stability/check.rs"]
pub mod check;
pub mod targets;
