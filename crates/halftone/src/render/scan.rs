//! The scanning pass (the paper's Fig. 3, Fig. 4): top to bottom over the
//! plan's lines, with active lists by v-range. On a line, every active
//! polyhedron's front faces give intervals that chain exactly (shared edges,
//! shared lines); a sweep over the polyhedra's intervals, keeping them in
//! front-to-back order by the pairwise order of `order`, gives the frontmost
//! polyhedron between events; the ground (below the horizon) or the
//! background fill the rest; then each visible face or ground piece gets its
//! shadow intervals, where overlapping shadows go to the caster nearest the
//! surface along the light (on a face; on the ground they are one shadow,
//! of no named caster).

use super::order::{Order, Source};
use super::project::{interval, interval_kept, Crossing, Edge2};
use super::{Renderer, ShadowPoly};
use crate::geom::{max_num, min_num, Line2, Vec3};
use crate::spans::{Light, ScanPlan, Span, Spans, Surface};

/// The edge whose line ends a span on the left: an index into the
/// renderer's edges, or [`NO_EDGE`] or [`HORIZON`]. Resolved to its line
/// only when a span is written, so that the sweeps move 4 bytes, not a
/// [`Line2`].
pub(super) type EdgeRef = u32;
/// No edge: the frame's left border.
pub(super) const NO_EDGE: EdgeRef = u32::MAX;
/// The ground's horizon.
pub(super) const HORIZON: EdgeRef = u32::MAX - 1;
/// No face: the ground or the background.
pub(super) const NO_FACE: u32 = u32::MAX;

/// An interval on a scanline, with the edges of its two ends.
#[derive(Clone, Copy, Debug)]
pub(super) struct Iv {
    lo: f64,
    hi: f64,
    pub(super) llo: EdgeRef,
    pub(super) lhi: EdgeRef,
    pub(super) id: u32,
}

/// A maximal run of one frontmost interval.
#[derive(Clone, Copy, Debug)]
struct Run {
    x0: f64,
    x1: f64,
    id: u32,
    l0: EdgeRef,
    l1: EdgeRef,
}

/// A face's piece of its polyhedron's interval.
#[derive(Clone, Copy, Debug)]
struct Piece {
    x0: f64,
    x1: f64,
    l0: EdgeRef,
    face: u32,
}

/// Sorts `v` by `less`: an inlined insertion sort for the few items of a
/// scanline (the usual case, stable), the standard unstable sort beyond 20
/// items (where the standard library's sort is not stable either).
#[inline]
fn small_sort<T: Copy>(v: &mut [T], less: impl Fn(&T, &T) -> bool) {
    if v.len() > 20 {
        v.sort_unstable_by(|a, b| {
            if less(a, b) {
                std::cmp::Ordering::Less
            } else if less(b, a) {
                std::cmp::Ordering::Greater
            } else {
                std::cmp::Ordering::Equal
            }
        });
        return;
    }
    for i in 1..v.len() {
        let x = v[i];
        let mut j = i;
        while j > 0 && less(&x, &v[j - 1]) {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = x;
    }
}

/// Keeps the items of `v` for which `f` holds, in order: `Vec::retain`
/// for the few items of a scanline, without its panic guard (which costs
/// more than the loop there).
#[inline]
pub(super) fn keep(v: &mut Vec<u32>, mut f: impl FnMut(u32) -> bool) {
    let mut kept = 0;
    for i in 0..v.len() {
        let k = v[i];
        if f(k) {
            v[kept] = k;
            kept += 1;
        }
    }
    v.truncate(kept);
}

/// Scratch buffers of one sweep.
#[derive(Default)]
struct Sweep {
    /// `(lo, index)` of the intervals, by `lo`.
    starts: Vec<(f64, u32)>,
    list: Vec<u32>,
}

impl Sweep {
    /// The runs of the frontmost interval, `first(a, b)` saying whether `a`
    /// is in front of `b` (called only for intervals with a common part).
    /// Run ids are indices into `ivs`.
    fn run(&mut self, ivs: &[Iv], runs: &mut Vec<Run>, mut first: impl FnMut(&Iv, &Iv) -> bool) {
        runs.clear();
        if ivs.is_empty() {
            return;
        }
        if ivs.len() == 1 {
            let a = ivs[0];
            if a.lo < a.hi {
                runs.push(Run {
                    x0: a.lo,
                    x1: a.hi,
                    id: 0,
                    l0: a.llo,
                    l1: a.lhi,
                });
            }
            return;
        }
        // Starts in increasing x (stable: equal starts keep their order);
        // the next end is the smallest `hi` among the open intervals.
        let starts = &mut self.starts;
        starts.clear();
        starts.extend(
            ivs.iter()
                .enumerate()
                .filter(|(_, iv)| iv.lo < iv.hi)
                .map(|(k, iv)| (iv.lo, k as u32)),
        );
        small_sort(starts, |a, b| a.0.total_cmp(&b.0).is_lt());
        let list = &mut self.list;
        list.clear();
        let mut open: Option<(f64, EdgeRef, u32)> = None;
        let mut si = 0;
        // The smallest `hi` in `list` (by `total_cmp`), kept as the list
        // changes; NaN while nothing is in it.
        let mut next_end = f64::NAN;
        let min_hi = |a: f64, b: f64| {
            if a.is_nan() || b.total_cmp(&a).is_lt() {
                b
            } else {
                a
            }
        };
        loop {
            let next_start = starts.get(si).map(|s| s.0);
            let x = match (next_start, list.is_empty()) {
                (None, true) => break,
                (Some(a), true) => a,
                (None, false) => next_end,
                (Some(a), false) => {
                    if next_end.total_cmp(&a).is_le() {
                        next_end
                    } else {
                        a
                    }
                }
            };
            let old = list.first().copied();
            // Ends before starts at the same x. Every `hi` is at least
            // `next_end`, so none can equal `x` unless `next_end` does.
            if !list.is_empty() && next_end == x {
                next_end = f64::NAN;
                keep(list, |k| {
                    let hi = ivs[k as usize].hi;
                    if hi != x {
                        next_end = min_hi(next_end, hi);
                    }
                    hi != x
                });
            }
            while si < starts.len() && starts[si].0 == x {
                let k = starts[si].1;
                let new = &ivs[k as usize];
                let pos = list.partition_point(|&e| first(&ivs[e as usize], new));
                list.insert(pos, k);
                next_end = min_hi(next_end, new.hi);
                si += 1;
            }
            let new = list.first().copied();
            if new == old {
                continue;
            }
            let line = match (new, old) {
                (Some(k), _) if ivs[k as usize].lo == x => ivs[k as usize].llo,
                (_, Some(o)) => ivs[o as usize].lhi,
                (Some(k), None) => ivs[k as usize].llo,
                (None, None) => continue,
            };
            if let Some((x0, l0, k)) = open {
                runs.push(Run {
                    x0,
                    x1: x,
                    id: k,
                    l0,
                    l1: line,
                });
            }
            open = new.map(|k| (x, line, k));
        }
    }
}

/// A uniform grid over the frame: each item (a polyhedron, a ground
/// shadow) in every cell its `u` and `v` ranges meet (or, in a fan grid,
/// its ranges of `v` and of the direction from a point beside the frame:
/// [`Fan`]), so that a window of a line finds its items without going
/// through all of them.
pub(super) struct UGrid {
    /// Cell `c`'s items are `items[start[c]..start[c + 1]]`, in increasing
    /// index (one list for all: a ground grid of 512 x 512 cells held 15 MB
    /// of vectors for a few MB of items).
    start: Vec<u32>,
    items: Vec<u32>,
    nu: usize,
    nv: usize,
    /// The columns' coordinate: `u` (`fan` none), or the fan's
    /// [`Fan::slope`]; the columns cover `x0..x0 + xw` of it.
    x0: f64,
    xw: f64,
    fan: Option<Fan>,
    h: f64,
    seen: Vec<u32>,
    stamp: u32,
}

/// The lines through a point `vp` outside the frame, as the columns of a
/// [`UGrid`] ([`UGrid::fan`]): a point's column coordinate is the slope of
/// its direction from `vp` against the unit direction `c` from `vp` to
/// the frame's centre (`cross / dot`, monotone in the angle on the side of
/// `vp` that the frame lies on). Ground shadows under a low sun are long
/// strips whose sides, parallel on the ground, meet at the vanishing point
/// of the shadows' direction: seen from there each strip is a thin wedge,
/// a column or two, however long it is. (In columns of `u`, a strip lying
/// almost level across the frame is in every cell of each row it crosses:
/// a window of the 10 k grazing forest's sweep read 85 ground shadows, of
/// which 22 cross the window, and one of the 100 k forest's 342.)
#[derive(Clone, Copy, Debug)]
pub(super) struct Fan {
    vp: (f64, f64),
    c: (f64, f64),
}

impl Fan {
    /// The fan of lines through the vanishing point of the ground's
    /// direction `(dx, dy)` in `view`, when that point lies far enough
    /// outside the `w` x `h` frame: 1.5 to 10^4 times the frame's half
    /// diagonal from its centre. (Nearer, the frame's directions from it
    /// span too wide an angle, and the slopes of its far side grow
    /// without bound; farther, the slopes lose the digits that tell the
    /// frame's points apart, relative to the margins. There the lines are
    /// about parallel, and columns across them would serve: not built,
    /// the shape grid in `u` is used.)
    pub(super) fn vanishing(view: &crate::view::View, dx: f64, dy: f64) -> Option<Fan> {
        let m = &view.projection;
        let [hu, hv, hw] = [0, 1, 2].map(|i| m[i][0] * dx + m[i][1] * dy);
        let (w, h) = (view.frame.width, view.frame.height);
        let half = w.hypot(h) / 2.0;
        let vp = (hu / hw, hv / hw);
        let (cx, cy) = (w / 2.0 - vp.0, h / 2.0 - vp.1);
        let d = cx.hypot(cy);
        (d.is_finite() && d >= 1.5 * half && d <= 1e4 * half).then(|| Fan {
            vp,
            c: (cx / d, cy / d),
        })
    }

    /// The column coordinate of `(u, v)`, if it lies on the frame's side
    /// of `vp` (`None` otherwise, or for NaN).
    #[inline]
    fn slope(&self, u: f64, v: f64) -> Option<f64> {
        let (x, y) = (u - self.vp.0, v - self.vp.1);
        let dot = self.c.0 * x + self.c.1 * y;
        let cross = self.c.0 * y - self.c.1 * x;
        (dot > 0.0).then(|| cross / dot).filter(|s| s.is_finite())
    }
}

impl UGrid {
    /// The grid of items with `[umin, umax, vmin, vmax]` ranges on a frame
    /// `w` x `h`.
    pub(super) fn new(w: f64, h: f64, ranges: &[[f64; 4]]) -> UGrid {
        UGrid::with_side(w, h, side_for(ranges.len(), 0.0)).filled(ranges.len(), |g, i, put| {
            let r = &ranges[i];
            if off_frame(r, w, h) {
                return;
            }
            let (u0, u1) = (g.col(r[0]), g.col(r[1]));
            let (v0, v1) = (g.row(r[2]), g.row(r[3]));
            for rv in v0..=v1 {
                for cu in u0..=u1 {
                    put(rv * g.nu + cu);
                }
            }
        })
    }

    /// [`UGrid::new`] for convex polygons given by their frame edges
    /// (`edges(i)` of item `i`): in each row of cells, an item is put only
    /// in the cells its polygon's `u` range across that row meets (with a
    /// margin of 1e-6 of the frame), not every cell of its bounding box.
    /// A long shadow lying across the frame, under a low sun, meets few
    /// cells of each row and many of its box.
    pub(super) fn with_shapes<'e>(
        w: f64,
        h: f64,
        ranges: &[[f64; 4]],
        edges: impl Fn(usize) -> &'e [Edge2],
    ) -> UGrid {
        // The polygons' extents across the frame, in its width and height
        // (each at most 1): a polygon is in about `1 + side (du + dv)`
        // cells, a cell or two in each row it crosses.
        let spread: f64 = ranges
            .iter()
            .filter(|r| !off_frame(r, w, h))
            .map(|r| extent((r[0], r[1]), (0.0, w), r, h))
            .sum();
        let side = side_for(ranges.len(), spread);
        let margin = 1e-6 * w.abs().max(h.abs());
        UGrid::with_side(w, h, side).filled(ranges.len(), |g, i, put| {
            let r = &ranges[i];
            if off_frame(r, w, h) {
                return;
            }
            let (v0, v1) = (g.row(r[2]), g.row(r[3]));
            let es = edges(i);
            for rv in v0..=v1 {
                // The polygon's u range on the band of this row (clipped
                // to the polygon's own v range, with the margin).
                let top = (rv as f64 * h / side as f64).max(r[2]) - margin;
                let bottom = ((rv + 1) as f64 * h / side as f64).min(r[3]) + margin;
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for e in es {
                    let (ea, eb) = if e.v0 <= e.v1 {
                        ((e.u0, e.v0), (e.u1, e.v1))
                    } else {
                        ((e.u1, e.v1), (e.u0, e.v0))
                    };
                    if eb.1 < top || ea.1 > bottom {
                        continue;
                    }
                    let at = |v: f64| {
                        if eb.1 > ea.1 {
                            ea.0 + (eb.0 - ea.0) * ((v - ea.1) / (eb.1 - ea.1)).clamp(0.0, 1.0)
                        } else {
                            ea.0
                        }
                    };
                    for u in [at(top.max(ea.1)), at(bottom.min(eb.1))] {
                        lo = lo.min(u);
                        hi = hi.max(u);
                    }
                }
                if lo > hi {
                    // No edge in the band (rounding at a corner): the box.
                    (lo, hi) = (r[0], r[1]);
                }
                let (u0, u1) = (g.col(lo - margin), g.col(hi + margin));
                for cu in u0..=u1 {
                    put(rv * g.nu + cu);
                }
            }
        })
    }

    /// [`UGrid::with_shapes`] for convex polygons, in the columns of
    /// `fan` ([`Fan`]): each polygon in the cells of its box in the fan's
    /// slope (from its vertices, with a margin) and in `v`. A polygon with
    /// a vertex off the frame's side of the fan's point is in every column
    /// of its rows. `None` when a corner of the frame is off that side.
    pub(super) fn fan<'e>(
        w: f64,
        h: f64,
        fan: Fan,
        ranges: &[[f64; 4]],
        edges: impl Fn(usize) -> &'e [Edge2],
    ) -> Option<UGrid> {
        let corners = [(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)].map(|(u, v)| fan.slope(u, v));
        let mut x = (f64::INFINITY, f64::NEG_INFINITY);
        for s in corners {
            let s = s?;
            x = (x.0.min(s), x.1.max(s));
        }
        if x.1 <= x.0 {
            return None;
        }
        // Each polygon's slopes, from its edges' ends (None: off the side,
        // or no edges).
        let slopes: Vec<Option<(f64, f64)>> = (0..ranges.len())
            .map(|i| {
                let mut s = (f64::INFINITY, f64::NEG_INFINITY);
                for e in edges(i) {
                    for (u, v) in [(e.u0, e.v0), (e.u1, e.v1)] {
                        let k = fan.slope(u, v)?;
                        s = (s.0.min(k), s.1.max(k));
                    }
                }
                (s.0 <= s.1).then_some(s)
            })
            .collect();
        let xw = x.1 - x.0;
        let spread: f64 = ranges
            .iter()
            .zip(&slopes)
            .filter(|(r, _)| !off_frame(r, w, h))
            // (Off the side: every column.)
            .map(|(r, s)| extent(s.unwrap_or(x), x, r, h))
            .sum();
        let mut grid = UGrid::with_side(w, h, side_for(ranges.len(), spread));
        (grid.x0, grid.xw, grid.fan) = (x.0, xw, Some(fan));
        let cols = |g: &UGrid, i: usize| match slopes[i] {
            Some((a, b)) => {
                let m = g.fan_margin(a.abs().max(b.abs()));
                (g.col(a - m), g.col(b + m))
            }
            None => (0, g.nu - 1),
        };
        // More columns than rows: where the fan's lines cross the lines of
        // the frame at a small angle (the sun low, behind one side of the
        // picture), a column is long along each line, and a window of a
        // few tenths of a unit found the shadows of some three units (the
        // 10 k grazing forest: 86 shadows a window, 22 of them on it; with
        // 16 columns a row, 25). Up to 16 times the rows and 8192, halved
        // while the entries are more than eight times those of square
        // cells (the 10 k forest's: 2.6 M entries, 10 MB).
        let entries = |g: &UGrid| -> usize {
            (0..ranges.len())
                .filter(|&i| !off_frame(&ranges[i], w, h))
                .map(|i| {
                    let (a, b) = cols(g, i);
                    (b - a + 1) * (g.row(ranges[i][3]) - g.row(ranges[i][2]) + 1)
                })
                .sum()
        };
        let square = entries(&grid);
        let side = grid.nu;
        grid.nu = (16 * side).min(8192).max(side);
        while grid.nu > side && entries(&grid) > 8 * square {
            grid.nu = (grid.nu / 2).max(side);
        }
        Some(grid.filled(ranges.len(), |g, i, put| {
            let r = &ranges[i];
            if off_frame(r, w, h) {
                return;
            }
            let (u0, u1) = cols(g, i);
            for rv in g.row(r[2])..=g.row(r[3]) {
                for cu in u0..=u1 {
                    put(rv * g.nu + cu);
                }
            }
        }))
    }

    /// The margin on a fan's slope of size up to `x`: 10^-6 of the
    /// frame's range of slopes (as the shape grid's in `u`) and of `x`,
    /// far above the rounding of the slopes of points of one polygon or
    /// line (a few ulps of `x`, and of the frame's range times the
    /// fan's point's distance over the frame's size, at most 10^4).
    fn fan_margin(&self, x: f64) -> f64 {
        1e-6 * (self.xw + x)
    }

    /// A grid of `side` x `side` cells with nothing in it.
    fn with_side(w: f64, h: f64, side: usize) -> UGrid {
        UGrid {
            start: Vec::new(),
            items: Vec::new(),
            nu: side,
            nv: side,
            x0: 0.0,
            xw: w,
            fan: None,
            h,
            seen: Vec::new(),
            stamp: 0,
        }
    }

    /// The grid with items `0..n`, item `i` in the cells `each(grid, i,
    /// put)` puts it in (each once): counted, then placed, in increasing
    /// index in each cell.
    fn filled(mut self, n: usize, each: impl Fn(&UGrid, usize, &mut dyn FnMut(usize))) -> UGrid {
        let cells = self.nu * self.nv;
        let mut start = vec![0u32; cells + 1];
        for i in 0..n {
            each(&self, i, &mut |c| start[c + 1] += 1);
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut next = start.clone();
        let mut items = vec![0u32; start[cells] as usize];
        for i in 0..n {
            each(&self, i, &mut |c| {
                items[next[c] as usize] = i as u32;
                next[c] += 1;
            });
        }
        self.start = start;
        self.items = items;
        self.seen = vec![0; n];
        self
    }

    /// The column of column coordinate `x` (`u`, or a fan's slope).
    fn col(&self, x: f64) -> usize {
        let b = (x - self.x0) / self.xw * self.nu as f64;
        if b.is_nan() || b < 0.0 {
            0
        } else {
            (b as usize).min(self.nu - 1)
        }
    }

    fn row(&self, v: f64) -> usize {
        let b = v / self.h * self.nv as f64;
        if b.is_nan() || b < 0.0 {
            0
        } else {
            (b as usize).min(self.nv - 1)
        }
    }

    /// The items of the cell that holds the point `(u, v)` (a point
    /// outside the frame: the nearest cell), in increasing index. With
    /// [`UGrid::with_shapes`], every polygon that holds a point of the
    /// frame is in that point's cell.
    pub(super) fn cell(&self, u: f64, v: f64) -> &[u32] {
        let col = match &self.fan {
            None => self.col(u),
            Some(f) => f.slope(u, v).map_or(0, |x| self.col(x)),
        };
        let c = self.row(v) * self.nu + col;
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// Whether the lines `v` and `w` lie in one row of cells (so that
    /// [`UGrid::query`] gives the same items on both).
    pub(super) fn same_row(&self, v: f64, w: f64) -> bool {
        self.row(v) == self.row(w)
    }

    /// The items in the cells that `lo..hi` on the line `v` meets, each
    /// once, in increasing index, into `out`.
    pub(super) fn query(&mut self, lo: f64, hi: f64, v: f64, out: &mut Vec<u32>) {
        out.clear();
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.seen.fill(0);
            self.stamp = 1;
        }
        let rv = self.row(v);
        let (a, b) = match &self.fan {
            None => (self.col(lo), self.col(hi)),
            // (The slope is monotone along the line, between its ends.)
            Some(f) => match (f.slope(lo, v), f.slope(hi, v)) {
                (Some(x), Some(y)) => {
                    let m = self.fan_margin(x.abs().max(y.abs()));
                    (self.col(x.min(y) - m), self.col(x.max(y) + m))
                }
                // Off the frame's side of the fan's point: every column.
                _ => (0, self.nu - 1),
            },
        };
        if a > b {
            return;
        }
        // A row's cells are one run of the list.
        let (first, last) = (rv * self.nu + a, rv * self.nu + b);
        let span = self.start[first] as usize..self.start[last + 1] as usize;
        for &i in &self.items[span] {
            if self.seen[i as usize] != self.stamp {
                self.seen[i as usize] = self.stamp;
                out.push(i);
            }
        }
        out.sort_unstable();
    }
}

/// An item's extent across a grid's frame, for [`side_for`]'s `spread`:
/// the share of the columns' range `lo..hi` that its range `x` covers,
/// plus the share of the frame's height `h` that its box `r` covers (each
/// at most 1; 0 when not finite).
fn extent(x: (f64, f64), (lo, hi): (f64, f64), r: &[f64; 4], h: f64) -> f64 {
    let dx = ((x.1.min(hi) - x.0.max(lo)) / (hi - lo)).clamp(0.0, 1.0);
    let dv = ((r[3].min(h) - r[2].max(0.0)) / h).clamp(0.0, 1.0);
    if (dx + dv).is_finite() {
        dx + dv
    } else {
        0.0
    }
}

/// The cells a side of a [`UGrid`] for `n` items whose extents across the
/// frame sum to `spread` (widths and heights; 0 for small items): about
/// two entries a cell, `2 side^2 = n + side spread`, at most 512. Long
/// shadows across the frame under a low sun (`spread` about `n`) get a
/// side of about `n / 2`, not `sqrt(n / 2)`: a 2 k thin-prism forest's
/// ground grid held a hundred shadows a cell, and each window of its
/// plot's sweep looked at all of them.
fn side_for(n: usize, spread: f64) -> usize {
    let side = if spread > 0.0 {
        (spread + (spread * spread + 8.0 * n as f64).sqrt()) / 4.0
    } else {
        ((n / 2) as f64).sqrt()
    };
    if side.is_finite() {
        side.ceil().clamp(1.0, 512.0) as usize
    } else {
        1
    }
}

/// Whether the range `[umin, umax, vmin, vmax]` has a NaN or lies wholly
/// outside a `w` x `h` frame (a grid holds it nowhere).
fn off_frame(r: &[f64; 4], w: f64, h: f64) -> bool {
    r.iter().any(|x| x.is_nan()) || r[1] < 0.0 || r[0] > w || r[3] < 0.0 || r[2] > h
}

/// Per-scan state.
pub(super) struct Scan<'r, 'm> {
    r: &'r Renderer<'m>,
    view_order: Order,
    light_order: Order,
    union_scratch: UnionScratch,
    sweep: Sweep,
    active: Vec<u32>,
    next_poly: usize,
    pub(super) active_ground: Vec<u32>,
    next_ground: usize,
    pieces: Vec<Piece>,
    piece_ranges: Vec<[u32; 2]>,
    pub(super) ivs: Vec<Iv>,
    runs: Vec<Run>,
    shadow_ivs: Vec<Iv>,
    shadow_runs: Vec<Run>,
    ground_parts: Vec<Run>,
    /// The runs' union on the current line (see [`cover`]).
    covered: Vec<(f64, f64)>,
    ground_next: usize,
    /// The u range of the ground on the current line.
    ground_range: (f64, f64),
    face_stamp: Vec<u32>,
    face_parts: Vec<[u32; 2]>,
    /// Per front face and ground shadow: the edges the last lines crossed
    /// ([`interval_kept`]). (Not for the shadows on faces: they are the
    /// most of a large scene's polygons, and a line takes few of them.)
    pub(super) face_crossing: Vec<Crossing>,
    pub(super) ground_crossing: Vec<Crossing>,
    parts: Vec<Run>,
    stamp: u32,
    pub(super) out: Vec<Span>,
    /// The edge that starts each span of `out` ([`NO_EDGE`] at the frame's
    /// left border), kept when `record_edges` is set (for the bands).
    pub(super) out_edges: Vec<EdgeRef>,
    /// The renderer's face (index into its faces) each span of `out` shows,
    /// [`NO_FACE`] for the ground and the background; kept with
    /// `out_edges`.
    pub(super) out_faces: Vec<u32>,
    /// The face being emitted.
    cur_face: u32,
    record_edges: bool,
    /// The `u` range scanned: the frame's width, or a window of it (the
    /// bands' local rescans).
    window: (f64, f64),
    windowed: bool,
    /// For windows: the polyhedra and the ground shadows by `u` (built
    /// for the bands only), and the candidates of one window.
    poly_grid: Option<UGrid>,
    pub(super) ground_grid: Option<UGrid>,
    /// For the bands: per edge, whether it is a ground shadow's buried
    /// edge (`bury.rs`; empty otherwise). Set, the ground's shadow runs
    /// are cut at every other edge of theirs, so that each such edge is a
    /// region side to the sweep (see [`union_runs`]).
    pub(super) buried: Vec<bool>,
    candidates: Vec<u32>,
    line_start: usize,
    cursor: f64,
}

impl<'r, 'm> Scan<'r, 'm> {
    /// The scratch of a scan of about `lines` lines of `r`, recording each
    /// span's starting edge when `record_edges` is set.
    pub(super) fn new(r: &'r Renderer<'m>, lines: usize, record_edges: bool) -> Scan<'r, 'm> {
        let this = r;
        // Scratch sized for the usual line, so that it does not regrow.
        let np = this.polys.len().min(256);
        let nf = this.faces.len().min(1024);
        let ng = this.ground_shadows.len().min(256);
        let FaceScratch {
            face_stamp,
            face_parts,
            face_crossing,
            ground_crossing,
        } = FaceScratch::take(this);
        Scan {
            r: this,
            view_order: Order::default(),
            light_order: Order::default(),
            union_scratch: UnionScratch::default(),
            sweep: Sweep {
                starts: Vec::with_capacity(np + ng + 4),
                list: Vec::with_capacity(np + ng + 4),
            },
            active: Vec::with_capacity(np),
            next_poly: 0,
            active_ground: Vec::with_capacity(ng),
            next_ground: 0,
            pieces: Vec::with_capacity(nf),
            piece_ranges: Vec::with_capacity(np),
            ivs: Vec::with_capacity(np),
            runs: Vec::with_capacity(2 * np + 4),
            shadow_ivs: Vec::with_capacity(ng + 8),
            shadow_runs: Vec::with_capacity(2 * ng + 8),
            ground_parts: Vec::with_capacity(2 * ng + 8),
            covered: Vec::new(),
            ground_next: 0,
            ground_range: (f64::INFINITY, f64::INFINITY),
            face_stamp,
            face_parts,
            face_crossing,
            ground_crossing,
            parts: Vec::with_capacity(64),
            stamp: 0,
            // About 4 spans a line in the fixtures; more grows the vector.
            // A generous first reservation costs more than growing: freed,
            // it makes the allocator trim and regrow its heap every render.
            out: Vec::with_capacity(lines * 4),
            out_edges: Vec::new(),
            out_faces: Vec::new(),
            cur_face: NO_FACE,
            record_edges,
            window: (0.0, this.view.frame.width),
            windowed: false,
            poly_grid: record_edges.then(|| {
                let ranges: Vec<[f64; 4]> = this
                    .polys
                    .iter()
                    .map(|p| [p.umin, p.umax, p.vmin, p.vmax])
                    .collect();
                UGrid::new(this.view.frame.width, this.view.frame.height, &ranges)
            }),
            ground_grid: record_edges.then(|| {
                let gs = &this.ground_shadows;
                let ranges: Vec<[f64; 4]> = gs
                    .iter()
                    .map(|p| [p.umin, p.umax, p.vmin, p.vmax])
                    .collect();
                let (w, h) = (this.view.frame.width, this.view.frame.height);
                let edges =
                    |i: usize| &this.edges[gs[i].edges[0] as usize..gs[i].edges[1] as usize];
                // Columns by the direction from the shadows' vanishing
                // point (`Fan`), where it has one off the frame.
                let l = this.model.light;
                Fan::vanishing(&this.view, -l.x, -l.y)
                    .and_then(|fan| UGrid::fan(w, h, fan, &ranges, edges))
                    .unwrap_or_else(|| UGrid::with_shapes(w, h, &ranges, edges))
            }),
            buried: Vec::new(),
            candidates: Vec::new(),
            line_start: 0,
            cursor: 0.0,
        }
    }

    /// Forgets the spans written so far (the scratch and the caches stay).
    pub(super) fn clear_output(&mut self) {
        self.out.clear();
        self.out_edges.clear();
        self.out_faces.clear();
    }

    /// One scanline at `v`, appended to `out` (and `out_edges`). Lines are
    /// scanned in increasing `v`, or within one band of the active lists
    /// (between two vertices of the frame polygons, where the active sets
    /// are the same).
    pub(super) fn scan_line(&mut self, v: f64) {
        self.stamp = self.stamp.wrapping_add(1);
        self.line(v);
    }

    /// [`scan_line`](Self::scan_line) over `lo..hi` only: the spans there,
    /// the first starting at `lo` (with whatever edge; the caller knows the
    /// side there), the last ending at `hi`. Only the polyhedra and ground
    /// shadows whose `u` range meets the window are taken.
    pub(super) fn scan_window(&mut self, v: f64, lo: f64, hi: f64) {
        self.window = (lo, hi);
        self.windowed = true;
        self.scan_line(v);
        self.window = (0.0, self.r.view.frame.width);
        self.windowed = false;
    }
}

/// A scan's scratch of one entry a front face and a ground shadow,
/// handed back to the renderer when the scan ends
/// ([`Renderer::scratch`]) and taken up by its next scan: a large scene's
/// rows are scanned a batch at a time (`lineprinter::mesh::ROWS_AT_ONCE`),
/// and 1 M boxes made 30 scans of 11 MB of it each, every one on fresh
/// pages.
#[derive(Debug, Default)]
pub(super) struct FaceScratch {
    face_stamp: Vec<u32>,
    face_parts: Vec<[u32; 2]>,
    face_crossing: Vec<Crossing>,
    ground_crossing: Vec<Crossing>,
}

impl FaceScratch {
    /// A scratch for a scan of `r`: one `r` kept, or new. A kept one's
    /// stamps are cleared (a new scan numbers its lines from 0 again); its
    /// crossings are kept, since [`interval_kept`] checks them before it
    /// reads them (the same bits whatever they are).
    fn take(r: &Renderer<'_>) -> FaceScratch {
        let kept = r.scratch.lock().ok().and_then(|mut pool| pool.pop());
        match kept {
            Some(mut s)
                if s.face_stamp.len() == r.faces.len()
                    && s.ground_crossing.len() == r.ground_shadows.len() =>
            {
                s.face_stamp.fill(u32::MAX);
                s
            }
            _ => FaceScratch {
                face_stamp: vec![u32::MAX; r.faces.len()],
                face_parts: vec![[0, 0]; r.faces.len()],
                face_crossing: vec![Crossing::default(); r.faces.len()],
                ground_crossing: vec![Crossing::default(); r.ground_shadows.len()],
            },
        }
    }
}

impl Drop for Scan<'_, '_> {
    fn drop(&mut self) {
        let s = FaceScratch {
            face_stamp: std::mem::take(&mut self.face_stamp),
            face_parts: std::mem::take(&mut self.face_parts),
            face_crossing: std::mem::take(&mut self.face_crossing),
            ground_crossing: std::mem::take(&mut self.ground_crossing),
        };
        if let Ok(mut pool) = self.r.scratch.lock() {
            pool.push(s);
        }
    }
}

/// Below this many polyhedra (in the view) a scan stays on one thread
/// whatever [`Renderer::scan_threads`] is given: starting a thread and a
/// second scan's scratch costs more than half of a small scene's scan
/// (the paper's fixtures scan in 20-60 µs).
pub const PARALLEL_MIN_POLYHEDRA: usize = 2_000;

impl Renderer<'_> {
    /// Scans the plan's lines. Lines need not be sorted (they are scanned
    /// in increasing order and returned in the plan's order).
    pub fn scan(&self, plan: &ScanPlan) -> Spans {
        self.scan_threads(plan, 1)
    }

    /// [`scan`](Self::scan) on up to `threads` threads, each scanning a
    /// run of consecutive lines with its own scratch. A line's spans depend
    /// only on the line (the scratch carried from one line to the next
    /// only saves work), so the result is identical to the serial scan's,
    /// bit for bit (`tests/threads.rs`). One thread below
    /// [`PARALLEL_MIN_POLYHEDRA`] polyhedra or with fewer lines than
    /// threads.
    pub fn scan_threads(&self, plan: &ScanPlan, threads: usize) -> Spans {
        let threads = if self.polys.len() < PARALLEL_MIN_POLYHEDRA {
            1
        } else {
            threads
        };
        self.scan_split(plan, threads)
    }

    /// [`scan_threads`](Self::scan_threads) without the size threshold:
    /// the lines in `threads` runs (fewer if there are fewer lines), each
    /// on its own thread, whatever the scene. For tests and benchmarks.
    pub fn scan_split(&self, plan: &ScanPlan, threads: usize) -> Spans {
        /// The size of the pieces a part after the first hands over.
        const PART_PIECE: usize = 1 << 15;
        let mut order: Vec<usize> = (0..plan.lines.len()).collect();
        let sorted = plan.lines.windows(2).all(|w| w[0] < w[1]);
        if !sorted {
            order.sort_by(|&a, &b| plan.lines[a].total_cmp(&plan.lines[b]));
        }
        let threads = threads.clamp(1, order.len().max(1));
        // Each part: its spans (in pieces of about `chunk` spans, whole
        // lines each) and, per line of the part, its range there.
        type Part = (Vec<Vec<Span>>, Vec<[usize; 2]>);
        let scan_part = |part: &[usize], first: usize, chunk: usize| -> Part {
            let mut s = Scan::new(self, part.len(), false);
            let mut ranges = Vec::with_capacity(part.len());
            let (mut pieces, mut base) = (Vec::new(), 0);
            for (n, &i) in part.iter().enumerate() {
                s.stamp = (first + n) as u32;
                let start = base + s.out.len();
                s.line(plan.lines[i]);
                ranges.push([start, base + s.out.len()]);
                if s.out.len() >= chunk {
                    base += s.out.len();
                    let next = Vec::with_capacity(chunk + chunk / 4);
                    pieces.push(std::mem::replace(&mut s.out, next));
                }
            }
            pieces.push(std::mem::take(&mut s.out));
            (pieces, ranges)
        };
        let parts: Vec<Part> = if threads <= 1 {
            vec![scan_part(&order, 0, usize::MAX)]
        } else {
            let chunk = order.len().div_ceil(threads);
            std::thread::scope(|scope| {
                let handles: Vec<_> = order
                    .chunks(chunk)
                    .enumerate()
                    .map(|(c, part)| {
                        let scan_part = &scan_part;
                        // The first part's spans become the result; the
                        // others are copied after it in pieces, each freed
                        // as it goes, so that they and the result are not
                        // all there at once (32 MB on the 40 k grazing
                        // forest). Unsorted lines are gathered whole.
                        let pieces = if c == 0 || !sorted {
                            usize::MAX
                        } else {
                            PART_PIECE
                        };
                        scope.spawn(move || scan_part(part, c * chunk, pieces))
                    })
                    .collect();
                handles.into_iter().map(super::joined).collect()
            })
        };
        let total: usize = parts.iter().flat_map(|p| &p.0).map(Vec::len).sum();
        let mut spans = Spans {
            width: self.view.frame.width,
            height: self.view.frame.height,
            lines: plan.lines.clone(),
            spans: Vec::new(),
            starts: Vec::with_capacity(plan.lines.len() + 1),
        };
        if sorted {
            // The parts are runs of consecutive lines: the first part's
            // spans become the result and the others are appended, each
            // freed as it goes (no second copy of the first).
            let mut parts = parts.into_iter();
            let (pieces, ranges) = parts.next().unwrap_or_default();
            let mut pieces = pieces.into_iter();
            spans.spans = pieces.next().unwrap_or_default();
            spans.spans.reserve(total - spans.spans.len());
            for piece in pieces {
                spans.spans.extend_from_slice(&piece);
            }
            spans.starts.extend(ranges.iter().map(|r| r[0]));
            for (pieces, ranges) in parts {
                let base = spans.spans.len();
                spans.starts.extend(ranges.iter().map(|r| base + r[0]));
                for piece in pieces {
                    spans.spans.extend_from_slice(&piece);
                }
            }
            spans.starts.push(spans.spans.len());
        } else {
            // The plan's line `order[j]` is the part's line `j - first`.
            let mut at = vec![(0usize, [0usize; 2]); plan.lines.len()];
            let mut j = 0;
            for (p, (_, ranges)) in parts.iter().enumerate() {
                for r in ranges {
                    at[order[j]] = (p, *r);
                    j += 1;
                }
            }
            spans.spans.reserve(total);
            spans.starts.push(0);
            for &(p, r) in &at {
                spans.spans.extend_from_slice(&parts[p].0[0][r[0]..r[1]]);
                spans.starts.push(spans.spans.len());
            }
        }
        spans
    }
}

/// The point where the ray through `(u, v)` meets the plane `n.x = off`.
fn on_plane(r: &Renderer, u: f64, v: f64, n: Vec3, off: f64) -> Vec3 {
    let eye = r.view.camera.eye;
    let d = r.view.ray(u, v);
    let t = (off - n.dot(eye)) / n.dot(d);
    let x = eye + d * t;
    if x.is_finite() {
        x
    } else {
        eye
    }
}

/// The intervals of the shadow polygons `list` (indices into `polys`; their
/// kept crossings in `kept`, when given) on the line `v`, into `ivs` (ids
/// are casters). Only shadows whose u range (`shows(umin, umax)`, first
/// of the polygon's bounding box, then of its interval) may show are
/// taken: leaving out one that covers no visible point of the surface
/// changes no run where the surface shows.
fn shadow_intervals(
    r: &Renderer,
    (polys, list, mut kept): (
        &[ShadowPoly],
        impl Iterator<Item = u32>,
        Option<&mut [Crossing]>,
    ),
    shows: impl Fn(f64, f64) -> bool,
    v: f64,
    ivs: &mut Vec<Iv>,
) {
    ivs.clear();
    for k in list {
        let s = polys[k as usize];
        if !(v >= s.vmin && v <= s.vmax && shows(s.umin, s.umax)) {
            continue;
        }
        let edges = &r.edges[s.edges[0] as usize..s.edges[1] as usize];
        let got = match kept.as_deref_mut() {
            Some(kept) => interval_kept(edges, v, &mut kept[k as usize]),
            None => interval(edges, v),
        };
        if let Some((lo, ilo, hi, ihi)) = got {
            if lo < hi && shows(lo, hi) {
                ivs.push(Iv {
                    lo,
                    hi,
                    llo: s.edges[0] + ilo as u32,
                    lhi: s.edges[0] + ihi as u32,
                    id: s.caster,
                });
            }
        }
    }
}

/// The shadow intervals `ivs` on a face (from [`shadow_intervals`], on the
/// line `v`) resolved into runs of one caster each (run ids are casters):
/// where shadows overlap, the caster a ray from the surface (plane
/// `n.x = off`, from `plane()`) towards the light meets first.
fn nearest_runs(
    r: &Renderer,
    v: f64,
    plane: impl Fn() -> (Vec3, f64),
    (sweep, order): (&mut Sweep, &mut Order),
    ivs: &mut [Iv],
    runs: &mut Vec<Run>,
) {
    runs.clear();
    if ivs.is_empty() {
        return;
    }
    let l = r.model.light;
    let polys = &r.model.polyhedra;
    sweep.run(ivs, runs, |a, b| {
        let (x0, x1) = (max_num(a.lo, b.lo), min_num(a.hi, b.hi));
        // The plane only where two shadows overlap: read from the model,
        // it is a cache miss a face on a large scene.
        let (n, off) = plane();
        let probe = |s: f64| (on_plane(r, x0 + (x1 - x0) * s, v, n, off), l);
        order.first(polys, a.id, b.id, Source::Direction(l), probe)
    });
    for run in runs.iter_mut() {
        run.id = ivs[run.id as usize].id;
    }
}

/// Scratch of [`union_runs`]: the cuts of one line and its whole runs.
#[derive(Default)]
struct UnionScratch {
    cuts: Vec<(f64, EdgeRef)>,
    whole: Vec<Run>,
}

/// The union of the intervals `ivs` as runs of no named caster, in order:
/// intervals that overlap or touch are one run, from the leftmost one's
/// left edge to the right edge of the one reaching farthest.
///
/// With `buried` (per edge, for the bands' sweep: [`Scan::buried`]), each
/// run is cut at every end of an interval inside it whose edge is not
/// buried, and each piece's id is its left edge (distinct neighbours, so
/// that the spans keep the cuts; the bands name no caster on the ground
/// again). The sweep then has every such edge as a region side, and
/// checks each against its neighbours: two of them that cross inside the
/// union can open a hole in it there (lit ground between two shadows that
/// part), a change no region side would meet otherwise. A buried edge
/// lies inside the others' union all along: it can meet no such change.
fn union_runs(ivs: &mut [Iv], buried: &[bool], scratch: &mut UnionScratch, runs: &mut Vec<Run>) {
    runs.clear();
    ivs.sort_unstable_by(|a, b| {
        a.lo.total_cmp(&b.lo)
            .then(b.hi.total_cmp(&a.hi))
            .then(a.llo.cmp(&b.llo))
    });
    let id = |e: EdgeRef| if buried.is_empty() { Light::UNNAMED } else { e };
    for iv in ivs.iter() {
        match runs.last_mut() {
            Some(run) if iv.lo <= run.x1 => {
                if iv.hi > run.x1 {
                    run.x1 = iv.hi;
                    run.l1 = iv.lhi;
                }
            }
            _ => runs.push(Run {
                x0: iv.lo,
                x1: iv.hi,
                id: id(iv.llo),
                l0: iv.llo,
                l1: iv.lhi,
            }),
        }
    }
    if buried.is_empty() {
        return;
    }
    // The cuts: the ends inside a run of the edges not buried, in order.
    let is_cut = |e: EdgeRef| !super::bury::is_buried(buried, e);
    let cuts = &mut scratch.cuts;
    cuts.clear();
    for iv in ivs.iter() {
        for (x, e) in [(iv.lo, iv.llo), (iv.hi, iv.lhi)] {
            if is_cut(e) {
                cuts.push((x, e));
            }
        }
    }
    if cuts.is_empty() {
        return;
    }
    cuts.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let whole = &mut scratch.whole;
    std::mem::swap(runs, whole);
    runs.clear();
    let mut c = 0;
    for &run in whole.iter() {
        while c < cuts.len() && cuts[c].0 <= run.x0 {
            c += 1;
        }
        let mut piece = run;
        while c < cuts.len() && cuts[c].0 < run.x1 {
            let (x, e) = cuts[c];
            c += 1;
            if x <= piece.x0 {
                continue;
            }
            runs.push(Run {
                x1: x,
                l1: e,
                ..piece
            });
            piece = Run {
                x0: x,
                id: e,
                l0: e,
                ..run
            };
        }
        runs.push(piece);
    }
}

/// The union of the runs `runs` (sorted, disjoint) as maximal covered
/// intervals: runs that touch (one starts where or before the last ended)
/// are one. `reaches_gap` then costs a binary search, not a walk along
/// touching runs (on a crowded line, a forest's prisms side by side, that
/// walk was as long as the line).
fn cover(runs: &[Run], out: &mut Vec<(f64, f64)>) {
    out.clear();
    for r in runs {
        match out.last_mut() {
            Some(c) if r.x0 <= c.1 => c.1 = r.x1,
            _ => out.push((r.x0, r.x1)),
        }
    }
}

/// Whether the open interval `(lo, hi)` (`lo < hi`) reaches outside the
/// covered intervals `covered` (from [`cover`]): into a gap between two
/// of them or beyond the first or the last.
fn reaches_gap(covered: &[(f64, f64)], lo: f64, hi: f64) -> bool {
    // The first interval ending after `lo`; those before it end at or
    // before `lo`.
    let i = covered.partition_point(|c| c.1 <= lo);
    covered.get(i).is_none_or(|c| c.0 > lo || c.1 < hi)
}

impl Scan<'_, '_> {
    /// One scanline at `v`.
    fn line(&mut self, v: f64) {
        let r = self.r;
        self.line_start = self.out.len();
        self.cursor = self.window.0;
        self.parts.clear();
        let (wlo, whi) = self.window;
        let windowed = self.windowed;

        // Active polyhedra: those on the line (in a window, those whose
        // range meets it, from the grid; in the same order).
        let mut polys = std::mem::take(&mut self.candidates);
        match (&mut self.poly_grid, windowed) {
            (Some(grid), true) => {
                grid.query(wlo, whi, v, &mut polys);
                polys.retain(|&k| {
                    let vp = &r.polys[k as usize];
                    vp.vmin <= v && vp.vmax >= v && vp.umax >= wlo && vp.umin <= whi
                });
            }
            _ => {
                while self.next_poly < r.polys.len() && r.polys[self.next_poly].vmin <= v {
                    self.active.push(self.next_poly as u32);
                    self.next_poly += 1;
                }
                keep(&mut self.active, |k| r.polys[k as usize].vmax >= v);
                if windowed {
                    polys.clear();
                    polys.extend(self.active.iter().copied().filter(|&k| {
                        let vp = &r.polys[k as usize];
                        vp.umax >= wlo && vp.umin <= whi
                    }));
                } else {
                    std::mem::swap(&mut polys, &mut self.active);
                }
            }
        }

        // Each active polyhedron's interval, from its front faces' pieces.
        self.ivs.clear();
        self.pieces.clear();
        self.piece_ranges.clear();
        for &k in &polys {
            let vp = r.polys[k as usize];
            let p0 = self.pieces.len();
            let mut right: Option<(f64, EdgeRef)> = None;
            for g in vp.faces[0]..vp.faces[1] {
                let f = &r.faces[g as usize];
                if !(v >= f.vmin && v <= f.vmax) {
                    continue;
                }
                let edges = &r.edges[f.edges[0] as usize..f.edges[1] as usize];
                let kept = &mut self.face_crossing[g as usize];
                if let Some((x0, i0, x1, i1)) = interval_kept(edges, v, kept) {
                    if x0 < x1 {
                        self.pieces.push(Piece {
                            x0,
                            x1,
                            l0: f.edges[0] + i0 as u32,
                            face: g,
                        });
                        if right.is_none_or(|(x, _)| x1 > x) {
                            right = Some((x1, f.edges[0] + i1 as u32));
                        }
                    }
                }
            }
            let Some((_, lhi)) = right else { continue };
            let ps = &mut self.pieces[p0..];
            small_sort(ps, |a, b| {
                a.x0.total_cmp(&b.x0).then(a.x1.total_cmp(&b.x1)).is_lt()
            });
            // Chain exactly: each piece starts where the previous ended.
            let (lo, llo) = (ps[0].x0, ps[0].l0);
            let mut end = lo;
            for p in ps.iter_mut() {
                p.x0 = end;
                p.x1 = max_num(p.x1, end);
                end = p.x1;
            }
            self.piece_ranges
                .push([p0 as u32, self.pieces.len() as u32]);
            self.ivs.push(Iv {
                lo,
                hi: end,
                llo,
                lhi,
                id: vp.index,
            });
        }
        if windowed {
            self.candidates = polys;
        } else {
            // The active list, back in place.
            std::mem::swap(&mut polys, &mut self.active);
            self.candidates = polys;
        }

        // Where the ground is on this line: z(u) = h.a u + h.b v + h.c < 0.
        if let Some(g) = &r.ground {
            let h = g.horizon;
            let rest = h.b * v + h.c;
            self.ground_range = if h.a == 0.0 {
                if rest < 0.0 {
                    (f64::NEG_INFINITY, f64::INFINITY)
                } else {
                    (f64::INFINITY, f64::INFINITY)
                }
            } else {
                let us = -rest / h.a;
                if h.a > 0.0 {
                    (f64::NEG_INFINITY, us)
                } else {
                    (us, f64::INFINITY)
                }
            };
        }

        // The visibility sweep.
        let eye = r.view.camera.eye;
        let view = &r.view;
        let polys = &r.model.polyhedra;
        let vo = &mut self.view_order;
        self.sweep.run(&self.ivs, &mut self.runs, |a, b| {
            let (x0, x1) = (max_num(a.lo, b.lo), min_num(a.hi, b.hi));
            let probe = |s: f64| (eye, view.ray(x0 + (x1 - x0) * s, v));
            vo.first(polys, a.id, b.id, Source::Point(eye), probe)
        });

        // Ground shadows on this line, where the ground may show: those
        // that reach into a gap between the runs (on a busy line most
        // shadows lie wholly behind polyhedra).
        self.ground_parts.clear();
        self.ground_next = 0;
        if r.ground
            .is_some_and(|g| matches!(g.light, Light::Lit { .. }))
        {
            let gs = &r.ground_shadows;
            // In a window, the ground shadows whose range meets it, from
            // the grid (in the same order).
            let mut list = std::mem::take(&mut self.candidates);
            match (&mut self.ground_grid, windowed) {
                (Some(grid), true) => grid.query(wlo, whi, v, &mut list),
                _ => {
                    while self.next_ground < gs.len() && gs[self.next_ground].vmin <= v {
                        self.active_ground.push(self.next_ground as u32);
                        self.next_ground += 1;
                    }
                    keep(&mut self.active_ground, |k| gs[k as usize].vmax >= v);
                    std::mem::swap(&mut list, &mut self.active_ground);
                }
            }
            cover(&self.runs, &mut self.covered);
            let covered = &self.covered;
            let shows = |lo: f64, hi: f64| {
                !(windowed && (hi < wlo || lo > whi)) && reaches_gap(covered, lo, hi)
            };
            shadow_intervals(
                r,
                (gs, list.iter().copied(), Some(&mut self.ground_crossing)),
                shows,
                v,
                &mut self.shadow_ivs,
            );
            union_runs(
                &mut self.shadow_ivs,
                &self.buried,
                &mut self.union_scratch,
                &mut self.ground_parts,
            );
            if !(windowed && self.ground_grid.is_some()) {
                std::mem::swap(&mut list, &mut self.active_ground);
            }
            self.candidates = list;
        }

        // Emit: gaps to the ground or background, runs to their faces.
        let runs = std::mem::take(&mut self.runs);
        let mut left = NO_EDGE;
        for run in &runs {
            if run.x0 > self.cursor {
                self.empty(run.x0, left);
            }
            let [p0, p1] = self.piece_ranges[run.id as usize];
            let mut l = run.l0;
            for pi in p0..p1 {
                let p = self.pieces[pi as usize];
                if p.x1 <= run.x0 {
                    continue;
                }
                if p.x0 >= run.x1 {
                    break;
                }
                if p.x0 > run.x0 {
                    l = p.l0;
                }
                self.face(p.face, min_num(p.x1, run.x1), v, l);
            }
            left = run.l1;
        }
        self.runs = runs;
        let w = whi;
        self.empty(w, left);
        if self.cursor < w {
            self.cur_face = NO_FACE;
            // Only for a frame or plan with non-finite numbers.
            self.emit(w, Surface::Background, Light::None, 0.0, left);
        }
    }

    /// The line of an edge reference.
    fn line_of(&self, e: EdgeRef) -> Option<Line2> {
        match e {
            NO_EDGE => None,
            HORIZON => self.r.ground.and_then(|g| g.edge),
            _ => Some(self.r.edges[e as usize].line),
        }
    }

    /// Appends a span from the cursor to `x` (clamped to the frame), merged
    /// with the previous one when surface and light are the same.
    fn emit(&mut self, x: f64, surface: Surface, light: Light, darkness: f64, left: EdgeRef) {
        let x = x.min(self.window.1);
        if x.is_nan() || x <= self.cursor {
            return;
        }
        if self.out.len() > self.line_start {
            let last = self.out.last_mut().expect("non-empty");
            if last.surface == surface && last.light == light {
                last.x1 = x;
                self.cursor = x;
                return;
            }
        }
        let edge = if self.cursor == 0.0 { NO_EDGE } else { left };
        if self.record_edges {
            self.out_edges.push(edge);
            self.out_faces.push(self.cur_face);
        }
        let left = self.line_of(edge);
        self.out.push(Span {
            x0: self.cursor,
            x1: x,
            surface,
            light,
            darkness,
            left_edge: left,
        });
        self.cursor = x;
    }

    /// Emits the surface `surface` (lit as `light`, `darkness`) up to `x`,
    /// with the shadow runs `parts` over it.
    #[allow(clippy::too_many_arguments)]
    fn shaded(
        &mut self,
        x: f64,
        surface: Surface,
        light: Light,
        darkness: f64,
        mut left: EdgeRef,
        parts: &[Run],
        next: &mut usize,
    ) {
        while *next < parts.len() && parts[*next].x1 <= self.cursor {
            *next += 1;
        }
        let mut k = *next;
        while k < parts.len() && parts[k].x0 < x {
            let p = parts[k];
            if p.x0 > self.cursor {
                self.emit(p.x0, surface, light, darkness, left);
                left = p.l0;
            }
            self.emit(
                p.x1.min(x),
                surface,
                Light::Shadow { caster: p.id },
                1.0,
                left,
            );
            if p.x1 > x {
                return;
            }
            left = p.l1;
            k += 1;
        }
        self.emit(x, surface, light, darkness, left);
    }

    /// Face `g` (an index into the renderer's faces) up to `x`.
    fn face(&mut self, g: u32, x: f64, v: f64, left: EdgeRef) {
        let r = self.r;
        self.cur_face = g;
        let f = &r.faces[g as usize];
        let surface = Surface::Face {
            polyhedron: f.poly,
            face: f.face,
        };
        if !matches!(f.light, Light::Lit { .. }) || f.shadows[0] == f.shadows[1] {
            self.emit(x, surface, f.light, f.darkness, left);
            return;
        }
        if self.face_stamp[g as usize] != self.stamp {
            self.face_stamp[g as usize] = self.stamp;
            let plane = || {
                let p = r.model.polyhedra[f.poly as usize].plane(f.face as usize);
                (p.normal, p.offset)
            };
            let mut runs = std::mem::take(&mut self.shadow_runs);
            shadow_intervals(
                r,
                (&r.shadows, f.shadows[0]..f.shadows[1], None),
                |_, _| true,
                v,
                &mut self.shadow_ivs,
            );
            nearest_runs(
                r,
                v,
                plane,
                (&mut self.sweep, &mut self.light_order),
                &mut self.shadow_ivs,
                &mut runs,
            );
            let p0 = self.parts.len() as u32;
            self.parts.extend_from_slice(&runs);
            self.face_parts[g as usize] = [p0, self.parts.len() as u32];
            self.shadow_runs = runs;
        }
        let [p0, p1] = self.face_parts[g as usize];
        let parts = std::mem::take(&mut self.parts);
        let mut next = 0;
        self.shaded(
            x,
            surface,
            f.light,
            f.darkness,
            left,
            &parts[p0 as usize..p1 as usize],
            &mut next,
        );
        self.parts = parts;
    }

    /// No polyhedron up to `x`: the ground where rays meet it, else the
    /// background.
    fn empty(&mut self, x: f64, left: EdgeRef) {
        let r = self.r;
        self.cur_face = NO_FACE;
        let Some(g) = &r.ground else {
            self.emit(x, Surface::Background, Light::None, 0.0, left);
            return;
        };
        let (ground_lo, ground_hi) = self.ground_range;
        let hl = HORIZON;
        let mut left = left;
        if ground_lo > self.cursor {
            self.emit(
                ground_lo.min(x),
                Surface::Background,
                Light::None,
                0.0,
                left,
            );
            left = hl;
        }
        if ground_lo < x && ground_hi > self.cursor {
            let parts = std::mem::take(&mut self.ground_parts);
            let mut next = self.ground_next;
            self.shaded(
                ground_hi.min(x),
                Surface::Ground,
                g.light,
                g.darkness,
                left,
                &parts,
                &mut next,
            );
            self.ground_next = next;
            self.ground_parts = parts;
            left = hl;
        }
        self.emit(x, Surface::Background, Light::None, 0.0, left);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed polygon through `pts`, as frame edges.
    fn polygon(pts: &[(f64, f64)]) -> Vec<Edge2> {
        let edge = |(u0, v0): (f64, f64), (u1, v1): (f64, f64)| Edge2 {
            u0,
            v0,
            u1,
            v1,
            line: Line2::through(
                crate::geom::Point2::new(u0, v0),
                crate::geom::Point2::new(u1, v1),
            ),
        };
        (0..pts.len())
            .map(|k| edge(pts[k], pts[(k + 1) % pts.len()]))
            .collect()
    }

    /// The polygons' `[umin, umax, vmin, vmax]` boxes.
    fn boxes_of(polys: &[Vec<Edge2>]) -> Vec<[f64; 4]> {
        polys
            .iter()
            .map(|es| {
                let us = es.iter().flat_map(|e| [e.u0, e.u1]);
                let vs = es.iter().flat_map(|e| [e.v0, e.v1]);
                [
                    us.clone().fold(f64::INFINITY, f64::min),
                    us.fold(f64::NEG_INFINITY, f64::max),
                    vs.clone().fold(f64::INFINITY, f64::min),
                    vs.fold(f64::NEG_INFINITY, f64::max),
                ]
            })
            .collect()
    }

    /// The grid of polygon shapes finds, for any window of any line, every
    /// polygon that meets it (against a brute force over all of them), and
    /// holds a long diagonal strip in far fewer cells than its box.
    #[test]
    fn shape_grid_finds_every_polygon_on_a_window() {
        let (w, h) = (135.0, 180.0);
        let mut x = 99u64;
        let mut f = || (crate::xorshift(&mut x) >> 11) as f64 / (1u64 << 53) as f64;
        // Long thin strips at random angles, and small triangles.
        let mut polys: Vec<Vec<Edge2>> = Vec::new();
        for i in 0..300 {
            let (cu, cv) = (f() * w, f() * h);
            let pts: Vec<(f64, f64)> = if i % 2 == 0 {
                let (a, len, wid) = (f() * 6.3, 20.0 + f() * 100.0, 0.05 + f() * 0.3);
                let (du, dv) = (a.cos() * len, a.sin() * len);
                let (nu, nv) = (-a.sin() * wid, a.cos() * wid);
                vec![
                    (cu, cv),
                    (cu + du, cv + dv),
                    (cu + du + nu, cv + dv + nv),
                    (cu + nu, cv + nv),
                ]
            } else {
                vec![
                    (cu, cv),
                    (cu + 2.0 * f(), cv + 0.3),
                    (cu + 0.5, cv + 2.0 * f()),
                ]
            };
            polys.push(polygon(&pts));
        }
        let ranges = boxes_of(&polys);
        let mut shapes = UGrid::with_shapes(w, h, &ranges, |i| &polys[i]);
        let mut boxes = UGrid::new(w, h, &ranges);
        // Finer than the boxes' grid for the long strips (`side_for`).
        assert!(shapes.nu > boxes.nu, "{} vs {}", shapes.nu, boxes.nu);
        let (mut found, mut boxed) = (0, 0);
        let mut got = Vec::new();
        for _ in 0..3000 {
            let v = f() * h;
            let lo = f() * w;
            let hi = lo + f() * 20.0;
            boxes.query(lo, hi, v, &mut got);
            boxed += got.len();
            shapes.query(lo, hi, v, &mut got);
            found += got.len();
            for (i, es) in polys.iter().enumerate() {
                if let Some((x0, _, x1, _)) = interval(es, v) {
                    if x1 >= lo && x0 <= hi && ranges[i][0] <= w && ranges[i][1] >= 0.0 {
                        assert!(
                            got.contains(&(i as u32)),
                            "polygon {i} at v {v} in {lo}..{hi}"
                        );
                    }
                }
            }
        }
        // A window's candidates: a third of the boxes' grid's or fewer.
        assert!(found * 3 < boxed, "{found} vs {boxed}");
    }

    /// The fan grid finds, for any window of any line and any point,
    /// every polygon that meets it (against a brute force), for strips
    /// that point at a vanishing point beside the frame and for small
    /// triangles and polygons reaching round behind that point; and a
    /// window's candidates are far fewer than the shape grid's.
    #[test]
    fn fan_grid_finds_every_polygon_on_a_window() {
        let (w, h) = (135.0, 180.0);
        let mut x = 7u64;
        let mut f = || (crate::xorshift(&mut x) >> 11) as f64 / (1u64 << 53) as f64;
        for vp in [(520.0, 18.0), (-300.0, 400.0), (60.0, -900.0)] {
            let fan = {
                let (cx, cy) = (w / 2.0 - vp.0, h / 2.0 - vp.1);
                let d = f64::hypot(cx, cy);
                Fan {
                    vp,
                    c: (cx / d, cy / d),
                }
            };
            // Strips along the lines from `vp` (a point, its width across
            // the line, and a length towards or away from `vp`), small
            // triangles, and a few long polygons that pass `vp`.
            let mut polys: Vec<Vec<Edge2>> = Vec::new();
            for i in 0..400 {
                let (pu, pv) = (f() * w * 1.4 - 0.2 * w, f() * h * 1.4 - 0.2 * h);
                let pts: Vec<(f64, f64)> = match i % 8 {
                    7 => {
                        let (qu, qv) = (2.0 * vp.0 - pu, 2.0 * vp.1 - pv);
                        vec![(pu, pv), (qu, qv), (qu + 1.0, qv + 2.0)]
                    }
                    k if k % 2 == 1 => vec![
                        (pu, pv),
                        (pu + 2.0 * f(), pv + 0.3),
                        (pu + 0.5, pv + 2.0 * f()),
                    ],
                    _ => {
                        let (du, dv) = (vp.0 - pu, vp.1 - pv);
                        let len = du.hypot(dv);
                        let (du, dv) = (du / len, dv / len);
                        let (a, b) = (f() * 0.6 - 0.3, 0.2 + f() * 0.5);
                        let wid = 0.05 + f() * 0.3;
                        let (nu, nv) = (-dv * wid, du * wid);
                        let at = |t: f64| (pu + du * t * len, pv + dv * t * len);
                        let (p, q) = (at(a), at(a + b));
                        vec![p, q, (q.0 + nu, q.1 + nv), (p.0 + nu, p.1 + nv)]
                    }
                };
                polys.push(polygon(&pts));
            }
            let ranges = boxes_of(&polys);
            let mut fans = UGrid::fan(w, h, fan, &ranges, |i| &polys[i]).expect("a fan");
            let mut shapes = UGrid::with_shapes(w, h, &ranges, |i| &polys[i]);
            let (mut found, mut shaped) = (0, 0);
            let mut got = Vec::new();
            for _ in 0..3000 {
                let v = f() * h;
                let lo = f() * w;
                let hi = (lo + f() * f() * 20.0).min(w);
                // (Counting the strips.)
                let strips = |got: &[u32]| got.iter().filter(|&&i| i % 2 == 0).count();
                shapes.query(lo, hi, v, &mut got);
                shaped += strips(&got);
                fans.query(lo, hi, v, &mut got);
                found += strips(&got);
                assert!(got.windows(2).all(|p| p[0] < p[1]));
                for (i, es) in polys.iter().enumerate() {
                    if let Some((x0, _, x1, _)) = interval(es, v) {
                        if x1 >= lo && x0 <= hi && ranges[i][0] <= w && ranges[i][1] >= 0.0 {
                            assert!(
                                got.contains(&(i as u32)),
                                "{vp:?}: polygon {i} at v {v} in {lo}..{hi}"
                            );
                        }
                    }
                }
                // A point of the window, in its cell.
                let u = lo + (hi - lo) * f();
                let cell = fans.cell(u, v);
                for (i, es) in polys.iter().enumerate() {
                    if interval(es, v).is_some_and(|(x0, _, x1, _)| x0 <= u && u <= x1) {
                        assert!(cell.contains(&(i as u32)), "{vp:?}: polygon {i} at {u} {v}");
                    }
                }
            }
            // Far fewer where the fan's lines cross the frame's lines at a
            // small angle (the first), no more elsewhere.
            let gain = if vp.1 == 18.0 { 2 } else { 1 };
            assert!(found * gain < shaped, "{vp:?}: {found} vs {shaped}");
        }
    }

    /// The fan's point is where lines parallel on the ground meet in the
    /// frame; none when it lies in the frame or about at infinity.
    #[test]
    fn the_fan_meets_the_grounds_parallels() {
        use crate::model::Camera;
        use crate::view::{Frame, View};
        let camera = Camera {
            eye: Vec3::new(30.0, -50.0, 25.0),
            target: Vec3::new(10.0, 10.0, 0.0),
            up: Vec3::Z,
            fov_deg: 40.0,
        };
        let view = View::new(&camera, Frame::PRINTER);
        let (dx, dy) = (2.0, 3.0);
        let fan = Fan::vanishing(&view, dx, dy).expect("beside the frame");
        for (x, y) in [(0.0, 0.0), (15.0, -4.0), (-8.0, 20.0)] {
            let far = view
                .project(Vec3::new(x + dx * 1e9, y + dy * 1e9, 0.0))
                .unwrap();
            assert!(
                (far.u - fan.vp.0).abs() < 1e-3 && (far.v - fan.vp.1).abs() < 1e-3,
                "{far:?} {:?}",
                fan.vp
            );
        }
        // Along the view: in the frame.
        let (fx, fy) = (view.forward.x, view.forward.y);
        assert!(Fan::vanishing(&view, fx, fy).is_none());
        // Across it, level: at infinity.
        assert!(Fan::vanishing(&view, -fy, fx).is_none());
        assert!(Fan::vanishing(&view, 0.0, 0.0).is_none());
    }

    #[test]
    fn grid_sides_follow_the_items_extents() {
        // Small items: about two a cell, as before the extents counted.
        for n in [0, 1, 3, 17, 2000, 100_000, 1_000_000] {
            let old = ((n / 2) as f64).sqrt().ceil().clamp(1.0, 512.0) as usize;
            assert_eq!(side_for(n, 0.0), old, "{n}");
        }
        // Long ones: finer, about two entries a cell.
        for (n, spread) in [(100, 50.0), (2000, 500.0), (300, 10.0)] {
            let side = side_for(n, spread) as f64;
            let per_cell = (n as f64 + side * spread) / (side * side);
            assert!(
                per_cell <= 2.0 + 1e-9 && per_cell > 1.5,
                "{n} {spread}: {per_cell}"
            );
        }
        assert_eq!(side_for(1 << 20, 1e9), 512);
        assert_eq!(side_for(10, f64::NAN), side_for(10, 0.0));
    }

    fn run(x0: f64, x1: f64) -> Run {
        Run {
            x0,
            x1,
            id: 0,
            l0: NO_EDGE,
            l1: NO_EDGE,
        }
    }

    #[test]
    fn reaches_gap_agrees_with_the_union_of_the_runs() {
        // Seeded runs on a grid of 0.5 (so that ends touch and coincide
        // with the queries' ends), against coverage point by point.
        let mut seed = 7u64;
        let mut next = |n: u64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) % n
        };
        for _ in 0..2000 {
            let mut runs = Vec::new();
            let mut x = next(4) as f64 * 0.5;
            for _ in 0..next(6) {
                let w = (1 + next(4)) as f64 * 0.5;
                runs.push(run(x, x + w));
                x += w + next(3) as f64 * 0.5;
            }
            let lo = next(30) as f64 * 0.5 - 1.0;
            let hi = lo + (1 + next(10)) as f64 * 0.5;
            // Covered when the middle of every half step inside is in a
            // run (all ends lie on the half steps).
            let covered = (0..((hi - lo) / 0.5) as usize).all(|k| {
                let x = lo + 0.25 + 0.5 * k as f64;
                runs.iter().any(|r| r.x0 <= x && x <= r.x1)
            });
            let mut merged = Vec::new();
            cover(&runs, &mut merged);
            assert_eq!(
                reaches_gap(&merged, lo, hi),
                !covered,
                "{runs:?} ({lo}, {hi})"
            );
        }
    }
}
