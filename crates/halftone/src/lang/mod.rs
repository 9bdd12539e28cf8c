//! The scene language: text to [`Scene`]. The language is described, with an
//! example per construct, in `docs/scene-language.md`.
//!
//! ```
//! use halftone::lang::parse_str;
//! use std::path::Path;
//!
//! let scene = parse_str("box \"crate\" { size 2 at 0 0 0 }", Path::new("<string>")).unwrap();
//! assert_eq!(scene.objects[0].name.as_deref(), Some("crate"));
//! ```
//!
//! # How it is built
//!
//! - `lex` (nom): blanks, comments and tokens; the grammar peeks one
//!   token at a time and commits, so every failure is reported at the token
//!   where it happened, naming what was expected and what was found.
//! - `grammar`: one source text to a list of statements, every value checked
//!   where its location is known (finite, in range, integer where an integer
//!   is required, sizes bounded before allocation).
//! - this module: reading files, splicing includes (relative to the
//!   including file's folder, cycles and depth checked), and checking
//!   statements against each other (one camera, light and ground; no
//!   redefinitions).
//! - [`to_text`]: the inverse, a [`Scene`] written back in the language.
//!
//! # Errors
//!
//! Every error carries the file, the 1-based line and column (in
//! characters) of the offending token, and that source line as the snippet.
//! No input makes the parser panic: invalid UTF-8, empty files, deep
//! nesting ([`MAX_NESTING`]) and include chains ([`MAX_INCLUDE_DEPTH`]) all
//! give errors.

mod grammar;
mod lex;
mod print;
mod source;

pub use grammar::{MAX_COUNT, MAX_LIST, MAX_NESTING, MAX_SIDES};
pub use print::to_text;

use crate::error::{Error, ErrorKind, Result};
use crate::scene::{Location, Scene};
use grammar::Stmt;
use source::Source;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Includes nest at most this deep.
pub const MAX_INCLUDE_DEPTH: usize = 32;

/// Parses a scene file, with its includes (resolved relative to the
/// including file's folder).
pub fn parse_file(path: &Path) -> Result<Scene> {
    let bytes = std::fs::read(path).map_err(|e| {
        Error::new(
            ErrorKind::Io,
            format!("cannot read {}: {e}", path.display()),
        )
    })?;
    let mut loader = Loader::default();
    loader.push(path);
    loader.file(&bytes, path)?;
    Ok(loader.scene)
}

/// Parses a scene file like [`parse_file`], and also returns every file
/// the parse read or tried to read: `path` first, then its includes in the
/// order they were met (an include that could not be read is listed too,
/// so a watcher notices when it appears). On an error the list holds the
/// files up to the failure. Used by `umbra preview --serve` to know which
/// files to watch.
pub fn parse_file_with_sources(path: &Path) -> (Result<Scene>, Vec<PathBuf>) {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => {
            let error = Error::new(
                ErrorKind::Io,
                format!("cannot read {}: {e}", path.display()),
            );
            return (Err(error), vec![path.to_path_buf()]);
        }
    };
    let mut loader = Loader::default();
    loader.sources.push(path.to_path_buf());
    loader.push(path);
    let result = loader.file(&bytes, path);
    let sources = std::mem::take(&mut loader.sources);
    (result.map(|()| loader.scene), sources)
}

/// Parses scene text that came from `file` (used in error locations and to
/// resolve includes; for text that is not in a file pass e.g. `<default>`,
/// and includes resolve against the current folder).
pub fn parse_str(text: &str, file: &Path) -> Result<Scene> {
    let mut loader = Loader::default();
    loader.push(file);
    loader.text(text, file)?;
    Ok(loader.scene)
}

/// Whether `file` names no file but a source such as `<default>` or
/// `<string>`.
fn is_pseudo_file(file: &Path) -> bool {
    let s = file.to_string_lossy();
    s.starts_with('<') && s.ends_with('>')
}

/// The folder includes of `file` are relative to.
fn include_base(file: &Path) -> PathBuf {
    if is_pseudo_file(file) {
        PathBuf::new()
    } else {
        file.parent().map(Path::to_path_buf).unwrap_or_default()
    }
}

/// Builds one [`Scene`] from a file and its includes.
#[derive(Default)]
struct Loader {
    scene: Scene,
    /// The files being read, outermost first: (identity for cycle checks,
    /// name as shown).
    stack: Vec<(PathBuf, PathBuf)>,
    camera_at: Option<Location>,
    light_at: Option<Location>,
    ground_at: Option<Location>,
    default_k_at: Option<Location>,
    default_detail_at: Option<Location>,
    defined: HashMap<String, Location>,
    /// Every file read or tried, in order (see [`parse_file_with_sources`]).
    sources: Vec<PathBuf>,
}

impl Loader {
    fn identity(file: &Path) -> PathBuf {
        if is_pseudo_file(file) {
            return file.to_path_buf();
        }
        std::fs::canonicalize(file).unwrap_or_else(|_| file.to_path_buf())
    }

    fn push(&mut self, file: &Path) {
        self.stack
            .push((Loader::identity(file), file.to_path_buf()));
    }

    /// Parses the bytes of a file (already on the stack).
    fn file(&mut self, bytes: &[u8], file: &Path) -> Result<()> {
        let text = match std::str::from_utf8(bytes) {
            Ok(t) => t,
            Err(e) => {
                let valid = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or("");
                let src = Source::new(valid, Arc::new(file.to_path_buf()));
                return Err(src.error_at(
                    "",
                    ErrorKind::Syntax,
                    format!(
                        "the file is not valid UTF-8 (byte 0x{:02x} at offset {})",
                        bytes[e.valid_up_to()],
                        e.valid_up_to()
                    ),
                ));
            }
        };
        self.text(text, file)
    }

    /// Parses one source text and adds its statements.
    fn text(&mut self, text: &str, file: &Path) -> Result<()> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let src = Source::new(text, Arc::new(file.to_path_buf()));
        let statements = grammar::statements(&src)?;
        for s in statements {
            self.statement(&src, s)?;
        }
        Ok(())
    }

    /// An error when something that a scene has once comes twice:
    /// `duplicate` says what, given where the first one is.
    fn once(
        src: &Source<'_>,
        first: &mut Option<Location>,
        duplicate: impl FnOnce(&Location) -> String,
        at: &Location,
    ) -> Result<()> {
        if let Some(f) = first {
            return Err(src.error_at_location(at.clone(), ErrorKind::Syntax, duplicate(f)));
        }
        *first = Some(at.clone());
        Ok(())
    }

    fn statement(&mut self, src: &Source<'_>, s: Stmt) -> Result<()> {
        let statement = |what: &str, f: &Location| {
            format!("duplicate `{what}`: a scene has one, and the first is at {f}")
        };
        let default =
            |what: &str, f: &Location| format!("the default `{what}` is already set at {f}");
        match s {
            Stmt::Include { path, at } => self.include(src, &path, at)?,
            Stmt::Camera(c) => {
                Loader::once(src, &mut self.camera_at, |f| statement("camera", f), &c.at)?;
                self.scene.camera = Some(c);
            }
            Stmt::Light(l) => {
                Loader::once(src, &mut self.light_at, |f| statement("light", f), &l.at)?;
                self.scene.light = Some(l);
            }
            Stmt::Ground(g) => {
                Loader::once(src, &mut self.ground_at, |f| statement("ground", f), &g.at)?;
                self.scene.ground = Some(g);
            }
            Stmt::Default { k, detail } => {
                if let Some((k, at)) = k {
                    Loader::once(src, &mut self.default_k_at, |f| default("k", f), &at)?;
                    self.scene.defaults.k = Some(k);
                }
                if let Some((d, at)) = detail {
                    let first = &mut self.default_detail_at;
                    Loader::once(src, first, |f| default("detail", f), &at)?;
                    self.scene.defaults.detail = Some(d);
                }
            }
            Stmt::Define(d) => {
                if let Some(first) = self.defined.get(&d.name) {
                    return Err(src.error_at_location(
                        d.at.clone(),
                        ErrorKind::Syntax,
                        format!("`{}` is already defined at {first}", d.name),
                    ));
                }
                self.defined.insert(d.name.clone(), d.at.clone());
                self.scene.definitions.push(d);
            }
            Stmt::Line(l) => self.scene.lines.push(l),
            Stmt::Object(o) => self.scene.objects.push(o),
        }
        Ok(())
    }

    fn include(&mut self, src: &Source<'_>, path: &str, at: Location) -> Result<()> {
        let error = |kind, message: String| src.error_at_location(at.clone(), kind, message);
        let target = include_base(&src.file).join(path);
        if self.stack.len() > MAX_INCLUDE_DEPTH {
            return Err(error(
                ErrorKind::TooLarge,
                format!("includes are nested more than {MAX_INCLUDE_DEPTH} deep"),
            ));
        }
        let identity = Loader::identity(&target);
        if self.stack.iter().any(|(id, _)| *id == identity) {
            let chain: Vec<String> = self
                .stack
                .iter()
                .map(|(_, shown)| shown.display().to_string())
                .chain(std::iter::once(target.display().to_string()))
                .collect();
            return Err(error(
                ErrorKind::IncludeCycle,
                format!("include cycle: {}", chain.join(" -> ")),
            ));
        }
        if !self.sources.contains(&target) {
            self.sources.push(target.clone());
        }
        let bytes = std::fs::read(&target).map_err(|e| {
            error(
                ErrorKind::Io,
                format!("cannot read included file {}: {e}", target.display()),
            )
        })?;
        self.stack.push((identity, target.clone()));
        self.file(&bytes, &target)?;
        self.stack.pop();
        Ok(())
    }
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod sources_tests {
    use super::*;

    fn fixture(rel: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures")
            .join(rel)
    }

    #[test]
    fn sources_list_the_file_and_its_includes_in_order() {
        let path = fixture("lang/includes.scene");
        let (scene, sources) = parse_file_with_sources(&path);
        assert_eq!(scene.unwrap(), parse_file(&path).unwrap());
        let names: Vec<String> = sources
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(
            names,
            ["includes.scene", "setting.inc", "row.inc", "pillar.inc"]
        );
    }

    #[test]
    fn sources_include_a_missing_include_and_survive_errors() {
        let dir = std::env::temp_dir().join(format!("umbra-sources-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let main = dir.join("main.scene");
        std::fs::write(&main, "include \"missing.inc\"\n").unwrap();
        let (scene, sources) = parse_file_with_sources(&main);
        assert_eq!(scene.unwrap_err().kind, ErrorKind::Io);
        assert_eq!(sources, [main.clone(), dir.join("missing.inc")]);
        let (scene, sources) = parse_file_with_sources(&dir.join("absent.scene"));
        assert!(scene.is_err());
        assert_eq!(sources, [dir.join("absent.scene")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
