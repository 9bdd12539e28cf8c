//! `umbra print` (owned by the line printer work, issue 4).

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct PrintArgs {
    /// The scene file (default: the embedded default scene).
    pub scene: Option<PathBuf>,
}

pub fn run(_args: PrintArgs) -> Result<()> {
    anyhow::bail!("umbra print is not wired in yet")
}

/// Emulates an ASA printout file (called by `umbra emulate`).
pub fn emulate(_args: &crate::emulate::EmulateArgs) -> Result<()> {
    anyhow::bail!("the printout emulator is not wired in yet")
}
