//! The picture as an exact trapezoid map, in two forms:
//!
//! - [`TrapezoidMap`] ([`Renderer::trapezoids`](crate::render::Renderer::trapezoids)):
//!   the picture's maximal trapezoids, each region from the `v` where it
//!   begins to the `v` where it ends, between two straight sides. Its size
//!   is what changes in the picture, so it is what both devices draw from.
//! - [`Bands`] ([`TrapezoidMap::bands`], [`Renderer::bands`](crate::render::Renderer::bands)):
//!   the same picture cut by horizontal borders at every top and bottom
//!   (and at device lines), each band listing its trapezoids across the
//!   whole frame: the simplest form to read and to check, but its size is
//!   the number of bands times the regions across.
//!
//! The frame is cut by horizontal *band borders* at every `v` where the
//! picture's topology changes (a vertex of a polygon that can show, two
//! boundaries crossing, a boundary leaving the frame) and at the device's
//! own lines. Between two borders no boundary starts, ends or crosses
//! another, so every region of one surface and light is a trapezoid
//! bounded by two straight sides; the sides' ends at the band's top and
//! bottom are computed from the edges' frame lines. See
//! `docs/algorithm.md`, "Bands".

use crate::geom::Line2;
use crate::spans::{Light, Surface};

/// Frame distances below this fraction of the frame's larger side are
/// not picture (see the crate docs, "Tolerances").
pub const BAND_TOLERANCE: f64 = 1e-9;

/// One region of a band: the part of the band between two straight sides,
/// of one surface and one light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trapezoid {
    /// `u` of the left side at the band's top and bottom.
    pub left: [f64; 2],
    /// `u` of the right side at the band's top and bottom.
    pub right: [f64; 2],
    /// The frame line of the edge along the left side; `None` on the
    /// frame's left border.
    pub left_line: Option<Line2>,
    pub surface: Surface,
    pub light: Light,
    /// The paper's H / Hmax: lit 1 - k cos, shade and shadow 1, background 0.
    pub darkness: f64,
}

impl Trapezoid {
    /// Width at the top and at the bottom.
    pub fn widths(&self) -> [f64; 2] {
        [self.right[0] - self.left[0], self.right[1] - self.left[1]]
    }

    /// The area in a band of height `h`.
    pub fn area(&self, h: f64) -> f64 {
        let [a, b] = self.widths();
        h * (a + b) / 2.0
    }

    /// The `u` range at fraction `t` of the band's height (0 at the top,
    /// 1 at the bottom).
    pub fn at(&self, t: f64) -> (f64, f64) {
        let lerp = |s: [f64; 2]| s[0] + (s[1] - s[0]) * t;
        (lerp(self.left), lerp(self.right))
    }
}

/// One band: the part of the frame between two successive borders.
#[derive(Clone, Copy, Debug)]
pub struct Band<'a> {
    pub top: f64,
    pub bottom: f64,
    /// Left to right.
    pub trapezoids: &'a [Trapezoid],
}

impl Band<'_> {
    pub fn height(&self) -> f64 {
        self.bottom - self.top
    }

    /// The fraction of the band's height at `v`.
    pub fn fraction(&self, v: f64) -> f64 {
        let h = self.height();
        if h > 0.0 {
            ((v - self.top) / h).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

/// The picture as bands of trapezoids.
///
/// # Guarantees
///
/// - `borders` increase strictly from `borders[0] = 0` to the last,
///   `height`; band `i` lies between `borders[i]` and `borders[i + 1]`.
/// - In every band the trapezoids are in order and cover the frame width
///   exactly: the first's left side is `[0, 0]` (with no line), the last's
///   right side is `[width, width]`, and each trapezoid's left side is
///   the previous one's right side, bit for bit.
/// - Sides do not cross: at the top and at the bottom, `left <= right`;
///   every trapezoid has a width above the band tolerance at its top or its
///   bottom (no slivers), and two neighbours differ in surface or light.
/// - Every number is finite and `darkness` is in [0, 1].
///
/// So the trapezoids' areas sum to `width * height` (up to rounding).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bands {
    pub width: f64,
    pub height: f64,
    /// The band borders, `len() == number of bands + 1`.
    pub borders: Vec<f64>,
    /// All trapezoids, band after band.
    pub trapezoids: Vec<Trapezoid>,
    /// `starts[i]..starts[i + 1]` are the trapezoids of band `i`
    /// (`starts.len() == borders.len()`).
    pub starts: Vec<usize>,
}

impl Bands {
    /// The number of bands.
    pub fn len(&self) -> usize {
        self.borders.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Band `i`.
    pub fn band(&self, i: usize) -> Band<'_> {
        Band {
            top: self.borders[i],
            bottom: self.borders[i + 1],
            trapezoids: &self.trapezoids[self.starts[i]..self.starts[i + 1]],
        }
    }

    /// The bands, top to bottom.
    pub fn iter(&self) -> impl Iterator<Item = Band<'_>> + '_ {
        (0..self.len()).map(move |i| self.band(i))
    }

    /// The band containing `v` (the lower one on a border; the last band
    /// for `v >= height`, the first for `v <= 0`).
    pub fn band_at(&self, v: f64) -> usize {
        let n = self.len();
        if n == 0 {
            return 0;
        }
        self.borders[1..n].partition_point(|&b| b <= v).min(n - 1)
    }

    /// The sum of the trapezoids' areas (the frame's area, up to rounding).
    pub fn area(&self) -> f64 {
        self.iter()
            .map(|b| {
                let h = b.height();
                b.trapezoids.iter().map(|t| t.area(h)).sum::<f64>()
            })
            .sum()
    }

    /// The integral of darkness over the frame.
    pub fn darkness_integral(&self) -> f64 {
        self.iter()
            .map(|b| {
                let h = b.height();
                b.trapezoids
                    .iter()
                    .map(|t| t.area(h) * t.darkness)
                    .sum::<f64>()
            })
            .sum()
    }

    /// The trapezoid covering frame point `(u, v)` (the right one on a
    /// side, the lower band on a border): its band and index in the band.
    pub fn locate(&self, u: f64, v: f64) -> (usize, usize) {
        let i = self.band_at(v);
        let b = self.band(i);
        let t = b.fraction(v);
        let k = b
            .trapezoids
            .partition_point(|z| z.at(t).1 <= u)
            .min(b.trapezoids.len().saturating_sub(1));
        (i, k)
    }

    /// The spans of the horizontal line at `v`: `(u0, u1, trapezoid)` of
    /// every trapezoid of the band containing `v` that is wider than 0
    /// there, left to right.
    pub fn line_at(&self, v: f64) -> impl Iterator<Item = (f64, f64, &Trapezoid)> + '_ {
        let b = self.band(self.band_at(v));
        let t = b.fraction(v);
        b.trapezoids.iter().filter_map(move |z| {
            let (u0, u1) = z.at(t);
            (u1 > u0).then_some((u0, u1, z))
        })
    }
}

/// One region of the picture: from `top` to `bottom`, between two straight
/// sides, of one surface and one light; maximal (it begins and ends where
/// a side, the surface or the light changes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    pub top: f64,
    pub bottom: f64,
    /// `u` of the left side at `top` and `bottom`.
    pub left: [f64; 2],
    /// `u` of the right side at `top` and `bottom`.
    pub right: [f64; 2],
    /// The identity of each side: equal ids are the same side (one frame
    /// edge, or the frame's sides [`TrapezoidMap::FRAME_LEFT`] and
    /// [`TrapezoidMap::FRAME_RIGHT`]); the region on each side of a side
    /// has it as its right or its left side.
    pub left_side: u32,
    pub right_side: u32,
    /// The frame lines of the sides (`None` on the frame's sides).
    pub left_line: Option<Line2>,
    pub right_line: Option<Line2>,
    pub surface: Surface,
    /// How the surface is lit. Exact in kind (lit, shade, shadow) and in
    /// darkness. On the ground no caster is named
    /// ([`Light::GROUND_SHADOW`](crate::Light::GROUND_SHADOW)): the
    /// overlapping ground shadows are one. **Known limitation:** in a
    /// shadow on a face, the caster named is one
    /// whose shadow covers the region, not always the nearest: where a
    /// nearer caster's shadow begins inside another's (the same tone, so
    /// the sweep finds no change there), the region keeps the first name.
    /// Measured: 472 of 160 000 sample points on one face of
    /// `fixtures/scale/forest-grazing-1k.scene`, where the spans of
    /// [`crate::render()`] (and the ray caster) name the nearest.
    pub light: Light,
    /// The paper's H / Hmax.
    pub darkness: f64,
}

impl Region {
    /// The `u` range at `v` (within `top..=bottom`).
    pub fn at(&self, v: f64) -> (f64, f64) {
        let h = self.bottom - self.top;
        let t = if h > 0.0 {
            ((v - self.top) / h).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let lerp = |s: [f64; 2]| s[0] + (s[1] - s[0]) * t;
        (lerp(self.left), lerp(self.right))
    }

    /// The area.
    pub fn area(&self) -> f64 {
        (self.bottom - self.top) * ((self.right[0] - self.left[0]) + (self.right[1] - self.left[1]))
            / 2.0
    }
}

/// The picture as its maximal trapezoids.
///
/// # Guarantees
///
/// - The regions tile the frame (up to regions narrower than the band
///   tolerance on the line where they appear, which are contact, not
///   picture): their areas sum to the frame's within 1e-9 relative.
/// - Every region has `top < bottom`, sides in order at its top and
///   bottom (`left <= right`), every number finite, `darkness` in [0, 1].
/// - Sorted by `top`, then by `left[0]`.
///
/// Two regions side by side may have the same surface and light: the
/// ground's shadow is cut along the edges the sweep follows inside it
/// (`render/scan.rs`, `union_runs`). Their common side is no boundary of
/// the picture; [`TrapezoidMap::bands`] merges them, and the plotter
/// draws only sides between different tones.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrapezoidMap {
    pub width: f64,
    pub height: f64,
    pub regions: Vec<Region>,
}

impl TrapezoidMap {
    /// The side id of the frame's left side.
    pub const FRAME_LEFT: u32 = u32::MAX;
    /// The side id of the frame's right side.
    pub const FRAME_RIGHT: u32 = u32::MAX - 2;

    /// The sum of the regions' areas.
    pub fn area(&self) -> f64 {
        self.regions.iter().map(Region::area).sum()
    }

    /// The same picture as bands: borders at every region's top and bottom
    /// (merged within the band tolerance) and at every `device_lines` value
    /// inside the frame (which wins over a border within the tolerance of
    /// it); each band's trapezoids across the whole frame, sides in order
    /// and shared bit for bit, slivers given to their neighbours.
    pub fn bands(&self, device_lines: &[f64]) -> Bands {
        let (w, h) = (self.width, self.height);
        let tol = BAND_TOLERANCE * w.abs().max(h.abs()).max(f64::MIN_POSITIVE);
        let mut borders: Vec<f64> = Vec::with_capacity(2 * self.regions.len() + 2);
        borders.push(0.0);
        borders.push(h);
        for r in &self.regions {
            borders.push(r.top);
            borders.push(r.bottom);
        }
        borders.retain(|&v| (0.0..=h).contains(&v));
        borders.sort_unstable_by(f64::total_cmp);
        let mut lines: Vec<f64> = device_lines
            .iter()
            .copied()
            .filter(|&v| v > tol && v < h - tol)
            .collect();
        lines.sort_unstable_by(f64::total_cmp);
        lines.dedup_by(|b, a| *b - *a <= tol);
        // Borders within the tolerance of a device line become it.
        if !lines.is_empty() {
            borders.retain(|&v| {
                v == 0.0 || v == h || {
                    let i = lines.partition_point(|&d| d < v);
                    let near = |j: usize| lines.get(j).is_some_and(|&d| (d - v).abs() <= tol);
                    !(near(i) || (i > 0 && near(i - 1)))
                }
            });
            borders.extend_from_slice(&lines);
            borders.sort_unstable_by(f64::total_cmp);
        }
        let mut merged: Vec<f64> = Vec::with_capacity(borders.len());
        for v in borders {
            match merged.last() {
                Some(&l) if v <= l + tol => {
                    // A device line wins over a border next to it.
                    if lines.binary_search_by(|d| d.total_cmp(&v)).is_ok() && l != 0.0 {
                        *merged.last_mut().expect("non-empty") = v;
                    }
                }
                _ => merged.push(v),
            }
        }
        if let Some(last) = merged.last_mut() {
            *last = h;
        }
        if merged.len() < 2 {
            merged = vec![0.0, h];
        }
        let mut out = Bands {
            width: w,
            height: h,
            borders: vec![0.0],
            trapezoids: Vec::new(),
            starts: vec![0],
        };
        // The regions of each band, by their left side at its middle.
        let mut next = 0;
        let mut active: Vec<usize> = Vec::new();
        let mut cells: Vec<BandCell> = Vec::new();
        for pair in merged.windows(2) {
            let (b0, b1) = (pair[0], pair[1]);
            let m = b0 + (b1 - b0) / 2.0;
            while next < self.regions.len() && self.regions[next].top < m {
                active.push(next);
                next += 1;
            }
            active.retain(|&i| self.regions[i].bottom > m);
            let x_at = |i: usize, v: f64| self.regions[i].at(v).0;
            active.sort_by(|&a, &b| x_at(a, m).total_cmp(&x_at(b, m)));
            cells.clear();
            for &i in &active {
                let r = &self.regions[i];
                cells.push((
                    [x_at(i, b0), x_at(i, b1)],
                    r.left_line,
                    r.surface,
                    r.light,
                    r.darkness,
                ));
            }
            band_of(&mut out, &cells, w, tol);
            out.borders.push(b1);
            out.starts.push(out.trapezoids.len());
        }
        if let Some(last) = out.borders.last_mut() {
            *last = h;
        }
        out
    }
}

/// A region as one band sees it: its left side at the band's top and
/// bottom, the side's line, surface, light and darkness.
type BandCell = ([f64; 2], Option<Line2>, Surface, Light, f64);

impl From<&Bands> for TrapezoidMap {
    /// The bands' trapezoids as regions, each band's own (a side between
    /// two trapezoids of a band is a side of its own, for that band).
    fn from(b: &Bands) -> TrapezoidMap {
        let mut regions = Vec::with_capacity(b.trapezoids.len());
        for (i, band) in b.iter().enumerate() {
            let first = b.starts[i];
            let n = band.trapezoids.len();
            for (k, z) in band.trapezoids.iter().enumerate() {
                let id = |j: usize| (first + j) as u32;
                regions.push(Region {
                    top: band.top,
                    bottom: band.bottom,
                    left: z.left,
                    right: z.right,
                    left_side: if k == 0 {
                        TrapezoidMap::FRAME_LEFT
                    } else {
                        id(k)
                    },
                    right_side: if k + 1 == n {
                        TrapezoidMap::FRAME_RIGHT
                    } else {
                        id(k + 1)
                    },
                    left_line: z.left_line,
                    right_line: band.trapezoids.get(k + 1).and_then(|n| n.left_line),
                    surface: z.surface,
                    light: z.light,
                    darkness: z.darkness,
                });
            }
        }
        TrapezoidMap {
            width: b.width,
            height: b.height,
            regions,
        }
    }
}

/// Appends to `out` the trapezoids of one band from its regions in order
/// (left side at the band's top and bottom, its line, surface, light,
/// darkness): sides kept in order and inside the frame, slivers (at most
/// `tol` wide at both the top and the bottom) given to the kept region on
/// their left (on their right at the frame's left side), neighbours of one
/// surface and light merged.
fn band_of(out: &mut Bands, cells: &[BandCell], w: f64, tol: f64) {
    let n = cells.len();
    if n == 0 {
        out.trapezoids.push(Trapezoid {
            left: [0.0, 0.0],
            right: [w, w],
            left_line: None,
            surface: Surface::Background,
            light: Light::None,
            darkness: 0.0,
        });
        return;
    }
    // Sides in order inside the frame; the first at the frame's side.
    let mut sides: Vec<[f64; 2]> = Vec::with_capacity(n + 1);
    let mut prev = [0.0f64, 0.0f64];
    for (k, c) in cells.iter().enumerate() {
        let x = if k == 0 { [0.0, 0.0] } else { c.0 };
        let fix = |x: f64, p: f64| if x.is_nan() { p } else { x.clamp(p, w.max(p)) };
        let x = [fix(x[0], prev[0]), fix(x[1], prev[1])];
        sides.push(x);
        prev = x;
    }
    sides.push([w, w]);
    let mut keepers: Vec<usize> = (0..n)
        .filter(|&k| {
            let (l, r) = (sides[k], sides[k + 1]);
            n == 1 || !(r[0] - l[0] <= tol && r[1] - l[1] <= tol)
        })
        .collect();
    if keepers.is_empty() {
        keepers.push(n - 1);
    }
    let start = out.trapezoids.len();
    for (i, &k) in keepers.iter().enumerate() {
        let c = &cells[k];
        let (lx, line) = if i == 0 {
            ([0.0, 0.0], None)
        } else {
            (sides[k], c.1)
        };
        let rx = sides[keepers.get(i + 1).copied().unwrap_or(n)];
        if let Some(last) = out.trapezoids[start..].last_mut() {
            if last.surface == c.2 && last.light == c.3 {
                last.right = rx;
                continue;
            }
        }
        out.trapezoids.push(Trapezoid {
            left: lx,
            right: rx,
            left_line: line,
            surface: c.2,
            light: c.3,
            darkness: c.4.clamp(0.0, 1.0),
        });
    }
    if let Some(last) = out.trapezoids[start..].last_mut() {
        last.right = [w, w];
    }
}
