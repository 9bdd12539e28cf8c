//! Plot paths: polylines clipped to the frame, tagged with their kind and
//! ordered for little pen-up travel.
//!
//! Clipping ([`clip_to_frame`]) is geometric: each segment is cut where it
//! leaves the frame rectangle (Liang-Barsky), so what is inside keeps its
//! shape exactly and the writers never see a point outside the frame.
//!
//! Greedy nearest neighbour with reversal: from the pen's position, the
//! next polyline is the one with the nearest end (either end; a polyline
//! entered at its last point is drawn reversed). Ends are found through a
//! uniform grid, so ordering n polylines costs about n log n. The greedy
//! order is then improved by 2-opt moves over neighbour lists
//! ([`crate::twoopt`]), linear in n with a bounded amount of work. A polyline
//! that starts where the previous one ended is appended to it (one stroke).

use crate::boundary::{dist, Polyline};
use crate::twoopt::pen_up;
use halftone::Point2;

/// What a line of the plot is: it decides the line's SVG layer and, in
/// HP-GL, its pen. Boundaries and hatch lines belong to their tone (the
/// tone's layer, the tone's pen); every other kind has a layer of its own
/// ([`LineKind::layer`]) and may have a pen of its own
/// ([`crate::PlotOptions::space_pen`], [`crate::PlotOptions::figure_pen`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[non_exhaustive]
pub enum LineKind {
    /// A boundary between regions of different tone (or, with
    /// `--outline`, a silhouette against the background).
    Boundary,
    /// A hatch line filling a tone (`--hatch`).
    Hatch,
    /// A line in space (`Model::lines`), hidden parts removed.
    Space,
    /// A figure on a face (`Model::figures`), drawn where its face is seen.
    Figure,
}

impl LineKind {
    /// Every kind, in layer order.
    pub const ALL: [LineKind; 4] = [
        LineKind::Boundary,
        LineKind::Hatch,
        LineKind::Space,
        LineKind::Figure,
    ];

    /// The SVG layer of a kind that has its own, as (`id`, `inkscape:label`);
    /// `None` for the kinds drawn in their tone's layer (boundaries, hatch).
    pub fn layer(self) -> Option<(&'static str, &'static str)> {
        match self {
            LineKind::Boundary | LineKind::Hatch => None,
            LineKind::Space => Some(("space", "lines in space")),
            LineKind::Figure => Some(("figures", "figures")),
        }
    }
}

/// A polyline drawn with one pen.
#[derive(Clone, Debug, PartialEq)]
pub struct Stroke {
    /// Pen number, 1 to the device's pen count.
    pub pen: u32,
    /// The tone the stroke belongs to (its SVG layer for boundaries and
    /// hatch lines).
    pub tone: u32,
    /// What the stroke is.
    pub kind: LineKind,
    /// At least two points, consecutive points distinct.
    pub points: Vec<Point2>,
}

/// Pen-down and pen-up distances of a plot, in frame units (mm).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathStats {
    /// Total length drawn.
    pub pen_down: f64,
    /// Total travel with the pen up, from `start` to the first stroke and
    /// between strokes (pen changes included).
    pub pen_up: f64,
    /// Number of strokes (pen-down runs).
    pub strokes: usize,
}

/// Orders `lines` for pen `pen_of(kind, tone)`: strokes grouped by pen
/// (ascending), each group ordered greedily from `start`, where the pen
/// starts (all kinds of one pen together), then improved by 2-opt and
/// Or-opt. Polylines of fewer than two points are dropped.
pub fn order(
    lines: Vec<(LineKind, Polyline)>,
    pen_of: impl Fn(LineKind, u32) -> u32,
    start: Point2,
) -> (Vec<Stroke>, PathStats) {
    order_with(lines, pen_of, start, true)
}

/// [`order`], with the 2-opt and Or-opt improvement (and the second pass
/// over the joined strokes) only when `improve`: without it, the greedy
/// order alone, the same strokes (a screen needs no short pen-up travel).
pub fn order_with(
    lines: Vec<(LineKind, Polyline)>,
    pen_of: impl Fn(LineKind, u32) -> u32,
    start: Point2,
    improve: bool,
) -> (Vec<Stroke>, PathStats) {
    let mut by_pen: std::collections::BTreeMap<u32, (Vec<Polyline>, Vec<LineKind>)> =
        Default::default();
    for (kind, p) in lines {
        if p.points.len() >= 2 {
            let group = by_pen.entry(pen_of(kind, p.tone)).or_default();
            group.0.push(p);
            group.1.push(kind);
        }
    }
    let mut out: Vec<Stroke> = Vec::new();
    let mut stats = PathStats::default();
    let mut at = start;
    for (pen, (group, kinds)) in by_pen {
        // The pen's polylines ordered and joined into strokes; then the
        // strokes themselves ordered again the same way (joining can make
        // a better order possible: what a tool such as vpype, reading the
        // file, would find), kept if shorter.
        // The strokes' ends are some of the pieces' ends, so their
        // neighbour lists are the pieces' ones, restricted.
        let pieces: Vec<(Polyline, LineKind)> = group.into_iter().zip(kinds).collect();
        let piece_ends = ends_of(&pieces);
        let near = improve.then(|| crate::twoopt::neighbours(&piece_ends));
        let (strokes, map) = join(&pieces, &sequence(&piece_ends, at, near.as_ref()));
        let kept: Vec<(usize, bool)> = (0..strokes.len()).map(|i| (i, false)).collect();
        let ends = if improve {
            ends_of(&strokes)
        } else {
            Vec::new()
        };
        let second = match &near {
            Some(near) => sequence(&ends, at, Some(&near.restrict(&map, 2 * strokes.len()))),
            None => kept.clone(),
        };
        let best = if improve && pen_up(&ends, at, &second) < pen_up(&ends, at, &kept) {
            second
        } else {
            kept
        };
        for (p, kind) in join(&strokes, &best).0 {
            stats.pen_up += dist(at, p.points[0]);
            stats.pen_down += p.length();
            at = *p.points.last().unwrap_or(&at);
            out.push(Stroke {
                pen,
                tone: p.tone,
                kind,
                points: p.points,
            });
        }
    }
    stats.strokes = out.len();
    (out, stats)
}

/// The order (index, entered reversed) of the pieces with ends `ends`
/// ([`ends_of`]) from `start`: greedy, then (given the ends' neighbour
/// lists `near`) improved by 2-opt and Or-opt moves
/// ([`crate::twoopt::improve`]).
fn sequence(
    ends: &[[Point2; 2]],
    start: Point2,
    near: Option<&crate::twoopt::Near>,
) -> Vec<(usize, bool)> {
    let mut visit = greedy_order(ends, start, near);
    if let Some(near) = near {
        crate::twoopt::improve_near(ends, start, &mut visit, near);
    }
    visit
}

/// The first and last point of each piece.
fn ends_of(pieces: &[(Polyline, LineKind)]) -> Vec<[Point2; 2]> {
    pieces.iter().map(|(p, _)| end_points(p)).collect()
}

/// A polyline's first and last points.
fn end_points(p: &Polyline) -> [Point2; 2] {
    [p.points[0], *p.points.last().unwrap_or(&p.points[0])]
}

/// `pieces` in the order `visit`, each oriented as it is drawn, and
/// joined where one starts where the previous one ended with the same
/// tone and kind. With them, for each piece end `2 i + k`, the end of the
/// result it is (`2 j` the first point of result `j`, `2 j + 1` its
/// last), or `u32::MAX` where two pieces were joined.
fn join(
    pieces: &[(Polyline, LineKind)],
    visit: &[(usize, bool)],
) -> (Vec<(Polyline, LineKind)>, Vec<u32>) {
    let mut out: Vec<(Polyline, LineKind)> = Vec::new();
    let mut map = vec![u32::MAX; 2 * pieces.len()];
    let mut last_exit: Option<usize> = None;
    for &(i, reversed) in visit {
        let (p, kind) = &pieces[i];
        let (entry, exit) = (2 * i + reversed as usize, 2 * i + 1 - reversed as usize);
        let mut pts = p.points.clone();
        if reversed {
            pts.reverse();
        }
        match out.last_mut() {
            Some((o, k)) if o.tone == p.tone && *k == *kind && o.points.last() == pts.first() => {
                o.points.extend_from_slice(&pts[1..]);
                if let Some(e) = last_exit {
                    map[e] = u32::MAX;
                }
            }
            _ => {
                map[entry] = 2 * out.len() as u32;
                out.push((
                    Polyline {
                        tone: p.tone,
                        points: pts,
                    },
                    *kind,
                ));
            }
        }
        map[exit] = 2 * (out.len() - 1) as u32 + 1;
        last_exit = Some(exit);
    }
    (out, map)
}

/// How far outside the frame, as a fraction of its larger side, a point
/// still counts as on it (it is moved onto the frame, at most 1e-9 of the
/// frame, before clipping): the bands' corners carry rounding errors of
/// that order, and a boundary along the frame's edge must not vanish
/// because of them.
pub const FRAME_SLACK: f64 = 1e-9;

/// The pieces of `poly` inside the frame `[0, width] x [0, height]`: each
/// segment is cut where it crosses the frame (Liang-Barsky), so the inside
/// keeps its shape; pieces that stay inside from one segment to the next
/// stay one polyline. Points within [`FRAME_SLACK`] outside the frame are
/// first moved onto it; segments with a non-finite point are dropped.
///
/// # Guarantees
///
/// Every returned point `p` has `0 <= p.u <= width` and `0 <= p.v <=
/// height`; every returned polyline has at least two points, consecutive
/// points distinct.
pub fn clip_to_frame(mut poly: Polyline, width: f64, height: f64) -> Vec<Polyline> {
    // Inside the frame (most lines): each segment is kept whole (the
    // snap below moves no point inside, and an inside segment clips to
    // exactly (0, 1)), so the line is its points with repeats dropped.
    let within = |p: &Point2| (0.0..=width).contains(&p.u) && (0.0..=height).contains(&p.v);
    if poly.points.iter().all(within) {
        poly.points.dedup();
        return if poly.points.len() >= 2 {
            vec![poly]
        } else {
            Vec::new()
        };
    }
    clip_segments_to_frame(poly, width, height)
}

/// [`clip_to_frame`] segment by segment.
fn clip_segments_to_frame(poly: Polyline, width: f64, height: f64) -> Vec<Polyline> {
    let eps = FRAME_SLACK * width.max(height);
    let onto = |x: f64, hi: f64| {
        if (-eps..0.0).contains(&x) {
            0.0
        } else if x > hi && x <= hi + eps {
            hi
        } else {
            x
        }
    };
    let snap = |p: Point2| Point2::new(onto(p.u, width), onto(p.v, height));
    // Cut points are on the frame up to rounding: kept inside exactly.
    let inside = |p: Point2| Point2::new(p.u.clamp(0.0, width), p.v.clamp(0.0, height));
    let mut out = Vec::new();
    let mut cur: Vec<Point2> = Vec::new();
    let flush = |cur: &mut Vec<Point2>, out: &mut Vec<Polyline>| {
        if cur.len() >= 2 {
            out.push(Polyline {
                tone: poly.tone,
                points: std::mem::take(cur),
            });
        }
        cur.clear();
    };
    for w in poly.points.windows(2) {
        let (a, b) = (snap(w[0]), snap(w[1]));
        let finite = a.u.is_finite() && a.v.is_finite() && b.u.is_finite() && b.v.is_finite();
        let Some((t0, t1)) = finite.then(|| liang_barsky(a, b, width, height)).flatten() else {
            flush(&mut cur, &mut out);
            continue;
        };
        let at = |t: f64| inside(Point2::new(a.u + (b.u - a.u) * t, a.v + (b.v - a.v) * t));
        let p = if t0 == 0.0 { a } else { at(t0) };
        let q = if t1 == 1.0 { b } else { at(t1) };
        if cur.last() != Some(&p) {
            flush(&mut cur, &mut out);
            cur.push(p);
        }
        if q != p {
            cur.push(q);
        }
        if t1 < 1.0 {
            flush(&mut cur, &mut out);
        }
    }
    flush(&mut cur, &mut out);
    out
}

/// The parameter range `[t0, t1]` of segment `ab` inside the rectangle
/// `[0, w] x [0, h]`, if it is more than a point. A segment inside gets
/// exactly `(0, 1)`.
pub(crate) fn liang_barsky(a: Point2, b: Point2, w: f64, h: f64) -> Option<(f64, f64)> {
    let (du, dv) = (b.u - a.u, b.v - a.v);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (pk, qk) in [(-du, a.u), (du, w - a.u), (-dv, a.v), (dv, h - a.v)] {
        if pk == 0.0 {
            if qk < 0.0 {
                return None;
            }
        } else {
            let r = qk / pk;
            if pk < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 < t1).then_some((t0, t1))
}

/// The greedy visiting order (index, entered reversed) of `polys` from
/// `start`, before [`crate::twoopt::improve`].
pub fn greedy(polys: &[Polyline], start: Point2) -> Vec<(usize, bool)> {
    let ends: Vec<[Point2; 2]> = polys.iter().map(end_points).collect();
    greedy_order(&ends, start, None)
}

/// The nearest unused end to end `from` by (distance, id), if its
/// neighbour list decides it: the first unused end on the list, unless
/// another at the same distance (a larger square, rounded to the same
/// root) could lie past the list's end. Any end not on the list is at
/// least as far as the list's last one, so only a tie running to the end
/// leaves the answer open. (The list's distances are `dist`'s from the
/// end, bit for bit.)
fn nearest_listed(near: &crate::twoopt::Near, from: usize, used: &[bool]) -> Option<(usize, u8)> {
    let mut list = near.of_dist(from);
    let (first, d) = list.find(|&(q, _)| !used[q / 2])?;
    let mut best = first;
    loop {
        let (q, dq) = list.next()?;
        if dq != d {
            break;
        }
        if !used[q / 2] && q < best {
            best = q;
        }
    }
    Some((best / 2, (best % 2) as u8))
}

/// The greedy order of [`greedy`] of the polylines with ends `ends`;
/// with their neighbour lists ([`crate::twoopt::neighbours`]), each pick
/// the list decides ([`nearest_listed`]) skips the grid search (the same
/// order: fig7e's 1.5 M instructions of greedy order were mostly the
/// grid's).
fn greedy_order(
    ends: &[[Point2; 2]],
    start: Point2,
    near: Option<&crate::twoopt::Near>,
) -> Vec<(usize, bool)> {
    let n = ends.len();
    if n == 0 {
        return Vec::new();
    }
    let mut used = vec![false; n];
    let mut order = Vec::with_capacity(n);
    // The last end left (none at the start).
    let mut from: Option<usize> = None;
    let mut at = start;
    let mut search: Option<Grid> = None;
    for _ in 0..n {
        let listed = match (near, from) {
            (Some(near), Some(from)) => nearest_listed(near, from, &used),
            _ => None,
        };
        let found = listed.or_else(|| {
            search
                .get_or_insert_with(|| Grid::new(ends, start))
                .nearest(at, ends, &used)
        });
        let Some((i, k)) = found else { break };
        used[i] = true;
        order.push((i, k == 1));
        from = Some(2 * i + 1 - k as usize);
        at = ends[i][1 - k as usize];
    }
    order
}

/// The uniform grid of [`greedy_order`]'s search: the ends in cells about
/// as wide as the ends are apart, searched in rings outwards from a point.
struct Grid {
    lo: Point2,
    cols: usize,
    rows: usize,
    side_u: f64,
    side_v: f64,
    cells: Vec<Vec<(usize, u8)>>,
}

impl Grid {
    fn new(ends: &[[Point2; 2]], start: Point2) -> Grid {
        let n = ends.len();
        let (mut lo, mut hi) = (start, start);
        for e in ends.iter().flatten() {
            lo = Point2::new(lo.u.min(e.u), lo.v.min(e.v));
            hi = Point2::new(hi.u.max(e.u), hi.v.max(e.v));
        }
        let side = ((hi.u - lo.u).max(hi.v - lo.v) / (n as f64).sqrt()).max(1e-6);
        let cols = (((hi.u - lo.u) / side) as usize + 1).min(4096);
        let rows = (((hi.v - lo.v) / side) as usize + 1).min(4096);
        let mut grid = Grid {
            lo,
            cols,
            rows,
            side_u: ((hi.u - lo.u) / cols as f64).max(1e-9),
            side_v: ((hi.v - lo.v) / rows as f64).max(1e-9),
            cells: vec![Vec::new(); cols * rows],
        };
        for (i, e) in ends.iter().enumerate() {
            for (k, p) in e.iter().enumerate() {
                let (c, r) = grid.cell(*p);
                grid.cells[r * cols + c].push((i, k as u8));
            }
        }
        grid
    }

    fn cell(&self, p: Point2) -> (usize, usize) {
        let c = (((p.u - self.lo.u) / self.side_u) as usize).min(self.cols - 1);
        let r = (((p.v - self.lo.v) / self.side_v) as usize).min(self.rows - 1);
        (c, r)
    }

    /// The nearest end to `at` of a polyline not `used`, by (distance,
    /// polyline, end); the used ones are dropped from the cells searched.
    fn nearest(&mut self, at: Point2, ends: &[[Point2; 2]], used: &[bool]) -> Option<(usize, u8)> {
        let (cols, rows) = (self.cols, self.rows);
        let ring_size = self.side_u.min(self.side_v);
        let (c0, r0) = self.cell(at);
        let mut best: Option<(f64, usize, u8)> = None;
        let max_ring = cols.max(rows);
        for ring in 0..=max_ring {
            if let Some((d, _, _)) = best {
                if d < (ring as f64 - 1.0).max(0.0) * ring_size {
                    break;
                }
            }
            let (rl, rh) = (r0.saturating_sub(ring), (r0 + ring).min(rows - 1));
            let (cl, ch) = (c0.saturating_sub(ring), (c0 + ring).min(cols - 1));
            for r in rl..=rh {
                for c in cl..=ch {
                    let edge = r + ring == r0 || r == r0 + ring || c + ring == c0 || c == c0 + ring;
                    if !edge {
                        continue;
                    }
                    let bucket = &mut self.cells[r * cols + c];
                    bucket.retain(|(i, _)| !used[*i]);
                    for &(i, k) in bucket.iter() {
                        // `sqrt` of the squares, as 2-opt's: `hypot`'s
                        // care for overflow was 6 % of a big plot.
                        let d = crate::twoopt::dist(at, ends[i][k as usize]);
                        if best.is_none_or(|(b, bi, bk)| d < b || (d == b && (i, k) < (bi, bk))) {
                            best = Some((d, i, k));
                        }
                    }
                }
            }
        }
        best.map(|(_, i, k)| (i, k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boundaries(p: Vec<Polyline>) -> Vec<(LineKind, Polyline)> {
        p.into_iter().map(|p| (LineKind::Boundary, p)).collect()
    }

    /// A fixed-seed generator (the 64-bit LCG of Knuth's MMIX).
    fn lcg(seed: u64) -> impl FnMut() -> u64 {
        let mut x = seed;
        move || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            x
        }
    }

    fn pl(pts: &[(f64, f64)]) -> Polyline {
        Polyline {
            tone: 1,
            points: pts.iter().map(|&(u, v)| Point2::new(u, v)).collect(),
        }
    }

    #[test]
    fn greedy_reverses_and_chains() {
        let p = vec![
            pl(&[(10.0, 0.0), (20.0, 0.0)]),
            pl(&[(5.0, 0.0), (1.0, 0.0)]),
            pl(&[(5.0, 0.0), (10.0, 0.0)]),
        ];
        let (s, st) = order(boundaries(p), |_, _| 1, Point2::new(0.0, 0.0));
        assert_eq!(s.len(), 1, "{s:?}");
        let u: Vec<f64> = s[0].points.iter().map(|p| p.u).collect();
        assert_eq!(u, vec![1.0, 5.0, 10.0, 20.0]);
        assert_eq!(st.pen_up, 1.0);
        assert_eq!(st.pen_down, 19.0);
    }

    /// `join`'s map takes each piece end that is a stroke's end to that
    /// end (the same point), every stroke end once, and the joined-away
    /// ends nowhere: chains of pieces in random order, some reversed.
    #[test]
    fn joined_ends_map_to_the_strokes_ends() {
        let mut lcg = lcg(11);
        let mut next = || (lcg() >> 33) as usize;
        for _ in 0..50 {
            // Chains of 1-4 pieces, each piece starting where the last ended.
            let mut pieces = Vec::new();
            let mut visit = Vec::new();
            for c in 0..8 {
                let len = 1 + next() % 4;
                let mut at = (c as f64 * 100.0, next() as f64 % 50.0);
                for _ in 0..len {
                    let to = (at.0 + 1.0 + (next() % 5) as f64, at.1 + (next() % 3) as f64);
                    let reversed = next() % 2 == 0;
                    let p = if reversed {
                        pl(&[to, at])
                    } else {
                        pl(&[at, to])
                    };
                    visit.push((pieces.len(), reversed));
                    pieces.push((p, LineKind::Boundary));
                    at = to;
                }
            }
            let (strokes, map) = join(&pieces, &visit);
            assert_eq!(strokes.len(), 8);
            let mut seen = vec![0; 2 * strokes.len()];
            for (end, &m) in map.iter().enumerate() {
                if m == u32::MAX {
                    continue;
                }
                let piece = &pieces[end / 2].0.points;
                let p = if end % 2 == 0 {
                    piece[0]
                } else {
                    piece[piece.len() - 1]
                };
                let s = &strokes[m as usize / 2].0.points;
                let q = if m % 2 == 0 { s[0] } else { s[s.len() - 1] };
                assert_eq!(p, q, "end {end} -> {m}");
                seen[m as usize] += 1;
            }
            assert!(seen.iter().all(|&n| n == 1), "{seen:?}");
        }
    }

    #[test]
    fn greedy_visits_everything_once_and_beats_input_order() {
        // A scattered set in a fixed pseudo-random order.
        let mut lcg = lcg(12345);
        let mut rnd = || (lcg() >> 11) as f64 / (1u64 << 53) as f64 * 100.0;
        let polys: Vec<Polyline> = (0..500)
            .map(|_| {
                let (u, v) = (rnd(), rnd());
                pl(&[(u, v), (u + 1.0, v + 0.5)])
            })
            .collect();
        let mut naive = 0.0;
        let mut at = Point2::new(0.0, 0.0);
        for p in &polys {
            naive += dist(at, p.points[0]);
            at = p.points[1];
        }
        let down: f64 = polys.iter().map(|p| p.length()).sum();
        let (s, st) = order(boundaries(polys), |_, _| 1, Point2::new(0.0, 0.0));
        assert_eq!(s.len(), 500);
        assert!((st.pen_down - down).abs() < 1e-9);
        assert!(st.pen_up < naive / 3.0, "{} vs {naive}", st.pen_up);
    }

    #[test]
    fn neighbour_lists_leave_the_greedy_order_as_the_grid_finds_it() {
        // Ends on a coarse lattice (many equal distances, ties decided by
        // id) and scattered ones; the lists of the ends themselves and
        // lists restricted to joined strokes: each pick the lists decide
        // must be the grid's.
        for seed in 1..=40u64 {
            let mut lcg = lcg(seed);
            let n = 20 + (lcg() >> 58) as usize * 12;
            let lattice = seed % 2 == 0;
            let mut coord = || {
                let x = (lcg() >> 11) as f64 / (1u64 << 53) as f64;
                if lattice {
                    (x * 6.0).floor()
                } else {
                    x * 100.0
                }
            };
            let polys: Vec<Polyline> = (0..n)
                .map(|_| pl(&[(coord(), coord()), (coord(), coord())]))
                .collect();
            let start = Point2::new(0.5, 0.5);
            let pieces: Vec<(Polyline, LineKind)> = polys
                .iter()
                .map(|p| (p.clone(), LineKind::Boundary))
                .collect();
            let ends = ends_of(&pieces);
            let near = crate::twoopt::neighbours(&ends);
            let by_grid = greedy_order(&ends, start, None);
            assert_eq!(by_grid, greedy(&polys, start));
            assert_eq!(
                greedy_order(&ends, start, Some(&near)),
                by_grid,
                "seed {seed}"
            );
            // Strokes: the pieces joined in the greedy order, with their
            // restricted lists.
            let (strokes, map) = join(&pieces, &by_grid);
            let stroke_ends = ends_of(&strokes);
            let restricted = near.restrict(&map, 2 * strokes.len());
            assert_eq!(
                greedy_order(&stroke_ends, start, Some(&restricted)),
                greedy_order(&stroke_ends, start, None),
                "seed {seed}, strokes"
            );
        }
    }

    #[test]
    fn a_tie_on_a_restricted_list_goes_to_the_lower_new_id() {
        // From (0, 0), old ends 2 at (1, 0) and 4 at (0, 1) tie. Renumbered
        // (old polyline 2 becomes new 1, old 1 new 2 reversed: new ends
        // (0, 0) (10, 10), (0, 1) (30, 30), (20, 20) (1, 0)), the
        // restricted list keeps the old order: new end 5, then new end 2.
        let p = |u: f64, v: f64| Point2::new(u, v);
        let old = [
            [p(0.0, 0.0), p(10.0, 10.0)],
            [p(1.0, 0.0), p(20.0, 20.0)],
            [p(0.0, 1.0), p(30.0, 30.0)],
        ];
        let near = crate::twoopt::neighbours(&old);
        assert_eq!(near.of(0).take(2).collect::<Vec<_>>(), vec![2, 4]);
        let map = [0, 1, 5, 4, 2, 3];
        let restricted = near.restrict(&map, 6);
        assert_eq!(restricted.of(0).take(2).collect::<Vec<_>>(), vec![5, 2]);
        let used = [true, false, false];
        assert_eq!(nearest_listed(&restricted, 0, &used), Some((1, 0)));
        // With new polyline 1 used, the tie is gone: new end 5.
        let used = [true, true, false];
        assert_eq!(nearest_listed(&restricted, 0, &used), Some((2, 1)));
    }

    #[test]
    fn lines_inside_the_frame_come_out_as_the_segment_clipping_finds() {
        // Points inside, on the frame's sides and corners, repeated; and
        // lines with a point outside (or a rounding outside) for the other
        // path.
        let mut lcg = lcg(77);
        let (w, h) = (250.0, 180.0);
        let mut coord = |hi: f64| match lcg() >> 61 {
            0 => 0.0,
            1 => hi,
            2 => -0.0,
            _ => (lcg() >> 11) as f64 / (1u64 << 53) as f64 * hi,
        };
        for n in 0..3000 {
            let len = 1 + n % 7;
            let mut points = Vec::new();
            for _ in 0..len {
                let p = Point2::new(coord(w), coord(h));
                points.push(p);
                if n % 5 == 0 {
                    points.push(p);
                }
            }
            if n % 3 == 0 {
                points[n % len] =
                    Point2::new(w + 1e-13 * (n % 2) as f64 + 3.0 * (n % 4 / 2) as f64, 1.0);
            }
            let poly = Polyline { tone: 3, points };
            assert_eq!(
                clip_to_frame(poly.clone(), w, h),
                clip_segments_to_frame(poly.clone(), w, h),
                "{:?}",
                poly.points
            );
        }
    }

    #[test]
    fn pens_are_grouped() {
        let mut a = pl(&[(0.0, 0.0), (1.0, 0.0)]);
        a.tone = 3;
        let b = pl(&[(2.0, 0.0), (3.0, 0.0)]);
        let (s, _) = order(boundaries(vec![a, b]), |_, t| t, Point2::new(0.0, 0.0));
        assert_eq!(s.iter().map(|s| s.pen).collect::<Vec<_>>(), vec![1, 3]);
    }

    #[test]
    fn kinds_share_a_pen_but_not_a_stroke() {
        // A line in space that starts where a boundary of the same tone
        // and pen ends is ordered with it, but stays a stroke of its own.
        let lines = vec![
            (LineKind::Boundary, pl(&[(0.0, 0.0), (1.0, 0.0)])),
            (LineKind::Space, pl(&[(1.0, 0.0), (2.0, 0.0)])),
        ];
        let (s, st) = order(lines, |_, _| 1, Point2::new(0.0, 0.0));
        let kinds: Vec<LineKind> = s.iter().map(|s| s.kind).collect();
        assert_eq!(kinds, vec![LineKind::Boundary, LineKind::Space]);
        assert_eq!((st.pen_up, st.pen_down), (0.0, 2.0));
        let lines = vec![
            (LineKind::Boundary, pl(&[(0.0, 0.0), (1.0, 0.0)])),
            (LineKind::Space, pl(&[(1.0, 0.0), (2.0, 0.0)])),
        ];
        let (s, _) = order(
            lines,
            |k, _| if k == LineKind::Space { 5 } else { 2 },
            Point2::new(0.0, 0.0),
        );
        assert_eq!(s.iter().map(|s| s.pen).collect::<Vec<_>>(), vec![2, 5]);
    }

    #[test]
    fn clipping_cuts_at_the_frame_and_keeps_the_inside() {
        let inside = pl(&[(1.0, 1.0), (5.0, 2.0), (9.0, 9.0)]);
        assert_eq!(clip_to_frame(inside.clone(), 10.0, 10.0), vec![inside]);
        // In, out through the right side, back in through the top, out.
        let p = pl(&[(5.0, 5.0), (15.0, 5.0), (5.0, -5.0), (5.0, 15.0)]);
        let got = clip_to_frame(p, 10.0, 10.0);
        let pts: Vec<Vec<(f64, f64)>> = got
            .iter()
            .map(|p| p.points.iter().map(|q| (q.u, q.v)).collect())
            .collect();
        assert_eq!(
            pts,
            vec![vec![(5.0, 5.0), (10.0, 5.0)], vec![(5.0, 0.0), (5.0, 10.0)]]
        );
        // A segment wholly outside, or not finite, is dropped.
        assert!(clip_to_frame(pl(&[(-5.0, 1.0), (-1.0, 9.0)]), 10.0, 10.0).is_empty());
        assert!(clip_to_frame(pl(&[(f64::NAN, 1.0), (1.0, 9.0)]), 10.0, 10.0).is_empty());
        // Within the slack of the frame: moved onto it, not dropped.
        let edge = pl(&[(-1e-12, 0.0), (-1e-12, 10.0 + 1e-12)]);
        let got = clip_to_frame(edge, 10.0, 10.0);
        assert_eq!(got.len(), 1);
        assert_eq!(
            got[0].points,
            vec![Point2::new(0.0, 0.0), Point2::new(0.0, 10.0)]
        );
    }

    #[test]
    fn clipped_points_are_inside_whatever_the_input() {
        let mut x: u64 = 99;
        let mut rnd = |scale: f64| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * scale
        };
        for i in 0..2000 {
            let scale = [30.0, 1e3, 1e9, 1e15][i % 4];
            let pts: Vec<(f64, f64)> = (0..2 + i % 5).map(|_| (rnd(scale), rnd(scale))).collect();
            let (w, h) = (7.0 + (i % 3) as f64, 5.5);
            for piece in clip_to_frame(pl(&pts), w, h) {
                assert!(piece.points.len() >= 2);
                for q in &piece.points {
                    assert!(
                        (0.0..=w).contains(&q.u) && (0.0..=h).contains(&q.v),
                        "{q:?}"
                    );
                }
                assert!(piece.points.windows(2).all(|w| w[0] != w[1]));
            }
        }
    }
}
