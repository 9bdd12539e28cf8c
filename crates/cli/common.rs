//! What every command shares: loading a scene (or the embedded default).
//! Writing output files: `output.rs`.

use anyhow::Result;
use halftone::{Model, ResolveOptions, Scene};
use std::path::Path;

/// The scene used when no SCENE is given: a picture of the paper's kind.
pub const DEFAULT_SCENE: &str = include_str!("../../fixtures/default.scene");

/// Parses the scene at `path` (`-`: standard input), or the embedded
/// default when `None`. Reading is bounded as `halftone::lang` says
/// (64 MiB of text, 2 M statements, includes spliced).
pub fn load_scene(path: Option<&Path>) -> Result<Scene> {
    let scene = match path {
        Some(p) => halftone::parse_file(p),
        None => halftone::parse_str(DEFAULT_SCENE, Path::new("<default>")),
    };
    scene.map_err(|e| anyhow::anyhow!("{e}"))
}

/// `--fit`, shared by the commands whose output depends on the camera
/// (`print`, `plot`, `preview`, `check`, `scene`).
#[derive(clap::Args, Clone, Copy, Debug, Default)]
pub struct FitArgs {
    /// Fit the camera: choose its field of view and look-at point so that
    /// the objects, their shadows on the ground and (on the plotter) the
    /// lines in space fill the device's frame with a margin of 4 % each
    /// side (as `camera { ... fit }`, without `look_at`). The eye stays
    /// where the scene's camera has it, or where the default camera would;
    /// docs/scene-language.md.
    #[arg(long)]
    pub fit: bool,
}

/// `--fit` for the preview, which its server reads again on every change
/// (through `preview::parse`): one process runs one command, so the flag
/// is process-wide, set once by `preview::run`.
static PREVIEW_FIT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Sets `--fit` for every scene the preview parses from now on.
pub fn set_preview_fit(fit: FitArgs) {
    PREVIEW_FIT.store(fit.fit, std::sync::atomic::Ordering::Relaxed);
}

/// The preview's `--fit` (see [`set_preview_fit`]).
pub fn preview_fit() -> FitArgs {
    FitArgs {
        fit: PREVIEW_FIT.load(std::sync::atomic::Ordering::Relaxed),
    }
}

/// `scene` with `--fit` applied when asked ([`halftone::resolve::fit_camera`]).
pub fn apply_fit(mut scene: Scene, fit: FitArgs) -> Result<Scene> {
    if fit.fit {
        halftone::resolve::fit_camera(&mut scene).map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(scene)
}

/// Parses and resolves, with `--fit` applied when asked; what resolution
/// changed that the scene may not have meant (figures cut to their faces)
/// is printed to standard error as warnings, located.
pub fn load_model(path: Option<&Path>, options: &ResolveOptions, fit: FitArgs) -> Result<Model> {
    let scene = apply_fit(load_scene(path)?, fit)?;
    // The scene's files are inputs: `-o` may not name one of them.
    crate::output::note_scene(&scene);
    let resolved = halftone::resolve_with_warnings(&scene, options).map_err(|e| {
        let name = match path {
            None => "<default>".to_string(),
            Some(p) if p == Path::new(halftone::lang::STDIN) => halftone::lang::STDIN_NAME.into(),
            Some(p) => p.display().to_string(),
        };
        if e.location.is_some() {
            anyhow::anyhow!("{e}")
        } else {
            anyhow::anyhow!("{name}: {e}")
        }
    });
    let (model, warnings) = resolved?;
    for w in &warnings {
        eprintln!("umbra: {w}");
    }
    Ok(model)
}

/// Whether standard output is a terminal.
pub fn stdout_is_terminal() -> bool {
    use std::io::IsTerminal;
    std::io::stdout().is_terminal()
}

/// The width of the terminal on standard output, in columns: the `COLUMNS`
/// environment variable when it is a positive number (as `ls` takes it),
/// else the terminal's window size (`TIOCGWINSZ`), else `None`.
pub fn terminal_columns() -> Option<u64> {
    columns_from_env(std::env::var_os("COLUMNS").as_deref()).or_else(window_columns)
}

/// A positive `COLUMNS` value.
fn columns_from_env(value: Option<&std::ffi::OsStr>) -> Option<u64> {
    value?
        .to_str()?
        .trim()
        .parse::<u64>()
        .ok()
        .filter(|&c| c > 0)
}

#[cfg(unix)]
fn window_columns() -> Option<u64> {
    let mut size = libc::winsize {
        ws_row: 0,
        ws_col: 0,
        ws_xpixel: 0,
        ws_ypixel: 0,
    };
    // SAFETY: TIOCGWINSZ writes one `winsize` through the pointer, which
    // points to a live, writable `winsize` for the whole call; on a file
    // that is not a terminal it fails with ENOTTY and writes nothing.
    let r = unsafe { libc::ioctl(libc::STDOUT_FILENO, libc::TIOCGWINSZ, &mut size) };
    (r == 0 && size.ws_col > 0).then_some(u64::from(size.ws_col))
}

#[cfg(not(unix))]
fn window_columns() -> Option<u64> {
    None
}

/// Lets a one-shot command's big values (the model, the picture) go
/// without freeing them: the process exits right after, and the operating
/// system takes its memory back at once, where freeing a million boxes'
/// model piece by piece took 1.2-1.45 s (issue 13). Only for the
/// commands that end the process (`print`, `plot`, `check`, `scene`),
/// never in the server.
pub fn leak_at_exit<T>(value: T) {
    std::mem::forget(value);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::OsStr;

    #[test]
    fn columns_from_the_environment() {
        assert_eq!(columns_from_env(Some(OsStr::new("80"))), Some(80));
        assert_eq!(columns_from_env(Some(OsStr::new(" 132 "))), Some(132));
        for bad in ["0", "-3", "wide", ""] {
            assert_eq!(columns_from_env(Some(OsStr::new(bad))), None, "{bad:?}");
        }
        assert_eq!(columns_from_env(None), None);
    }
}
