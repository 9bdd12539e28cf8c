//! Real, independent clients read what umbra writes (issues 7 and 16).
//! Run by `.ci/run` (through `ci/clients.sh`) as `UMBRA_CLIENTS=1 cargo
//! test --test clients` after it installs Debian's `chromium`, `hp2xx`,
//! `poppler-utils` and `python3`; see `docs/preview.md` and
//! `docs/plotter.md`.
//!
//! Without `UMBRA_CLIENTS=1` every test that needs a client skips,
//! printing why (so the README's `cargo test --workspace` passes on a
//! machine without them); with it, a missing client is a failure. The ASA
//! filter's own POSIX cases need only `awk` and always run when it exists.
//!
//! For every scene (`fixtures/paper/*.scene` and the default scene):
//!
//! - **Chromium** draws `umbra plot`'s SVG at its true size (96 CSS px per
//!   inch); `umbra emulate` draws the same plot's HPGL at 96 dpi. Both ink
//!   masks (grey < 160) are cropped to their bounding boxes, the second is
//!   resampled to the first's size, and each ink pixel must lie within
//!   [`DILATE`] px of ink in the other: the mismatch fraction (unmatched
//!   ink pixels of both over all ink pixels of both) must be at most
//!   [`TOLERANCE`]. The preview page must load with no console message at
//!   all and show ink (the plot and the printer page).
//! - **hp2xx** converts the HPGL (`-t -m png -d 96 -p 3`: true size, 96
//!   dpi, 0.3 mm pens) and must report no ignored commands and no
//!   unexpected events; its drawing is compared with the emulator's the
//!   same way.
//! - **ASA**: `ci/asa.awk` (POSIX `asa`; Debian has no `asa` command) turns
//!   `umbra print --format asa` into exactly the bytes of `--format
//!   overstrike`.
//! - **pdftoppm** renders `umbra plot`'s PDF (one page, the frame's size)
//!   and `umbra print`'s (three or four 14 7/8 x 11 inch sheets), and the
//!   plot's page draws what the emulator draws of the plot's HPGL.
//! - **ci/virtual_plotter.py**, a virtual plotter on a pseudo-terminal
//!   written apart from umbra's own, receives every fixture plot from
//!   `umbra send` byte for byte with no overflow, at 1200 to 115200 baud,
//!   into a 1 KB (7475A) and a 255-byte (7470A) buffer.

#[path = "util.rs"]
mod util;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use util::{ok, root, tempdir};

/// Ink within this many pixels of ink in the other picture matches.
const DILATE: usize = 2;
/// Largest mismatch fraction allowed between two drawings of a plot.
const TOLERANCE: f64 = 0.01;
/// A pixel darker than this (0..255 grey) is ink.
const INK: u8 = 160;

fn required() -> bool {
    std::env::var("UMBRA_CLIENTS").is_ok_and(|v| v == "1")
}

/// The program `name` on PATH, or None (after printing why the test skips;
/// with UMBRA_CLIENTS=1 a missing program fails the test).
fn client(name: &str) -> Option<PathBuf> {
    if !required() {
        eprintln!("skipping: set UMBRA_CLIENTS=1 to run the real-client tests (needs {name}; .ci/run installs it)");
        return None;
    }
    let found = std::env::var_os("PATH")
        .map(|paths| {
            std::env::split_paths(&paths)
                .map(|d| d.join(name))
                .find(|p| p.is_file())
        })
        .unwrap_or(None);
    match found {
        Some(p) => Some(p),
        None => {
            panic!("UMBRA_CLIENTS=1 but {name} is not on PATH (Debian: apt-get install {name})")
        }
    }
}

/// Runs `cmd`, killing it after `limit`.
fn run_limited(cmd: &mut Command, limit: Duration) -> Output {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    let start = Instant::now();
    // Read the pipes on threads so a chatty child cannot block.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let out = std::thread::spawn(move || {
        let mut b = Vec::new();
        let _ = std::io::Read::read_to_end(&mut out, &mut b);
        b
    });
    let err = std::thread::spawn(move || {
        let mut b = Vec::new();
        let _ = std::io::Read::read_to_end(&mut err, &mut b);
        b
    });
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{cmd:?} took more than {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output {
        status,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
    }
}

/// The scenes: every paper fixture, then the default scene (None).
fn scenes() -> Vec<Option<PathBuf>> {
    let mut v: Vec<Option<PathBuf>> = std::fs::read_dir(root().join("fixtures/paper"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "scene"))
        .map(Some)
        .collect();
    v.sort();
    assert!(v.len() >= 6, "the paper fixtures are missing");
    v.push(None);
    v
}

fn scene_name(s: &Option<PathBuf>) -> String {
    s.as_ref().map_or("default".to_string(), |p| {
        p.file_stem().unwrap().to_string_lossy().into_owned()
    })
}

/// `umbra SUB [SCENE] REST...` in `dir`.
fn umbra_scene(dir: &Path, sub: &str, scene: &Option<PathBuf>, rest: &[&str]) -> String {
    let mut args = vec![sub.to_string()];
    if let Some(s) = scene {
        args.push(s.display().to_string());
    }
    args.extend(rest.iter().map(|s| s.to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    ok(dir, &args)
}

/// An ink mask: width, height, pixels (true = ink).
#[derive(Clone)]
struct Mask {
    w: usize,
    h: usize,
    ink: Vec<bool>,
}

impl Mask {
    fn load(path: &Path) -> Mask {
        let img = image::open(path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
            .to_luma8();
        let (w, h) = (img.width() as usize, img.height() as usize);
        Mask {
            w,
            h,
            ink: img.pixels().map(|p| p.0[0] < INK).collect(),
        }
    }

    fn count(&self) -> usize {
        self.ink.iter().filter(|&&b| b).count()
    }

    /// The bounding box of the ink, cropped out (None: no ink).
    fn crop(&self) -> Option<Mask> {
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        for y in 0..self.h {
            for x in 0..self.w {
                if self.ink[y * self.w + x] {
                    x0 = x0.min(x);
                    y0 = y0.min(y);
                    x1 = x1.max(x);
                    y1 = y1.max(y);
                }
            }
        }
        if x0 == usize::MAX {
            return None;
        }
        let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
        let mut ink = Vec::with_capacity(w * h);
        for y in y0..=y1 {
            ink.extend_from_slice(&self.ink[y * self.w + x0..=y * self.w + x1]);
        }
        Some(Mask { w, h, ink })
    }

    /// Nearest-neighbour resampling to `w` x `h`.
    fn resample(&self, w: usize, h: usize) -> Mask {
        let mut ink = Vec::with_capacity(w * h);
        for y in 0..h {
            let sy = ((y as f64 + 0.5) * self.h as f64 / h as f64) as usize;
            for x in 0..w {
                let sx = ((x as f64 + 0.5) * self.w as f64 / w as f64) as usize;
                ink.push(self.ink[sy.min(self.h - 1) * self.w + sx.min(self.w - 1)]);
            }
        }
        Mask { w, h, ink }
    }

    /// Square dilation by `r` pixels.
    fn dilate(&self, r: usize) -> Mask {
        let mut rows = vec![false; self.w * self.h];
        for y in 0..self.h {
            for x in 0..self.w {
                let (a, b) = (x.saturating_sub(r), (x + r).min(self.w - 1));
                rows[y * self.w + x] = self.ink[y * self.w + a..=y * self.w + b].iter().any(|&v| v);
            }
        }
        let mut out = vec![false; self.w * self.h];
        for y in 0..self.h {
            let (a, b) = (y.saturating_sub(r), (y + r).min(self.h - 1));
            for x in 0..self.w {
                out[y * self.w + x] = (a..=b).any(|yy| rows[yy * self.w + x]);
            }
        }
        Mask {
            w: self.w,
            h: self.h,
            ink: out,
        }
    }
}

/// The mismatch fraction of two drawings of one plot (see the module docs),
/// and the two bounding-box sizes.
fn mismatch(a: &Path, b: &Path) -> (f64, (usize, usize), (usize, usize)) {
    let a = Mask::load(a)
        .crop()
        .unwrap_or_else(|| panic!("{} has no ink", a.display()));
    let b = Mask::load(b)
        .crop()
        .unwrap_or_else(|| panic!("{} has no ink", b.display()));
    let sizes = ((a.w, a.h), (b.w, b.h));
    let b = b.resample(a.w, a.h);
    let (da, db) = (a.dilate(DILATE), b.dilate(DILATE));
    let unmatched_a = a.ink.iter().zip(&db.ink).filter(|(&x, &y)| x && !y).count();
    let unmatched_b = b.ink.iter().zip(&da.ink).filter(|(&x, &y)| x && !y).count();
    let total = a.count() + b.count();
    (
        (unmatched_a + unmatched_b) as f64 / total as f64,
        sizes.0,
        sizes.1,
    )
}

/// Asserts two drawings match; prints the figures.
fn assert_same_drawing(what: &str, a: &Path, b: &Path) {
    let (m, sa, sb) = mismatch(a, b);
    println!(
        "{what}: mismatch {:.4} (bounding boxes {}x{} and {}x{} px)",
        m, sa.0, sa.1, sb.0, sb.1
    );
    let (dw, dh) = (sa.0.abs_diff(sb.0), sa.1.abs_diff(sb.1));
    assert!(
        dw <= 4 && dh <= 4,
        "{what}: the drawings differ in size: {sa:?} vs {sb:?}"
    );
    assert!(
        m <= TOLERANCE,
        "{what}: mismatch {m:.4} is more than {TOLERANCE} ({} vs {})",
        a.display(),
        b.display()
    );
}

/// Headless Chromium with the flags a closed, root-run CI needs.
fn chromium(exe: &Path, profile: &Path) -> Command {
    let mut c = Command::new(exe);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--force-device-scale-factor=1",
    ]);
    c.arg(format!("--user-data-dir={}", profile.display()));
    c
}

fn file_url(p: &Path) -> String {
    format!("file://{}", p.canonicalize().unwrap().display())
}

fn print_version(exe: &Path, args: &[&str]) {
    let o = run_limited(Command::new(exe).args(args), Duration::from_secs(60));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let line = text
        .lines()
        .find(|l| !l.trim().is_empty() && !l.contains("unexpected operator"))
        .unwrap_or("");
    println!("client: {} {args:?}: {}", exe.display(), line.trim());
}

/// Reads the SVG's width and height (mm).
fn svg_size_mm(svg: &str) -> (f64, f64) {
    let attr = |name: &str| -> f64 {
        let key = format!(" {name}=\"");
        let i = svg.find(&key).unwrap() + key.len();
        svg[i..].split("mm\"").next().unwrap().parse().unwrap()
    };
    (attr("width"), attr("height"))
}

#[test]
fn chromium_draws_the_svg_as_the_emulator_draws_the_hpgl() {
    let Some(exe) = client("chromium") else {
        return;
    };
    print_version(&exe, &["--version"]);
    let dir = tempdir();
    let d = dir.path();
    for scene in scenes() {
        let name = scene_name(&scene);
        umbra_scene(d, "plot", &scene, &["-o", &format!("{name}.svg")]);
        umbra_scene(d, "plot", &scene, &["-o", &format!("{name}.hpgl")]);
        ok(
            d,
            &[
                "emulate",
                &format!("{name}.hpgl"),
                "--dpi",
                "96",
                "-o",
                &format!("{name}-emu.png"),
            ],
        );
        let svg = std::fs::read_to_string(d.join(format!("{name}.svg"))).unwrap();
        let (w, h) = svg_size_mm(&svg);
        let (wp, hp) = (
            (w / 25.4 * 96.0).ceil() as u32 + 16,
            (h / 25.4 * 96.0).ceil() as u32 + 16,
        );
        let shot = d.join(format!("{name}-chromium.png"));
        let profile = tempdir();
        let o = run_limited(
            chromium(&exe, profile.path())
                .arg(format!("--screenshot={}", shot.display()))
                .arg(format!("--window-size={wp},{hp}"))
                .arg(file_url(&d.join(format!("{name}.svg")))),
            Duration::from_secs(120),
        );
        assert!(
            o.status.success() && shot.exists(),
            "chromium failed on {name}.svg:\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_same_drawing(
            &format!("{name}: chromium SVG vs emulated HPGL"),
            &shot,
            &d.join(format!("{name}-emu.png")),
        );
    }
}

#[test]
fn chromium_renders_the_preview_page_without_console_messages() {
    let Some(exe) = client("chromium") else {
        return;
    };
    print_version(&exe, &["--version"]);
    let dir = tempdir();
    let d = dir.path();
    for scene in scenes() {
        let name = scene_name(&scene);
        let page = d.join(format!("{name}.html"));
        umbra_scene(d, "preview", &scene, &["-o", page.to_str().unwrap()]);
        // The same page without its two pictures: what text and controls
        // alone put on the screen.
        let html = std::fs::read_to_string(&page).unwrap();
        let (s0, s1) = (
            html.find("<svg id=\"plot\"").unwrap(),
            html.find("</svg>").unwrap() + 6,
        );
        let bare = format!("{}{}", &html[..s0], &html[s1..]);
        let i0 = bare.find("<img id=\"page\"").unwrap();
        let i1 = i0 + bare[i0..].find('>').unwrap() + 1;
        let bare = format!("{}{}", &bare[..i0], &bare[i1..]);
        // And without the plot playback (a third picture, drawn by its
        // script; it would move up into the shot where the pictures were).
        let p0 = bare.find("<section id=\"playback\"").unwrap();
        let p1 = p0 + bare[p0..].find("</section>").unwrap() + "</section>".len();
        let bare = format!("{}{}", &bare[..p0], &bare[p1..]);
        let bare_page = d.join(format!("{name}-bare.html"));
        std::fs::write(&bare_page, bare).unwrap();
        let mut halves = Vec::new();
        for (what, file) in [("page", &page), ("bare", &bare_page)] {
            let shot = d.join(format!("{name}-{what}.png"));
            let profile = tempdir();
            let o = run_limited(
                chromium(&exe, profile.path())
                    .args([
                        "--enable-logging=stderr",
                        "--v=0",
                        "--window-size=2200,1400",
                    ])
                    .arg(format!("--screenshot={}", shot.display()))
                    .arg(file_url(file)),
                Duration::from_secs(120),
            );
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert!(
                o.status.success() && shot.exists(),
                "chromium failed on {}:\n{stderr}",
                file.display()
            );
            let console: Vec<&str> = stderr.lines().filter(|l| l.contains("CONSOLE")).collect();
            assert!(
                console.is_empty(),
                "{}: console messages:\n{}",
                file.display(),
                console.join("\n")
            );
            let ink = Mask::load(&shot);
            let half = ink.w / 2;
            let left = (0..ink.h)
                .flat_map(|y| (0..half).map(move |x| (x, y)))
                .filter(|&(x, y)| ink.ink[y * ink.w + x])
                .count();
            halves.push((left, ink.count() - left));
        }
        let (plot, printer) = (
            halves[0].0.saturating_sub(halves[1].0),
            halves[0].1.saturating_sub(halves[1].1),
        );
        println!("{name}.html: no console messages; ink of the pictures: plot {plot} px (left half), printer page {printer} px (right half)");
        assert!(
            plot > 3000,
            "{name}.html: the plot is not visible ({plot} ink pixels more than the bare page)"
        );
        assert!(printer > 3000, "{name}.html: the printer page is not visible ({printer} ink pixels more than the bare page)");
    }
}

/// `umbra emulate` and hp2xx (`-t -m png -d 96 -p 3`: true size, 96 dpi,
/// 0.3 mm pen) on `stem.hpgl` in `d`: hp2xx must succeed, report no
/// command ignored and no unexpected event, and draw what the emulator
/// draws (`what` names the comparison). Returns hp2xx's report.
fn hp2xx_against_emulator(exe: &Path, d: &Path, stem: &str, what: &str) -> String {
    let hpgl = format!("{stem}.hpgl");
    let emulated = format!("{stem}-emu.png");
    ok(d, &["emulate", &hpgl, "--dpi", "96", "-o", &emulated]);
    let out = d.join(format!("{stem}-hp2xx.png"));
    let o = run_limited(
        Command::new(exe)
            .current_dir(d)
            .args(["-t", "-m", "png", "-d", "96", "-p", "3", "-f"])
            .arg(&out)
            .arg(&hpgl),
        Duration::from_secs(120),
    );
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        o.status.success() && out.exists(),
        "hp2xx failed on {hpgl}:\n{log}"
    );
    for expected in ["HPGL command(s) ignored: 0", "Unexpected event(s):  0"] {
        assert!(
            log.contains(expected),
            "hp2xx on {hpgl} does not say {expected:?}:\n{log}"
        );
    }
    assert_same_drawing(what, &out, &d.join(&emulated));
    log
}

#[test]
fn hp2xx_reads_every_plot_and_draws_what_the_emulator_draws() {
    let Some(exe) = client("hp2xx") else { return };
    let dir = tempdir();
    let d = dir.path();
    let mut version_printed = false;
    for scene in scenes() {
        let name = scene_name(&scene);
        umbra_scene(d, "plot", &scene, &["-o", &format!("{name}.hpgl")]);
        let what = format!("{name}: hp2xx vs emulated HPGL");
        let log = hp2xx_against_emulator(&exe, d, &name, &what);
        if !version_printed {
            let v = log
                .lines()
                .find(|l| l.trim_start().starts_with("V "))
                .unwrap_or("(no version line)");
            println!("client: hp2xx {}", v.trim());
            version_printed = true;
        }
        let lower = log.to_ascii_lowercase();
        for bad in [
            "unknown",
            "warning",
            "error",
            "not supported",
            "unsupported",
        ] {
            assert!(
                !lower.contains(bad),
                "hp2xx on {name}.hpgl says {bad:?}:\n{log}"
            );
        }
    }
}

/// Issue 14: the figures on faces on a pen of their own (`--figure-pen`):
/// hp2xx reads the plot without complaint and draws what the emulator
/// draws, and the figure pen's strokes are there.
#[test]
fn hp2xx_reads_the_figures_pen() {
    let Some(exe) = client("hp2xx") else { return };
    let dir = tempdir();
    let d = dir.path();
    for name in ["fig7d", "fig7e"] {
        let scene = Some(root().join(format!("fixtures/paper/{name}.scene")));
        let stem = format!("{name}-figures");
        umbra_scene(
            d,
            "plot",
            &scene,
            &["--figure-pen", "2", "-o", &format!("{stem}.hpgl")],
        );
        let text = std::fs::read_to_string(d.join(format!("{stem}.hpgl"))).unwrap();
        assert!(text.contains("SP2;"), "{name}: no figure pen");
        let what = format!("{name}: hp2xx vs emulated HPGL, figures on pen 2");
        hp2xx_against_emulator(&exe, d, &stem, &what);
    }
}

/// Runs `ci/asa.awk` on `input`.
fn asa(awk: &Path, input: &[u8]) -> Vec<u8> {
    let dir = tempdir();
    let f = dir.path().join("in.asa");
    std::fs::write(&f, input).unwrap();
    let o = run_limited(
        Command::new(awk)
            .arg("-f")
            .arg(root().join("ci/asa.awk"))
            .arg(&f),
        Duration::from_secs(60),
    );
    assert!(
        o.status.success(),
        "awk -f ci/asa.awk failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    o.stdout
}

/// `awk` on PATH (no UMBRA_CLIENTS needed: every POSIX system has it).
fn awk() -> Option<PathBuf> {
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join("awk"))
            .find(|p| p.is_file())
    });
    if found.is_none() {
        assert!(!required(), "UMBRA_CLIENTS=1 but awk is not on PATH");
        eprintln!("skipping: no awk on PATH");
    }
    found
}

#[test]
fn asa_filter_follows_posix() {
    let Some(awk) = awk() else { return };
    let o = run_limited(
        Command::new(&awk).args(["-W", "version"]),
        Duration::from_secs(10),
    );
    let v = String::from_utf8_lossy(&o.stdout);
    println!(
        "client: awk: {}",
        v.lines().next().unwrap_or("(version unknown)")
    );
    // POSIX asa: ' ' next line, '0' a blank line first, '1' a new page,
    // '+' overprints (the previous <newline> becomes a return), '+' first
    // acts as ' ', other characters and empty lines as ' '.
    let cases: [(&str, &str); 10] = [
        ("", ""),
        (" a\n", "a\n"),
        (" a\n b\n", "a\nb\n"),
        (" a\n+b\n+c\n d\n", "a\rb\rc\nd\n"),
        (" a\n0b\n", "a\n\nb\n"),
        ("0a\n", "\na\n"),
        (" a\n1b\n", "a\n\u{c}b\n"),
        ("1a\n+b\n", "\u{c}a\rb\n"),
        ("+a\n", "a\n"),
        ("xa\n\n c\n", "a\n\nc\n"),
    ];
    for (input, expected) in cases {
        assert_eq!(
            String::from_utf8(asa(&awk, input.as_bytes())).unwrap(),
            expected,
            "asa of {input:?}"
        );
    }
    // A last line without a newline is still a line.
    assert_eq!(asa(&awk, b" a\n+b"), b"a\rb\n");
}

#[test]
fn asa_printouts_give_the_overstrike_text() {
    let Some(awk) = awk() else { return };
    if !required() {
        eprintln!("skipping: set UMBRA_CLIENTS=1 to run the real-client tests");
        return;
    }
    let dir = tempdir();
    let d = dir.path();
    for scene in scenes() {
        let name = scene_name(&scene);
        umbra_scene(
            d,
            "print",
            &scene,
            &["--format", "asa", "-o", &format!("{name}.asa")],
        );
        umbra_scene(
            d,
            "print",
            &scene,
            &["--format", "overstrike", "-o", &format!("{name}.txt")],
        );
        let printed = std::fs::read(d.join(format!("{name}.asa"))).unwrap();
        let expected = std::fs::read(d.join(format!("{name}.txt"))).unwrap();
        let actual = asa(&awk, &printed);
        let overstrikes = expected.iter().filter(|&&b| b == b'\r').count();
        println!(
            "{name}: asa filter output {} bytes, {overstrikes} overprints, identical: {}",
            actual.len(),
            actual == expected
        );
        assert!(
            overstrikes > 0,
            "{name}: the printout has no overstrikes to check"
        );
        if actual != expected {
            let first = actual
                .iter()
                .zip(&expected)
                .position(|(a, b)| a != b)
                .unwrap_or(actual.len().min(expected.len()));
            panic!("{name}: asa output differs from --format overstrike at byte {first} ({} vs {} bytes)", actual.len(), expected.len());
        }
    }
}

/// A white PNG with black line segments (axis-parallel, 2 px thick).
fn synthetic(path: &Path, w: u32, h: u32, segments: &[(u32, u32, u32, u32)]) {
    let mut img = image::GrayImage::from_pixel(w, h, image::Luma([255]));
    for &(x0, y0, x1, y1) in segments {
        for y in y0..=y1 {
            for x in x0..=x1 {
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    if x + dx < w && y + dy < h {
                        img.put_pixel(x + dx, y + dy, image::Luma([0]));
                    }
                }
            }
        }
    }
    img.save(path).unwrap();
}

#[test]
fn the_drawing_comparison_tells_drawings_apart() {
    let dir = tempdir();
    let d = dir.path();
    let square = [
        (20, 20, 120, 20),
        (20, 20, 20, 80),
        (120, 20, 120, 80),
        (20, 80, 120, 80),
    ];
    synthetic(&d.join("a.png"), 200, 120, &square);
    // Moved on the page: the same drawing once cropped.
    let moved: Vec<_> = square
        .iter()
        .map(|&(a, b, c, e)| (a + 30, b + 7, c + 30, e + 7))
        .collect();
    synthetic(&d.join("b.png"), 220, 130, &moved);
    // One pixel off in places (a rounding difference): within tolerance.
    let nudged = [
        (20, 21, 120, 21),
        (20, 20, 20, 80),
        (121, 20, 121, 80),
        (20, 80, 120, 80),
    ];
    synthetic(&d.join("c.png"), 200, 120, &nudged);
    // A stroke more: out of tolerance.
    let more = [
        square[0],
        square[1],
        square[2],
        square[3],
        (20, 50, 120, 50),
    ];
    synthetic(&d.join("e.png"), 200, 120, &more);
    // A stroke less (same bounding box): out of tolerance.
    let less = [square[0], square[1], square[2], (20, 80, 70, 80)];
    synthetic(&d.join("f.png"), 200, 120, &less);
    assert_eq!(mismatch(&d.join("a.png"), &d.join("b.png")).0, 0.0);
    assert!(mismatch(&d.join("a.png"), &d.join("c.png")).0 <= TOLERANCE);
    for other in ["e.png", "f.png"] {
        let (m, _, _) = mismatch(&d.join("a.png"), &d.join(other));
        assert!(
            m > 2.0 * TOLERANCE,
            "{other}: mismatch {m} should be well above {TOLERANCE}"
        );
    }
}

/// Polls the served `/version` until the first render is done (version
/// 1 or later), panicking after `limit`.
fn wait_for_first_render(url: &str, limit: Duration) {
    use std::io::{Read, Write};
    let addr = url
        .strip_prefix("http://")
        .and_then(|a| a.strip_suffix('/'))
        .unwrap_or_else(|| panic!("not a served URL: {url}"));
    let start = Instant::now();
    let mut last = String::new();
    while start.elapsed() < limit {
        let mut s = std::net::TcpStream::connect(addr).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
        write!(
            s,
            "GET /version HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
        )
        .unwrap();
        let mut reply = String::new();
        s.read_to_string(&mut reply).unwrap();
        let body = reply.split("\r\n\r\n").nth(1).unwrap_or("");
        let v: serde_json::Value =
            serde_json::from_str(body).unwrap_or_else(|e| panic!("{url}version: {e}: {reply}"));
        if v["version"].as_u64().is_some_and(|n| n >= 1) {
            return;
        }
        last = body.to_string();
        std::thread::sleep(Duration::from_millis(50));
    }
    panic!("{url}: no render within {limit:?}; /version said {last}");
}

/// The `--serve` child, killed when dropped (also when a test fails).
struct Served(std::process::Child);

/// `umbra preview SCENE --serve --port 0` in `dir`: the child and its URL.
fn serve(dir: &Path, scene: &str) -> (Served, String) {
    let mut child = util::umbra(dir)
        .args(["preview", scene, "--serve", "--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let guard = Served(child);
    let mut url = String::new();
    std::io::BufRead::read_line(&mut std::io::BufReader::new(stdout), &mut url).unwrap();
    (guard, url.trim().to_string())
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn chromium_loads_the_served_page_and_its_polling_without_console_messages() {
    let Some(exe) = client("chromium") else {
        return;
    };
    let dir = tempdir();
    let scene = dir.path().join("s.scene");
    std::fs::copy(root().join("fixtures/paper/fig7a.scene"), &scene).unwrap();
    let (_guard, url) = serve(dir.path(), "s.scene");
    assert!(url.starts_with("http://127.0.0.1:"), "{url}");
    // The first render runs in the background. Chromium's virtual time
    // does not wait for it, so on a busy machine the budget could run out
    // on the "Rendering…" page (CI once did): wait for the picture first.
    wait_for_first_render(&url, Duration::from_secs(60));
    let profile = tempdir();
    // Virtual time lets the page's 500 ms /version polls run several times.
    let o = run_limited(
        chromium(&exe, profile.path())
            .args([
                "--enable-logging=stderr",
                "--v=0",
                "--virtual-time-budget=3000",
                "--dump-dom",
            ])
            .arg(&url),
        Duration::from_secs(120),
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    let dom = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "chromium failed on {url}:\n{stderr}");
    let console: Vec<&str> = stderr.lines().filter(|l| l.contains("CONSOLE")).collect();
    assert!(
        console.is_empty(),
        "{url}: console messages:\n{}",
        console.join("\n")
    );
    assert!(
        dom.contains("<svg id=\"plot\""),
        "the served page shows the plot:\n{}",
        &dom[..dom.len().min(2000)]
    );
    assert!(
        dom.contains("class=\"fit\""),
        "the page's script ran (fit is on by default)"
    );
    println!(
        "served page {url}: {} bytes of DOM, no console messages",
        dom.len()
    );
}

/// A minimal Chrome DevTools Protocol client over `--remote-debugging-pipe`
/// (messages are JSON terminated by NUL; Chromium reads fd 3 and writes
/// fd 4, which a shell connects to two FIFOs).
struct Cdp {
    child: std::process::Child,
    to: std::fs::File,
    from: std::sync::mpsc::Receiver<serde_json::Value>,
    next_id: u64,
    /// Events seen so far, in order.
    events: Vec<serde_json::Value>,
    _dir: tempfile::TempDir,
}

impl Drop for Cdp {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Cdp {
    fn start(exe: &Path) -> Cdp {
        let dir = tempdir();
        let (fin, fout) = (dir.path().join("in"), dir.path().join("out"));
        for f in [&fin, &fout] {
            let o = run_limited(Command::new("mkfifo").arg(f), Duration::from_secs(10));
            assert!(o.status.success(), "mkfifo failed");
        }
        let profile = dir.path().join("profile");
        let mut cmd = chromium(exe, &profile);
        let args: Vec<String> = cmd
            .get_args()
            .map(|a| a.to_string_lossy().into_owned())
            .collect();
        let mut sh = Command::new("sh");
        sh.arg("-c")
            .arg("exec \"$0\" \"$@\" 3<\"$CDP_IN\" 4>\"$CDP_OUT\"")
            .arg(cmd.get_program())
            .args(&args)
            .arg("--remote-debugging-pipe")
            .arg("about:blank")
            .env("CDP_IN", &fin)
            .env("CDP_OUT", &fout)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null());
        cmd = sh;
        let child = cmd.spawn().expect("cannot start chromium");
        let to = std::fs::OpenOptions::new().write(true).open(&fin).unwrap();
        let mut from = std::fs::File::open(&fout).unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            let mut chunk = [0u8; 65536];
            loop {
                let n = match std::io::Read::read(&mut from, &mut chunk) {
                    Ok(0) | Err(_) => return,
                    Ok(n) => n,
                };
                buf.extend_from_slice(&chunk[..n]);
                while let Some(end) = buf.iter().position(|&b| b == 0) {
                    let msg: Vec<u8> = buf.drain(..=end).collect();
                    if let Ok(v) = serde_json::from_slice(&msg[..msg.len() - 1]) {
                        if tx.send(v).is_err() {
                            return;
                        }
                    }
                }
            }
        });
        Cdp {
            child,
            to,
            from: rx,
            next_id: 1,
            events: Vec::new(),
            _dir: dir,
        }
    }

    /// Sends a command (to the page session if given) and waits for its result.
    fn call(
        &mut self,
        session: Option<&str>,
        method: &str,
        params: serde_json::Value,
    ) -> serde_json::Value {
        let id = self.next_id;
        self.next_id += 1;
        let mut msg = serde_json::json!({ "id": id, "method": method, "params": params });
        if let Some(s) = session {
            msg["sessionId"] = serde_json::json!(s);
        }
        let mut bytes = msg.to_string().into_bytes();
        bytes.push(0);
        std::io::Write::write_all(&mut self.to, &bytes).unwrap();
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let v = self
                .from
                .recv_timeout(left)
                .unwrap_or_else(|_| panic!("no answer to {method}"));
            if v["id"] == id {
                assert!(v.get("error").is_none(), "{method} failed: {v}");
                return v["result"].clone();
            }
            self.events.push(v);
        }
    }

    /// Waits for the `n`-th event called `method` (counting all seen so far).
    fn wait_event(&mut self, method: &str, n: usize, limit: Duration) {
        let deadline = Instant::now() + limit;
        while self.events.iter().filter(|e| e["method"] == method).count() < n {
            let left = deadline.saturating_duration_since(Instant::now());
            let v = self
                .from
                .recv_timeout(left)
                .unwrap_or_else(|_| panic!("no {method} #{n} within {limit:?}"));
            self.events.push(v);
        }
    }

    /// A new page, attached (flat session) with Runtime, Page and Log on:
    /// its session id.
    fn page_session(&mut self) -> String {
        let target = self.call(
            None,
            "Target.createTarget",
            serde_json::json!({ "url": "about:blank" }),
        );
        let attached = self.call(
            None,
            "Target.attachToTarget",
            serde_json::json!({ "targetId": target["targetId"], "flatten": true }),
        );
        let session = attached["sessionId"].as_str().unwrap().to_string();
        for m in ["Runtime.enable", "Page.enable", "Log.enable"] {
            self.call(Some(&session), m, serde_json::json!({}));
        }
        session
    }

    /// The console messages, exceptions and log entries seen so far.
    fn console_noise(&self) -> Vec<String> {
        self.events
            .iter()
            .filter(|e| {
                let m = e["method"].as_str().unwrap_or("");
                m == "Runtime.consoleAPICalled"
                    || m == "Runtime.exceptionThrown"
                    || m == "Log.entryAdded"
            })
            .map(|e| e.to_string())
            .collect()
    }

    fn eval(&mut self, session: &str, expression: &str) -> serde_json::Value {
        let r = self.call(
            Some(session),
            "Runtime.evaluate",
            serde_json::json!({ "expression": expression, "returnByValue": true }),
        );
        r["result"]["value"].clone()
    }
}

/// Replaces the file at `path` with `text` in one step (a temporary file
/// renamed over it, as editors save): written in place, the watcher could
/// see the truncated file between the two steps and render twice, and the
/// page's version would count both (a busy CI machine saw 4 for 3).
fn replace(path: &std::path::Path, text: &str) {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).unwrap();
    std::fs::rename(&tmp, path).unwrap();
}

#[test]
fn chromium_reloads_the_served_page_after_a_scene_edit() {
    let Some(exe) = client("chromium") else {
        return;
    };
    let dir = tempdir();
    let scene = dir.path().join("s.scene");
    std::fs::copy(root().join("fixtures/paper/fig7a.scene"), &scene).unwrap();
    let (_guard, url) = serve(dir.path(), "s.scene");
    let mut cdp = Cdp::start(&exe);
    let session = cdp.page_session();
    let loads = |c: &Cdp| {
        c.events
            .iter()
            .filter(|e| e["method"] == "Page.loadEventFired")
            .count()
    };
    let mut version = serde_json::Value::Null;
    for _ in 0..100 {
        let before = loads(&cdp);
        cdp.call(
            Some(&session),
            "Page.navigate",
            serde_json::json!({ "url": url }),
        );
        cdp.wait_event("Page.loadEventFired", before + 1, Duration::from_secs(30));
        version = cdp.eval(&session, "document.body.dataset.version");
        if version != "0" {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    assert_eq!(version, "1", "the first render");
    assert_eq!(
        cdp.eval(&session, "document.getElementById('plot') !== null"),
        true
    );
    let before = loads(&cdp);
    let mut text = std::fs::read_to_string(&scene).unwrap();
    text.push_str("box \"new\" { size 1  at 3 -3 0 }\n");
    replace(&scene, &text);
    cdp.wait_event("Page.loadEventFired", before + 1, Duration::from_secs(30));
    assert_eq!(
        cdp.eval(&session, "document.body.dataset.version"),
        "2",
        "the page reloaded itself after the edit"
    );
    assert_eq!(
        cdp.eval(&session, "document.getElementById('plot') !== null"),
        true
    );
    // A broken edit: the page reloads, shows the error, keeps the picture.
    let before = loads(&cdp);
    replace(&scene, "box { size 1 at 0 0 }\n");
    cdp.wait_event("Page.loadEventFired", before + 1, Duration::from_secs(30));
    assert_eq!(cdp.eval(&session, "document.body.dataset.version"), "3");
    let error = cdp.eval(&session, "document.getElementById('error').textContent");
    assert!(
        error.as_str().is_some_and(|e| e.contains("s.scene:1:")),
        "the error shows: {error}"
    );
    assert_eq!(
        cdp.eval(&session, "document.getElementById('plot') !== null"),
        true
    );
    let noise = cdp.console_noise();
    assert!(noise.is_empty(), "console messages:\n{}", noise.join("\n"));
    println!("served page {url}: chromium reloaded it by itself after a scene edit and a broken edit (versions 1, 2, 3), no console messages");
}

/// Issue 15: the served page's live controls in Chromium. `?selftest=1`
/// makes the page move the light control 12 times (an `input` event each,
/// the next after both pictures are back) and write what happened into
/// `#selftest`: the pictures changed, no error, and the page's own redraw
/// time (from the control's event to the new picture in the DOM, decoded)
/// per picture, whose median is printed (target: under 33 ms, 30 frames
/// a second).
#[test]
fn chromium_redraws_the_served_page_when_a_control_moves() {
    let Some(exe) = client("chromium") else {
        return;
    };
    let dir = tempdir();
    for f in ["fig7e.scene", "town.inc"] {
        std::fs::copy(root().join("fixtures/paper").join(f), dir.path().join(f)).unwrap();
    }
    let (_guard, url) = serve(dir.path(), "fig7e.scene");
    wait_for_first_render(&url, Duration::from_secs(60));
    let mut cdp = Cdp::start(&exe);
    let session = cdp.page_session();
    cdp.call(
        Some(&session),
        "Page.navigate",
        serde_json::json!({ "url": format!("{url}?selftest=1") }),
    );
    cdp.wait_event("Page.loadEventFired", 1, Duration::from_secs(30));
    let start = Instant::now();
    let result = loop {
        let r = cdp.eval(
            &session,
            "(function () { var e = document.getElementById('selftest'); return e && e.getAttribute('data-done') ? e.textContent : null; })()",
        );
        if let Some(text) = r.as_str() {
            break serde_json::from_str::<serde_json::Value>(text).unwrap();
        }
        assert!(
            start.elapsed() < Duration::from_secs(90),
            "the self-test did not finish"
        );
        std::thread::sleep(Duration::from_millis(200));
    };
    assert_eq!(result["done"], true, "{result}");
    assert!(result["controls"].as_u64().unwrap() >= 8, "{result}");
    assert_eq!(result["redraws"]["plot"], 12, "{result}");
    assert_eq!(result["redraws"]["print"], 12, "{result}");
    assert_eq!(result["plot_changed"], true, "{result}");
    assert_eq!(result["print_changed"], true, "{result}");
    assert_eq!(result["error"], serde_json::Value::Null, "{result}");
    assert_eq!(result["errors"], serde_json::json!([]), "{result}");
    // Every control has a label; nothing is loaded from elsewhere.
    let labelled = cdp.eval(
        &session,
        "Array.prototype.every.call(document.querySelectorAll('#live input'), function (i) { return i.labels && i.labels.length > 0; })",
    );
    assert_eq!(labelled, true, "an input without a label");
    let refs = cdp.eval(
        &session,
        "Array.prototype.map.call(document.querySelectorAll('[src],[href]'), function (e) { return e.getAttribute('src') || e.getAttribute('href'); }).filter(function (u) { return /^(https?:)?\\/\\//i.test(u); })",
    );
    assert_eq!(refs, serde_json::json!([]), "external references");
    let csp = cdp.eval(
        &session,
        "document.querySelector('meta[http-equiv=Content-Security-Policy]').content",
    );
    let csp = csp.as_str().unwrap_or("").to_string();
    assert!(
        csp.starts_with("default-src 'none';") && !csp.contains("http") && !csp.contains('*'),
        "{csp}"
    );
    // Issue 15, item 3: the plot playback. The embedded timeline (the
    // scene's own plot) has a total time and a scrubber; after the light
    // moved, Play fetches the new plot's timeline (`/timeline?...`) and
    // plays it: the time advances.
    let total = cdp.eval(&session, "window.umbraPlayback.total()");
    let total = total.as_f64().unwrap_or(0.0);
    assert!(total > 1.0, "playback total {total} s");
    let half = cdp.eval(
        &session,
        "(function () { var s = document.getElementById('playback-time'); s.value = '500'; s.dispatchEvent(new Event('input', { bubbles: true })); return window.umbraPlayback.time(); })()",
    );
    let half = half.as_f64().unwrap_or(-1.0);
    assert!(
        (half - total / 2.0).abs() < total * 0.01,
        "scrubbed to {half} of {total}"
    );
    cdp.eval(
        &session,
        "(function () { document.getElementById('playback-speed').value = '100'; document.getElementById('playback-play').click(); return true; })()",
    );
    let start = Instant::now();
    let played = loop {
        let r = cdp.eval(
            &session,
            "(function () { var n = document.getElementById('playback-note').textContent; return [window.umbraPlayback.time(), window.umbraPlayback.total(), n]; })()",
        );
        let t = r[0].as_f64().unwrap_or(0.0);
        let note = r[2].as_str().unwrap_or("").to_string();
        assert!(!note.contains("no timeline"), "{note}");
        if t > 0.5 && !note.contains("loading") {
            break (t, r[1].as_f64().unwrap_or(0.0), note);
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "the playback did not start: {r}"
        );
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(
        played.1 > 1.0 && played.1 != total,
        "the new plot's timeline: {played:?}"
    );
    let noise = cdp.console_noise();
    assert!(noise.is_empty(), "console messages:\n{}", noise.join("\n"));
    println!(
        "playback: the scene's plot {total:.1} s on the HP 7475A; after the light moved, the new plot {:.1} s, playing ({:?})",
        played.1, played.2
    );
    println!(
        "served page {url}?selftest=1: 12 light changes, both pictures redrawn each time; \
         the page's own redraw time, median: plot {:.1} ms (of which the fetch until the body \
         is in: {:.1} ms), printer {:.1} ms (target < 33 ms); no console messages",
        result["median_ms"]["plot"].as_f64().unwrap_or(f64::NAN),
        result["fetch_median_ms"]["plot"]
            .as_f64()
            .unwrap_or(f64::NAN),
        result["median_ms"]["print"].as_f64().unwrap_or(f64::NAN)
    );
}

/// The PNG's width and height, from its header.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert!(b.starts_with(b"\x89PNG"), "{} is not a PNG", path.display());
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

/// `pdftoppm -r DPI -png FILE PREFIX` in `dir`; the pages it wrote, in order.
fn pdftoppm(exe: &Path, dir: &Path, pdf: &str, dpi: u32) -> Vec<PathBuf> {
    let prefix = pdf.trim_end_matches(".pdf").to_string() + "-ppm";
    let o = run_limited(
        Command::new(exe)
            .current_dir(dir)
            .args(["-r", &dpi.to_string(), "-png", pdf, &prefix]),
        Duration::from_secs(120),
    );
    let log = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "pdftoppm failed on {pdf}:\n{log}");
    assert!(log.trim().is_empty(), "pdftoppm on {pdf} says:\n{log}");
    let mut pages: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(&format!("{prefix}-"))
        })
        .collect();
    pages.sort();
    pages
}

/// Issue 16: poppler's pdftoppm renders every PDF umbra writes, with the
/// page count and page size docs/lineprinter.md and docs/plotter.md give;
/// the plot's PDF draws what the emulator draws of the plot's HP-GL.
#[test]
fn pdftoppm_renders_every_pdf_with_the_right_pages() {
    let Some(exe) = client("pdftoppm") else {
        return;
    };
    print_version(&exe, &["-v"]);
    let dir = tempdir();
    let d = dir.path();
    let mut plots = 0;
    for scene in scenes() {
        let name = scene_name(&scene);
        // The plot: one page, the 250 x 180 mm frame.
        umbra_scene(d, "plot", &scene, &["-o", &format!("{name}.pdf")]);
        umbra_scene(d, "plot", &scene, &["-o", &format!("{name}.hpgl")]);
        let pages = pdftoppm(&exe, d, &format!("{name}.pdf"), 96);
        assert_eq!(pages.len(), 1, "{name}: plot pages");
        let (w, h) = png_size(&pages[0]);
        let want = ((250.0 / 25.4 * 96.0) as u32, (180.0 / 25.4 * 96.0) as u32);
        assert!(
            w.abs_diff(want.0) <= 1 && h.abs_diff(want.1) <= 1,
            "{name}: plot page {w}x{h} px, not {want:?}"
        );
        println!("{name}: plot: pdftoppm rendered 1 page of {w}x{h} px at 96 dpi");
        // With hatching and a pen a tone: more lines and layers.
        umbra_scene(
            d,
            "plot",
            &scene,
            &["--hatch", "--pen-per-tone", "-o", &format!("{name}-h.pdf")],
        );
        let hatched = pdftoppm(&exe, d, &format!("{name}-h.pdf"), 24);
        assert_eq!(hatched.len(), 1, "{name}: hatched plot pages");
        let (w, h) = png_size(&hatched[0]);
        let want = ((250.0 / 25.4 * 24.0) as u32, (180.0 / 25.4 * 24.0) as u32);
        assert!(
            w.abs_diff(want.0) <= 1 && h.abs_diff(want.1) <= 1,
            "{name}: hatched plot page {w}x{h} px, not {want:?}"
        );
        ok(
            d,
            &[
                "emulate",
                &format!("{name}.hpgl"),
                "--dpi",
                "96",
                "-o",
                &format!("{name}-emu.png"),
            ],
        );
        assert_same_drawing(
            &format!("{name}: pdftoppm of the plot's PDF vs emulated HPGL"),
            &pages[0],
            &d.join(format!("{name}-emu.png")),
        );
        // The printout: 180 lines from half an inch at 6 lpi, three
        // sheets of 14 7/8 x 11 inches; with pages of 60 lines, three
        // too, and of 90 lines, four; at 8 lpi, three; 80 columns by 60
        // lines fit one 9 1/2 inch sheet (docs/lineprinter.md, "PDF").
        let mut cases: Vec<(&[&str], usize, f64)> = vec![
            (&["--greenbar", "--text-layer"], 3, 14.875),
            (&["--page-lines", "90"], 4, 14.875),
        ];
        if name == "fig7a" {
            cases.extend_from_slice(&[
                (&[][..], 3, 14.875),
                (&["--page-lines", "60"], 3, 14.875),
                (&["--lpi", "8", "--greenbar"], 3, 14.875),
                (&["--columns", "80", "--lines", "60"], 1, 9.5),
            ]);
        }
        for (i, (extra, sheets, width_in)) in cases.into_iter().enumerate() {
            let file = format!("{name}-print{i}.pdf");
            let mut rest = vec!["-o", &file];
            rest.extend_from_slice(extra);
            umbra_scene(d, "print", &scene, &rest);
            let pages = pdftoppm(&exe, d, &file, 20);
            assert_eq!(pages.len(), sheets, "{name}: printout sheets {extra:?}");
            let want = ((width_in * 20.0f64).ceil() as u32, 220);
            for p in &pages {
                let (w, h) = png_size(p);
                assert!(
                    w.abs_diff(want.0) <= 1 && h.abs_diff(want.1) <= 1,
                    "{name}: sheet {w}x{h} px, not {want:?} {extra:?}"
                );
            }
            println!(
                "{name}: print {extra:?}: pdftoppm rendered {sheets} sheet(s) of {}x{} px at 20 dpi",
                want.0, want.1
            );
        }
        plots += 1;
    }
    assert!(plots >= 7);
}

/// Starts `ci/virtual_plotter.py` (the independent plotter) linked at
/// `link`; returns it once it printed the link.
fn python_plotter(python: &Path, link: &Path, args: &[&str]) -> std::process::Child {
    let mut child = Command::new(python)
        .arg(root().join("ci/virtual_plotter.py"))
        .arg("--link")
        .arg(link)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(child.stdout.as_mut().unwrap()),
        &mut first,
    )
    .unwrap();
    assert_eq!(first.trim(), link.to_str().unwrap());
    child
}

/// The report the independent plotter prints at the end.
fn python_report(child: std::process::Child) -> (Option<i32>, serde_json::Value, String) {
    let start = Instant::now();
    let mut child = child;
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("the independent virtual plotter did not end");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let report = out
        .lines()
        .rev()
        .find_map(|l| serde_json::from_str(l).ok())
        .unwrap_or_else(|| panic!("no report from the virtual plotter:\n{out}\n{err}"));
    (o.status.code(), report, err)
}

/// The serial line rates a 7475A's switches offer, 1200 and up.
const BAUD_RATES: [u32; 8] = [1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200];

/// Issue 16's acceptance: an independent virtual plotter on a
/// pseudo-terminal (ci/virtual_plotter.py: no code shared with umbra's
/// own; its buffer drained at the 7475A's 38.1 cm/s, ESC . B answered, the
/// line modelled at the baud rate) receives every fixture plot byte for
/// byte, with no overflow, from `umbra send`, into a 1024-byte (7475A)
/// and a 255-byte (7470A) buffer.
///
/// Why this subset covers "1200 to 115200 baud": every fixture plot goes
/// at 1200, 9600 and 115200 (the two ends of the range and the default),
/// and fig7a (1434 bytes, more than either buffer) at all eight rates
/// between. At 1200 and 2400 baud the line is slower than the pen and the
/// buffer holds 20 to 140 bytes at most; from 4800 (255 bytes) or 9600
/// (1 KB) up the pen is the slower and the buffer fills (the report's
/// `peak`): at 115200 the test checks that it came within a chunk (64
/// bytes) of full whenever the plot is larger than the buffer, so the
/// flow control, not the line's slowness, is what kept the bytes. 7470A
/// runs at 9600 and above query the plotter 20 to 150 times a plot.
///
/// The plotter's clock runs 10 times faster (--speed-up 10: the pen and
/// the modelled line alike, so which of them is the slower is as at the
/// real speed), which keeps the suite at about a minute; fig7a at 9600
/// and 115200 goes at the real speed. The speed-up cannot hide an
/// overflow: umbra sends at most what the plotter last said was free,
/// and between its answer and the chunk's arrival the plotter only
/// drains, whatever the clock.
#[test]
fn independent_virtual_plotter_receives_every_fixture_plot() {
    let Some(python) = client("python3") else {
        return;
    };
    let dir = tempdir();
    let d = dir.path();
    let mut runs = 0;
    let mut fixtures = 0;
    for scene in scenes().into_iter().flatten() {
        fixtures += 1;
        let name = scene_name(&Some(scene.clone()));
        let file = d.join(format!("{name}.hpgl"));
        ok(
            d,
            &[
                "plot",
                scene.to_str().unwrap(),
                "-o",
                file.to_str().unwrap(),
            ],
        );
        let want = std::fs::read(&file).unwrap();
        let bauds: Vec<u32> = if name == "fig7a" {
            BAUD_RATES.to_vec()
        } else {
            vec![1200, 9600, 115200]
        };
        for (device, buffer) in [("7475a-a4", 1024u64), ("7470a-a4", 255)] {
            for &baud in &bauds {
                let real = name == "fig7a" && (baud == 9600 || baud == 115200);
                let speed_up = if real { "1" } else { "10" };
                let (buffer_s, baud_s) = (buffer.to_string(), baud.to_string());
                let link = d.join(format!("vp-{name}-{buffer}-{baud}"));
                let capture = d.join(format!("got-{name}-{buffer}-{baud}.hpgl"));
                let child = python_plotter(
                    &python,
                    &link,
                    &[
                        "--buffer",
                        &buffer_s,
                        "--speed-up",
                        speed_up,
                        "--baud",
                        &baud_s,
                        "--capture",
                        capture.to_str().unwrap(),
                    ],
                );
                let t = Instant::now();
                ok(
                    d,
                    &[
                        "send",
                        file.to_str().unwrap(),
                        "--port",
                        link.to_str().unwrap(),
                        "--baud",
                        &baud_s,
                        "--device",
                        device,
                    ],
                );
                let (code, report, err) = python_report(child);
                let what = format!("{name} ({} bytes) {device} {baud} baud", want.len());
                println!(
                    "{what}{}: {report} ({:.1} s)",
                    if real { " (real speed)" } else { "" },
                    t.elapsed().as_secs_f64()
                );
                assert_eq!(code, Some(0), "{what}: {report}\n{err}");
                assert_eq!(report["lost"], 0, "{what}: {report}");
                assert_eq!(report["hpgl"], want.len() as u64, "{what}: {report}");
                assert_eq!(
                    std::fs::read(&capture).unwrap(),
                    want,
                    "{what}: not byte for byte"
                );
                assert!(report["queries"].as_u64().unwrap() >= 1, "{what}: {report}");
                let peak = report["peak"].as_u64().unwrap();
                assert!(peak <= buffer, "{what}: {report}");
                if baud == 115200 && want.len() as u64 > buffer {
                    assert!(
                        peak + 64 >= buffer,
                        "{what}: the buffer never came near full: {report}"
                    );
                }
                runs += 1;
            }
        }
    }
    assert!(fixtures >= 6);
    assert_eq!(runs, 2 * (BAUD_RATES.len() + 3 * (fixtures - 1)));
}

/// The independent plotter can fail: a plot written to the line without
/// flow control overflows its 255-byte buffer.
#[test]
fn independent_virtual_plotter_sees_an_overflow() {
    let Some(python) = client("python3") else {
        return;
    };
    let dir = tempdir();
    let d = dir.path();
    let file = d.join("p.hpgl");
    let scene = root().join("fixtures/paper/fig7f.scene");
    ok(
        d,
        &[
            "plot",
            scene.to_str().unwrap(),
            "-o",
            file.to_str().unwrap(),
        ],
    );
    let link = d.join("vp");
    let child = python_plotter(&python, &link, &["--buffer", "255"]);
    {
        let mut port = std::fs::OpenOptions::new().write(true).open(&link).unwrap();
        std::io::Write::write_all(&mut port, &std::fs::read(&file).unwrap()).unwrap();
    }
    let (code, report, _) = python_report(child);
    assert_eq!(code, Some(3), "{report}");
    assert!(report["lost"].as_u64().unwrap() > 0, "{report}");
}

/// Headless Firefox (`--screenshot`), with a fresh profile that prints the
/// page's console to standard output; its standard error carries the
/// page's uncaught errors as `JavaScript error: URL, line N: ...`.
fn firefox_shot(exe: &Path, url: &str, shot: &Path) -> (String, String) {
    let profile = tempdir();
    std::fs::write(
        profile.path().join("user.js"),
        "user_pref(\"devtools.console.stdout.content\", true);\n",
    )
    .unwrap();
    let o = run_limited(
        Command::new(exe)
            .args(["--headless", "--no-remote", "--profile"])
            .arg(profile.path())
            .arg("--screenshot")
            .arg(shot)
            .args(["--window-size=1400,6000", url]),
        Duration::from_secs(120),
    );
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    );
    assert!(
        o.status.success() && shot.exists(),
        "firefox failed on {url}:\n{err}"
    );
    (out, err)
}

/// The page's own errors and warnings in Firefox's output (its internal
/// services' messages, about the network it may not use here, left out).
fn page_errors(url_prefix: &str, err: &str) -> Vec<String> {
    err.lines()
        .filter(|l| {
            (l.starts_with("JavaScript error:") || l.starts_with("JavaScript warning:"))
                && l.contains(url_prefix)
        })
        .map(str::to_string)
        .collect()
}

/// Issue 15: the pages work in Firefox too. The file page's scripts run
/// without an error and draw the plot playback (its canvas has ink that
/// the same page without the playback script lacks); the served page, with
/// its live controls' script, loads without an error. (A screenshot is
/// taken at load: the live redraws themselves are measured in Chromium.)
#[test]
fn firefox_runs_the_preview_pages_without_script_errors() {
    let Some(exe) = client("firefox-esr") else {
        return;
    };
    print_version(&exe, &["--version"]);
    let dir = tempdir();
    let d = dir.path();
    for f in ["fig7e.scene", "town.inc"] {
        std::fs::copy(root().join("fixtures/paper").join(f), d.join(f)).unwrap();
    }
    let page = d.join("page.html");
    ok(d, &["preview", "fig7e.scene", "-o", page.to_str().unwrap()]);
    let html = std::fs::read_to_string(&page).unwrap();
    let at = html
        .find("document.getElementById(\"playback-data\")")
        .unwrap();
    let s0 = html[..at].rfind("<script>").unwrap();
    let s1 = at + html[at..].find("</script>").unwrap() + "</script>".len();
    let still = d.join("still.html");
    std::fs::write(&still, format!("{}{}", &html[..s0], &html[s1..])).unwrap();
    let mut inks = Vec::new();
    for (what, file) in [("page", &page), ("still", &still)] {
        let shot = d.join(format!("{what}.png"));
        let url = file_url(file);
        let (_, err) = firefox_shot(&exe, &url, &shot);
        let errors = page_errors(&url, &err);
        assert!(errors.is_empty(), "{what}: {}", errors.join("\n"));
        inks.push(Mask::load(&shot).count());
    }
    let drawn = inks[0].saturating_sub(inks[1]);
    assert!(
        drawn > 3000,
        "the playback canvas is not drawn in Firefox ({drawn} ink pixels)"
    );
    let (_guard, url) = serve(d, "fig7e.scene");
    wait_for_first_render(&url, Duration::from_secs(60));
    let shot = d.join("served.png");
    let (_, err) = firefox_shot(&exe, &url, &shot);
    let base = url.trim_end_matches('/');
    let errors = page_errors(base, &err);
    assert!(errors.is_empty(), "served page: {}", errors.join("\n"));
    let served = Mask::load(&shot).count();
    assert!(served > 3000, "the served page shows nothing in Firefox");
    println!(
        "firefox: file page and served page load without script errors; the playback canvas \
         drawn ({drawn} ink pixels), the served page {served} ink pixels"
    );
}
