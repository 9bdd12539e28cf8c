//! `umbra`: half-toned pictures of convex polyhedra under a parallel light,
//! for line printers and pen plotters.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod chart;
mod common;
mod emulate;
mod plot;
mod preview;
mod print;
mod scene_cmd;
mod serve;

#[derive(Parser, Debug)]
#[command(
    name = "umbra",
    version,
    about = "Half-tone pictures of convex polyhedra for line printers and pen plotters (Nishita & Nakamae 1974)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Validate a scene and print the Table 1 columns: polyhedra, vertices, planes.
    Check(scene_cmd::CheckArgs),
    /// Print the resolved scene (as the algorithm sees it).
    Scene(scene_cmd::SceneArgs),
    /// Render for the line printer: ASA text, overstrike, ASCII, PGM or PNG.
    Print(print::PrintArgs),
    /// Render for the pen plotter: HPGL or SVG.
    Plot(plot::PlotArgs),
    /// Chart speed against accuracy: every method and setting, timed and scored.
    Chart(chart::ChartArgs),
    /// Draw what a device would make of a file: an ASA printout or an HPGL plot, as PNG.
    Emulate(emulate::EmulateArgs),
    /// An HTML preview: the plot SVG (layers, pen-up travel) beside the printed page; --serve for a live one.
    Preview(preview::PreviewArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = match cli.command {
        Command::Check(a) => scene_cmd::check(a),
        Command::Scene(a) => scene_cmd::scene(a),
        Command::Print(a) => print::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Emulate(a) => emulate::run(a),
        Command::Preview(a) => preview::run(a),
        Command::Chart(a) => chart::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("umbra: {e:#}");
            ExitCode::FAILURE
        }
    }
}
