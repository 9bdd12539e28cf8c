//! The brute-force exact reference for plane-faced scenes: the picture as
//! trapezoids found without the renderer.
//!
//! It shares nothing with `render` but the [`Model`] and the [`View`]:
//!
//! 1. **Every segment that could bound a region**, projected into the
//!    frame: every edge of every polyhedron (front or back); on every lit
//!    face, the outline of each other polyhedron's shadow on the face's
//!    plane (the hull of the caster's part outside the plane, projected
//!    along the light) clipped to the face; on the ground, each
//!    polyhedron's shadow hull; the horizon; the frame's sides. This is a
//!    superset of the picture's boundaries.
//! 2. **Every crossing**: band borders at every segment end and at every
//!    crossing of two segments (all pairs, `O(n^2)`).
//! 3. **Every cell of the arrangement is labelled by the oracle**: between
//!    two successive borders the segments are ordered by `u`, and the
//!    trapezoid between two neighbours gets the surface, light and darkness
//!    that [`raycast::sample`] sees at its centre.
//!
//! Slow (quadratic in segments, one ray per arrangement cell) and obviously
//! right; the exact reference of the bands tests and of the speed/accuracy
//! chart for plane-faced scenes. The result has the layout of [`Bands`] but
//! not all of its guarantees: neighbours of one surface are not merged, and
//! the trapezoids are those of the whole arrangement.

use crate::bands::{Bands, Trapezoid};
use crate::geom::{Point2, Vec3};
use crate::model::{Model, Polyhedron};
use crate::raycast;
use crate::view::View;

/// A segment in the frame, `v0 <= v1`.
#[derive(Clone, Copy, Debug)]
struct Seg {
    a: Point2,
    b: Point2,
}

impl Seg {
    fn new(p: Point2, q: Point2) -> Seg {
        if p.v <= q.v {
            Seg { a: p, b: q }
        } else {
            Seg { a: q, b: p }
        }
    }

    /// `u` at `v` (within the segment's `v` range).
    fn u_at(&self, v: f64) -> f64 {
        if self.b.v == self.a.v {
            return self.a.u;
        }
        let t = ((v - self.a.v) / (self.b.v - self.a.v)).clamp(0.0, 1.0);
        self.a.u + (self.b.u - self.a.u) * t
    }
}

/// The segment `p q` in space, clipped to depth `w >= near` and projected,
/// then clipped to the frame grown by one unit.
fn project(view: &View, near: f64, p: Vec3, q: Vec3, out: &mut Vec<Seg>) {
    let (hp, hq) = (view.project_h(p), view.project_h(q));
    let (mut hp, mut hq) = (hp, hq);
    if hp[2] < near && hq[2] < near {
        return;
    }
    let cut = |a: [f64; 3], b: [f64; 3]| {
        let t = (near - a[2]) / (b[2] - a[2]);
        [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, near]
    };
    if hp[2] < near {
        hp = cut(hp, hq);
    } else if hq[2] < near {
        hq = cut(hq, hp);
    }
    let (f, g) = (
        Point2::new(hp[0] / hp[2], hp[1] / hp[2]),
        Point2::new(hq[0] / hq[2], hq[1] / hq[2]),
    );
    let (w, h) = (view.frame.width, view.frame.height);
    if let Some(s) = clip_rect(f, g, [-1.0, w + 1.0, -1.0, h + 1.0]) {
        out.push(s);
    }
}

/// Liang–Barsky clipping of `p q` to `[u0, u1] x [v0, v1]`.
fn clip_rect(p: Point2, q: Point2, r: [f64; 4]) -> Option<Seg> {
    let (du, dv) = (q.u - p.u, q.v - p.v);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (d, x, lo, hi) in [(du, p.u, r[0], r[1]), (dv, p.v, r[2], r[3])] {
        if d == 0.0 {
            if x < lo || x > hi {
                return None;
            }
            continue;
        }
        let (a, b) = ((lo - x) / d, (hi - x) / d);
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        t0 = t0.max(a);
        t1 = t1.min(b);
    }
    let ok = t0 <= t1 && t0.is_finite() && t1.is_finite();
    if !ok {
        return None;
    }
    let at = |t: f64| Point2::new(p.u + du * t, p.v + dv * t);
    Some(Seg::new(at(t0), at(t1)))
}

/// The convex hull (counter-clockwise in `(x, y)`) of 2-D points.
fn hull(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut h: Vec<(f64, f64)> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let it: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in it {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], p) <= 0.0 {
                h.pop();
            }
            h.push(p);
        }
        h.pop();
    }
    h
}

/// `poly` (counter-clockwise) clipped to the convex `clip`
/// (counter-clockwise), Sutherland–Hodgman.
fn clip_convex(poly: Vec<(f64, f64)>, clip: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = poly;
    for i in 0..clip.len() {
        let (a, b) = (clip[i], clip[(i + 1) % clip.len()]);
        let side = |p: (f64, f64)| (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0);
        let input = std::mem::take(&mut out);
        for j in 0..input.len() {
            let (p, q) = (input[j], input[(j + 1) % input.len()]);
            let (sp, sq) = (side(p), side(q));
            if sp >= 0.0 {
                out.push(p);
            }
            if (sp >= 0.0) != (sq >= 0.0) {
                let t = sp / (sp - sq);
                out.push((p.0 + (q.0 - p.0) * t, p.1 + (q.1 - p.1) * t));
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

/// The points of `c` on the outer side of the plane `n.x >= off`: its
/// vertices there and where its edges cross the plane.
fn outside_part(c: &Polyhedron, n: Vec3, off: f64) -> Vec<Vec3> {
    let d = |p: Vec3| n.dot(p) - off;
    let mut pts: Vec<Vec3> = c
        .vertices
        .iter()
        .copied()
        .filter(|&p| d(p) >= 0.0)
        .collect();
    for e in c.edges.iter() {
        let (p, q) = (
            c.vertices[e.vertices[0] as usize],
            c.vertices[e.vertices[1] as usize],
        );
        let (dp, dq) = (d(p), d(q));
        if (dp > 0.0 && dq < 0.0) || (dp < 0.0 && dq > 0.0) {
            pts.push(p + (q - p) * (dp / (dp - dq)));
        }
    }
    pts
}

/// Every segment that could bound a region of the picture (see the module
/// docs).
fn segments(model: &Model, view: &View) -> Vec<Seg> {
    let (w, h) = (view.frame.width, view.frame.height);
    let eye = view.camera.eye;
    let mut scale = eye.max_abs().max(1e-300);
    for p in &model.polyhedra {
        scale = scale.max(p.min.max_abs()).max(p.max.max_abs());
    }
    let near = 1e-9 * scale;
    let l = model.light;
    let mut out = Vec::new();
    // Frame sides.
    out.push(Seg::new(Point2::new(0.0, 0.0), Point2::new(0.0, h)));
    out.push(Seg::new(Point2::new(w, 0.0), Point2::new(w, h)));
    // Edges of every polyhedron.
    for p in &model.polyhedra {
        for e in p.edges.iter() {
            let (a, b) = (
                p.vertices[e.vertices[0] as usize],
                p.vertices[e.vertices[1] as usize],
            );
            project(view, near, a, b, &mut out);
        }
    }
    // Shadow outlines on lit faces.
    for (pi, p) in model.polyhedra.iter().enumerate() {
        for (f, plane) in p.faces.iter().zip(p.planes()) {
            let n = plane.normal;
            let nl = n.dot(l);
            if nl <= 0.0 {
                continue;
            }
            // A basis on the face's plane, counter-clockwise seen from
            // outside.
            let e1 = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
            let e1 = (e1 - n * n.dot(e1)).normalized().unwrap_or(Vec3::X);
            let e2 = n.cross(e1);
            let origin = n * plane.offset;
            let to2 = |x: Vec3| ((x - origin).dot(e1), (x - origin).dot(e2));
            let to3 = |(x, y): (f64, f64)| origin + e1 * x + e2 * y;
            let face = hull(
                f.vertices
                    .iter()
                    .map(|&i| to2(p.vertices[i as usize]))
                    .collect(),
            );
            if face.len() < 3 {
                continue;
            }
            for (ci, c) in model.polyhedra.iter().enumerate() {
                if ci == pi {
                    continue;
                }
                let pts = outside_part(c, n, plane.offset);
                if pts.is_empty() {
                    continue;
                }
                let shadow = hull(
                    pts.iter()
                        .map(|&x| to2(x - l * ((n.dot(x) - plane.offset) / nl)))
                        .collect(),
                );
                if shadow.len() < 3 {
                    continue;
                }
                let cut = clip_convex(shadow, &face);
                for i in 0..cut.len() {
                    let (a, b) = (to3(cut[i]), to3(cut[(i + 1) % cut.len()]));
                    project(view, near, a, b, &mut out);
                }
            }
        }
    }
    // The ground: shadow hulls and the horizon.
    if model.ground.is_some() && eye.z > 0.0 {
        if l.z > 0.0 {
            for c in &model.polyhedra {
                let s = hull(
                    c.vertices
                        .iter()
                        .map(|&x| (x.x - l.x * x.z / l.z, x.y - l.y * x.z / l.z))
                        .collect(),
                );
                for i in 0..s.len() {
                    let (a, b) = (s[i], s[(i + 1) % s.len()]);
                    project(
                        view,
                        near,
                        Vec3::new(a.0, a.1, 0.0),
                        Vec3::new(b.0, b.1, 0.0),
                        &mut out,
                    );
                }
            }
        }
        // z(u, v) of the ray through (u, v) is affine: its zero line.
        let z = |u: f64, v: f64| view.ray(u, v).z;
        let (z0, zu, zv) = (
            z(0.0, 0.0),
            z(1.0, 0.0) - z(0.0, 0.0),
            z(0.0, 1.0) - z(0.0, 0.0),
        );
        let big = 1e3 * w.max(h);
        let (p, q) = if zv.abs() >= zu.abs() {
            let at = |u: f64| Point2::new(u, -(z0 + zu * u) / zv);
            (at(-big), at(big))
        } else {
            let at = |v: f64| Point2::new(-(z0 + zv * v) / zu, v);
            (at(-big), at(big))
        };
        if let Some(s) = clip_rect(p, q, [-1.0, w + 1.0, -1.0, h + 1.0]) {
            out.push(s);
        }
    }
    out.retain(|s| {
        s.a.u.is_finite() && s.a.v.is_finite() && s.b.u.is_finite() && s.b.v.is_finite()
    });
    out
}

/// The `v` where segments `s` and `t` cross or touch, if they do.
fn crossing(s: &Seg, t: &Seg) -> Option<f64> {
    let (d1u, d1v) = (s.b.u - s.a.u, s.b.v - s.a.v);
    let (d2u, d2v) = (t.b.u - t.a.u, t.b.v - t.a.v);
    let det = d1u * d2v - d1v * d2u;
    if det == 0.0 {
        return None;
    }
    let (ru, rv) = (t.a.u - s.a.u, t.a.v - s.a.v);
    let a = (ru * d2v - rv * d2u) / det;
    let b = (ru * d1v - rv * d1u) / det;
    let eps = 1e-12;
    ((-eps..=1.0 + eps).contains(&a) && (-eps..=1.0 + eps).contains(&b))
        .then(|| s.a.v + d1v * a.clamp(0.0, 1.0))
}

/// The picture of a plane-faced scene as the labelled trapezoids of the
/// arrangement of every possible boundary (see the module docs). Curved
/// primitives are taken as their facets.
pub fn trapezoids(model: &Model, view: &View) -> Bands {
    let (w, h) = (view.frame.width, view.frame.height);
    let segs = segments(model, view);
    let mut events = vec![0.0, h];
    for s in &segs {
        events.push(s.a.v);
        events.push(s.b.v);
    }
    for i in 0..segs.len() {
        for j in i + 1..segs.len() {
            let (s, t) = (&segs[i], &segs[j]);
            if s.b.v < t.a.v || t.b.v < s.a.v {
                continue;
            }
            if s.a.u.max(s.b.u) < t.a.u.min(t.b.u) || t.a.u.max(t.b.u) < s.a.u.min(s.b.u) {
                continue;
            }
            events.extend(crossing(s, t));
        }
    }
    let tiny = 1e-12 * w.max(h);
    events.retain(|&v| v >= 0.0 && v <= h);
    events.sort_by(f64::total_cmp);
    events.dedup_by(|b, a| *b - *a <= tiny);
    if let Some(last) = events.last_mut() {
        *last = h;
    }
    let mut out = Bands {
        width: w,
        height: h,
        borders: events.clone(),
        trapezoids: Vec::new(),
        starts: vec![0],
    };
    let mut at: Vec<(f64, f64, f64)> = Vec::new();
    for pair in events.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let m = (a + b) / 2.0;
        at.clear();
        for s in &segs {
            if s.a.v <= a + tiny && s.b.v >= b - tiny && s.b.v > s.a.v {
                at.push((s.u_at(m), s.u_at(a), s.u_at(b)));
            }
        }
        at.sort_by(|x, y| x.0.total_cmp(&y.0));
        at.retain(|x| x.0 >= 0.0 && x.0 <= w);
        // The frame's sides are among the segments: from 0 to w.
        let mut left = [0.0, 0.0];
        let mut left_mid = 0.0;
        for &(um, ua, ub) in at.iter().skip_while(|x| x.0 <= 0.0) {
            if um - left_mid <= tiny {
                continue;
            }
            let right = if um >= w {
                [w, w]
            } else {
                [ua.clamp(0.0, w), ub.clamp(0.0, w)]
            };
            let o = raycast::sample(model, view, (left_mid + um) / 2.0, m);
            out.trapezoids.push(Trapezoid {
                left,
                right,
                left_line: None,
                surface: o.surface,
                light: o.light,
                darkness: o.darkness,
            });
            left = right;
            left_mid = um;
            if um >= w {
                break;
            }
        }
        out.starts.push(out.trapezoids.len());
    }
    out
}
