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
//! - `read`: reading a source, bounded (regular files and pipes for the
//!   scene, regular files only for includes, never waiting on a FIFO).
//! - this module: splicing includes (relative to the including file's
//!   folder, cycles and depth checked), and checking statements against
//!   each other (one camera, light and ground; no redefinitions).
//! - [`to_text`]: the inverse, a [`Scene`] written back in the language.
//!
//! # Limits
//!
//! Input is bounded before it can grow: a scene is at most
//! [`MAX_SCENE_BYTES`] (64 MiB) of text and [`MAX_STATEMENTS`] (2,000,000)
//! statements, both counted with its includes spliced in (a file included
//! ten times counts ten times; `include` and `line` statements count like
//! any other). Splicing is done in two passes: the first reads and parses
//! each distinct file once and counts what every include expands to, so an
//! include that would cross a limit is refused at that `include` before
//! anything is spliced (nine files of ten `include`s each, 10^9 statements
//! from 2 KB, are refused at once). The other limits of the language are
//! [`MAX_INCLUDE_DEPTH`], [`MAX_NESTING`], [`MAX_COUNT`], [`MAX_SIDES`],
//! [`MAX_LIST`], [`MAX_NAME`] and [`MAX_PATH`]; resolution has its own
//! (`resolve::expand`).
//!
//! # Errors
//!
//! Every error carries the file, the 1-based line and column (in
//! characters) of the offending token, and that source line as the snippet.
//! No input makes the parser panic: invalid UTF-8, empty files, deep
//! nesting ([`MAX_NESTING`]), include chains ([`MAX_INCLUDE_DEPTH`]),
//! devices, FIFOs and oversized files all give errors. The parsed
//! [`Scene`] keeps its source texts ([`Scene::sources`]) so that errors
//! found later, in resolution, show their source line too.

mod figure;
mod grammar;
mod lex;
mod print;
mod read;
mod source;

pub use grammar::{MAX_COUNT, MAX_LIST, MAX_NAME, MAX_NESTING, MAX_PATH, MAX_SIDES};
pub use print::to_text;

use crate::error::{Error, ErrorKind, Result};
use crate::scene::{Location, Scene};
use grammar::Stmt;
use read::Refusal;
use source::Source;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Includes nest at most this deep.
pub const MAX_INCLUDE_DEPTH: usize = 32;
/// The most text a scene may have, in bytes, its includes spliced in
/// (each counted every time it is included): 64 MiB. Also the most that is
/// read of any one source.
pub const MAX_SCENE_BYTES: u64 = 64 << 20;
/// The most statements a scene may have, its includes spliced in (`include`
/// and `line` statements count too).
pub const MAX_STATEMENTS: u64 = 2_000_000;

/// The path that names standard input in [`parse_file`]; errors call it
/// [`STDIN_NAME`].
pub const STDIN: &str = "-";
/// How standard input is named in error locations. Its includes are
/// relative to the current folder.
pub const STDIN_NAME: &str = "<stdin>";

/// The limits a load checks (the constants, or small ones in tests).
#[derive(Clone, Copy, Debug)]
struct Limits {
    bytes: u64,
    statements: u64,
}

const LIMITS: Limits = Limits {
    bytes: MAX_SCENE_BYTES,
    statements: MAX_STATEMENTS,
};

/// Parses a scene file, with its includes (resolved relative to the
/// including file's folder). `-` ([`STDIN`]) reads standard input. The
/// file may be a regular file or a pipe; includes must be regular files.
/// Everything is bounded as the module docs say.
pub fn parse_file(path: &Path) -> Result<Scene> {
    parse_file_with_sources(path).0
}

/// Parses a scene file like [`parse_file`], and also returns every file
/// the parse read or tried to read: `path` first, then its includes in the
/// order they were met (an include that could not be read is listed too,
/// so a watcher notices when it appears). On an error the list holds the
/// files up to the failure. Used by `umbra preview --serve` to know which
/// files to watch.
pub fn parse_file_with_sources(path: &Path) -> (Result<Scene>, Vec<PathBuf>) {
    parse_file_limited(path, LIMITS)
}

fn parse_file_limited(path: &Path, limits: Limits) -> (Result<Scene>, Vec<PathBuf>) {
    let mut loader = Loader::new(limits);
    loader.sources.push(path.to_path_buf());
    let result = loader.main(path);
    let sources = std::mem::take(&mut loader.sources);
    (result.map(|()| loader.scene), sources)
}

/// Parses scene text that came from `file` (used in error locations and to
/// resolve includes; for text that is not in a file pass e.g. `<default>`,
/// and includes resolve against the current folder).
pub fn parse_str(text: &str, file: &Path) -> Result<Scene> {
    parse_str_limited(text, file, LIMITS)
}

fn parse_str_limited(text: &str, file: &Path, limits: Limits) -> Result<Scene> {
    let mut loader = Loader::new(limits);
    if text.len() as u64 > limits.bytes {
        return Err(Error::new(
            ErrorKind::TooLarge,
            format!(
                "{}: the scene text is larger than {}, the limit",
                file.display(),
                read::bytes(limits.bytes)
            ),
        ));
    }
    let text: Arc<str> = text.strip_prefix('\u{feff}').unwrap_or(text).into();
    loader.root(file, text)?;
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

/// What a source text expands to with its includes spliced in.
#[derive(Clone, Copy, Debug, Default)]
struct Counts {
    statements: u64,
    bytes: u64,
    objects: u64,
    lines: u64,
}

impl Counts {
    fn add(&mut self, other: Counts) {
        self.statements = self.statements.saturating_add(other.statements);
        self.bytes = self.bytes.saturating_add(other.bytes);
        self.objects = self.objects.saturating_add(other.objects);
        self.lines = self.lines.saturating_add(other.lines);
    }
}

/// Up to this many bytes of text in all, [`Loader::count`] keeps files'
/// statements for [`Loader::splice`] (each such file is parsed once, not
/// twice: 0.5 M instructions of fig7e's 1.2 M of parsing). Past it files
/// are parsed again, as they come: kept statements take some ten times
/// their text, and a scene may have 64 MiB of text in many small files.
const KEEP_STATEMENTS: usize = 256 * 1024;

/// Builds one [`Scene`] from a file and its includes, in two passes (see
/// the module docs): [`Loader::count`], then [`Loader::splice`].
struct Loader {
    limits: Limits,
    scene: Scene,
    /// The files being read, outermost first: (identity for cycle checks,
    /// name as shown).
    stack: Vec<(PathBuf, PathBuf)>,
    /// The text of every distinct file read, by identity.
    texts: HashMap<PathBuf, Arc<str>>,
    /// Bytes read so far (each distinct file once).
    read: u64,
    /// What each file expands to, by the name it was included as.
    counted: HashMap<PathBuf, Counts>,
    /// The statements the first pass parsed from files, by the same
    /// name, for the second pass's first splice of each; and how many
    /// bytes of text more may be kept so ([`KEEP_STATEMENTS`] in all).
    parsed: HashMap<PathBuf, Vec<Stmt>>,
    keep_budget: usize,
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
    fn new(limits: Limits) -> Loader {
        Loader {
            limits,
            scene: Scene::default(),
            stack: Vec::new(),
            texts: HashMap::new(),
            read: 0,
            counted: HashMap::new(),
            parsed: HashMap::new(),
            keep_budget: KEEP_STATEMENTS,
            camera_at: None,
            light_at: None,
            ground_at: None,
            default_k_at: None,
            default_detail_at: None,
            defined: HashMap::new(),
            sources: Vec::new(),
        }
    }

    fn identity(file: &Path) -> PathBuf {
        if is_pseudo_file(file) {
            return file.to_path_buf();
        }
        std::fs::canonicalize(file).unwrap_or_else(|_| file.to_path_buf())
    }

    /// Reads and loads the scene file `path` (or standard input for `-`).
    fn main(&mut self, path: &Path) -> Result<()> {
        let stdin = path == Path::new(STDIN);
        let (shown, bytes) = if stdin {
            (
                Path::new(STDIN_NAME),
                read::standard_input(self.limits.bytes),
            )
        } else {
            (path, read::scene_file(path, self.limits.bytes))
        };
        let bytes = bytes.map_err(|r| {
            let name = if stdin {
                "standard input"
            } else {
                &*path.to_string_lossy()
            };
            let kind = match r {
                Refusal::TooLarge(_) => ErrorKind::TooLarge,
                _ => ErrorKind::Io,
            };
            Error::new(kind, format!("cannot read {name}: {r}"))
        })?;
        let text = text_of(bytes, shown)?;
        self.root(shown, text)
    }

    /// Loads the outermost text: counts it with its includes, then splices.
    fn root(&mut self, file: &Path, text: Arc<str>) -> Result<()> {
        let identity = Loader::identity(file);
        self.read = text.len() as u64;
        self.texts.insert(identity.clone(), text.clone());
        self.stack.push((identity, file.to_path_buf()));
        let counts = self.count(file, &text)?;
        let objects = usize::try_from(counts.objects).unwrap_or(0);
        let lines = usize::try_from(counts.lines).unwrap_or(0);
        self.scene.objects.reserve_exact(objects);
        self.scene.lines.reserve_exact(lines);
        self.splice(file, &text)
    }

    /// The first pass over one text (already on the stack): parses it,
    /// counts its statements and bytes with every include expanded (each
    /// distinct included file read and counted once), and refuses the
    /// statement at which a limit is crossed.
    fn count(&mut self, file: &Path, text: &Arc<str>) -> Result<Counts> {
        let src = Source::new(text, Arc::new(file.to_path_buf()));
        let limits = self.limits;
        let mut c = Counts {
            bytes: text.len() as u64,
            ..Counts::default()
        };
        // The statements are kept for the second pass (which would parse
        // the text again) while the budget lasts.
        let keep = text.len() <= self.keep_budget;
        if keep {
            self.keep_budget -= text.len();
        }
        let mut kept = Vec::new();
        grammar::statements(&src, |stmt, start| {
            c.statements += 1;
            match &stmt {
                Stmt::Include { path, at } => {
                    let inner = self.count_include(&src, path, at)?;
                    c.add(inner);
                    if c.bytes > limits.bytes {
                        return Err(src.error_at_location(
                            at.clone(),
                            ErrorKind::TooLarge,
                            format!(
                                "with this include the scene has more than {} of text (includes count every time they are included)",
                                read::bytes(limits.bytes)
                            ),
                        ));
                    }
                    if c.statements > limits.statements {
                        return Err(src.error_at_location(
                            at.clone(),
                            ErrorKind::TooLarge,
                            format!(
                                "with this include the scene has more than {} statements (includes count every time they are included)",
                                limits.statements
                            ),
                        ));
                    }
                }
                Stmt::Object(_) => c.objects += 1,
                Stmt::Line(_) => c.lines += 1,
                _ => {}
            }
            if c.statements > limits.statements {
                return Err(src.error_at(
                    start,
                    ErrorKind::TooLarge,
                    format!(
                        "the scene has more than {} statements, the limit",
                        limits.statements
                    ),
                ));
            }
            if keep {
                kept.push(stmt);
            }
            Ok(())
        })?;
        if keep {
            self.parsed.insert(file.to_path_buf(), kept);
        }
        Ok(c)
    }

    /// Where an include in `src` leads: its path as shown, and its identity.
    /// Refuses includes nested too deep and include cycles.
    fn target(&self, src: &Source<'_>, path: &str, at: &Location) -> Result<(PathBuf, PathBuf)> {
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
        Ok((target, identity))
    }

    /// Counts what an include expands to, reading and counting its file the
    /// first time it is met.
    fn count_include(&mut self, src: &Source<'_>, path: &str, at: &Location) -> Result<Counts> {
        let (target, identity) = self.target(src, path, at)?;
        if !self.sources.contains(&target) {
            self.sources.push(target.clone());
        }
        if let Some(&c) = self.counted.get(&target) {
            return Ok(c);
        }
        let text = match self.texts.get(&identity) {
            Some(t) => t.clone(),
            None => {
                let left = self.limits.bytes.saturating_sub(self.read);
                let error =
                    |kind, message: String| src.error_at_location(at.clone(), kind, message);
                let bytes = read::included_file(&target, left).map_err(|r| match r {
                    Refusal::TooLarge(_) => error(
                        ErrorKind::TooLarge,
                        format!(
                            "included file {} would make the scene more than {} of text",
                            target.display(),
                            read::bytes(self.limits.bytes)
                        ),
                    ),
                    r => error(
                        ErrorKind::Io,
                        format!("cannot read included file {}: {r}", target.display()),
                    ),
                })?;
                self.read += bytes.len() as u64;
                let text = text_of(bytes, &target)?;
                self.texts.insert(identity.clone(), text.clone());
                text
            }
        };
        self.stack.push((identity, target.clone()));
        let c = self.count(&target, &text)?;
        self.stack.pop();
        self.counted.insert(target, c);
        Ok(c)
    }

    /// The second pass over one text (already on the stack): adds its
    /// statements to the scene, splicing includes.
    fn splice(&mut self, file: &Path, text: &Arc<str>) -> Result<()> {
        let name = Arc::new(file.to_path_buf());
        self.scene.sources.insert(name.clone(), text.clone());
        let src = Source::new(text, name);
        match self.parsed.remove(file) {
            Some(kept) => kept
                .into_iter()
                .try_for_each(|stmt| self.statement(&src, stmt)),
            None => grammar::statements(&src, |stmt, _| self.statement(&src, stmt)),
        }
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

    /// Splices an include (counted by the first pass, so its text is read
    /// and within the limits).
    fn include(&mut self, src: &Source<'_>, path: &str, at: Location) -> Result<()> {
        let (target, identity) = self.target(src, path, &at)?;
        let Some(text) = self.texts.get(&identity).cloned() else {
            return Err(src.error_at_location(
                at,
                ErrorKind::Io,
                format!("included file {} was not read", target.display()),
            ));
        };
        self.stack.push((identity, target.clone()));
        self.splice(&target, &text)?;
        self.stack.pop();
        Ok(())
    }
}

/// The text of a source: UTF-8, a leading byte order mark dropped.
fn text_of(bytes: Vec<u8>, file: &Path) -> Result<Arc<str>> {
    match String::from_utf8(bytes) {
        Ok(t) => Ok(t.strip_prefix('\u{feff}').unwrap_or(&t).into()),
        Err(e) => {
            let bytes = e.as_bytes();
            let at = e.utf8_error().valid_up_to();
            let valid = std::str::from_utf8(&bytes[..at]).unwrap_or("");
            let src = Source::new(valid, Arc::new(file.to_path_buf()));
            Err(src.error_at(
                "",
                ErrorKind::Syntax,
                format!(
                    "the file is not valid UTF-8 (byte 0x{:02x} at offset {at})",
                    bytes[at]
                ),
            ))
        }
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
