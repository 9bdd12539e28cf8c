//! `umbra emulate FILE -o page.png`: an ASA printout or an HPGL plot drawn
//! as the device would draw it.

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Input {
    /// ASA carriage-control text (a line-printer file).
    Asa,
    /// HP-GL plot file.
    Hpgl,
}

#[derive(Args, Debug)]
pub struct EmulateArgs {
    /// The file to draw (ASA text or HPGL).
    pub file: PathBuf,
    /// The PNG to write.
    #[arg(short, long)]
    pub output: PathBuf,
    /// What the file is (default: by extension, .hpgl/.plt/.hpg are HPGL, else by content).
    #[arg(long, value_enum)]
    pub input: Option<Input>,
    /// Resolution of the picture, dots per inch.
    #[arg(long, default_value_t = 100.0)]
    pub dpi: f64,
    /// Printer: draw greenbar paper.
    #[arg(long)]
    pub greenbar: bool,
    /// Printer: characters per inch.
    #[arg(long, default_value_t = 10.0)]
    pub cpi: f64,
    /// Printer: lines per inch (6 or 8).
    #[arg(long, default_value_t = 6.0)]
    pub lpi: f64,
    /// Plotter: pen width in mm.
    #[arg(long, default_value_t = 0.3)]
    pub pen_width: f64,
    /// Plotter: pen colours, comma-separated, pen 1 first (CSS names or #rrggbb).
    #[arg(long, default_value = "black")]
    pub pens: String,
    /// Plotter: the page is this device's paper (default 7475a-a4).
    #[arg(long)]
    pub device: Option<String>,
    /// Plotter: the page is the drawing's bounding box with a 5 mm margin.
    #[arg(long)]
    pub fit: bool,
}

pub fn run(args: EmulateArgs) -> Result<()> {
    let input = match args.input {
        Some(i) => i,
        None => detect(&args.file)?,
    };
    match input {
        Input::Asa => crate::print::emulate(&args),
        Input::Hpgl => crate::plot::emulate(&args),
    }
}

fn detect(path: &std::path::Path) -> Result<Input> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    if let Some(e) = ext.as_deref() {
        if matches!(e, "hpgl" | "hpg" | "plt" | "hgl") {
            return Ok(Input::Hpgl);
        }
        if matches!(e, "txt" | "asa" | "lst" | "prn") {
            return Ok(Input::Asa);
        }
    }
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(64)]).to_ascii_uppercase();
    let head = head.trim_start();
    Ok(
        if head.starts_with("IN")
            || head.starts_with("PU")
            || head.starts_with("SP")
            || head.starts_with("DF")
        {
            Input::Hpgl
        } else {
            Input::Asa
        },
    )
}
