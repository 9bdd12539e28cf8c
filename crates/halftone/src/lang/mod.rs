//! The scene language (nom). See `docs/scene-language.md`.
//! SCAFFOLD: being written now; the signatures below are the contract.

use crate::error::{Error, ErrorKind, Result};
use crate::scene::Scene;
use std::path::Path;

/// Parses a scene file, with its includes (resolved relative to the
/// including file's folder).
pub fn parse_file(path: &Path) -> Result<Scene> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::new(ErrorKind::Io, format!("cannot read {}: {e}", path.display())))?;
    parse_str(&text, path)
}

/// Parses scene text that came from `file` (used in error locations and to
/// resolve includes; for text that is not in a file pass e.g. `<default>`,
/// and includes resolve against the current folder).
pub fn parse_str(_text: &str, _file: &Path) -> Result<Scene> {
    Err(Error::new(ErrorKind::Syntax, "the scene language is not wired in yet"))
}
