//! `umbra`: half-toned pictures of convex polyhedra under a parallel light,
//! for line printers and pen plotters.

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

mod alloc;
mod chart;
mod common;
mod emulate;
mod listen;
mod live;
mod live_page;
mod output;
mod playback;
mod plot;
mod png;
mod preview;
mod print;
mod scene_cmd;
mod send;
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
    /// Draw what a device would make of a file: an ASA printout or an HPGL plot, as PNG; --listen: a virtual plotter on a serial line.
    Emulate(emulate::EmulateArgs),
    /// Send an HP-GL file to a plotter on a serial line, with its flow control.
    Send(send::SendArgs),
    /// An HTML preview: the plot SVG (layers, pen-up travel) beside the printed page; --serve for a live one.
    Preview(preview::PreviewArgs),
}

impl Command {
    /// The files the command reads (as named on the command line) and
    /// the file it writes, if any.
    fn files(&self) -> (Option<&Path>, Option<&Path>) {
        match self {
            Command::Check(a) => (a.scene.as_deref(), None),
            Command::Scene(a) => (a.scene.as_deref(), a.output.as_deref()),
            Command::Print(a) => (a.scene.as_deref(), a.output.as_deref()),
            Command::Plot(a) => (a.scene.as_deref(), a.output.as_deref()),
            Command::Emulate(a) => (a.file.as_deref(), Some(&a.output)),
            Command::Send(a) => (Some(&a.file), None),
            Command::Preview(a) if a.serve => (a.scene.as_deref(), None),
            Command::Preview(a) => (a.scene.as_deref(), Some(&a.output)),
            Command::Chart(a) => (None, Some(&a.output)),
        }
    }
}

/// The command line, with what `-o FILE` does in the `--help` of every
/// command that has one.
fn command() -> clap::Command {
    Cli::command().mut_subcommands(|sub| {
        if sub.get_arguments().any(|a| a.get_id() == "output") {
            sub.after_long_help(output::OUTPUT_HELP)
        } else {
            sub
        }
    })
}

fn run(command: Command) -> anyhow::Result<()> {
    // Refuse an output that is the named input before any work; the
    // files a scene includes are checked when it has been read.
    let (input, out) = command.files();
    if let Some(input) = input {
        output::note_input(input);
    }
    if let Some(out) = out {
        output::refuse_input(out)?;
    }
    match command {
        Command::Check(a) => scene_cmd::check(a),
        Command::Scene(a) => scene_cmd::scene(a),
        Command::Print(a) => print::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Emulate(a) => emulate::run(a),
        Command::Send(a) => send::run(a),
        Command::Preview(a) => preview::run(a),
        Command::Chart(a) => chart::run(a),
    }
}

/// The message of a panic of `print!`/`println!` (`eprint!`/`eprintln!`)
/// on a failed write to standard output (error): std's
/// `failed printing to stdout: ERROR`. Such a panic is a write error, not
/// a bug: [`main`] reports it like any other.
fn print_failure(message: &str) -> Option<(&str, &str)> {
    let rest = message.strip_prefix("failed printing to ")?;
    let (stream, error) = rest.split_once(": ")?;
    matches!(stream, "stdout" | "stderr").then_some((stream, error))
}

/// The text of a panic payload (a `String` for formatted messages).
fn panic_message(payload: &(dyn std::any::Any + Send)) -> Option<&str> {
    payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
}

/// Whether an error chain ends in a closed pipe.
fn broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// The allocator: glibc's, its blocks of 2 MB or more advised for
/// transparent huge pages (`alloc.rs`).
#[global_allocator]
static GLOBAL: alloc::Alloc = alloc::Alloc;

/// Has glibc's allocator give freed memory at the top of its heaps back
/// to the system at once, but for a pad of [`TOP_PAD`] (`M_TRIM_THRESHOLD`
/// 0 and `M_TOP_PAD`; glibc's default keeps up to 128 kB, raised as far as
/// 64 MB by each large block freed, and every thread has heaps of its
/// own). A large scene's render frees big blocks as it goes (the light
/// pass's transient lists, the scan's second part copied after the first
/// in pieces), and the next ones touched fresh pages while the freed ones
/// were still counted: 40 k thin prisms under a grazing sun on two
/// threads, peak RSS 289 -> 239 MB; 100 k boxes 330 -> 306 MB
/// (docs/performance.md, "Memory"). Without the pad, though, every free at
/// the top gave its pages back and the next block took them again, each
/// page a fault: the pad cut a tenth to a quarter of the faults and 6-12 %
/// of the CPU time of the 100 k scale scenes, for 10-30 MB more peak RSS
/// (docs/performance.md, "Sixteenth session"). Each is left as it is when
/// the user set it (`MALLOC_TRIM_THRESHOLD_`, `MALLOC_TOP_PAD_`,
/// `GLIBC_TUNABLES`).
fn return_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        let tunables = std::env::var("GLIBC_TUNABLES").unwrap_or_default();
        let set_by_user = |var: &str, tunable: &str| {
            std::env::var_os(var).is_some() || tunables.contains(tunable)
        };
        // SAFETY: mallopt only sets a parameter of the allocator, before
        // any thread is started.
        unsafe {
            if !set_by_user("MALLOC_TRIM_THRESHOLD_", "trim_threshold") {
                libc::mallopt(libc::M_TRIM_THRESHOLD, 0);
            }
            if !set_by_user("MALLOC_TOP_PAD_", "top_pad") {
                libc::mallopt(libc::M_TOP_PAD, TOP_PAD);
            }
        }
    }
}

/// The free memory glibc keeps at the top of each heap (see
/// [`return_freed_memory`]): 12 MB kept 1 M boxes within 1 KB a box of
/// peak RSS (970 MB; 16 MB took 976 MB, 32 MB 988 MB); with the compact
/// model, 852 MB (32 MB: 914 MB, and no clear gain in time:
/// docs/performance.md, "Nineteenth session").
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const TOP_PAD: libc::c_int = 12 << 20;

fn main() -> ExitCode {
    return_freed_memory();
    // A failed write of `println!` and the like panics inside std; say so
    // as an error (below), without the panic message and backtrace. Every
    // other panic keeps the default report.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if panic_message(info.payload())
            .and_then(print_failure)
            .is_none()
        {
            default_hook(info);
        }
    }));
    let cli = match command()
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m))
    {
        Ok(c) => c,
        Err(e) => {
            let printed = e.print();
            if let Err(w) = printed {
                if w.kind() != std::io::ErrorKind::BrokenPipe {
                    let _ = writeln!(std::io::stderr(), "umbra: cannot write the help: {w}");
                    return ExitCode::FAILURE;
                }
            }
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = match std::panic::catch_unwind(|| run(cli.command)) {
        Ok(r) => r,
        Err(payload) => {
            match panic_message(payload.as_ref()).and_then(print_failure) {
                // A closed pipe downstream (`umbra check | head -1`), EPIPE
                // as strerror spells it: quietly.
                Some((_, error)) if error.starts_with("Broken pipe") => return ExitCode::SUCCESS,
                Some(("stdout", error)) => {
                    Err(anyhow::anyhow!("cannot write to standard output: {error}"))
                }
                // Standard error failed: nothing can be said.
                Some(_) => return ExitCode::FAILURE,
                None => std::panic::resume_unwind(payload),
            }
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "umbra: {e:#}");
            ExitCode::FAILURE
        }
    }
}
