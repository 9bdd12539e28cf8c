//! `umbra plot` (owned by the plotter work, issue 5).

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// The scene file (default: the embedded default scene).
    pub scene: Option<PathBuf>,
}

pub fn run(_args: PlotArgs) -> Result<()> {
    anyhow::bail!("umbra plot is not wired in yet")
}

/// Emulates an HPGL file (called by `umbra emulate`).
pub fn emulate(_args: &crate::emulate::EmulateArgs) -> Result<()> {
    anyhow::bail!("the plot emulator is not wired in yet")
}
