//! Iso-illuminance boundaries from scanline spans.
//!
//! The picture is the partition of the frame into regions of one quantized
//! tone (the paper's "planes which have same illuminance"). On every
//! scanline, a *crossing* is a span boundary where the tone changes (with
//! [`TraceOptions::outline`], also where a surface meets the background).
//! Between two successive scanlines (a *band*):
//!
//! 1. crossings of the upper line are matched with crossings of the lower
//!    line that separate the same pair of tones: first those on the same
//!    edge line (`Span::left_edge`), whatever their distance, then the others
//!    when the two edges' lines meet inside the band (a corner, recovered by
//!    [`Line2::intersect`]) or they are at most one band height apart;
//! 2. a matched pair is joined by a straight segment, or through the corner;
//! 3. an unmatched crossing (a region that starts, ends, or turns along an
//!    edge no scanline crosses, such as a horizontal edge) is followed along
//!    its line to the middle of the band, and along that middle line a
//!    horizontal boundary is drawn wherever the tone above differs from the
//!    tone below.
//!
//! Points of one edge line are collinear, so the straight runs collapse to
//! one segment each when the pieces are joined ([`join`]). Where an edge is
//! crossed by scanlines the result is exact (corners included); an edge no
//! scanline crosses is placed in the middle of its band, at most half a band
//! height from where it is.

use halftone::{Line2, Point2, Span, Spans, Surface};
use std::collections::HashMap;

/// A polyline of the plot, with the tone it belongs to: the darker of the
/// two tones a boundary separates, or the tone of a hatch line.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    /// Tone step, 0 (paper) to T - 1 (shadow).
    pub tone: u32,
    /// At least two points, consecutive points distinct.
    pub points: Vec<Point2>,
}

impl Polyline {
    /// Length in frame units.
    pub fn length(&self) -> f64 {
        self.points.windows(2).map(|w| dist(w[0], w[1])).sum()
    }
}

/// How boundaries are traced.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct TraceOptions {
    /// Tone steps T (default 10, the paper's plotter figures); at least 2.
    pub tones: u32,
    /// Also draw the outline of objects against the background where the
    /// tones are equal (default false: only boundaries between tones).
    pub outline: bool,
}

impl TraceOptions {
    /// The defaults: 10 tones, no outline.
    pub const DEFAULT: TraceOptions = TraceOptions {
        tones: 10,
        outline: false,
    };

    /// Sets the tone count (clamped to at least 2).
    pub fn with_tones(mut self, tones: u32) -> TraceOptions {
        self.tones = tones.max(2);
        self
    }
    /// Sets whether silhouettes against the background are always drawn.
    pub fn with_outline(mut self, outline: bool) -> TraceOptions {
        self.outline = outline;
        self
    }
}

impl Default for TraceOptions {
    fn default() -> Self {
        TraceOptions::DEFAULT
    }
}

/// The tone step of a darkness: `min(T - 1, floor(T darkness))`.
pub fn tone(darkness: f64, tones: u32) -> u32 {
    let t = (tones as f64 * darkness.clamp(0.0, 1.0)).floor() as u32;
    t.min(tones.saturating_sub(1))
}

/// What makes two spans the same region: the tone, and with `outline`
/// whether the span is background.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Class {
    pub tone: u32,
    pub background: bool,
}

pub(crate) fn class(s: &Span, o: &TraceOptions) -> Class {
    Class {
        tone: tone(s.darkness, o.tones),
        background: o.outline && s.surface == Surface::Background,
    }
}

#[derive(Clone, Copy, Debug)]
struct Crossing {
    x: f64,
    left: Class,
    right: Class,
    line: Option<Line2>,
}

fn crossings(spans: &[Span], o: &TraceOptions) -> (Class, Vec<Crossing>) {
    let first = class(&spans[0], o);
    let mut prev = first;
    let mut out = Vec::new();
    for s in &spans[1..] {
        let c = class(s, o);
        if c != prev {
            out.push(Crossing {
                x: s.x0,
                left: prev,
                right: c,
                line: s.left_edge,
            });
        }
        prev = c;
    }
    (first, out)
}

/// A line normalized so that equal lines compare (nearly) equal.
fn normal(l: &Line2) -> Option<(f64, f64, f64)> {
    let h = l.a.hypot(l.b);
    if h.is_nan() || h <= 0.0 || !h.is_finite() {
        return None;
    }
    let s = if l.a > 0.0 || (l.a == 0.0 && l.b > 0.0) {
        1.0
    } else {
        -1.0
    } / h;
    Some((l.a * s, l.b * s, l.c * s))
}

fn same_line(p: &Option<Line2>, q: &Option<Line2>, scale: f64) -> bool {
    match (p.as_ref().and_then(normal), q.as_ref().and_then(normal)) {
        (Some(a), Some(b)) => {
            (a.0 - b.0).abs() <= 1e-9
                && (a.1 - b.1).abs() <= 1e-9
                && (a.2 - b.2).abs() <= 1e-9 * scale
        }
        _ => false,
    }
}

/// Collects the boundary pieces: straight segments with their tone.
struct Pieces {
    segments: Vec<(Point2, Point2, u32)>,
}

impl Pieces {
    fn add(&mut self, a: Point2, b: Point2, tone: u32) {
        if a != b {
            self.segments.push((a, b, tone));
        }
    }
}

/// Traces the boundaries between regions of different tone in `spans`.
/// The result is joined ([`join`]): every boundary once, straight runs as
/// single segments, no zero-length strokes.
pub fn trace(spans: &Spans, options: &TraceOptions) -> Vec<Polyline> {
    let n = spans.len();
    let mut pieces = Pieces {
        segments: Vec::new(),
    };
    if n == 0 {
        return Vec::new();
    }
    let width = spans.width;
    let scale = spans.width.abs().max(spans.height.abs()).max(1.0);
    let lines: Vec<(Class, Vec<Crossing>)> =
        spans.iter().map(|(_, s)| crossings(s, options)).collect();
    // The frame's top and bottom: follow each crossing of the first (last)
    // scanline along its line to the border.
    let borders = [(0usize, 0.0), (n - 1, spans.height)];
    for (k, &(i, vb)) in borders.iter().enumerate() {
        let v = spans.lines[i];
        let reach = if n > 1 {
            (spans.lines[1] - spans.lines[0]).abs()
        } else {
            spans.height
        };
        if k == 1 && n == 1 && borders[0].0 == i && vb == spans.lines[0] {
            continue;
        }
        for c in &lines[i].1 {
            let xb = along(c, vb, reach).clamp(0.0, width);
            pieces.add(
                Point2::new(xb, vb),
                Point2::new(c.x, v),
                c.left.tone.max(c.right.tone),
            );
        }
    }
    for i in 0..n.saturating_sub(1) {
        band(
            &mut pieces,
            spans,
            &lines[i],
            &lines[i + 1],
            spans.lines[i],
            spans.lines[i + 1],
            scale,
        );
    }
    join(pieces.segments)
}

/// `u` of crossing `c`'s line at `v`, no further than `reach` from `c.x`.
fn along(c: &Crossing, v: f64, reach: f64) -> f64 {
    match c.line.and_then(|l| l.u_at(v)) {
        Some(u) if u.is_finite() => u.clamp(c.x - reach, c.x + reach),
        _ => c.x,
    }
}

#[allow(clippy::too_many_arguments)]
fn band(
    pieces: &mut Pieces,
    spans: &Spans,
    (up_first, up): &(Class, Vec<Crossing>),
    (dn_first, dn): &(Class, Vec<Crossing>),
    vi: f64,
    vj: f64,
    scale: f64,
) {
    let h = vj - vi;
    let vm = vi + h / 2.0;
    let mut mu: Vec<Option<usize>> = vec![None; up.len()];
    let mut md: Vec<Option<usize>> = vec![None; dn.len()];
    // 1. Same pair of tones on the same edge line.
    for (k, c) in up.iter().enumerate() {
        let Some(l) = c.line else { continue };
        let Some(x) = l.u_at(vj).filter(|x| x.is_finite()) else {
            continue;
        };
        let tol = 1e-7 * scale;
        let start = dn.partition_point(|d| d.x < x - tol);
        let mut best: Option<(f64, usize)> = None;
        for (j, d) in dn.iter().enumerate().skip(start) {
            if d.x > x + tol {
                break;
            }
            if md[j].is_none()
                && d.left == c.left
                && d.right == c.right
                && same_line(&c.line, &d.line, scale)
            {
                let e = (d.x - x).abs();
                if best.is_none_or(|(b, _)| e < b) {
                    best = Some((e, j));
                }
            }
        }
        if let Some((_, j)) = best {
            mu[k] = Some(j);
            md[j] = Some(k);
        }
    }
    // 2. Corners and short moves, without crossing the matches of step 1.
    let mut corner: Vec<Option<Point2>> = vec![None; up.len()];
    let mut next_partner = vec![dn.len(); up.len() + 1];
    for k in (0..up.len()).rev() {
        next_partner[k] = mu[k].unwrap_or(next_partner[k + 1]);
    }
    let mut lo = 0;
    for k in 0..up.len() {
        if let Some(j) = mu[k] {
            lo = j + 1;
            continue;
        }
        let c = &up[k];
        let hi = next_partner[k + 1];
        let mut best: Option<(f64, usize, Option<Point2>)> = None;
        for (j, d) in dn.iter().enumerate().take(hi).skip(lo) {
            if md[j].is_some() || d.left != c.left || d.right != c.right {
                continue;
            }
            let dx = (d.x - c.x).abs();
            let p = match (c.line, d.line) {
                (Some(a), Some(b)) => a.intersect(&b).filter(|p| {
                    p.v >= vi - 1e-9 * scale
                        && p.v <= vj + 1e-9 * scale
                        && p.u >= c.x.min(d.x) - h
                        && p.u <= c.x.max(d.x) + h
                }),
                _ => None,
            };
            if (p.is_some() || dx <= h) && best.as_ref().is_none_or(|(b, _, _)| dx < *b) {
                best = Some((dx, j, p));
            }
        }
        if let Some((_, j, p)) = best {
            mu[k] = Some(j);
            md[j] = Some(k);
            corner[k] = p;
            lo = j + 1;
        }
    }
    // Paths of matched pairs, and where they cross the middle of the band.
    let mut xm_up = vec![0.0; up.len()];
    let mut xm_dn = vec![0.0; dn.len()];
    for (k, c) in up.iter().enumerate() {
        let Some(j) = mu[k] else { continue };
        let d = &dn[j];
        let (a, b) = (Point2::new(c.x, vi), Point2::new(d.x, vj));
        let t = c.left.tone.max(c.right.tone);
        let xm = match corner[k] {
            Some(p) if p != a && p != b => {
                let p = Point2::new(p.u, p.v.clamp(vi, vj));
                pieces.add(a, p, t);
                pieces.add(p, b, t);
                if vm <= p.v {
                    lerp_u(a, p, vm)
                } else {
                    lerp_u(p, b, vm)
                }
            }
            _ => {
                pieces.add(a, b, t);
                lerp_u(a, b, vm)
            }
        };
        xm_up[k] = xm;
        xm_dn[j] = xm;
    }
    // Vertices inside the band: two neighbouring unmatched crossings of one
    // scanline whose lines meet in the band (the top or bottom of a region,
    // or a junction of three regions, whose third boundary is an unmatched
    // crossing of the other scanline).
    let mut done_up: Vec<Option<usize>> = mu.clone();
    let mut done_dn: Vec<Option<usize>> = md.clone();
    apexes(
        pieces,
        up,
        dn,
        &mut done_up,
        &mut done_dn,
        &mut xm_up,
        &mut xm_dn,
        (vi, vj, vi),
        h,
    );
    apexes(
        pieces,
        dn,
        up,
        &mut done_dn,
        &mut done_up,
        &mut xm_dn,
        &mut xm_up,
        (vi, vj, vj),
        h,
    );
    let (mu, md) = (done_up, done_dn);
    // Unmatched crossings: along their line to the middle, kept in order.
    settle(&up[..], &mu, &mut xm_up, vm, h);
    settle(&dn[..], &md, &mut xm_dn, vm, h);
    for (k, c) in up.iter().enumerate() {
        if mu[k].is_none() {
            pieces.add(
                Point2::new(c.x, vi),
                Point2::new(xm_up[k], vm),
                c.left.tone.max(c.right.tone),
            );
        }
    }
    for (j, d) in dn.iter().enumerate() {
        if md[j].is_none() {
            pieces.add(
                Point2::new(xm_dn[j], vm),
                Point2::new(d.x, vj),
                d.left.tone.max(d.right.tone),
            );
        }
    }
    // 3. Horizontal boundaries along the middle where above != below.
    let mut events: Vec<(f64, bool, Class)> = Vec::with_capacity(up.len() + dn.len());
    events.extend(up.iter().zip(&xm_up).map(|(c, &x)| (x, true, c.right)));
    events.extend(dn.iter().zip(&xm_dn).map(|(d, &x)| (x, false, d.right)));
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut above, mut below) = (*up_first, *dn_first);
    let mut prev = 0.0;
    let mut e = 0;
    while e <= events.len() {
        let x = if e < events.len() {
            events[e].0
        } else {
            spans.width
        };
        if above != below && x > prev {
            pieces.add(
                Point2::new(prev, vm),
                Point2::new(x, vm),
                above.tone.max(below.tone),
            );
        }
        if e == events.len() {
            break;
        }
        while e < events.len() && events[e].0 == x {
            if events[e].1 {
                above = events[e].2;
            } else {
                below = events[e].2;
            }
            e += 1;
        }
        prev = x;
    }
}

/// Finds vertices between neighbouring unmatched crossings of `cs` (on the
/// scanline at `band.2`) and joins them through the vertex; the third
/// boundary of a junction is looked for among the unmatched crossings of
/// `other`. Joined crossings are marked done (`usize::MAX`) and placed at the
/// vertex's `u` for the middle-line sweep.
#[allow(clippy::too_many_arguments)]
fn apexes(
    pieces: &mut Pieces,
    cs: &[Crossing],
    other: &[Crossing],
    done: &mut [Option<usize>],
    done_other: &mut [Option<usize>],
    xm: &mut [f64],
    xm_other: &mut [f64],
    (vi, vj, v): (f64, f64, f64),
    h: f64,
) {
    let mut k = 0;
    while k + 1 < cs.len() {
        let (a, b) = (&cs[k], &cs[k + 1]);
        if done[k].is_some() || done[k + 1].is_some() {
            k += 1;
            continue;
        }
        let p = match (a.line, b.line) {
            (Some(la), Some(lb)) => la.intersect(&lb).filter(|p| {
                p.v > vi && p.v < vj && p.u >= a.x - h && p.u <= b.x + h && (p.v - v).abs() > 0.0
            }),
            _ => None,
        };
        let Some(p) = p else {
            k += 1;
            continue;
        };
        let third = if a.left == b.right {
            None
        } else {
            // The boundary between a.left and b.right continues on the
            // other scanline.
            let near = other
                .iter()
                .enumerate()
                .filter(|(j, c)| done_other[*j].is_none() && c.left == a.left && c.right == b.right)
                .filter(|(_, c)| match c.line.as_ref().and_then(normal) {
                    // The vertex lies on the third boundary's line too.
                    Some((na, nb, nc)) => (na * p.u + nb * p.v + nc).abs() <= 0.05 * h,
                    None => (c.x - p.u).abs() <= 2.0 * h,
                })
                .map(|(j, c)| ((c.x - p.u).abs(), j))
                .min_by(|x, y| x.0.total_cmp(&y.0));
            match near {
                Some((_, j)) => Some(j),
                None => {
                    k += 1;
                    continue;
                }
            }
        };
        let pa = Point2::new(a.x, v);
        let pb = Point2::new(b.x, v);
        pieces.add(pa, p, a.left.tone.max(a.right.tone));
        pieces.add(p, pb, b.left.tone.max(b.right.tone));
        done[k] = Some(usize::MAX);
        done[k + 1] = Some(usize::MAX);
        xm[k] = p.u;
        xm[k + 1] = p.u;
        if let Some(j) = third {
            let c = &other[j];
            let pc = Point2::new(c.x, if v == vi { vj } else { vi });
            pieces.add(p, pc, c.left.tone.max(c.right.tone));
            done_other[j] = Some(usize::MAX);
            xm_other[j] = p.u;
        }
        k += 2;
    }
}

/// Positions on the middle line for the unmatched crossings of one
/// scanline: along their edge line (at most one band height away), kept in
/// the order of the crossings.
fn settle(cs: &[Crossing], matched: &[Option<usize>], xm: &mut [f64], vm: f64, h: f64) {
    let mut prev = f64::NEG_INFINITY;
    for k in 0..cs.len() {
        if matched[k].is_some() {
            prev = prev.max(xm[k]);
            continue;
        }
        let next = (k + 1..cs.len())
            .find(|&q| matched[q].is_some())
            .map_or(f64::INFINITY, |q| xm[q]);
        let x = along(&cs[k], vm, 2.0 * h.abs())
            .max(prev)
            .min(next.max(prev));
        xm[k] = x;
        prev = x;
    }
}

fn lerp_u(a: Point2, b: Point2, v: f64) -> f64 {
    if b.v == a.v {
        return (a.u + b.u) / 2.0;
    }
    let t = ((v - a.v) / (b.v - a.v)).clamp(0.0, 1.0);
    a.u + (b.u - a.u) * t
}

pub(crate) fn dist(a: Point2, b: Point2) -> f64 {
    (a.u - b.u).hypot(a.v - b.v)
}

fn key(p: Point2) -> (u64, u64) {
    // -0.0 and 0.0 are the same point.
    ((p.u + 0.0).to_bits(), (p.v + 0.0).to_bits())
}

/// Joins segments into polylines: duplicates and zero-length segments are
/// dropped, segments of one tone that meet end to end (at a point where no
/// third segment ends) become one polyline, and points collinear with their
/// neighbours (within 1e-7 frame units) are removed, so a straight edge is
/// one segment.
pub fn join(segments: Vec<(Point2, Point2, u32)>) -> Vec<Polyline> {
    let mut ids: HashMap<(u64, u64), usize> = HashMap::new();
    let mut pts: Vec<Point2> = Vec::new();
    let mut id = |p: Point2, pts: &mut Vec<Point2>| {
        *ids.entry(key(p)).or_insert_with(|| {
            pts.push(p);
            pts.len() - 1
        })
    };
    let mut seen = std::collections::HashSet::new();
    let mut segs: Vec<(usize, usize, u32)> = Vec::new();
    for (a, b, t) in segments {
        if !(a.u.is_finite() && a.v.is_finite() && b.u.is_finite() && b.v.is_finite()) {
            continue;
        }
        let (i, j) = (id(a, &mut pts), id(b, &mut pts));
        if i == j || !seen.insert((i.min(j), i.max(j), t)) {
            continue;
        }
        segs.push((i, j, t));
    }
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); pts.len()];
    for (s, &(i, j, _)) in segs.iter().enumerate() {
        adj[i].push(s);
        adj[j].push(s);
    }
    let mut used = vec![false; segs.len()];
    let mut out = Vec::new();
    // The segment continuing `s` through node `n`, if the chain goes on.
    let through = |n: usize, s: usize, used: &[bool]| -> Option<usize> {
        if adj[n].len() != 2 {
            return None;
        }
        let o = if adj[n][0] == s { adj[n][1] } else { adj[n][0] };
        (o != s && !used[o] && segs[o].2 == segs[s].2).then_some(o)
    };
    for s0 in 0..segs.len() {
        if used[s0] {
            continue;
        }
        used[s0] = true;
        let (a, b, t) = segs[s0];
        // Forward from b.
        let mut fwd = vec![a, b];
        let (mut n, mut s) = (b, s0);
        while let Some(o) = through(n, s, &used) {
            used[o] = true;
            n = if segs[o].0 == n { segs[o].1 } else { segs[o].0 };
            fwd.push(n);
            s = o;
        }
        // Backward from a.
        let mut back = Vec::new();
        let (mut n, mut s) = (a, s0);
        while let Some(o) = through(n, s, &used) {
            used[o] = true;
            n = if segs[o].0 == n { segs[o].1 } else { segs[o].0 };
            back.push(n);
            s = o;
        }
        back.reverse();
        back.extend(fwd);
        let mut points = simplify(back.into_iter().map(|i| pts[i]).collect());
        // A closed loop may start in the middle of a straight run.
        if points.len() >= 4 && points[0] == points[points.len() - 1] {
            let m = points.len();
            if on_segment(points[m - 2], points[0], points[1]) {
                points.pop();
                points.remove(0);
                let first = points[0];
                points.push(first);
            }
        }
        if points.len() >= 2 {
            out.push(Polyline { tone: t, points });
        }
    }
    out
}

/// Removes points that lie on the segment between their neighbours.
pub(crate) fn simplify(points: Vec<Point2>) -> Vec<Point2> {
    let mut out: Vec<Point2> = Vec::with_capacity(points.len());
    for p in points {
        if out.last() == Some(&p) {
            continue;
        }
        while out.len() >= 2 {
            let a = out[out.len() - 2];
            let b = out[out.len() - 1];
            if on_segment(a, b, p) {
                out.pop();
            } else {
                break;
            }
        }
        out.push(p);
    }
    out
}

/// Whether `b` lies on segment `a`-`c` within 1e-7 units.
fn on_segment(a: Point2, b: Point2, c: Point2) -> bool {
    let (dx, dy) = (c.u - a.u, c.v - a.v);
    let len = dx.hypot(dy);
    if len == 0.0 {
        return false;
    }
    let cross = (dx * (b.v - a.v) - dy * (b.u - a.u)) / len;
    let along = (dx * (b.u - a.u) + dy * (b.v - a.v)) / len;
    cross.abs() <= 1e-7 && along >= 0.0 && along <= len
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paint::{self, Polygon};
    use halftone::ScanPlan;

    fn poly(points: &[(f64, f64)], darkness: f64) -> Polygon {
        Polygon {
            points: points.iter().map(|&(u, v)| Point2::new(u, v)).collect(),
            darkness,
            surface: Surface::Ground,
        }
    }

    fn dist_to_segment(p: Point2, a: Point2, b: Point2) -> f64 {
        let (dx, dy) = (b.u - a.u, b.v - a.v);
        let l2 = dx * dx + dy * dy;
        let t = if l2 == 0.0 {
            0.0
        } else {
            (((p.u - a.u) * dx + (p.v - a.v) * dy) / l2).clamp(0.0, 1.0)
        };
        dist(p, Point2::new(a.u + t * dx, a.v + t * dy))
    }

    #[test]
    fn square_is_four_segments_with_exact_corners() {
        let sq = poly(&[(2.0, 2.0), (6.0, 2.0), (6.0, 6.0), (2.0, 6.0)], 0.55);
        let spans = paint::spans(10.0, 10.0, &ScanPlan::uniform(10.0, 47), &[sq]);
        let p = trace(&spans, &TraceOptions::DEFAULT);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].tone, 5);
        let pts = &p[0].points;
        // Closed: 4 corners + the start repeated.
        assert_eq!(pts.len(), 5, "{pts:?}");
        assert_eq!(pts[0], pts[4]);
        // Vertical edges are exact; horizontal ones within half a band.
        let h = 10.0 / 47.0;
        for q in &pts[..4] {
            assert!(q.u == 2.0 || q.u == 6.0, "{q:?}");
            assert!(
                (q.v - 2.0).abs() <= h / 2.0 + 1e-12 || (q.v - 6.0).abs() <= h / 2.0 + 1e-12,
                "{q:?}"
            );
        }
    }

    #[test]
    fn triangle_corners_are_recovered_by_intersection() {
        let tri = poly(&[(5.0, 1.03), (9.0, 8.91), (1.2, 7.0)], 0.35);
        let spans = paint::spans(
            10.0,
            10.0,
            &ScanPlan::uniform(10.0, 20),
            std::slice::from_ref(&tri),
        );
        let p = trace(&spans, &TraceOptions::DEFAULT);
        assert_eq!(p.len(), 1, "{p:?}");
        let pts = &p[0].points;
        assert_eq!(pts.len(), 4, "{pts:?}");
        for c in &tri.points {
            let best = pts
                .iter()
                .map(|q| dist(*q, *c))
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-9, "corner {c:?} not recovered: {pts:?}");
        }
    }

    #[test]
    fn equal_tones_merge_and_background_tone_zero_draws_nothing() {
        // Two touching squares of the same tone: one outline, no middle line.
        let a = poly(&[(1.0, 1.0), (5.0, 1.0), (5.0, 5.0), (1.0, 5.0)], 0.52);
        let b = poly(&[(5.0, 1.0), (9.0, 1.0), (9.0, 5.0), (5.0, 5.0)], 0.57);
        let faint = poly(&[(1.0, 6.0), (4.0, 6.0), (4.0, 9.0)], 0.05);
        let spans = paint::spans(10.0, 10.0, &ScanPlan::uniform(10.0, 40), &[a, b, faint]);
        let p = trace(&spans, &TraceOptions::DEFAULT);
        assert_eq!(p.len(), 1);
        assert!(
            p[0].points
                .iter()
                .all(|q| q.u != 5.0 || q.v < 1.2 || q.v > 4.8),
            "{p:?}"
        );
        // With the outline, the faint triangle is drawn too.
        let p = trace(&spans, &TraceOptions::DEFAULT.with_outline(true));
        assert_eq!(p.len(), 2);
        assert!(p.iter().any(|l| l.tone == 0));
    }

    #[test]
    fn nested_and_overlapping_regions_are_within_half_a_band() {
        let shadow = poly(&[(1.0, 5.0), (8.5, 6.2), (9.5, 9.5), (2.0, 9.0)], 1.0);
        let face = poly(&[(3.0, 1.5), (7.0, 2.5), (7.5, 7.0), (3.5, 6.5)], 0.42);
        let top = poly(&[(3.0, 1.5), (7.0, 2.5), (6.0, 0.5)], 0.81);
        let polys = [shadow, face, top];
        let n = 60;
        let spans = paint::spans(10.0, 10.0, &ScanPlan::uniform(10.0, n), &polys);
        let p = trace(&spans, &TraceOptions::DEFAULT);
        // Every plotted point lies near some polygon edge.
        let edges: Vec<(Point2, Point2)> = polys
            .iter()
            .flat_map(|q| {
                (0..q.points.len()).map(move |i| (q.points[i], q.points[(i + 1) % q.points.len()]))
            })
            .collect();
        let h = 10.0 / n as f64;
        for l in &p {
            for w in l.points.windows(2) {
                for k in 0..=10 {
                    let t = k as f64 / 10.0;
                    let q = Point2::new(
                        w[0].u + (w[1].u - w[0].u) * t,
                        w[0].v + (w[1].v - w[0].v) * t,
                    );
                    let d = edges
                        .iter()
                        .map(|&(a, b)| dist_to_segment(q, a, b))
                        .fold(f64::INFINITY, f64::min);
                    assert!(d <= h, "point {q:?} is {d} from every edge");
                }
            }
        }
        // No duplicate segments.
        let mut segs = std::collections::HashSet::new();
        for l in &p {
            for w in l.points.windows(2) {
                let k = (key(w[0]).min(key(w[1])), key(w[0]).max(key(w[1])));
                assert!(segs.insert(k), "segment drawn twice: {w:?}");
                assert_ne!(w[0], w[1]);
            }
        }
    }

    #[test]
    fn tone_quantization() {
        assert_eq!(tone(0.0, 10), 0);
        assert_eq!(tone(0.0999, 10), 0);
        assert_eq!(tone(0.1, 10), 1);
        assert_eq!(tone(1.0, 10), 9);
        assert_eq!(tone(0.95, 20), 19);
    }
}
