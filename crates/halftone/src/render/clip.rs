//! Convex polygon clipping in space (Sutherland–Hodgman), keeping for every
//! edge the two points that define its supporting line ("source"), so that
//! the same geometric edge always yields the bit-identical frame line,
//! whichever polygon it belongs to and however it was clipped.

use crate::geom::Vec3;

/// One polygon vertex and the source segment of the edge that starts at it
/// (the edge to the next vertex, cyclically).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PVert {
    /// The vertex.
    pub p: Vec3,
    /// Two points spanning the supporting line of the edge from `p` to the
    /// next vertex. For an original face edge, its two end vertices.
    pub src: [Vec3; 2],
}

/// Lexicographic order of points, for canonical computations.
pub(crate) fn lex_less(a: Vec3, b: Vec3) -> bool {
    (a.x, a.y, a.z) < (b.x, b.y, b.z)
}

/// The polygon of the given vertices (in order), each edge its own source.
pub(crate) fn polygon(points: impl IntoIterator<Item = Vec3>, out: &mut Vec<PVert>) {
    out.clear();
    let mut points = points.into_iter();
    let Some(first) = points.next() else {
        return;
    };
    let mut prev = first;
    for p in points {
        out.push(PVert {
            p: prev,
            src: [prev, p],
        });
        prev = p;
    }
    out.push(PVert {
        p: prev,
        src: [prev, first],
    });
}

/// The point where segment `p`–`q` crosses the zero of a linear function
/// with values `dp`, `dq` (of opposite strict signs) at its ends. Computed
/// from the lexicographically smaller end, so that the result does not
/// depend on the direction in which the segment is walked.
pub(crate) fn crossing(p: Vec3, dp: f64, q: Vec3, dq: f64) -> Vec3 {
    let (p, dp, q, dq) = if lex_less(q, p) {
        (q, dq, p, dp)
    } else {
        (p, dp, q, dq)
    };
    let t = dp / (dp - dq);
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    p.lerp(q, t)
}

/// Clips the convex polygon `poly` to the half-space `dist(x) <= 0`,
/// writing the result into `out` (cleared first). `new_src`, when given,
/// is the source of the new edge along the clipping plane; otherwise that
/// edge is its own source. Fewer than 3 vertices in `out` means empty.
pub(crate) fn clip(
    poly: &[PVert],
    dist: impl Fn(Vec3) -> f64,
    new_src: Option<[Vec3; 2]>,
    out: &mut Vec<PVert>,
) {
    out.clear();
    let n = poly.len();
    if n == 0 {
        return;
    }
    // Pushes a vertex; a vertex equal to the previous one replaces its
    // source (the later edge is the one with length).
    fn push(out: &mut Vec<PVert>, v: PVert) -> usize {
        if let Some(last) = out.last_mut() {
            if last.p == v.p {
                last.src = v.src;
                return out.len() - 1;
            }
        }
        out.push(v);
        out.len() - 1
    }
    let mut own: Option<usize> = None;
    let d_first = dist(poly[0].p);
    let mut da = d_first;
    for i in 0..n {
        let a = poly[i];
        let b = poly[if i + 1 == n { 0 } else { i + 1 }];
        let db = if i + 1 == n { d_first } else { dist(b.p) };
        let a_in = da <= 0.0;
        let b_in = db <= 0.0;
        if a_in {
            push(out, a);
        }
        if a_in && !b_in {
            let x = crossing(a.p, da, b.p, db);
            let k = push(
                out,
                PVert {
                    p: x,
                    src: new_src.unwrap_or([x, x]),
                },
            );
            own = if new_src.is_none() { Some(k) } else { None };
        } else if !a_in && b_in {
            let y = crossing(a.p, da, b.p, db);
            push(out, PVert { p: y, src: a.src });
            if own == Some(out.len() - 1) {
                own = None;
            }
        }
        da = db;
    }
    if out.len() > 1 && out[out.len() - 1].p == out[0].p {
        out.pop();
        if own == Some(out.len()) {
            own = None;
        }
    }
    if out.len() < 3 {
        out.clear();
        return;
    }
    if let Some(k) = own {
        let next = out[(k + 1) % out.len()].p;
        out[k].src = [out[k].p, next];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<PVert> {
        let mut v = Vec::new();
        polygon(
            [
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            &mut v,
        );
        v
    }

    #[test]
    fn clip_keeps_sources_of_cut_edges() {
        let sq = square();
        let mut out = Vec::new();
        clip(&sq, |p| p.x - 0.5, None, &mut out);
        assert_eq!(out.len(), 4);
        // The bottom edge (0,0)-(1,0) is cut at x = 0.5 but keeps its source.
        assert_eq!(out[0].p, Vec3::new(0.0, 0.0, 0.0));
        assert_eq!(
            out[0].src,
            [Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0)]
        );
        assert_eq!(out[1].p, Vec3::new(0.5, 0.0, 0.0));
        // The new edge along x = 0.5 is its own source.
        assert_eq!(
            out[1].src,
            [Vec3::new(0.5, 0.0, 0.0), Vec3::new(0.5, 1.0, 0.0)]
        );
        assert_eq!(
            out[2].src,
            [Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)]
        );
    }

    #[test]
    fn clip_all_out_and_all_in() {
        let sq = square();
        let mut out = Vec::new();
        clip(&sq, |p| 2.0 - p.x, None, &mut out);
        assert!(out.is_empty());
        clip(&sq, |p| p.x - 2.0, None, &mut out);
        assert_eq!(out, sq);
        // Touching along an edge only: two distinct points remain, which is
        // no polygon.
        clip(&sq, |p| p.x, None, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn crossing_is_direction_independent() {
        let p = Vec3::new(0.1, 0.7, 0.3);
        let q = Vec3::new(3.3, -1.9, 2.0);
        let f = |x: Vec3| x.dot(Vec3::new(0.3, 0.9, -0.2)) - 0.05;
        assert_eq!(crossing(p, f(p), q, f(q)), crossing(q, f(q), p, f(p)));
    }
}
