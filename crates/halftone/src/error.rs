//! The one error type of the crate. Every failure happens while parsing or
//! resolving; rendering a resolved [`crate::Model`] cannot fail.

use crate::scene::Location;
use std::fmt;

/// What went wrong, as a kind a program can match on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The file could not be read.
    Io,
    /// The text is not in the scene language (unknown keyword, missing
    /// brace, bad number...).
    Syntax,
    /// A number that is not finite, or out of its range.
    BadNumber,
    /// A required field is missing.
    MissingField,
    /// An include refers back to a file that is being read.
    IncludeCycle,
    /// A scene too large to build (too many copies, vertices...).
    TooLarge,
    /// A polyhedron that is not a valid convex polyhedron.
    BadPolyhedron,
    /// Two polyhedra share interior points.
    Interpenetrating,
    /// Camera problems: eye inside an object, look-at equal to eye...
    BadCamera,
    /// Light problems: zero direction.
    BadLight,
    /// A `use` of an unknown definition, or a recursive definition.
    UnknownName,
    /// A polyhedron below the ground plane.
    BelowGround,
}

/// An error with the place it was found: a source location for syntax
/// errors, an object's name for semantic ones.
#[derive(Clone, Debug, PartialEq)]
pub struct Error {
    pub kind: ErrorKind,
    pub message: String,
    /// Where in the scene text, when known.
    pub location: Option<Location>,
    /// The offending source text (one line), when known.
    pub snippet: Option<String>,
    /// The object concerned, when the error is about an object.
    pub object: Option<String>,
}

impl Error {
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Error {
        Error {
            kind,
            message: message.into(),
            location: None,
            snippet: None,
            object: None,
        }
    }
    pub fn at(mut self, location: Location) -> Error {
        self.location = Some(location);
        self
    }
    pub fn with_snippet(mut self, snippet: impl Into<String>) -> Error {
        self.snippet = Some(snippet.into());
        self
    }
    pub fn object(mut self, name: impl Into<String>) -> Error {
        self.object = Some(name.into());
        self
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(l) = &self.location {
            write!(f, "{l}: ")?;
        }
        if let Some(o) = &self.object {
            write!(f, "object '{o}': ")?;
        }
        write!(f, "{}", self.message)?;
        if let Some(s) = &self.snippet {
            write!(f, "\n    | {s}")?;
            if let Some(l) = &self.location {
                let pad = " ".repeat(l.column.saturating_sub(1) as usize);
                write!(f, "\n    | {pad}^")?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for Error {}

pub type Result<T> = std::result::Result<T, Error>;
