//! Iso-illuminance boundaries from bands.
//!
//! The picture is the partition of the frame into regions of one quantized
//! tone (the paper's "planes which have same illuminance"). The bands
//! ([`halftone::Bands`]) give it exactly: in every band, trapezoids whose
//! sides are straight segments between the band's top and bottom. So:
//!
//! 1. in each band, neighbouring trapezoids of one class (tone, and with
//!    [`TraceOptions::outline`] whether they are background) merge into
//!    runs; every side between two runs is a boundary segment, exactly
//!    where the edge is;
//! 2. along each band border, the runs above (their bottoms) and the runs
//!    below (their tops) split the border into pieces; a piece whose class
//!    above differs from its class below is a horizontal boundary segment
//!    (a level edge, or a region's level top or bottom);
//! 3. the segments' ends on one border are the border's *nodes*: the side
//!    ends there, merged when closer than the band tolerance (several sides
//!    meeting at a vertex or a crossing end at one node, their true corner);
//! 4. the segments form a graph on the nodes, walked into maximal
//!    polylines of one tone through the nodes where exactly two segments
//!    meet; points on the straight line between their neighbours (within
//!    1e-7 frame units) are dropped, so a straight edge is one segment.
//!
//! Each boundary segment comes from exactly one band side or one border
//! piece, so nothing is drawn twice; the result depends on no sampling
//! density.

use halftone::render::BAND_TOLERANCE;
use halftone::{Point2, Region, Surface, TrapezoidMap};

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

pub(crate) fn class_of(r: &Region, o: &TraceOptions) -> Class {
    Class {
        tone: tone(r.darkness, o.tones),
        background: o.outline && r.surface == Surface::Background,
    }
}

/// Traces the boundaries between regions of different class in `map`.
/// The result is joined: every boundary once, maximal polylines of one
/// tone, straight runs as single segments, no zero-length strokes.
pub fn trace(map: &TrapezoidMap, options: &TraceOptions) -> Vec<Polyline> {
    let regions = &map.regions;
    if regions.is_empty() {
        return Vec::new();
    }
    let (w, h) = (map.width, map.height);
    let tol = BAND_TOLERANCE * w.abs().max(h.abs());
    let classes: Vec<Class> = regions.iter().map(|r| class_of(r, options)).collect();
    let mut segs: Vec<(Point2, Point2, u32)> = Vec::new();
    // 1. Sides: for every side, the regions left and right of it, each in
    // order down it; where both have a region of other classes, the side
    // is a boundary.
    let mut sides: Vec<(u32, f64, u32, bool)> = Vec::with_capacity(2 * regions.len());
    for (i, r) in regions.iter().enumerate() {
        if r.left_side != TrapezoidMap::FRAME_LEFT {
            sides.push((r.left_side, r.top, i as u32, false));
        }
        if r.right_side != TrapezoidMap::FRAME_RIGHT {
            sides.push((r.right_side, r.top, i as u32, true));
        }
    }
    sides.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut k = 0;
    let (mut left, mut right): (Vec<u32>, Vec<u32>) = (Vec::new(), Vec::new());
    while k < sides.len() {
        let id = sides[k].0;
        let end = k + sides[k..].partition_point(|s| s.0 == id);
        let group = &sides[k..end];
        left.clear();
        left.extend(group.iter().filter(|s| s.3).map(|s| s.2));
        right.clear();
        right.extend(group.iter().filter(|s| !s.3).map(|s| s.2));
        let (mut i, mut j) = (0, 0);
        while i < left.len() && j < right.len() {
            let (a, b) = (&regions[left[i] as usize], &regions[right[j] as usize]);
            let (v0, v1) = (a.top.max(b.top), a.bottom.min(b.bottom));
            if v0 < v1 {
                let (ca, cb) = (classes[left[i] as usize], classes[right[j] as usize]);
                if ca != cb {
                    let x = |v: f64| b.at(v).0;
                    segs.push((
                        Point2::new(x(v0), v0),
                        Point2::new(x(v1), v1),
                        ca.tone.max(cb.tone),
                    ));
                }
            }
            if a.bottom <= b.bottom {
                i += 1;
            } else {
                j += 1;
            }
        }
        k = end;
    }
    // 2. Borders: where regions end and others begin at one `v`, the
    // pieces of the line with another class above than below.
    // (The regions are sorted by top, then left: the beginnings are in
    // order already.)
    let mut by_end: Vec<(f64, f64, u32)> = regions
        .iter()
        .enumerate()
        .map(|(i, r)| (r.bottom, r.left[1], i as u32))
        .collect();
    by_end.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let ends: Vec<u32> = by_end.into_iter().map(|e| e.2).collect();
    let begins: Vec<u32> = (0..regions.len() as u32).collect();
    let (mut ie, mut ib) = (0, 0);
    while ie < ends.len() {
        let v = regions[ends[ie] as usize].bottom;
        let e_end = ie + ends[ie..].partition_point(|&x| regions[x as usize].bottom <= v);
        while ib < begins.len() && regions[begins[ib] as usize].top < v {
            ib += 1;
        }
        let b_end = ib + begins[ib..].partition_point(|&x| regions[x as usize].top <= v);
        if v > 0.0 && v < h {
            let (above, below) = (&ends[ie..e_end], &begins[ib..b_end]);
            let (mut p, mut q) = (0, 0);
            while p < above.len() && q < below.len() {
                let (a, b) = (&regions[above[p] as usize], &regions[below[q] as usize]);
                let (x0, x1) = (a.left[1].max(b.left[0]), a.right[1].min(b.right[0]));
                if x1 > x0 + tol {
                    let (ca, cb) = (classes[above[p] as usize], classes[below[q] as usize]);
                    if ca != cb {
                        segs.push((Point2::new(x0, v), Point2::new(x1, v), ca.tone.max(cb.tone)));
                    }
                }
                if a.right[1] <= b.right[0] {
                    p += 1;
                } else {
                    q += 1;
                }
            }
        }
        ie = e_end;
        ib = b_end;
    }
    // Top to bottom, left to right (the polylines' order, which the path
    // ordering starts from).
    segs.sort_unstable_by(|a, b| {
        let key = |s: &(Point2, Point2, u32)| (s.0.v.min(s.1.v), s.0.u.min(s.1.u));
        let (ka, kb) = (key(a), key(b));
        ka.0.total_cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    });
    // 3. Nodes: segment ends on one line `v` within the tolerance of a
    // node's first end are that node.
    let mut ends_at: Vec<(f64, f64, u32)> = Vec::with_capacity(2 * segs.len());
    for (i, (a, b, _)) in segs.iter().enumerate() {
        ends_at.push((a.v, a.u, 2 * i as u32));
        ends_at.push((b.v, b.u, 2 * i as u32 + 1));
    }
    ends_at.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut node_of = vec![0usize; 2 * segs.len()];
    let mut pts: Vec<Point2> = Vec::with_capacity(ends_at.len());
    for &(v, u, end) in &ends_at {
        match pts.last() {
            Some(p) if p.v == v && u <= p.u + tol => {}
            _ => pts.push(Point2::new(u, v)),
        }
        node_of[end as usize] = pts.len() - 1;
    }
    let graph: Vec<(usize, usize, u32)> = segs
        .iter()
        .enumerate()
        .filter_map(|(i, s)| {
            let (a, b) = (node_of[2 * i], node_of[2 * i + 1]);
            (a != b).then_some((a, b, s.2))
        })
        .collect();
    join_graph(&pts, graph)
}

/// Joins segments (node indices into `pts`, and a tone) into polylines:
/// segments of one tone that meet end to end at a node where no third
/// segment ends become one polyline, and points on the straight line
/// between their neighbours are dropped (see [`simplify`]). Segments are
/// expected once each, between distinct nodes.
fn join_graph(pts: &[Point2], segs: Vec<(usize, usize, u32)>) -> Vec<Polyline> {
    // Adjacency in compressed rows: the segments at each node.
    let mut deg = vec![0u32; pts.len() + 1];
    for &(a, b, _) in &segs {
        deg[a] += 1;
        deg[b] += 1;
    }
    let mut off = vec![0usize; pts.len() + 1];
    for i in 0..pts.len() {
        off[i + 1] = off[i] + deg[i] as usize;
    }
    let mut fill = off.clone();
    let mut adj = vec![0usize; off[pts.len()]];
    for (s, &(a, b, _)) in segs.iter().enumerate() {
        adj[fill[a]] = s;
        fill[a] += 1;
        adj[fill[b]] = s;
        fill[b] += 1;
    }
    let at = |n: usize| &adj[off[n]..off[n + 1]];
    let mut used = vec![false; segs.len()];
    // The segment continuing `s` through node `n`, if the chain goes on.
    let through = |n: usize, s: usize, used: &[bool]| -> Option<usize> {
        let a = at(n);
        if a.len() != 2 {
            return None;
        }
        let o = if a[0] == s { a[1] } else { a[0] };
        (o != s && !used[o] && segs[o].2 == segs[s].2).then_some(o)
    };
    let other = |s: usize, n: usize| if segs[s].0 == n { segs[s].1 } else { segs[s].0 };
    let mut out = Vec::new();
    // The points ahead of a first segment and behind it (kept for all).
    let (mut fwd, mut back) = (Vec::new(), Vec::new());
    for s0 in 0..segs.len() {
        if used[s0] {
            continue;
        }
        used[s0] = true;
        let (a, b, t) = segs[s0];
        fwd.clear();
        fwd.extend([a, b]);
        let (mut n, mut s) = (b, s0);
        while let Some(o) = through(n, s, &used) {
            used[o] = true;
            n = other(o, n);
            fwd.push(n);
            s = o;
        }
        back.clear();
        let (mut n, mut s) = (a, s0);
        while let Some(o) = through(n, s, &used) {
            used[o] = true;
            n = other(o, n);
            back.push(n);
            s = o;
        }
        let chain = back.iter().rev().chain(&fwd);
        let mut points = simplify(chain.map(|&i| pts[i]).collect());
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

pub(crate) fn dist(a: Point2, b: Point2) -> f64 {
    (a.u - b.u).hypot(a.v - b.v)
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

    #[test]
    fn tone_quantization() {
        assert_eq!(tone(0.0, 10), 0);
        assert_eq!(tone(0.0999, 10), 0);
        assert_eq!(tone(0.1, 10), 1);
        assert_eq!(tone(1.0, 10), 9);
        assert_eq!(tone(0.95, 20), 19);
    }
}
