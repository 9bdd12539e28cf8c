//! The output of the algorithm, consumed by every device: per scanline, an
//! ordered partition of the frame width into spans of one surface each.

use crate::geom::Line2;

/// Where the scanlines are. Each scanline is a horizontal line `v = const`
/// of the frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanPlan {
    /// Scanline positions, strictly increasing, each within [0, height].
    pub lines: Vec<f64>,
}

impl ScanPlan {
    /// One scanline through the centre of each of `rows` rows of unit
    /// height: v = r + 0.5 (the paper's one sample per mesh cell).
    pub fn cell_centres(rows: u32) -> ScanPlan {
        ScanPlan::per_row(rows, 1)
    }

    /// `n` scanlines per row of unit height, at v = r + (i + 0.5) / n, for
    /// area averaging.
    pub fn per_row(rows: u32, n: u32) -> ScanPlan {
        let n = n.max(1);
        let mut lines = Vec::with_capacity(rows as usize * n as usize);
        for r in 0..rows {
            for i in 0..n {
                lines.push(r as f64 + (i as f64 + 0.5) / n as f64);
            }
        }
        ScanPlan { lines }
    }

    /// `count` scanlines evenly spread over [0, height], at
    /// v = (i + 0.5) height / count.
    pub fn uniform(height: f64, count: u32) -> ScanPlan {
        let c = count.max(1) as f64;
        ScanPlan {
            lines: (0..count.max(1))
                .map(|i| (i as f64 + 0.5) * height / c)
                .collect(),
        }
    }
}

/// The surface a span shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Surface {
    /// Nothing: paper.
    Background,
    /// The ground plane z = 0.
    Ground,
    /// Face `face` of polyhedron `polyhedron` (indices into the model).
    Face { polyhedron: u32, face: u32 },
}

/// How the surface of a span is lit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// The background: not a surface.
    None,
    /// Lit, with `cos` = L . N > 0 (eq. 4).
    Lit { cos: f64 },
    /// Turned away from the light (L . N <= 0): the paper's "shade".
    Shade,
    /// In the cast shadow of polyhedron `caster`: the polyhedron nearest
    /// to the surface along the ray towards the light. On the ground the
    /// caster is not named: `caster` is [`Light::UNNAMED`] there (see
    /// [`Light::GROUND_SHADOW`]).
    Shadow { caster: u32 },
}

impl Light {
    /// The `caster` of a shadow on the ground: none is named. The tone is
    /// the same whichever polyhedron casts it, and naming one would cost
    /// the scan every ground shadow that lies inside the others: under a
    /// low sun each shadow is longer than a forest is deep, and the exact
    /// sweep followed each buried edge across every prism it passes
    /// behind (docs/performance.md, "Twenty-first session").
    pub const UNNAMED: u32 = u32::MAX;

    /// The light state of the ground where a shadow falls on it.
    pub const GROUND_SHADOW: Light = Light::Shadow {
        caster: Light::UNNAMED,
    };
}

/// One span of a scanline: `x0 < x1`, one surface, one light state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    pub x0: f64,
    pub x1: f64,
    pub surface: Surface,
    pub light: Light,
    /// The paper's H / Hmax: lit 1 - k cos, shade and shadow 1, background 0.
    pub darkness: f64,
    /// The frame line of the edge (face edge, silhouette, shadow edge or
    /// horizon) that ends this span on the left; `None` at the frame's
    /// left border.
    pub left_edge: Option<Line2>,
}

/// All scanlines of a render.
///
/// # Guarantees
///
/// For every scanline: its spans are in order, the first starts at 0, the
/// last ends at `width`, each starts where the previous ended, `x0 < x1`,
/// every number is finite and `darkness` is in [0, 1].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Spans {
    pub width: f64,
    pub height: f64,
    /// The scanline positions (the plan's).
    pub lines: Vec<f64>,
    /// All spans, scanline after scanline.
    pub spans: Vec<Span>,
    /// `starts[i]..starts[i + 1]` are the spans of scanline i
    /// (`starts.len() == lines.len() + 1`).
    pub starts: Vec<usize>,
}

impl Spans {
    /// The number of scanlines.
    pub fn len(&self) -> usize {
        self.lines.len()
    }
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }
    /// Scanline `i`: its `v` and its spans.
    pub fn line(&self, i: usize) -> (f64, &[Span]) {
        (
            self.lines[i],
            &self.spans[self.starts[i]..self.starts[i + 1]],
        )
    }
    /// Iterates over `(v, spans)` of every scanline, top to bottom.
    pub fn iter(&self) -> impl Iterator<Item = (f64, &[Span])> + '_ {
        (0..self.len()).map(move |i| self.line(i))
    }
    /// The span covering `u` on scanline `i` (the right one at a boundary).
    pub fn at(&self, i: usize, u: f64) -> &Span {
        let (_, s) = self.line(i);
        let k = s.partition_point(|sp| sp.x1 <= u).min(s.len() - 1);
        &s[k]
    }
}
