//! Helpers for end-to-end tests: run the real binary in a fresh temp dir.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root (where `fixtures/` is).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fixture path.
pub fn fixture(rel: &str) -> PathBuf {
    root().join("fixtures").join(rel)
}

/// A command running the `umbra` binary in `dir`.
pub fn umbra(dir: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_umbra"));
    c.current_dir(dir);
    c
}

/// Runs `umbra ARGS` in `dir` and returns its output.
pub fn run(dir: &Path, args: &[&str]) -> Output {
    umbra(dir).args(args).output().expect("cannot run umbra")
}

/// Runs and asserts success, returning stdout.
pub fn ok(dir: &Path, args: &[&str]) -> String {
    let o = run(dir, args);
    assert!(
        o.status.success(),
        "umbra {args:?} failed ({:?})\nstdout:\n{}\nstderr:\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).expect("stdout is UTF-8")
}

/// Runs and asserts a clean failure: non-zero exit, not a panic (101), and
/// a message on stderr. Returns stderr.
pub fn fails(dir: &Path, args: &[&str]) -> String {
    let o = run(dir, args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(
        !o.status.success(),
        "umbra {args:?} should fail\nstdout:\n{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert_ne!(
        o.status.code(),
        Some(101),
        "umbra {args:?} panicked:\n{err}"
    );
    assert!(!err.contains("panicked"), "umbra {args:?} panicked:\n{err}");
    assert!(
        !err.trim().is_empty(),
        "umbra {args:?} failed without a message"
    );
    err
}

/// A fresh temporary directory.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("cannot make a temp dir")
}

/// Compares `actual` with the golden file `fixtures/golden/<name>`; with
/// UMBRA_BLESS=1 in the environment, (re)writes the golden file instead.
pub fn golden(name: &str, actual: &[u8]) {
    let path = fixture("golden").join(name);
    if std::env::var_os("UMBRA_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, actual).unwrap();
        return;
    }
    let expected = std::fs::read(&path).unwrap_or_else(|_| {
        panic!(
            "golden file {} is missing; run with UMBRA_BLESS=1 to create it",
            path.display()
        )
    });
    if expected != actual {
        let e = String::from_utf8_lossy(&expected);
        let a = String::from_utf8_lossy(actual);
        let first = e.lines().zip(a.lines()).position(|(x, y)| x != y);
        panic!(
            "output differs from golden file {} (first differing line: {:?})\n--- expected\n{}\n--- actual\n{}\nRun with UMBRA_BLESS=1 to accept the new output.",
            path.display(),
            first.map(|i| i + 1),
            e.lines().take(40).collect::<Vec<_>>().join("\n"),
            a.lines().take(40).collect::<Vec<_>>().join("\n")
        );
    }
}
