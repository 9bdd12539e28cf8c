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
pub fn tone_of(d: f64, tones: u32) -> u8 {
    let t = tones.clamp(2, 255) as f64;
    let d = if d.is_nan() { 0.0 } else { d.clamp(0.0, 1.0) };
    (t * d).floor().min(t - 1.0) as u8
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

/// The tone mesh of the spans: [`darkness_mesh`], then [`tone_of`] per
/// cell. The tone count is clamped to 2..=64.
pub fn tone_mesh(spans: &Spans, options: &MeshOptions) -> ToneMesh {
    let tones = options.tones.clamp(2, 64);
    let d = darkness_mesh(spans, options.sampling);
    let cells = d.cells.iter().map(|&x| tone_of(x, tones)).collect();
    ToneMesh {
        mesh: Mesh {
            columns: d.columns,
            lines: d.lines,
            cells,
        },
        tones,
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

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use halftone::{Light, Surface};
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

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
}
