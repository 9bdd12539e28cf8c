//! The paper's "lines in space": 3-D segments drawn with their hidden parts
//! removed.
//!
//! A point Q of a segment AB is hidden by a convex polyhedron when the
//! segment from the eye E to Q meets the solid before Q. Writing
//! `X = E + t (A - E) + r (B - A)` (`r = t s` for the point `s` of AB), the
//! points X of the solid with `0 < t < 1` form a convex polygon in the
//! `(t, r)` plane (one half-plane per face), and the hidden part of AB is
//! the range of `s = r / t` over it: one interval per polyhedron. A point on
//! a face (a figure drawn on a plane) is not hidden by that face: the solid
//! is shrunk by 1e-9 of its size. The ground hides what is below it when the
//! eye is above it. Polyhedra whose bounding box misses the triangle's
//! (E, A, B) are skipped. The visible pieces are projected (a straight
//! segment projects to a straight segment) and clipped to the frame.

use crate::boundary::Polyline;
use halftone::{Model, Point2, Vec3, View};

/// The visible parts of `model.lines`, projected on the view's frame, as
/// polylines of tone `tone`.
pub fn visible_lines(model: &Model, view: &View, tone: u32) -> Vec<Polyline> {
    let mut out = Vec::new();
    let eye = view.camera.eye;
    for &[a, b] in &model.lines {
        if !(a.is_finite() && b.is_finite()) || a == b {
            continue;
        }
        let mut hidden: Vec<(f64, f64)> = Vec::new();
        let lo = eye.min(a).min(b);
        let hi = eye.max(a).max(b);
        for p in &model.polyhedra {
            if p.max.x < lo.x
                || p.min.x > hi.x
                || p.max.y < lo.y
                || p.min.y > hi.y
                || p.max.z < lo.z
                || p.min.z > hi.z
            {
                continue;
            }
            if let Some(iv) = hidden_by(p, eye, a, b) {
                hidden.push(iv);
            }
        }
        if model.ground.is_some() && eye.z > 0.0 {
            // z(s) = a.z + s (b.z - a.z) < 0 is below the ground.
            let dz = b.z - a.z;
            if dz == 0.0 {
                if a.z < 0.0 {
                    hidden.push((0.0, 1.0));
                }
            } else {
                let s0 = -a.z / dz;
                if dz > 0.0 {
                    hidden.push((f64::NEG_INFINITY, s0));
                } else {
                    hidden.push((s0, f64::INFINITY));
                }
            }
        }
        for (s0, s1) in visible(hidden) {
            let (p, q) = (a.lerp(b, s0), a.lerp(b, s1));
            if let Some((p, q)) = project_clip(view, p, q) {
                if p != q {
                    out.push(Polyline {
                        tone,
                        points: vec![p, q],
                    });
                }
            }
        }
    }
    out
}

/// The complement in [0, 1] of a union of intervals.
fn visible(mut hidden: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    hidden.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out = Vec::new();
    let mut at = 0.0;
    for (h0, h1) in hidden {
        if h0 > at {
            out.push((at, h0.min(1.0)));
        }
        at = at.max(h1);
        if at >= 1.0 {
            break;
        }
    }
    if at < 1.0 {
        out.push((at, 1.0));
    }
    out.retain(|(x, y)| y - x > 1e-12);
    out
}

/// The interval of s hidden by polyhedron `p`, if any.
fn hidden_by(p: &halftone::Polyhedron, e: Vec3, a: Vec3, b: Vec3) -> Option<(f64, f64)> {
    let size = (p.max - p.min).max_abs().max(1e-300);
    let shrink = 1e-9 * size;
    let tmax = 1.0 - 1e-9;
    // Triangle 0 <= r <= t <= tmax in (t, r).
    let mut poly: Vec<(f64, f64)> = vec![(0.0, 0.0), (tmax, 0.0), (tmax, tmax)];
    let (da, dba) = (a - e, b - a);
    for f in p.planes() {
        // n . (E + t da + r dba) <= offset - shrink
        let n = f.normal;
        let (ct, cr, c0) = (n.dot(da), n.dot(dba), f.offset - shrink - n.dot(e));
        poly = clip(&poly, ct, cr, c0);
        if poly.is_empty() {
            return None;
        }
    }
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for &(t, r) in &poly {
        if t <= 1e-12 {
            // The eye itself is in the solid: resolution forbids it; treat
            // the whole segment as hidden.
            return Some((0.0, 1.0));
        }
        let s = r / t;
        lo = lo.min(s);
        hi = hi.max(s);
    }
    (hi > lo).then_some((lo.max(0.0), hi.min(1.0)))
}

/// Sutherland-Hodgman clip of a convex polygon by `ct t + cr r <= c0`.
fn clip(poly: &[(f64, f64)], ct: f64, cr: f64, c0: f64) -> Vec<(f64, f64)> {
    let f = |p: (f64, f64)| ct * p.0 + cr * p.1 - c0;
    let mut out = Vec::with_capacity(poly.len() + 1);
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let (fp, fq) = (f(p), f(q));
        if fp <= 0.0 {
            out.push(p);
        }
        if (fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0) {
            let t = fp / (fp - fq);
            out.push((p.0 + (q.0 - p.0) * t, p.1 + (q.1 - p.1) * t));
        }
    }
    out
}

/// Projects a 3-D segment, clipped in front of the eye and to the frame.
fn project_clip(view: &View, p: Vec3, q: Vec3) -> Option<(Point2, Point2)> {
    let near = 1e-6
        * (p - view.camera.eye)
            .length()
            .max((q - view.camera.eye).length())
            .max(1e-300);
    let (dp, dq) = (view.depth(p), view.depth(q));
    if dp < near && dq < near {
        return None;
    }
    let (mut p, mut q) = (p, q);
    if dp < near {
        p = p.lerp(q, (near - dp) / (dq - dp));
    } else if dq < near {
        q = q.lerp(p, (near - dq) / (dp - dq));
    }
    let (a, b) = (view.project(p)?, view.project(q)?);
    // Liang-Barsky against the frame.
    let (t0, t1) = crate::path::liang_barsky(a, b, view.frame.width, view.frame.height)?;
    let (du, dv) = (b.u - a.u, b.v - a.v);
    Some((
        Point2::new(a.u + du * t0, a.v + dv * t0),
        Point2::new(a.u + du * t1, a.v + dv * t1),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use halftone::{Camera, Frame, Polyhedron};

    fn cube(at: Vec3, s: f64) -> Polyhedron {
        let v: Vec<Vec3> = (0..8)
            .map(|i| {
                at + Vec3::new(
                    (i & 1) as f64 * s,
                    ((i >> 1) & 1) as f64 * s,
                    ((i >> 2) & 1) as f64 * s,
                )
            })
            .collect();
        let f = vec![
            vec![0, 1, 3, 2],
            vec![4, 5, 7, 6],
            vec![0, 1, 5, 4],
            vec![2, 3, 7, 6],
            vec![0, 2, 6, 4],
            vec![1, 3, 7, 5],
        ];
        Polyhedron::new("cube", 0.5, v, f).unwrap()
    }

    fn model(lines: Vec<[Vec3; 2]>) -> (Model, View) {
        let camera = Camera {
            eye: Vec3::new(0.0, -10.0, 0.5),
            target: Vec3::new(0.0, 0.0, 0.5),
            up: Vec3::Z,
            fov_deg: 60.0,
        };
        let m = Model {
            polyhedra: vec![cube(Vec3::new(-1.0, -1.0, 0.0), 2.0)],
            ground: None,
            light: Vec3::Z,
            camera,
            lines,
            figures: Vec::new(),
        };
        let v = View::new(&m.camera, Frame::PLOTTER);
        (m, v)
    }

    #[test]
    fn a_line_behind_the_cube_is_cut_in_two() {
        let (m, v) = model(vec![[Vec3::new(-5.0, 3.0, 0.5), Vec3::new(5.0, 3.0, 0.5)]]);
        let l = visible_lines(&m, &v, 9);
        assert_eq!(l.len(), 2, "{l:?}");
        // The gap is the cube's silhouette: the front face x = +-1 at y = -1.
        let left = v.project(Vec3::new(-1.0, -1.0, 0.5)).unwrap();
        let right = v.project(Vec3::new(1.0, -1.0, 0.5)).unwrap();
        let mut ends: Vec<f64> = l
            .iter()
            .flat_map(|p| p.points.iter().map(|q| q.u))
            .collect();
        ends.sort_by(f64::total_cmp);
        assert!((ends[1] - left.u).abs() < 1e-6, "{ends:?} {left:?}");
        assert!((ends[2] - right.u).abs() < 1e-6, "{ends:?} {right:?}");
    }

    #[test]
    fn lines_in_front_and_on_a_face_stay_whole() {
        let (m, v) = model(vec![
            [Vec3::new(-5.0, -3.0, 0.5), Vec3::new(5.0, -3.0, 0.5)],
            [Vec3::new(-0.5, -1.0, 0.2), Vec3::new(0.5, -1.0, 1.5)],
        ]);
        let l = visible_lines(&m, &v, 9);
        assert_eq!(l.len(), 2, "{l:?}");
    }

    #[test]
    fn visible_complement() {
        assert_eq!(
            visible(vec![(0.2, 0.4), (0.3, 0.5)]),
            vec![(0.0, 0.2), (0.5, 1.0)]
        );
        assert!(visible(vec![(-1.0, 2.0)]).is_empty());
    }
}
