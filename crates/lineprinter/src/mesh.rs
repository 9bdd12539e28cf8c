//! Spans to the tone mesh: one darkness, then one tone, per character cell.
//!
//! The printer frame's unit is one cell (`halftone::Frame::printer`), so a
//! render of `columns` x `lines` gives spans of width `columns` and height
//! `lines`; cell `(c, r)` covers `[c, c + 1) x [r, r + 1)`. A scanline at
//! `v` belongs to row `floor(v)`.
//!
//! - [`Sampling::Centre`]: the darkness of the span covering `u = c + 0.5`
//!   (the span to the right at a boundary, as `Spans::at`) on the row's
//!   scanline nearest the row centre — the paper's one sample per mesh cell
//!   (render with `ScanPlan::cell_centres`).
//! - [`Sampling::Area`]: the darkness integrated exactly over `[c, c + 1]`
//!   from the spans of every scanline of the row, averaged over the row's
//!   scanlines (render with `ScanPlan::per_row(lines, n)`). No raster: span
//!   ends are exact.
//!
//! A row without a scanline takes the nearest scanline's values; spans
//! without any scanline give blank paper. Tone `t = min(T - 1, floor(T d))`.

use halftone::{Span, Spans};

/// How a cell's darkness is taken from the spans.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// One point sample at the cell centre.
    Centre,
    /// The mean darkness over the cell area (exact in x, averaged over the
    /// row's scanlines in y).
    Area,
}

/// The scanlines per row that `umbra print` renders by default (see
/// docs/lineprinter.md for the measurement behind the choice).
pub const DEFAULT_SAMPLES: u32 = 4;

/// How to build a tone mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct MeshOptions {
    /// Tone steps T, 2..=64. Default: 20 (the paper's).
    pub tones: u32,
    /// Default: [`Sampling::Area`].
    pub sampling: Sampling,
}

impl MeshOptions {
    /// 20 tones, area sampling.
    pub const DEFAULT: MeshOptions = MeshOptions {
        tones: 20,
        sampling: Sampling::Area,
    };

    /// The options for `samples` scanlines per row: one sample means a
    /// point sample at the cell centre, more mean area averaging.
    pub fn for_samples(tones: u32, samples: u32) -> MeshOptions {
        let sampling = if samples <= 1 {
            Sampling::Centre
        } else {
            Sampling::Area
        };
        MeshOptions { tones, sampling }
    }

    /// With `tones` tone steps.
    pub fn with_tones(mut self, tones: u32) -> MeshOptions {
        self.tones = tones;
        self
    }

    /// With `sampling`.
    pub fn with_sampling(mut self, sampling: Sampling) -> MeshOptions {
        self.sampling = sampling;
        self
    }
}

impl Default for MeshOptions {
    fn default() -> Self {
        MeshOptions::DEFAULT
    }
}

/// How `umbra print` takes each cell's darkness: exactly from the bands,
/// or from `n` scanlines per row (`n = 1`: the paper's one sample at the
/// cell centre).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Samples {
    /// The exact area average ([`crate::area`]).
    Exact,
    /// `n` scanlines per row, 1..=1024.
    PerRow(u32),
}

impl std::fmt::Display for Samples {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Samples::Exact => f.write_str("exact"),
            Samples::PerRow(n) => write!(f, "{n}"),
        }
    }
}

impl std::str::FromStr for Samples {
    type Err = String;
    /// `exact`, or a number of scanlines per row in 1..=1024.
    fn from_str(s: &str) -> Result<Samples, String> {
        if s.eq_ignore_ascii_case("exact") {
            return Ok(Samples::Exact);
        }
        match s.parse::<u32>() {
            Ok(n) if (1..=1024).contains(&n) => Ok(Samples::PerRow(n)),
            _ => Err(format!(
                "{s:?} is neither `exact` nor a number of scanlines per row in 1..=1024"
            )),
        }
    }
}

/// Renders `model` through `view` (a printer frame of whole cells) and
/// takes the tone mesh as `samples` says.
pub fn render_tone_mesh(
    model: &halftone::Model,
    view: &halftone::View,
    samples: Samples,
    tones: u32,
) -> ToneMesh {
    render_tone_mesh_threads(model, view, samples, tones, 1)
}

/// [`render_tone_mesh`] with the scan of sampled rows on up to `threads`
/// threads (the same mesh, cell for cell; a large scene's rows a batch at
/// a time, see [`ROWS_AT_ONCE`]). `Samples::Exact` sweeps on one thread.
pub fn render_tone_mesh_threads(
    model: &halftone::Model,
    view: &halftone::View,
    samples: Samples,
    tones: u32,
    threads: usize,
) -> ToneMesh {
    match samples {
        Samples::Exact => {
            crate::area::tone_mesh_trapezoids(&halftone::render_trapezoids(model, view), tones)
        }
        Samples::PerRow(n) => sampled_tone_mesh(model, view, n, tones, threads, None),
    }
}

/// Rows of the mesh scanned together on a large scene (see
/// [`render_tone_mesh_threads`]): each batch's spans turned into its rows
/// and dropped.
pub const ROWS_AT_ONCE: u32 = 12;

/// From this many front faces kept for the plan the sampled mesh is
/// scanned [`ROWS_AT_ONCE`] rows at a time; below it, all at once (each
/// batch starts its scan afresh: 1 % more instructions for the 10 k
/// grazing forest, 39 k faces, whose spans take a few MB; 1 M boxes keep
/// 649 k faces and 54 MB of spans).
pub const ROWS_AT_ONCE_MIN_FACES: usize = 100_000;

/// The tone mesh from `n` scanlines a row: the renderer built for the
/// plan ([`halftone::render::PlanRenderer`]), its spans turned into
/// tones. On a large scene the rows are scanned [`ROWS_AT_ONCE`] at a
/// time (`rows_at_once` overrides it, for tests), each batch's spans
/// turned into its rows and dropped: a row's tones depend only on its own
/// scanlines and a scanline's spans only on the line, so the mesh is the
/// one [`tone_mesh`] makes of the whole plan's spans, cell for cell, and
/// the spans of the whole frame (54 MB for 1 M boxes) are never all held.
fn sampled_tone_mesh(
    model: &halftone::Model,
    view: &halftone::View,
    n: u32,
    tones: u32,
    threads: usize,
    rows_at_once: Option<u32>,
) -> ToneMesh {
    let lines = frame_size(view.frame.height);
    let per = n.max(1);
    // (`cell_centres` is `per_row` with one line a row.)
    let plan = halftone::ScanPlan::per_row(lines, per);
    let options = MeshOptions::for_samples(tones, n);
    let renderer = halftone::render::Renderer::for_plan(model, view, &plan, threads);
    let at_once = rows_at_once.unwrap_or(if renderer.counts().0 >= ROWS_AT_ONCE_MIN_FACES {
        ROWS_AT_ONCE
    } else {
        lines
    });
    let at_once = at_once.clamp(1, lines.max(1));
    let mut mesh = ToneMesh::blank(frame_size(view.frame.width), lines, options.tones);
    let w = mesh.columns() as usize;
    let cells = &mut mesh.mesh.cells;
    let mut r0 = 0;
    while r0 < lines {
        let r1 = (r0 + at_once).min(lines);
        // `per_row` and `cell_centres` give each row `per` lines, in order.
        let spans = renderer.scan_lines((r0 * per) as usize..(r1 * per) as usize, threads);
        fill_rows(
            &spans,
            &options,
            lines,
            r0 as usize..r1 as usize,
            &mut cells[r0 as usize * w..r1 as usize * w],
        );
        r0 = r1;
    }
    mesh
}

/// A mesh of values per cell, row-major, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh<T> {
    pub columns: u32,
    pub lines: u32,
    /// `columns * lines` values, row `r` at `r * columns..(r + 1) * columns`.
    pub cells: Vec<T>,
}

impl<T: Copy> Mesh<T> {
    /// The value of cell `(c, r)`.
    pub fn get(&self, c: u32, r: u32) -> T {
        self.cells[r as usize * self.columns as usize + c as usize]
    }

    /// Row `r`.
    pub fn row(&self, r: u32) -> &[T] {
        let w = self.columns as usize;
        &self.cells[r as usize * w..(r as usize + 1) * w]
    }
}

/// The darkness of every cell, each in [0, 1].
pub type DarknessMesh = Mesh<f64>;

/// The tone of every cell.
///
/// # Guarantees
///
/// Every tone is below `tones`.
#[derive(Clone, Debug, PartialEq)]
pub struct ToneMesh {
    pub mesh: Mesh<u8>,
    /// Tone steps T.
    pub tones: u32,
}

impl ToneMesh {
    /// `columns` x `lines` cells of tone 0, with `tones` tone steps
    /// (clamped to 2..=64, as [`MeshOptions::tones`]).
    fn blank(columns: u32, lines: u32, tones: u32) -> ToneMesh {
        ToneMesh {
            mesh: Mesh {
                columns,
                lines,
                cells: vec![0; columns as usize * lines as usize],
            },
            tones: tones.clamp(2, 64),
        }
    }

    /// Columns.
    pub fn columns(&self) -> u32 {
        self.mesh.columns
    }
    /// Lines.
    pub fn lines(&self) -> u32 {
        self.mesh.lines
    }
    /// The tone of cell `(c, r)`.
    pub fn get(&self, c: u32, r: u32) -> u8 {
        self.mesh.get(c, r)
    }
    /// The tones of row `r`.
    pub fn row(&self, r: u32) -> &[u8] {
        self.mesh.row(r)
    }
}

/// The tone of darkness `d` with `tones` steps: `min(T - 1, floor(T d))`.
///
/// `d` is clamped to [0, 1] first (NaN counts as 0). Computed as a
/// saturating float-to-integer conversion of `T d`, which for `T d >= 0`
/// is `floor(T d)` and maps NaN and negatives to 0: no `floor` call (a libm
/// call on the x86-64 baseline) and no threshold search.
#[inline]
pub fn tone_of(d: f64, tones: u32) -> u8 {
    let tones = tones.clamp(2, 255);
    tone_unclamped(d, tones as f64, tones - 1)
}

/// [`tone_of`] with `t = T as f64` and `top = T - 1` precomputed, `T` in
/// 2..=255. Identical results: for `d` in [0, 1] `t d` is at most `t`
/// (then capped at `top`), for `d > 1` capped too, for `d < 0` and NaN the
/// saturating conversion gives 0, exactly what clamping first gives.
#[inline(always)]
fn tone_unclamped(d: f64, t: f64, top: u32) -> u8 {
    ((t * d) as u32).min(top) as u8
}

/// The darkness of every cell of the frame the spans cover.
pub fn darkness_mesh(spans: &Spans, sampling: Sampling) -> DarknessMesh {
    let columns = frame_size(spans.width);
    let lines = frame_size(spans.height);
    let w = columns as usize;
    let mut cells = vec![0.0; w * lines as usize];
    if spans.is_empty() || w == 0 {
        return Mesh {
            columns,
            lines,
            cells,
        };
    }
    let rows = Rows::new(spans, lines);
    let mut scratch = Scratch::default();
    for (r, out) in cells.chunks_exact_mut(w).enumerate() {
        match sampling {
            Sampling::Centre => sample_centres(spans.line(rows.centre_line(r)).1, out, |d| d),
            Sampling::Area => rows.area(r, &mut scratch, |c0, c1, sum, n| {
                out[c0..c1].fill((sum / n).clamp(0.0, 1.0));
            }),
        }
    }
    Mesh {
        columns,
        lines,
        cells,
    }
}

/// The tone mesh of the spans: [`darkness_mesh`], then [`tone_of`] per
/// cell. The tone count is clamped to 2..=64.
///
/// Computed row by row without the darkness mesh, one tone per run of
/// cells of equal darkness (with [`Sampling::Centre`] per span, with
/// [`Sampling::Area`] per run of cells that no span end crosses on any of
/// the row's scanlines, and per crossed cell), filled into the run: linear
/// in spans and runs per row, no search per cell, results identical to the
/// two steps.
pub fn tone_mesh(spans: &Spans, options: &MeshOptions) -> ToneMesh {
    let lines = frame_size(spans.height);
    let mut mesh = ToneMesh::blank(frame_size(spans.width), lines, options.tones);
    fill_rows(
        spans,
        options,
        lines,
        0..lines as usize,
        &mut mesh.mesh.cells,
    );
    mesh
}

/// The tones of rows `rows` (of `lines`) from `spans` into `out` (those
/// rows' cells), as [`tone_mesh`] takes them.
fn fill_rows(
    spans: &Spans,
    options: &MeshOptions,
    lines: u32,
    rows: std::ops::Range<usize>,
    out: &mut [u8],
) {
    let tones = options.tones.clamp(2, 64);
    let (t, top) = (tones as f64, tones - 1);
    let w = frame_size(spans.width) as usize;
    if spans.is_empty() || w == 0 {
        return;
    }
    let all = Rows::new(spans, lines);
    let cells = rows.zip(out.chunks_exact_mut(w));
    match options.sampling {
        Sampling::Centre => {
            for (r, out) in cells {
                let line = spans.line(all.centre_line(r)).1;
                sample_centres(line, out, |d| tone_unclamped(d, t, top));
            }
        }
        Sampling::Area => {
            let mut scratch = Scratch::default();
            for (r, out) in cells {
                all.area(r, &mut scratch, |c0, c1, sum, n| {
                    let tone = tone_unclamped((sum / n).clamp(0.0, 1.0), t, top);
                    // Most runs are one cell: no memset call for them.
                    if c1 == c0 + 1 {
                        out[c0] = tone;
                    } else {
                        out[c0..c1].fill(tone);
                    }
                });
            }
        }
    }
}

/// The scanlines of each row of a render.
struct Rows<'a> {
    spans: &'a Spans,
    /// The cells per row.
    columns: usize,
    /// `(start, end)`: the scanlines `start..end` of each row, or of the
    /// nearest scanline when the row has none.
    groups: Vec<(usize, usize)>,
}

impl<'a> Rows<'a> {
    /// `spans` must not be empty.
    fn new(spans: &'a Spans, lines: u32) -> Rows<'a> {
        // Scanlines are in increasing v.
        let mut groups: Vec<(usize, usize)> = vec![(0, 0); lines as usize];
        let mut i = 0;
        for (r, g) in groups.iter_mut().enumerate() {
            while i < spans.len() && row_of(spans.lines[i], lines) < r {
                i += 1;
            }
            let start = i;
            let mut end = i;
            while end < spans.len() && row_of(spans.lines[end], lines) == r {
                end += 1;
            }
            *g = if start == end {
                let k = nearest_line(spans, r as f64 + 0.5);
                (k, k + 1)
            } else {
                (start, end)
            };
            i = end;
        }
        Rows {
            spans,
            columns: frame_size(spans.width) as usize,
            groups,
        }
    }

    /// The scanline of row `r` nearest the row centre (the first on a tie).
    fn centre_line(&self, r: usize) -> usize {
        let (start, end) = self.groups[r];
        let centre = r as f64 + 0.5;
        let lines = &self.spans.lines;
        (start..end)
            .min_by(|&a, &b| {
                (lines[a] - centre)
                    .abs()
                    .total_cmp(&(lines[b] - centre).abs())
            })
            .unwrap_or(start)
    }

    /// The darkness integrated over each cell of row `r`, summed over the
    /// row's scanlines: `emit(c0, c1, sum, n)` for cells `c0..c1` of equal
    /// sum, `n` the number of scanlines, in order across the row.
    ///
    /// A sweep over the cells that jumps from span end to span end: where
    /// every scanline has one span over a whole run of cells (or none), the
    /// run's cells have one sum, `darkness` added per scanline; a cell
    /// with a span end inside it on some scanline is summed exactly, span
    /// by span. The sums are bit-identical to [`integrate`] (same terms,
    /// same order: scanline by scanline, span by span, `darkness * 1.0`
    /// being `darkness`), which remains the way for scanlines whose spans
    /// overlap (never from `halftone::render`).
    fn area(&self, r: usize, scratch: &mut Scratch, mut emit: impl FnMut(usize, usize, f64, f64)) {
        let (start, end) = self.groups[r];
        let n = (end - start) as f64;
        let w = self.columns;
        let wf = w as f64;
        let Scratch {
            pieces,
            cursors,
            sums,
        } = scratch;
        // The pieces of every scanline of the row, each scanline's closed
        // by a sentinel that starts and ends at infinity.
        pieces.clear();
        cursors.clear();
        let mut ordered = true;
        for k in start..end {
            cursors.push(pieces.len());
            let mut prev = 0.0;
            for s in self.spans.line(k).1 {
                if let Some(p) = Piece::of(s, wf) {
                    ordered &= p.x0 >= prev;
                    prev = p.x1;
                    pieces.push(p);
                }
            }
            pieces.push(Piece::END);
        }
        if !ordered {
            sums.clear();
            sums.resize(w, 0.0);
            for k in start..end {
                integrate(self.spans.line(k).1, sums);
            }
            for (c, &sum) in sums.iter().enumerate() {
                emit(c, c + 1, sum, n);
            }
            return;
        }
        let mut c = 0;
        while c < w {
            let cf = c as f64;
            // The end of the run of cells from c on which no scanline
            // changes piece (c itself when a piece end lies inside cell c).
            let mut next = w;
            for at in cursors.iter_mut() {
                while pieces[*at].x1 <= cf {
                    *at += 1;
                }
                let p = &pieces[*at];
                next = next.min(if p.x0 <= cf { p.floor1 } else { p.floor0 });
            }
            let mut sum = 0.0;
            if next > c {
                for &at in cursors.iter() {
                    let p = &pieces[at];
                    if p.x0 <= cf {
                        sum += p.darkness;
                    }
                }
                emit(c, next, sum, n);
                c = next;
            } else {
                let hi_c = cf + 1.0;
                for &at in cursors.iter() {
                    for p in &pieces[at..] {
                        if p.x0 >= hi_c {
                            break;
                        }
                        // max and min: the pieces hold no NaN.
                        let lo = if p.x0 > cf { p.x0 } else { cf };
                        let hi = if p.x1 < hi_c { p.x1 } else { hi_c };
                        if hi > lo {
                            sum += p.darkness * (hi - lo);
                        }
                    }
                }
                emit(c, c + 1, sum, n);
                c += 1;
            }
        }
    }
}

/// Buffers reused from row to row by [`Rows::area`].
#[derive(Default)]
struct Scratch {
    pieces: Vec<Piece>,
    cursors: Vec<usize>,
    sums: Vec<f64>,
}

/// A span as the integration sees it: clipped to [0, w], not empty, not
/// blank (a blank span adds nothing), with the cells of its ends.
#[derive(Clone, Copy)]
struct Piece {
    x0: f64,
    x1: f64,
    darkness: f64,
    /// floor(x0), floor(x1).
    floor0: usize,
    floor1: usize,
}

impl Piece {
    /// After the last piece of a scanline.
    const END: Piece = Piece {
        x0: f64::INFINITY,
        x1: f64::INFINITY,
        darkness: 0.0,
        floor0: usize::MAX,
        floor1: usize::MAX,
    };

    /// The piece of `s` in a frame of width `wf`, as [`integrate`] clips.
    #[inline(always)]
    fn of(s: &Span, wf: f64) -> Option<Piece> {
        let (x0, x1) = (s.x0.max(0.0), s.x1.min(wf));
        if x1 <= x0 || s.darkness == 0.0 {
            None
        } else {
            // 0 <= x0 < x1 <= w <= u32::MAX: the conversions are floors
            // (and through u32 much cheaper than to usize).
            Some(Piece {
                x0,
                x1,
                darkness: s.darkness,
                floor0: x0 as u32 as usize,
                floor1: x1 as u32 as usize,
            })
        }
    }
}

pub(crate) fn frame_size(x: f64) -> u32 {
    if x.is_finite() && x > 0.0 {
        x.round().min(u32::MAX as f64) as u32
    } else {
        0
    }
}

/// `floor(v)` clamped to the rows: the saturating conversion is `floor` for
/// `v >= 0` and 0 for negatives and NaN (u32::MAX above, clamped too).
fn row_of(v: f64, lines: u32) -> usize {
    (v as u32).min(lines.saturating_sub(1)) as usize
}

fn nearest_line(spans: &Spans, v: f64) -> usize {
    let k = spans.lines.partition_point(|&x| x < v);
    if k == 0 {
        0
    } else if k == spans.len() || (v - spans.lines[k - 1]) <= (spans.lines[k] - v) {
        k - 1
    } else {
        k
    }
}

/// Point samples at u = c + 0.5: `value` of the darkness of the span
/// covering it, the right one at a boundary (`x1 <= u` moves on), the last
/// span beyond its end, 0 for no span. One sweep over spans and cells,
/// `value` once per span.
fn sample_centres<T: Copy>(line: &[Span], out: &mut [T], value: impl Fn(f64) -> T) {
    let Some((last, init)) = line.split_last() else {
        out.fill(value(0.0));
        return;
    };
    let w = out.len();
    let mut c = 0;
    for s in init {
        if c == w {
            return;
        }
        let x1 = s.x1;
        let start = c;
        // Not `x1 <= u`: stays for x1 > u, and for a NaN x1.
        while c < w && x1.partial_cmp(&(c as f64 + 0.5)).is_none_or(|o| o.is_gt()) {
            c += 1;
        }
        if c > start {
            out[start..c].fill(value(s.darkness));
        }
    }
    out[c..].fill(value(last.darkness));
}

/// Adds the exact integral of darkness over [c, c + 1] to `out[c]`: for
/// each span `darkness * (min(x1, c + 1) - max(x0, c))` in its first and
/// last cell, and `darkness` itself in the cells between (where that
/// product is exactly `darkness * 1.0`).
fn integrate(line: &[Span], out: &mut [f64]) {
    let w = out.len();
    let wf = w as f64;
    for s in line {
        let (x0, x1) = (s.x0.max(0.0), s.x1.min(wf));
        if x1 <= x0 || s.darkness == 0.0 {
            continue;
        }
        // 0 <= x0 < x1 <= w: the conversions are floor(x0) and, corrected,
        // ceil(x1); c0 < c1 <= w.
        let c0 = x0 as usize;
        let f1 = x1 as usize;
        let c1 = if (f1 as f64) < x1 { f1 + 1 } else { f1 }.min(w);
        let d = s.darkness;
        let mut add = |c: usize| {
            let lo = x0.max(c as f64);
            let hi = x1.min(c as f64 + 1.0);
            if hi > lo {
                out[c] += d * (hi - lo);
            }
        };
        let last = c1 - 1;
        add(c0);
        if last > c0 {
            add(last);
            for v in &mut out[c0 + 1..last] {
                *v += d;
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use halftone::{Light, Surface};
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

    /// Scanned a few rows at a time, the mesh is the one made of the whole
    /// plan's spans, cell for cell: the paper's fixtures, a box grid and
    /// the grazing forest, one and four lines a row, batches of 1, 5 and
    /// 12 rows (the last one shorter), one and two threads.
    #[test]
    fn rows_scanned_in_batches_make_the_same_mesh() {
        let model = |path: &str| {
            let path = format!("{}/../../fixtures/{path}", env!("CARGO_MANIFEST_DIR"));
            let scene = halftone::parse_file(std::path::Path::new(&path)).unwrap();
            let frame = halftone::Frame::PRINTER;
            halftone::resolve(&scene, &halftone::ResolveOptions { frame, tones: 20 }).unwrap()
        };
        for path in [
            "paper/fig7e.scene",
            "paper/fig7c.scene",
            "scale/boxes-10k.scene",
            "scale/forest-grazing-1k.scene",
        ] {
            let m = model(path);
            let view = halftone::View::new(&m.camera, halftone::Frame::PRINTER);
            for n in [1, 4] {
                let whole = sampled_tone_mesh(&m, &view, n, 20, 1, Some(u32::MAX));
                let plan = halftone::ScanPlan::per_row(180, n);
                let direct = tone_mesh(
                    &halftone::render(&m, &view, &plan),
                    &MeshOptions::for_samples(20, n),
                );
                assert_eq!(whole, direct, "{path}: the renderer for the plan");
                for (at_once, threads) in [(1, 1), (5, 2), (12, 1), (12, 2)] {
                    let batched = sampled_tone_mesh(&m, &view, n, 20, threads, Some(at_once));
                    assert_eq!(
                        batched, whole,
                        "{path}: {n} a row, {at_once} rows at once, {threads} threads"
                    );
                }
                assert_eq!(
                    sampled_tone_mesh(&m, &view, n, 20, 2, None),
                    whole,
                    "{path}: default"
                );
            }
        }
    }

    /// Spans from per-scanline lists of (x1, darkness); x0 follows.
    pub(crate) fn spans_from(width: f64, height: f64, lines: &[(f64, Vec<(f64, f64)>)]) -> Spans {
        let mut s = Spans {
            width,
            height,
            ..Default::default()
        };
        s.starts.push(0);
        for (v, parts) in lines {
            s.lines.push(*v);
            let mut x0 = 0.0;
            for &(x1, darkness) in parts {
                let (surface, light) = if darkness == 0.0 {
                    (Surface::Background, Light::None)
                } else {
                    (
                        Surface::Ground,
                        Light::Lit {
                            cos: 1.0 - darkness,
                        },
                    )
                };
                s.spans.push(Span {
                    x0,
                    x1,
                    surface,
                    light,
                    darkness,
                    left_edge: None,
                });
                x0 = x1;
            }
            s.starts.push(s.spans.len());
        }
        s
    }

    #[test]
    fn tone_of_follows_the_design_formula() {
        assert_eq!(tone_of(0.0, 20), 0);
        assert_eq!(tone_of(0.0499, 20), 0);
        assert_eq!(tone_of(0.05, 20), 1);
        assert_eq!(tone_of(0.999, 20), 19);
        assert_eq!(tone_of(1.0, 20), 19);
        assert_eq!(tone_of(0.5, 2), 1);
        assert_eq!(tone_of(f64::NAN, 20), 0);
    }

    #[test]
    fn centre_sampling_takes_the_span_right_of_a_boundary() {
        // Boundary exactly at u = 1.5 (centre of cell 1): the right span wins.
        let s = spans_from(3.0, 1.0, &[(0.5, vec![(1.5, 0.2), (3.0, 0.9)])]);
        let m = darkness_mesh(&s, Sampling::Centre);
        assert_eq!(m.cells, vec![0.2, 0.9, 0.9]);
        for c in 0..3 {
            assert_eq!(m.get(c, 0), s.at(0, c as f64 + 0.5).darkness);
        }
    }

    #[test]
    fn area_sampling_integrates_exactly() {
        let s = spans_from(
            2.0,
            1.0,
            &[
                (0.25, vec![(0.25, 1.0), (2.0, 0.0)]),
                (0.75, vec![(1.5, 0.5), (2.0, 1.0)]),
            ],
        );
        let m = darkness_mesh(&s, Sampling::Area);
        // Cell 0: (0.25 + 0.5) / 2; cell 1: (0 + 0.25 + 0.5) / 2.
        assert!((m.get(0, 0) - 0.375).abs() < 1e-12, "{:?}", m.cells);
        assert!((m.get(1, 0) - 0.375).abs() < 1e-12, "{:?}", m.cells);
    }

    #[test]
    fn rows_without_scanlines_take_the_nearest() {
        let s = spans_from(
            1.0,
            3.0,
            &[(0.5, vec![(1.0, 0.3)]), (2.5, vec![(1.0, 0.9)])],
        );
        let m = darkness_mesh(&s, Sampling::Area);
        assert_eq!(m.cells, vec![0.3, 0.3, 0.9]);
        let empty = Spans {
            width: 4.0,
            height: 2.0,
            starts: vec![0],
            ..Default::default()
        };
        let m = tone_mesh(&empty, &MeshOptions::DEFAULT);
        assert_eq!((m.columns(), m.lines()), (4, 2));
        assert!(m.mesh.cells.iter().all(|&t| t == 0));
    }

    /// Random spans: for a constant darkness per span, area sampling equals
    /// the length-weighted mean, and many scanlines of a vertically uniform
    /// picture agree with one.
    #[test]
    fn area_mean_equals_weighted_span_darkness() {
        let mut runner = TestRunner::new_with_rng(
            Config {
                cases: 200,
                ..Config::default()
            },
            TestRng::from_seed(RngAlgorithm::ChaCha, &[11; 32]),
        );
        let strat = (
            1u32..20,
            prop::collection::vec((0.01f64..1.0, 0.0f64..=1.0), 1..12),
        );
        runner
            .run(&strat, |(width, parts)| {
                let total: f64 = parts.iter().map(|p| p.0).sum();
                let mut x = 0.0;
                let mut line = Vec::new();
                for (len, d) in &parts {
                    x += len / total * width as f64;
                    line.push((x, *d));
                }
                line.last_mut().unwrap().0 = width as f64;
                let one = spans_from(width as f64, 1.0, &[(0.5, line.clone())]);
                let four = spans_from(
                    width as f64,
                    1.0,
                    &[0.125, 0.375, 0.625, 0.875].map(|v| (v, line.clone())),
                );
                let a = darkness_mesh(&one, Sampling::Area);
                let b = darkness_mesh(&four, Sampling::Area);
                let mean_a = a.cells.iter().sum::<f64>() / width as f64;
                let mut expect = 0.0;
                let mut x0 = 0.0;
                for &(x1, d) in &line {
                    expect += (x1 - x0) * d;
                    x0 = x1;
                }
                prop_assert!((mean_a - expect / width as f64).abs() < 1e-9);
                for (p, q) in a.cells.iter().zip(&b.cells) {
                    prop_assert!((p - q).abs() < 1e-9);
                    prop_assert!((0.0..=1.0).contains(p));
                }
                let t = tone_mesh(&one, &MeshOptions::DEFAULT);
                prop_assert!(t.mesh.cells.iter().all(|&x| x < 20));
                Ok(())
            })
            .unwrap();
    }

    /// The first implementation (a search per cell, `floor` calls, the
    /// darkness mesh then tones), kept as the oracle of the fast one.
    mod reference {
        use super::super::{DarknessMesh, Mesh, Sampling};
        use halftone::{Span, Spans};

        /// The tone of darkness `d` with `tones` steps: `min(T - 1, floor(T d))`.
        pub(crate) fn tone_of(d: f64, tones: u32) -> u8 {
            let t = tones.clamp(2, 255) as f64;
            let d = if d.is_nan() { 0.0 } else { d.clamp(0.0, 1.0) };
            (t * d).floor().min(t - 1.0) as u8
        }

        /// The darkness of every cell of the frame the spans cover.
        pub(crate) fn darkness_mesh(spans: &Spans, sampling: Sampling) -> DarknessMesh {
            let columns = frame_size(spans.width);
            let lines = frame_size(spans.height);
            let w = columns as usize;
            let mut cells = vec![0.0; w * lines as usize];
            if spans.is_empty() || w == 0 {
                return Mesh {
                    columns,
                    lines,
                    cells,
                };
            }
            // Scanlines of each row (scanlines are in increasing v).
            let mut groups: Vec<(usize, usize)> = vec![(0, 0); lines as usize];
            let mut i = 0;
            for (r, g) in groups.iter_mut().enumerate() {
                while i < spans.len() && row_of(spans.lines[i], lines) < r {
                    i += 1;
                }
                let start = i;
                let mut end = i;
                while end < spans.len() && row_of(spans.lines[end], lines) == r {
                    end += 1;
                }
                *g = (start, end);
                i = end;
            }
            for (r, &(start, end)) in groups.iter().enumerate() {
                let out = &mut cells[r * w..(r + 1) * w];
                let centre = r as f64 + 0.5;
                let (start, end) = if start == end {
                    let k = nearest_line(spans, centre);
                    (k, k + 1)
                } else {
                    (start, end)
                };
                match sampling {
                    Sampling::Centre => {
                        let k = (start..end)
                            .min_by(|&a, &b| {
                                (spans.lines[a] - centre)
                                    .abs()
                                    .total_cmp(&(spans.lines[b] - centre).abs())
                            })
                            .unwrap_or(start);
                        sample_centres(spans.line(k).1, out);
                    }
                    Sampling::Area => {
                        for k in start..end {
                            integrate(spans.line(k).1, out);
                        }
                        let n = (end - start) as f64;
                        for d in out.iter_mut() {
                            *d = (*d / n).clamp(0.0, 1.0);
                        }
                    }
                }
            }
            Mesh {
                columns,
                lines,
                cells,
            }
        }

        fn frame_size(x: f64) -> u32 {
            if x.is_finite() && x > 0.0 {
                x.round().min(u32::MAX as f64) as u32
            } else {
                0
            }
        }

        fn row_of(v: f64, lines: u32) -> usize {
            (v.floor().max(0.0) as usize).min(lines.saturating_sub(1) as usize)
        }

        fn nearest_line(spans: &Spans, v: f64) -> usize {
            let k = spans.lines.partition_point(|&x| x < v);
            if k == 0 {
                0
            } else if k == spans.len() || (v - spans.lines[k - 1]) <= (spans.lines[k] - v) {
                k - 1
            } else {
                k
            }
        }

        /// Point samples at u = c + 0.5: the span covering it, the right one at a
        /// boundary (`x1 <= u` moves on).
        fn sample_centres(line: &[Span], out: &mut [f64]) {
            let mut k = 0;
            for (c, d) in out.iter_mut().enumerate() {
                let u = c as f64 + 0.5;
                while k + 1 < line.len() && line[k].x1 <= u {
                    k += 1;
                }
                *d = line.get(k).map_or(0.0, |s| s.darkness);
            }
        }

        /// Adds the exact integral of darkness over [c, c + 1] to `out[c]`.
        fn integrate(line: &[Span], out: &mut [f64]) {
            let w = out.len();
            for s in line {
                let (x0, x1) = (s.x0.max(0.0), s.x1.min(w as f64));
                if x1 <= x0 || s.darkness == 0.0 {
                    continue;
                }
                let c0 = x0.floor() as usize;
                let c1 = (x1.ceil() as usize).min(w);
                for (c, d) in out.iter_mut().enumerate().take(c1).skip(c0) {
                    let lo = x0.max(c as f64);
                    let hi = x1.min(c as f64 + 1.0);
                    if hi > lo {
                        *d += s.darkness * (hi - lo);
                    }
                }
            }
        }
    }

    /// Random scanlines (integer, half-integer and arbitrary boundaries,
    /// several scanlines per row, rows without scanlines, overlapping spans
    /// now and then): the fast mesh is
    /// bit-identical to the reference, darkness and tones, both samplings.
    #[test]
    fn fast_mesh_equals_the_reference_bit_for_bit() {
        let mut runner = TestRunner::new_with_rng(
            Config {
                cases: 400,
                ..Config::default()
            },
            TestRng::from_seed(RngAlgorithm::ChaCha, &[23; 32]),
        );
        let boundary = prop_oneof![
            (0u32..40).prop_map(|x| x as f64),
            (0u32..40).prop_map(|x| x as f64 + 0.5),
            0.0f64..40.0,
        ];
        let darkness = prop_oneof![Just(0.0), Just(1.0), 0.0f64..=1.0];
        let line = prop::collection::vec((boundary, darkness), 1..14);
        let strat = (
            1u32..30,
            1u32..12,
            prop::collection::vec((0.0f64..12.0, line), 0..40),
            2u32..=64,
            any::<bool>(),
        );
        runner
            .run(&strat, |(width, height, raw, tones, overlap)| {
                let wf = width as f64;
                let mut lines: Vec<(f64, Vec<(f64, f64)>)> = raw
                    .into_iter()
                    .map(|(v, parts)| {
                        let mut xs: Vec<f64> = parts.iter().map(|p| p.0.min(wf)).collect();
                        // Unsorted ends make overlapping spans (never
                        // rendered, but integrated all the same).
                        if !overlap {
                            xs.sort_by(f64::total_cmp);
                            xs.dedup();
                        }
                        xs.retain(|&x| x > 0.0 && x < wf);
                        xs.push(wf);
                        let line = xs.iter().zip(&parts).map(|(&x, p)| (x, p.1)).collect();
                        (v.min(height as f64 - 1e-9), line)
                    })
                    .collect();
                lines.sort_by(|a, b| a.0.total_cmp(&b.0));
                let s = spans_from(wf, height as f64, &lines);
                for sampling in [Sampling::Centre, Sampling::Area] {
                    let fast = darkness_mesh(&s, sampling);
                    let slow = reference::darkness_mesh(&s, sampling);
                    prop_assert_eq!((fast.columns, fast.lines), (slow.columns, slow.lines));
                    for (a, b) in fast.cells.iter().zip(&slow.cells) {
                        prop_assert_eq!(a.to_bits(), b.to_bits());
                    }
                    let options = MeshOptions::DEFAULT
                        .with_tones(tones)
                        .with_sampling(sampling);
                    let t = tone_mesh(&s, &options);
                    let expect: Vec<u8> = slow
                        .cells
                        .iter()
                        .map(|&d| reference::tone_of(d, tones))
                        .collect();
                    prop_assert_eq!(&t.mesh.cells, &expect);
                }
                Ok(())
            })
            .unwrap();
    }

    /// Spans no render makes (NaN and infinite ends and darkness, ends
    /// outside the frame, a frame width that is not whole): still the
    /// reference's results.
    #[test]
    fn odd_spans_give_the_reference_results() {
        let nan = f64::NAN;
        let inf = f64::INFINITY;
        type Lines = Vec<(f64, Vec<(f64, f64)>)>;
        let cases: Vec<(f64, Lines)> = vec![
            (4.6, vec![(0.5, vec![(1.25, 0.5), (2.0, 0.25), (4.6, 1.0)])]),
            (4.0, vec![(0.5, vec![(1.5, 0.5), (nan, 0.3), (4.0, 0.9)])]),
            (4.0, vec![(0.5, vec![(1.5, nan), (4.0, 0.9)])]),
            (4.0, vec![(0.25, vec![(-1.0, 0.7), (2.5, 0.2), (9.0, 0.4)])]),
            (4.0, vec![(0.75, vec![(inf, 0.6)]), (0.8, vec![(2.0, inf)])]),
            (
                4.0,
                vec![(0.1, vec![(3.0, -0.5), (4.0, 2.0)]), (0.9, vec![])],
            ),
            (
                3.0,
                vec![(nan, vec![(3.0, 0.5)]), (0.5, vec![(1.0, 0.1), (3.0, 0.2)])],
            ),
        ];
        for (width, lines) in cases {
            let s = spans_from(width, 2.0, &lines);
            for sampling in [Sampling::Centre, Sampling::Area] {
                let fast = darkness_mesh(&s, sampling);
                let slow = reference::darkness_mesh(&s, sampling);
                let bits =
                    |m: &DarknessMesh| m.cells.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fast), bits(&slow), "{width} {lines:?} {sampling:?}");
                let t = tone_mesh(&s, &MeshOptions::DEFAULT.with_sampling(sampling));
                let expect: Vec<u8> = slow
                    .cells
                    .iter()
                    .map(|&d| reference::tone_of(d, 20))
                    .collect();
                assert_eq!(t.mesh.cells, expect, "{width} {lines:?} {sampling:?}");
            }
        }
    }

    #[test]
    fn fast_tone_of_equals_the_reference() {
        let special = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            0.0,
            -1e-300,
            1.0,
            1.0 + f64::EPSILON,
            1.0 - f64::EPSILON / 2.0,
            2.0,
            -3.0,
        ];
        for tones in 0..=300 {
            for &d in &special {
                assert_eq!(
                    tone_of(d, tones),
                    reference::tone_of(d, tones),
                    "{d} {tones}"
                );
            }
            for i in 0..=4000 {
                let d = i as f64 / 4000.0;
                assert_eq!(
                    tone_of(d, tones),
                    reference::tone_of(d, tones),
                    "{d} {tones}"
                );
                // Near every threshold k / T.
                let k = (i % (tones.max(2) as i32 + 1)) as f64 / tones.max(2) as f64;
                for x in [k, k.next_up(), k.next_down()] {
                    assert_eq!(
                        tone_of(x, tones),
                        reference::tone_of(x, tones),
                        "{x} {tones}"
                    );
                }
            }
        }
    }
}
