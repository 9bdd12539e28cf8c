//! Resolution: a parsed [`Scene`] to a validated [`Model`].
//! SCAFFOLD: being written now; the signatures below are the contract.

use crate::error::{Error, ErrorKind, Result};
use crate::model::Model;
use crate::scene::Scene;
use crate::view::Frame;

/// What resolution needs to know of the device: `detail auto` picks facet
/// counts from the primitive's projected size on this frame and the tone
/// count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResolveOptions {
    pub frame: Frame,
    pub tones: u32,
}

impl Default for ResolveOptions {
    fn default() -> Self {
        ResolveOptions { frame: Frame::PRINTER, tones: 20 }
    }
}

/// Resolves a scene: primitives to convex polyhedra, transforms and
/// generators expanded, everything validated.
pub fn resolve(_scene: &Scene, _options: &ResolveOptions) -> Result<Model> {
    Err(Error::new(ErrorKind::Syntax, "resolution is not wired in yet"))
}
