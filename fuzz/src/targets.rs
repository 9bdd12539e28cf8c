//! The bodies of the fuzz targets, shared by the cargo-fuzz binaries
//! (`fuzz/fuzz_targets/*.rs`) and the stable-Rust smoke test of the
//! stability suite (`tests/stability/fuzz_smoke.rs`, which includes this
//! file with `#[path]`). Each body panics, with a message, exactly when it
//! finds a bug: a panic in the code under test, or a broken guarantee.

use super::check::{self, Rng};
use halftone::resolve::expand::Expander;
use halftone::{Frame, ResolveOptions, ScanPlan, View};
use plotter::hpgl;
use std::fmt::Write as _;
use std::path::Path;

/// Scenes larger than this many polyhedra are not resolved by
/// [`scene_parser`] (resolution would be correct but slow for a fuzzer).
pub const MAX_FUZZ_POLYHEDRA: u64 = 50;
/// Nor scenes with more vertices than this.
pub const MAX_FUZZ_VERTICES: u64 = 20_000;

/// Arbitrary bytes as scene text: parsing must not panic; a scene that
/// parses must resolve or fail without panicking; a small scene that
/// resolves must render at a small plan, with valid spans.
///
/// Text containing `include` is skipped: an include reads files, and a
/// fuzzer must not read the machine's files (`/dev/zero` never ends).
pub fn scene_parser(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if text.contains("include") {
        return;
    }
    let Ok(scene) = halftone::parse_str(&text, Path::new("fuzz.scene")) else {
        return;
    };
    // Resolution counts first and refuses huge scenes itself; only scenes it
    // would accept but that are slow to build are skipped here.
    if let Ok(mut ex) = Expander::new(&scene) {
        if let Ok((polyhedra, vertices)) = ex.count_scene() {
            if polyhedra > MAX_FUZZ_POLYHEDRA || vertices > MAX_FUZZ_VERTICES {
                return;
            }
        }
    }
    let Ok(model) = halftone::resolve(&scene, &ResolveOptions::default()) else {
        return;
    };
    let view = View::new(&model.camera, Frame::PRINTER);
    let plan = ScanPlan::uniform(Frame::PRINTER.height, 8);
    let spans = halftone::render(&model, &view, &plan);
    if let Err(e) = check::check_spans(&spans, &plan.lines) {
        panic!("invalid spans for the scene\n{text}\n{e}");
    }
    check_bands(&model, &view, &text);
}

/// The bands of a render keep their guarantees (issue 11).
fn check_bands(model: &halftone::Model, view: &View, text: &str) {
    let r = halftone::render::Renderer::new(model, view);
    let tol = halftone::render::BAND_TOLERANCE * view.frame.width.max(view.frame.height);
    let rows: Vec<f64> = (1..view.frame.height as u32).map(f64::from).collect();
    for lines in [&[][..], &rows[..]] {
        if let Err(e) = check::check_bands(&r.bands(lines), tol) {
            panic!("invalid bands for the scene\n{text}\n{e}");
        }
    }
}

/// Arbitrary bytes as HP-GL: the reader must not panic, and what it returns
/// must be bounded by the input: at most one point per input byte (plus
/// the starting point), every coordinate finite, at most
/// [`hpgl::MAX_WARNINGS`] warnings.
pub fn hpgl_reader(data: &[u8]) {
    let Ok((plot, warnings)) = hpgl::parse(data) else {
        return;
    };
    let points: usize = plot.strokes.iter().map(|s| s.points.len()).sum();
    assert!(
        points <= data.len() + 1,
        "{points} points from {} bytes",
        data.len()
    );
    assert!(points <= hpgl::MAX_POINTS, "{points} points: over the cap");
    assert!(
        warnings.len() <= hpgl::MAX_WARNINGS,
        "{} warnings",
        warnings.len()
    );
    for s in &plot.strokes {
        assert!(!s.points.is_empty(), "an empty stroke");
        assert!(
            s.points
                .iter()
                .all(|&(x, y)| x.is_finite() && y.is_finite()),
            "a coordinate is not finite: {s:?}"
        );
    }
}

/// Reads bytes as small numbers; past the end, zeros.
struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

impl Bytes<'_> {
    fn byte(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    /// One of 256 evenly spaced values in [lo, hi]: coarse on purpose, so
    /// that coincidences (touching, flush, aligned) are frequent.
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.byte() as f64 / 255.0
    }
}

/// The scene text that [`random_scene`] renders for these bytes.
///
/// Up to six objects, one per cell of a 3 x 2 grid of cells 3 wide (so they
/// cannot interpenetrate, but may touch where a box reaches its cell's
/// edge): rotated boxes, tetrahedra, octahedra, and boxes stacked on boxes;
/// the ground on or off; a camera outside everything looking at the grid
/// (sometimes fitted: `fit`);
/// a light often axis-aligned (parallel to faces, along face normals,
/// grazing equal heights), otherwise anywhere above the horizon (anywhere
/// at all without ground); reflection coefficients in [0, 1].
pub fn random_scene_text(data: &[u8]) -> String {
    let mut b = Bytes { data, pos: 0 };
    let ground = b.byte() % 4 != 0;
    let n = 1 + b.byte() % 6;
    let mut s = String::new();
    let (az, el, dist) = (
        b.range(0.0, 360.0),
        b.range(if ground { 5.0 } else { -80.0 }, 80.0),
        b.range(9.0, 25.0),
    );
    let (az, el) = (az.to_radians(), el.to_radians());
    let centre = (3.0, 1.5, 0.6);
    let eye = (
        centre.0 + dist * el.cos() * az.cos(),
        centre.1 + dist * el.cos() * az.sin(),
        centre.2 + dist * el.sin(),
    );
    let look = (
        centre.0 + b.range(-2.0, 2.0),
        centre.1 + b.range(-1.0, 1.0),
        centre.2 + b.range(-0.5, 0.5),
    );
    let fov = b.range(25.0, 90.0);
    // A wide lens draws a fitted camera instead (issue 15): above 85
    // degrees `fit` with the look-at point, from 80 to 85 `fit` alone.
    let lens = if fov > 85.0 {
        "fit".to_string()
    } else {
        format!("fov {fov:.6}")
    };
    if fov > 80.0 && fov <= 85.0 {
        let _ = writeln!(
            s,
            "camera {{ eye {:.9} {:.9} {:.9}  fit }}",
            eye.0, eye.1, eye.2
        );
    } else {
        let _ = writeln!(
            s,
            "camera {{ eye {:.9} {:.9} {:.9}  look_at {:.9} {:.9} {:.9}  {lens} }}",
            eye.0, eye.1, eye.2, look.0, look.1, look.2
        );
    }
    let (laz, lel) = (
        b.range(0.0, 360.0).to_radians(),
        b.range(if ground { 0.05 } else { -89.0 }, 89.9)
            .to_radians(),
    );
    // Often an axis-aligned light: exactly parallel to faces, along face
    // normals, grazing the tops of equally tall boxes.
    let special = b.byte();
    if special < 96 {
        let dirs = [
            "1 0 0", "0 1 0", "-1 0 0", "1 1 0", "1 0 1", "0 1 1", "1 1 1", "0 0 1", "-1 1 1",
            "1 -1 2",
        ];
        let _ = writeln!(
            s,
            "light {{ direction {} }}",
            dirs[special as usize % dirs.len()]
        );
    } else {
        let _ = writeln!(
            s,
            "light {{ direction {:.9} {:.9} {:.9} }}",
            lel.cos() * laz.cos(),
            lel.cos() * laz.sin(),
            lel.sin()
        );
    }
    if ground {
        let _ = writeln!(s, "ground {{ k {:.4} }}", b.range(0.0, 1.0));
    } else {
        s.push_str("ground off\n");
    }
    for j in 0..n {
        let (cx, cy) = (3.0 * (j % 3) as f64, 3.0 * (j / 3) as f64);
        let (x, y) = (cx + b.range(-0.5, 0.5), cy + b.range(-0.5, 0.5));
        // On the ground (a zero byte is common), floating, or anywhere
        // without ground.
        let z = if ground {
            (b.range(-0.6, 1.4)).max(0.0)
        } else {
            b.range(-1.5, 1.5)
        };
        let k = b.range(0.0, 1.0);
        let turn = b.range(0.0, 180.0);
        match b.byte() % 4 {
            0 => {
                // Half-sizes up to 0.8: with an offset of 0.5, a turned box
                // may reach a neighbour (touching, or refused by resolution).
                let (sx, sy, sz) = (b.range(0.2, 1.6), b.range(0.2, 1.6), b.range(0.2, 1.6));
                let _ = writeln!(s, "box {{ size {sx:.6} {sy:.6} {sz:.6}  rotate {turn:.6} about z  at {x:.6} {y:.6} {z:.6}  k {k:.4} }}");
            }
            1 => {
                let (r, h) = (b.range(0.3, 1.0), b.range(0.3, 2.0));
                let _ = writeln!(s, "tetrahedron {{ radius {r:.6} height {h:.6}  rotate {turn:.6} about z  at {x:.6} {y:.6} {z:.6}  k {k:.4} }}");
            }
            2 => {
                let r = b.range(0.3, 1.0);
                let tilt = if ground { 0.0 } else { b.range(0.0, 90.0) };
                let _ = writeln!(
                    s,
                    "octahedron {{ radius {r:.6}  rotate {tilt:.6} about x  rotate {turn:.6} about z  at {x:.6} {y:.6} {z:.6}  k {k:.4} }}"
                );
            }
            _ => {
                // A box on a box: they share the plane of the lower top.
                let (sx, sy, sz) = (b.range(0.5, 1.4), b.range(0.5, 1.4), b.range(0.2, 1.0));
                let (tx, ty, tz) = (
                    sx * b.range(0.2, 1.0),
                    sy * b.range(0.2, 1.0),
                    b.range(0.2, 1.0),
                );
                let _ = writeln!(
                    s,
                    "group {{ box {{ size {sx:.6} {sy:.6} {sz:.6} }}  box {{ size {tx:.6} {ty:.6} {tz:.6}  at 0 0 {sz:.6} }}  rotate {turn:.6} about z  at {x:.6} {y:.6} {z:.6}  k {k:.4} }}"
                );
            }
        }
    }
    s
}

/// Bytes to a small random scene ([`random_scene_text`]): it must parse;
/// if it resolves (the camera may be refused, e.g. looking straight down
/// with the default up), the render must have valid spans and agree with
/// the ray-casting oracle at sampled points away from span boundaries (see
/// [`check`]).
pub fn random_scene(data: &[u8]) {
    let text = random_scene_text(data);
    let scene = match halftone::parse_str(&text, Path::new("random.scene")) {
        Ok(s) => s,
        Err(e) => panic!("the generated scene does not parse: {e}\n{text}"),
    };
    let Ok(model) = halftone::resolve(&scene, &ResolveOptions::default()) else {
        return;
    };
    let frame = Frame::PRINTER;
    let view = View::new(&model.camera, frame);
    // A few cell-centre scanlines and a few at byte-chosen positions.
    let mut lines: Vec<f64> = (0..12).map(|i| i as f64 * 15.0 + 7.5).collect();
    lines.extend(
        data.iter()
            .rev()
            .take(6)
            .map(|&x| x as f64 * frame.height / 256.0 + 0.25),
    );
    lines.sort_by(f64::total_cmp);
    lines.dedup();
    let plan = ScanPlan { lines };
    let spans = halftone::render(&model, &view, &plan);
    if let Err(e) = check::check_spans(&spans, &plan.lines) {
        panic!("invalid spans for the scene\n{text}\n{e}");
    }
    let seed = data.iter().fold(0u64, |h, &x| h.rotate_left(5) ^ x as u64);
    let mut rng = Rng(seed);
    if let Err(e) = check::agree(&model, &view, &spans, 135, 20, &mut rng) {
        panic!("the render disagrees with the oracle for the scene\n{text}\n{e}");
    }
    // Dropping the shadows on a face that a nearer caster's shadow there
    // covers changes no span, bit for bit (docs/algorithm.md, "Covered
    // shadows, skipped"): every row's middle line, against the renderer
    // that keeps them all.
    let rows = ScanPlan::per_row(frame.height.ceil() as u32, 1);
    let kept = halftone::render::Renderer::new_keeping_covered_shadows(&model, &view).scan(&rows);
    if halftone::render(&model, &view, &rows) != kept {
        panic!("dropping the covered shadows changed the spans of the scene\n{text}");
    }
    check_bands(&model, &view, &text);
    let bands = halftone::render_bands(&model, &view, &[]);
    if let Err(e) = check::agree_bands(&model, &view, &bands, 2000, &mut rng) {
        panic!("the bands disagree with the oracle for the scene\n{text}\n{e}");
    }
}
