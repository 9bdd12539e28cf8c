//! The view pass: polygons in space to convex polygons in the frame, clipped
//! to the near plane `w >= w_near` before the perspective division, with
//! every edge's frame line computed from its source segment in homogeneous
//! coordinates (so that it does not depend on clipping) and canonically (so
//! that two polygons sharing an edge get the bit-identical line).

use super::clip::{clip, lex_less, PVert};
use crate::geom::{clamp_num, max_num, min_num, Line2, Vec3};
use crate::view::View;

/// Frame coordinates are clamped to this magnitude (points just in front
/// of the near plane, far off the frame, could otherwise overflow).
const COORD_LIMIT: f64 = 1e200;

/// One edge of a frame polygon: its end points and its line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Edge2 {
    pub u0: f64,
    pub v0: f64,
    pub u1: f64,
    pub v1: f64,
    pub line: Line2,
}

/// A frame bounding box `[umin, umax, vmin, vmax]` with nothing in it.
pub(crate) const EMPTY_BOX: [f64; 4] = [
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::INFINITY,
    f64::NEG_INFINITY,
];

/// `bb` grown to take in the frame point `(u, v)` (neither NaN).
#[inline(always)]
pub(crate) fn take_in(bb: [f64; 4], u: f64, v: f64) -> [f64; 4] {
    [
        min_num(bb[0], u),
        max_num(bb[1], u),
        min_num(bb[2], v),
        max_num(bb[3], v),
    ]
}

/// The frame position of a point: `(u, v)`.
pub(crate) fn project(view: &View, p: Vec3) -> (f64, f64) {
    from_h(view.project_h(p))
}

/// The frame position of homogeneous image `(u w, v w, w)`, clamped.
pub(crate) fn from_h([uw, vw, w]: [f64; 3]) -> (f64, f64) {
    let u = clamp_num(uw / w, -COORD_LIMIT, COORD_LIMIT);
    let v = clamp_num(vw / w, -COORD_LIMIT, COORD_LIMIT);
    (
        if u.is_nan() { 0.0 } else { u },
        if v.is_nan() { 0.0 } else { v },
    )
}

/// The frame line of the projection of the line through `a` and `b`:
/// the cross product of their homogeneous images, normalised so that
/// `a^2 + b^2 = 1`. Canonical in the order of `a` and `b`. `None` when the
/// line passes through the eye (it projects to a point).
pub(crate) fn line_of(view: &View, a: Vec3, b: Vec3) -> Option<Line2> {
    let (a, b) = if lex_less(b, a) { (b, a) } else { (a, b) };
    line_h(view.project_h(a), view.project_h(b))
}

/// [`line_of`] from the homogeneous images of the lexicographically
/// smaller end `p` and the larger end `q` (the same numbers, so the same
/// line bit for bit).
pub(crate) fn line_h(p: [f64; 3], q: [f64; 3]) -> Option<Line2> {
    let la = p[1] * q[2] - p[2] * q[1];
    let lb = p[2] * q[0] - p[0] * q[2];
    let lc = p[0] * q[1] - p[1] * q[0];
    let mut n = (la * la + lb * lb).sqrt();
    if !(n > 0.0 && n.is_finite()) {
        // Under- or overflow of the squares: the careful norm.
        n = la.hypot(lb);
    }
    if n > 0.0 && n.is_finite() {
        let (la, lb, lc) = (la / n, lb / n, lc / n);
        if la.is_finite() && lb.is_finite() && lc.is_finite() {
            return Some(Line2 {
                a: la,
                b: lb,
                c: lc,
            });
        }
    }
    None
}

/// The depth `w` of a point (the third row of the projection).
pub(crate) fn depth(view: &View, p: Vec3) -> f64 {
    view.project_h(p)[2]
}

/// Projects the convex polygon `poly` (in space) into the frame, after
/// clipping it to `w >= w_near`; appends its edges to `edges` and returns
/// the polygon's frame bounding box `[umin, umax, vmin, vmax]`, or `None`
/// when nothing is left. `tmp` is scratch space.
pub(crate) fn project_polygon(
    view: &View,
    w_near: f64,
    poly: &[PVert],
    tmp: &mut Vec<PVert>,
    edges: &mut Vec<Edge2>,
) -> Option<[f64; 4]> {
    let all_in = poly.iter().all(|v| depth(view, v.p) >= w_near);
    let poly: &[PVert] = if all_in {
        poly
    } else {
        clip(poly, |p| w_near - depth(view, p), None, tmp);
        tmp
    };
    if poly.len() < 3 {
        return None;
    }
    let start = edges.len();
    let mut bb = EMPTY_BOX;
    let first = project(view, poly[0].p);
    let mut cur = first;
    for i in 0..poly.len() {
        let next = if i + 1 == poly.len() {
            first
        } else {
            project(view, poly[i + 1].p)
        };
        let (u0, v0) = cur;
        let (u1, v1) = next;
        bb = take_in(bb, u0, v0);
        let line =
            line_of(view, poly[i].src[0], poly[i].src[1]).or_else(|| line_through(u0, v0, u1, v1));
        if let Some(line) = line {
            edges.push(Edge2 {
                u0,
                v0,
                u1,
                v1,
                line,
            });
        }
        cur = next;
    }
    if edges.len() - start < 2 {
        edges.truncate(start);
        return None;
    }
    Some(bb)
}

/// The normalised line through two frame points, if they differ.
pub(crate) fn line_through(u0: f64, v0: f64, u1: f64, v1: f64) -> Option<Line2> {
    let a = v1 - v0;
    let b = u0 - u1;
    let n = a.hypot(b);
    if !(n > 0.0 && n.is_finite()) {
        return None;
    }
    let (a, b) = (a / n, b / n);
    let c = -(a * u0 + b * v0);
    c.is_finite().then_some(Line2 { a, b, c })
}

/// `u` where the edge `e` crosses the scanline `v` strictly between its
/// ends' `v`: from its line, clamped to the edge's `u` range (by
/// interpolation between the ends where the line is numerically
/// horizontal).
#[inline(always)]
pub(crate) fn crossing_u(e: &Edge2, v: f64) -> f64 {
    let (umin, umax) = if e.u0 <= e.u1 {
        (e.u0, e.u1)
    } else {
        (e.u1, e.u0)
    };
    let x = -(e.line.b * v + e.line.c) / e.line.a;
    let x = if x.is_finite() {
        x
    } else {
        // Numerically horizontal line on a non-horizontal edge:
        // interpolate between the ends.
        let t = (v - e.v0) / (e.v1 - e.v0);
        let x = e.u0 + (e.u1 - e.u0) * t;
        if x.is_finite() {
            x
        } else {
            umin
        }
    };
    clamp_num(x, umin, umax)
}

/// `u` of the edge `e` at `v`, as [`interval`] takes it: an end's own `u`
/// when `v` is that end's `v`, else [`crossing_u`] (for `v` a little
/// outside the edge's `v` range too: clamped to the nearer end).
#[inline]
pub(crate) fn edge_u(e: &Edge2, v: f64) -> f64 {
    if v == e.v0 {
        e.u0
    } else if v == e.v1 {
        e.u1
    } else {
        crossing_u(e, v)
    }
}

/// The interval a convex frame polygon (its edges) covers on the scanline
/// `v`: `(x_left, edge_left, x_right, edge_right)` (edges as indices into
/// `edges`), or `None` when the
/// scanline misses it. An edge end exactly on the scanline contributes its
/// own `u` (shared by all polygons with that vertex); otherwise the edge's
/// line gives `u`, clamped to the edge's `u` range.
#[inline]
pub(crate) fn interval(edges: &[Edge2], v: f64) -> Option<(f64, usize, f64, usize)> {
    interval_of(edges, v, 0..edges.len())
}

/// [`interval`] over the edges `ks` of `edges` (in increasing order)
/// alone: the same as over all when the others all lie wholly above or
/// below the line.
#[inline]
fn interval_of(
    edges: &[Edge2],
    v: f64,
    ks: impl Iterator<Item = usize>,
) -> Option<(f64, usize, f64, usize)> {
    if v.is_nan() {
        return None;
    }
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let (mut ilo, mut ihi) = (usize::MAX, usize::MAX);
    for k in ks {
        let e = &edges[k];
        let (v0, v1) = (e.v0, e.v1);
        let below = v < v0 && v < v1;
        let above = v > v0 && v > v1;
        if below || above {
            continue;
        }
        // Up to two candidates: the ends on the line, or the crossing.
        let (xa, xb) = if v0 == v {
            (e.u0, if v1 == v { e.u1 } else { e.u0 })
        } else if v1 == v {
            (e.u1, e.u1)
        } else {
            let x = crossing_u(e, v);
            (x, x)
        };
        let (xmin, xmax) = if xa <= xb { (xa, xb) } else { (xb, xa) };
        // On ties prefer the steeper line (the less horizontal one).
        if xmin < lo || (xmin == lo && e.line.a.abs() > edges[ilo].line.a.abs()) {
            lo = xmin;
            ilo = k;
        }
        if xmax > hi || (xmax == hi && e.line.a.abs() > edges[ihi].line.a.abs()) {
            hi = xmax;
            ihi = k;
        }
    }
    (ilo != usize::MAX && ihi != usize::MAX).then_some((lo, ilo, hi, ihi))
}

/// What a scan keeps of one frame polygon between its lines, so that a
/// line reads the two edges it crosses rather than all the polygon's.
///
/// Kept: two edges `a < b` (their indices in the polygon, up to 255; all
/// zeros is none), such that every other edge lies wholly at or above the
/// lower of the two edges' upper ends, or wholly at or below the higher of
/// their lower ends. On every line strictly between those two levels the
/// two cross the line with no end on it and no other edge reaches it, so
/// [`interval`] over the two alone is [`interval`] over all, bit for bit.
/// The levels are read off the two edges themselves, which the line reads
/// anyway: two bytes a polygon.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Crossing([u8; 2]);

/// The open `v` range between the two edges' inner ends (see
/// [`Crossing`]).
#[inline]
fn between(ea: &Edge2, eb: &Edge2) -> (f64, f64) {
    // (Plain comparisons: the kept edges' ends are not NaN.)
    let order = |x: f64, y: f64| if x < y { (x, y) } else { (y, x) };
    let ((a0, a1), (b0, b1)) = (order(ea.v0, ea.v1), order(eb.v0, eb.v1));
    (if a0 > b0 { a0 } else { b0 }, if a1 < b1 { a1 } else { b1 })
}

/// [`interval`], reading the edges `crossing` keeps when the line lies
/// where they hold, and keeping them for the next lines when it does not.
#[inline]
pub(crate) fn interval_kept(
    edges: &[Edge2],
    v: f64,
    crossing: &mut Crossing,
) -> Option<(f64, usize, f64, usize)> {
    if let Some(got) = interval_if_kept(edges, v, crossing) {
        return got;
    }
    // The nearest vertex levels above and below the line, and the edges
    // that reach it (as `interval` takes them).
    let (mut below, mut above) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut on = v.is_nan();
    let mut reach = [0usize; 2];
    let mut n = 0;
    for (k, e) in edges.iter().enumerate() {
        for w in [e.v0, e.v1] {
            if w < v {
                below = if w > below { w } else { below };
            } else if w > v {
                above = if w < above { w } else { above };
            } else {
                // On the line, or NaN.
                on = true;
            }
        }
        if !((v < e.v0 && v < e.v1) || (v > e.v0 && v > e.v1)) {
            if n < 2 {
                reach[n] = k;
            }
            n += 1;
        }
    }
    if on || n != 2 {
        return interval(edges, v);
    }
    // Just two reach the line, with no end on it: kept if no other end
    // lies between their inner ends (then the levels next to the line are
    // theirs).
    let [a, b] = reach;
    if b <= 0xff && between(&edges[a], &edges[b]) == (below, above) {
        *crossing = Crossing([a as u8, b as u8]);
    }
    interval_of_two(edges, v, a, b)
}

/// [`interval`] on the line `v` from the edges `crossing` keeps, when
/// they hold there (`None` when they do not): the same, bit for bit (see
/// [`Crossing`]). The kept edges are not changed.
#[inline]
pub(crate) fn interval_if_kept(
    edges: &[Edge2],
    v: f64,
    crossing: &Crossing,
) -> Option<Option<(f64, usize, f64, usize)>> {
    let [a, b] = crossing.0.map(usize::from);
    if a != b && b < edges.len() {
        let (lo, hi) = between(&edges[a], &edges[b]);
        if lo < v && v < hi {
            return Some(interval_of_two(edges, v, a, b));
        }
    }
    None
}

/// [`interval`] when edges `a < b` alone reach the line `v` (not NaN),
/// each crossing it with no end on it: `interval`'s loop over the two (one
/// candidate each, `a` first), written out.
#[inline]
fn interval_of_two(
    edges: &[Edge2],
    v: f64,
    a: usize,
    b: usize,
) -> Option<(f64, usize, f64, usize)> {
    let (ea, eb) = (&edges[a], &edges[b]);
    let (xa, xb) = (crossing_u(ea, v), crossing_u(eb, v));
    if !(xa.is_finite() && xb.is_finite()) {
        return interval_of(edges, v, [a, b].into_iter());
    }
    let steeper = eb.line.a.abs() > ea.line.a.abs();
    let (lo, ilo) = if xb < xa || (xb == xa && steeper) {
        (xb, b)
    } else {
        (xa, a)
    };
    let (hi, ihi) = if xb > xa || (xb == xa && steeper) {
        (xb, b)
    } else {
        (xa, a)
    };
    Some((lo, ilo, hi, ihi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Camera;
    use crate::render::clip::polygon;
    use crate::view::Frame;

    fn view() -> View {
        let cam = Camera {
            eye: Vec3::new(0.0, -10.0, 0.0),
            target: Vec3::ZERO,
            up: Vec3::Z,
            fov_deg: 60.0,
        };
        View::new(&cam, Frame::PRINTER)
    }

    #[test]
    fn shared_edges_give_identical_lines() {
        let v = view();
        let a = Vec3::new(0.3, 1.0, 0.7);
        let b = Vec3::new(-0.2, 2.0, -0.4);
        assert_eq!(line_of(&v, a, b), line_of(&v, b, a));
        let l = line_of(&v, a, b).unwrap();
        let (u, w) = project(&v, a);
        assert!((l.a * u + l.b * w + l.c).abs() < 1e-9);
    }

    #[test]
    fn polygon_crossing_the_eye_plane_is_clipped() {
        let v = view();
        let mut poly = Vec::new();
        // A floor quad reaching from behind the eye to far ahead.
        polygon(
            [
                Vec3::new(-1.0, -20.0, -1.0),
                Vec3::new(-1.0, 20.0, -1.0),
                Vec3::new(1.0, 20.0, -1.0),
                Vec3::new(1.0, -20.0, -1.0),
            ],
            &mut poly,
        );
        let mut tmp = Vec::new();
        let mut edges = Vec::new();
        let bb = project_polygon(&v, 1e-6, &poly, &mut tmp, &mut edges).unwrap();
        assert!(bb.iter().all(|x| x.is_finite()));
        // The far edge projects below the centre, the near side far below.
        let (lo, _, hi, _) = interval(&edges, 100.0).unwrap();
        assert!(lo < 67.5 && hi > 67.5, "{lo} {hi}");
        // The edge lines are those of the unclipped edges.
        let side = line_of(&v, poly[0].p, poly[1].p).unwrap();
        assert!(edges.iter().any(|e| e.line == side));
    }

    #[test]
    fn vertex_on_scanline_uses_the_vertex() {
        let edges = [
            Edge2 {
                u0: 0.0,
                v0: 0.0,
                u1: 1.0,
                v1: 1.0,
                line: line_through(0.0, 0.0, 1.0, 1.0).unwrap(),
            },
            Edge2 {
                u0: 1.0,
                v0: 1.0,
                u1: 0.0,
                v1: 2.0,
                line: line_through(1.0, 1.0, 0.0, 2.0).unwrap(),
            },
            Edge2 {
                u0: 0.0,
                v0: 2.0,
                u1: 0.0,
                v1: 0.0,
                line: line_through(0.0, 2.0, 0.0, 0.0).unwrap(),
            },
        ];
        let (lo, _, hi, _) = interval(&edges, 1.0).unwrap();
        assert_eq!((lo, hi), (0.0, 1.0));
        assert!(interval(&edges, 2.5).is_none());
    }

    /// The kept crossings give what `interval` gives, bit for bit, over
    /// random polygons, most convex (some with their vertices on a coarse
    /// grid: level edges, repeated vertices, several vertices at one `v`,
    /// flat polygons; some self-crossing; some with an end that is NaN),
    /// for lines at and next to every vertex, between them and at random,
    /// in increasing, decreasing and random order, each polygon keeping
    /// its crossing from line to line.
    #[test]
    fn kept_crossings_give_the_intervals_bit_for_bit() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut unit = move || {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
        };
        // The next float above or below `x` (finite).
        let step = |x: f64, up: bool| {
            let b = x.to_bits();
            if x == 0.0 {
                let tiny = f64::from_bits(1);
                if up {
                    tiny
                } else {
                    -tiny
                }
            } else {
                f64::from_bits(if (x > 0.0) == up { b + 1 } else { b - 1 })
            }
        };
        let (mut kept_hits, mut lines) = (0usize, 0usize);
        for poly in 0..3000 {
            let n = 3 + (unit() * 6.0) as usize;
            let (cu, cv, r) = (unit() * 100.0, unit() * 100.0, 0.01 + unit() * 20.0);
            let coarse = poly % 3 == 0;
            let flat = poly % 50 == 7;
            let mut angles: Vec<f64> = (0..n).map(|_| unit() * std::f64::consts::TAU).collect();
            // Some not convex (a star, a bow tie): lines with four edges.
            if poly % 7 != 3 {
                angles.sort_by(f64::total_cmp);
            }
            let pts: Vec<(f64, f64)> = angles
                .iter()
                .map(|&a| {
                    let (mut u, mut v) = (cu + r * a.cos(), cv + r * a.sin());
                    if coarse {
                        (u, v) = ((u / 4.0).round() * 4.0, (v / 4.0).round() * 4.0);
                    }
                    if flat {
                        v = cv;
                    }
                    (u, v)
                })
                .collect();
            let mut edges: Vec<Edge2> = (0..n)
                .filter_map(|i| {
                    let ((u0, v0), (u1, v1)) = (pts[i], pts[(i + 1) % n]);
                    Some(Edge2 {
                        u0,
                        v0,
                        u1,
                        v1,
                        line: line_through(u0, v0, u1, v1)?,
                    })
                })
                .collect();
            if poly % 13 == 5 && !edges.is_empty() {
                // An end that is NaN: that edge is a candidate on every line.
                edges[0].v1 = f64::NAN;
            }
            let mut vs: Vec<f64> = Vec::new();
            for &(_, v) in &pts {
                vs.extend([v, step(v, true), step(v, false), v + 1e-9, v - 1e-9]);
            }
            let mut sorted: Vec<f64> = pts.iter().map(|p| p.1).collect();
            sorted.sort_by(f64::total_cmp);
            for w in sorted.windows(2) {
                vs.push((w[0] + w[1]) / 2.0);
                vs.push(w[0] + (w[1] - w[0]) * unit());
            }
            for _ in 0..10 {
                vs.push(cv + (unit() - 0.5) * 3.0 * r);
            }
            let mut runs = vec![vs.clone(), vs.clone(), vs];
            runs[0].sort_by(f64::total_cmp);
            runs[1].sort_by(|a, b| b.total_cmp(a));
            let mut kept = Crossing::default();
            for v in runs.into_iter().flatten() {
                let before = kept != Crossing::default() && {
                    let [a, b] = kept.0.map(usize::from);
                    let (lo, hi) = between(&edges[a], &edges[b]);
                    lo < v && v < hi
                };
                let got = interval_kept(&edges, v, &mut kept);
                let want = interval(&edges, v);
                let bits = |x: Option<(f64, usize, f64, usize)>| {
                    x.map(|(a, i, b, j)| (a.to_bits(), i, b.to_bits(), j))
                };
                assert_eq!(bits(got), bits(want), "polygon {poly} at v {v}: {pts:?}");
                kept_hits += usize::from(before);
                lines += 1;
            }
        }
        // The kept edges are read (not only computed) on many lines, though
        // most of these lie at or next to a vertex.
        assert!(kept_hits * 4 > lines, "{kept_hits} of {lines}");
    }
}
