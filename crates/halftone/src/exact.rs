//! The exact reference: the picture the scene *means*, not the picture its
//! facets make.
//!
//! Like [`crate::raycast`] it casts a ray per sample, but a polyhedron that
//! stands for a curved primitive ([`Polyhedron::curved`]) is replaced by the
//! true solid — sphere, cylinder or cone, intersected analytically in its
//! canonical frame — with the true surface normal, both for visibility and
//! for cast shadows. Plane-faced polyhedra are clipped by their face planes
//! with the oracle's own clipping ([`crate::raycast`]).
//! Darkness per cell is the mean over `n` x `n` stratified samples (area
//! averaged), the reference of the speed/accuracy comparison.

use crate::geom::Vec3;
use crate::model::{Curved, CurvedKind, Model, Polyhedron};
use crate::raycast::{clip_ray, meets_box};
use crate::view::View;

/// A ray's stay inside a solid: entry and exit parameters and the outward
/// (world) normal at the entry, not normalised.
#[derive(Clone, Copy, Debug)]
struct Hit {
    t_in: f64,
    t_out: f64,
    normal: Vec3,
}

fn mat_vec(m: &[[f64; 3]; 3], v: Vec3) -> Vec3 {
    Vec3::new(
        m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
        m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
        m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
    )
}

/// The inverse of the linear part of a curved solid's map.
#[derive(Clone, Copy, Debug)]
struct Canonical {
    kind: CurvedKind,
    inv: [[f64; 3]; 3],
    offset: Vec3,
}

impl Canonical {
    fn new(c: &Curved) -> Option<Canonical> {
        let m = &c.to_world;
        let a = [
            [m[0][0], m[0][1], m[0][2]],
            [m[1][0], m[1][1], m[1][2]],
            [m[2][0], m[2][1], m[2][2]],
        ];
        let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let mut inv = [[0.0; 3]; 3];
        for (i, row) in inv.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                // Cofactor of a[j][i] over det.
                let (r0, r1) = ((j + 1) % 3, (j + 2) % 3);
                let (c0, c1) = ((i + 1) % 3, (i + 2) % 3);
                *x = (a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0]) / det;
            }
        }
        Some(Canonical {
            kind: c.kind,
            inv,
            offset: Vec3::new(m[0][3], m[1][3], m[2][3]),
        })
    }

    /// The world normal for a canonical normal: inverse transpose.
    fn world_normal(&self, n: Vec3) -> Vec3 {
        let m = &self.inv;
        Vec3::new(
            m[0][0] * n.x + m[1][0] * n.y + m[2][0] * n.z,
            m[0][1] * n.x + m[1][1] * n.y + m[2][1] * n.z,
            m[0][2] * n.x + m[1][2] * n.y + m[2][2] * n.z,
        )
    }

    fn clip(&self, o: Vec3, d: Vec3) -> Option<Hit> {
        let o = mat_vec(&self.inv, o - self.offset);
        let d = mat_vec(&self.inv, d);
        let (t_in, t_out, n) = match self.kind {
            CurvedKind::Sphere => {
                let (a, b, c) = (d.dot(d), 2.0 * o.dot(d), o.dot(o) - 1.0);
                let (t0, t1) = roots(a, b, c)?;
                (t0, t1, o + d * t0)
            }
            CurvedKind::Cylinder => cone_clip(o, d, 0.0)?,
            CurvedKind::Cone { top } => cone_clip(o, d, 1.0 - top)?,
        };
        (t_in < t_out).then(|| Hit {
            t_in,
            t_out,
            normal: self.world_normal(n),
        })
    }
}

/// The real roots `t0 <= t1` of `a t^2 + b t + c` with `a > 0`.
fn roots(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    if a <= 0.0 {
        return None;
    }
    let disc = b * b - 4.0 * a * c;
    if disc <= 0.0 || !disc.is_finite() {
        return None;
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let (r0, r1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some((r0.min(r1), r0.max(r1)))
}

/// The ray `o + t d` in the canonical cone `x^2 + y^2 <= (1 - s z)^2`,
/// `0 <= z <= 1` (`s = 0`: the cylinder): entry, exit and the canonical
/// normal at the entry.
fn cone_clip(o: Vec3, d: Vec3, s: f64) -> Option<(f64, f64, Vec3)> {
    // The slab 0 <= z <= 1.
    let (mut lo, mut hi, mut n_lo) = (f64::NEG_INFINITY, f64::INFINITY, Vec3::ZERO);
    if d.z == 0.0 {
        if !(0.0..=1.0).contains(&o.z) {
            return None;
        }
    } else {
        let (a, b) = (-o.z / d.z, (1.0 - o.z) / d.z);
        if a < b {
            (lo, hi, n_lo) = (a, b, -Vec3::Z);
        } else {
            (lo, hi, n_lo) = (b, a, Vec3::Z);
        }
    }
    // The quadric F(t) = A t^2 + B t + C <= 0.
    let w = 1.0 - s * o.z;
    let a = d.x * d.x + d.y * d.y - s * s * d.z * d.z;
    let b = 2.0 * (o.x * d.x + o.y * d.y + s * d.z * w);
    let c = o.x * o.x + o.y * o.y - w * w;
    let side = |t: f64| {
        let p = o + d * t;
        Vec3::new(p.x, p.y, s * (1.0 - s * p.z))
    };
    // Candidate intervals of F <= 0, each with the normal at its start.
    let mut pieces: [(f64, f64, bool); 2] = [(f64::NAN, f64::NAN, false); 2];
    let disc = b * b - 4.0 * a * c;
    if a == 0.0 {
        if b == 0.0 {
            if c > 0.0 {
                return None;
            }
            pieces[0] = (f64::NEG_INFINITY, f64::INFINITY, false);
        } else {
            let t = -c / b;
            pieces[0] = if b > 0.0 {
                (f64::NEG_INFINITY, t, false)
            } else {
                (t, f64::INFINITY, true)
            };
        }
    } else if disc <= 0.0 {
        if a > 0.0 {
            return None;
        }
        pieces[0] = (f64::NEG_INFINITY, f64::INFINITY, false);
    } else {
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        let (r0, r1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
        let (t0, t1) = (r0.min(r1), r0.max(r1));
        if a > 0.0 {
            pieces[0] = (t0, t1, true);
        } else {
            pieces[0] = (f64::NEG_INFINITY, t0, false);
            pieces[1] = (t1, f64::INFINITY, true);
        }
    }
    for (p0, p1, starts_on_side) in pieces {
        if p0.is_nan() {
            continue;
        }
        let t_in = p0.max(lo);
        let t_out = p1.min(hi);
        if t_in < t_out {
            let n = if starts_on_side && p0 >= lo {
                side(t_in)
            } else {
                n_lo
            };
            return Some((t_in, t_out, n));
        }
    }
    None
}

/// A solid of the reference: the true curved one or the plane-faced one.
enum Solid<'m> {
    Curved(Canonical),
    Faces(&'m Polyhedron),
}

/// The scene prepared for exact sampling.
pub struct Reference<'m> {
    model: &'m Model,
    solids: Vec<Solid<'m>>,
}

impl<'m> Reference<'m> {
    pub fn new(model: &'m Model) -> Reference<'m> {
        let solids = model
            .polyhedra
            .iter()
            .map(|p| match p.curved.as_deref().and_then(Canonical::new) {
                Some(c) => Solid::Curved(c),
                None => Solid::Faces(p),
            })
            .collect();
        Reference { model, solids }
    }

    fn clip(&self, i: usize, o: Vec3, d: Vec3) -> Option<Hit> {
        let p = &self.model.polyhedra[i];
        // Every solid lies inside its polyhedron's bounding box grown by 10%
        // (facets are inscribed or close to the true surface).
        let grow = (p.max - p.min) * 0.1;
        match &self.solids[i] {
            Solid::Curved(c) if meets_box(p.min - grow, p.max + grow, o, d) => c.clip(o, d),
            Solid::Curved(_) => None,
            Solid::Faces(p) => clip_ray(p, o, d).map(|(t_in, t_out, f)| Hit {
                t_in,
                t_out,
                normal: p.normals[f],
            }),
        }
    }

    fn shadowed(&self, x: Vec3, skip: Option<usize>) -> bool {
        (0..self.solids.len()).any(|i| {
            Some(i) != skip
                && self
                    .clip(i, x, self.model.light)
                    .is_some_and(|h| h.t_out > 0.0)
        })
    }

    /// The exact darkness at frame point `(u, v)`.
    pub fn darkness(&self, view: &View, u: f64, v: f64) -> f64 {
        let eye = view.camera.eye;
        let d = view.ray(u, v);
        let mut best: Option<(f64, usize, Vec3)> = None;
        for i in 0..self.solids.len() {
            if let Some(h) = self.clip(i, eye, d) {
                if h.t_in > 0.0 && best.is_none_or(|(t, _, _)| h.t_in < t) {
                    best = Some((h.t_in, i, h.normal));
                }
            }
        }
        let l = self.model.light;
        if let Some((t, i, n)) = best {
            let Some(n) = n.normalized() else { return 1.0 };
            let cos = n.dot(l).min(1.0);
            if cos <= 0.0 || self.shadowed(eye + d * t, Some(i)) {
                return 1.0;
            }
            return 1.0 - self.model.polyhedra[i].k * cos;
        }
        match self.model.ground {
            Some(g) if eye.z > 0.0 && d.z < 0.0 => {
                let x = eye + d * (-eye.z / d.z);
                if l.z <= 0.0 || self.shadowed(Vec3::new(x.x, x.y, 0.0), None) {
                    1.0
                } else {
                    1.0 - g.k * l.z
                }
            }
            _ => 0.0,
        }
    }

    /// The darkness of each unit cell of a `columns` x `rows` mesh, the mean
    /// of `n` x `n` stratified samples, row after row from the top.
    pub fn darkness_mesh(&self, view: &View, columns: u32, rows: u32, n: u32) -> Vec<f64> {
        let n = n.max(1);
        let mut out = Vec::with_capacity(columns as usize * rows as usize);
        for r in 0..rows {
            for c in 0..columns {
                let mut sum = 0.0;
                for j in 0..n {
                    for i in 0..n {
                        let u = c as f64 + (i as f64 + 0.5) / n as f64;
                        let v = r as f64 + (j as f64 + 0.5) / n as f64;
                        sum += self.darkness(view, u, v);
                    }
                }
                out.push(sum / (n * n) as f64);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn canon(kind: CurvedKind, scale: f64, at: Vec3) -> Canonical {
        Canonical::new(&Curved {
            kind,
            to_world: [
                [scale, 0.0, 0.0, at.x],
                [0.0, scale, 0.0, at.y],
                [0.0, 0.0, scale, at.z],
            ],
        })
        .unwrap()
    }

    #[test]
    fn sphere_entry_and_normal() {
        let s = canon(CurvedKind::Sphere, 2.0, Vec3::new(0.0, 0.0, 2.0));
        let h = s.clip(Vec3::new(-10.0, 0.0, 2.0), Vec3::X).unwrap();
        assert!((h.t_in - 8.0).abs() < 1e-12 && (h.t_out - 12.0).abs() < 1e-12);
        let n = h.normal.normalized().unwrap();
        assert!((n - -Vec3::X).max_abs() < 1e-12);
        assert!(s.clip(Vec3::new(-10.0, 0.0, 4.1), Vec3::X).is_none());
    }

    #[test]
    fn cylinder_sides_and_caps() {
        let c = canon(CurvedKind::Cylinder, 1.0, Vec3::ZERO);
        // Through the side.
        let h = c.clip(Vec3::new(-5.0, 0.0, 0.5), Vec3::X).unwrap();
        assert!((h.t_in - 4.0).abs() < 1e-12 && (h.t_out - 6.0).abs() < 1e-12);
        assert!((h.normal.normalized().unwrap() - -Vec3::X).max_abs() < 1e-12);
        // Down through the top cap.
        let h = c.clip(Vec3::new(0.2, 0.1, 5.0), -Vec3::Z).unwrap();
        assert!((h.t_in - 4.0).abs() < 1e-12 && (h.t_out - 5.0).abs() < 1e-12);
        assert_eq!(h.normal, Vec3::Z);
        // Above the top: misses.
        assert!(c.clip(Vec3::new(-5.0, 0.0, 1.5), Vec3::X).is_none());
    }

    #[test]
    fn cone_side_and_apex_region() {
        let c = canon(CurvedKind::Cone { top: 0.0 }, 1.0, Vec3::ZERO);
        // At height 0.5 the radius is 0.5.
        let h = c.clip(Vec3::new(-5.0, 0.0, 0.5), Vec3::X).unwrap();
        assert!(
            (h.t_in - 4.5).abs() < 1e-12 && (h.t_out - 5.5).abs() < 1e-12,
            "{h:?}"
        );
        let n = h.normal.normalized().unwrap();
        assert!(n.x < 0.0 && n.z > 0.0 && (n.x + n.z).abs() < 1e-12, "{n:?}");
        // A steep ray down the axis enters at the apex region and leaves
        // through the base.
        let h = c.clip(Vec3::new(0.0, 0.0, 3.0), -Vec3::Z).unwrap();
        assert!(
            (h.t_in - 2.0).abs() < 1e-9 && (h.t_out - 3.0).abs() < 1e-12,
            "{h:?}"
        );
        // A truncated cone's top cap.
        let c = canon(CurvedKind::Cone { top: 0.5 }, 1.0, Vec3::ZERO);
        let h = c.clip(Vec3::new(0.1, 0.0, 3.0), -Vec3::Z).unwrap();
        assert_eq!(h.normal, Vec3::Z);
        assert!((h.t_in - 2.0).abs() < 1e-12);
    }
}

#[cfg(test)]
mod resolved_tests {
    use super::*;
    use crate::{parse_str, resolve, Frame, ResolveOptions};
    use std::path::Path;

    /// Resolution records the true solid of each curved primitive: every
    /// facet vertex lies on (inscribed in) it, transforms included.
    #[test]
    fn facet_vertices_lie_on_the_true_solids() {
        let text = "camera { eye 20 -20 10 look_at 0 0 0 }\n\
                    sphere { radius 1.5 detail 16 at 1 2 0 }\n\
                    cylinder { radius 0.7 height 2 detail 12 rotate 30 about z scale 1 2 1 at -4 0 0 }\n\
                    cone { radius 1 height 3 top 0.25 detail 10 at 4 -3 0 }\n";
        let scene = parse_str(text, Path::new("<test>")).unwrap();
        let model = resolve(
            &scene,
            &ResolveOptions {
                frame: Frame::PRINTER,
                tones: 20,
            },
        )
        .unwrap();
        assert_eq!(model.polyhedra.len(), 3);
        for p in &model.polyhedra {
            let c = Canonical::new(p.curved.as_deref().expect("curved recorded")).unwrap();
            for &v in &p.vertices {
                let q = mat_vec(&c.inv, v - c.offset);
                let on = match c.kind {
                    CurvedKind::Sphere => (q.dot(q) - 1.0).abs() < 1e-9,
                    CurvedKind::Cylinder => {
                        ((q.x * q.x + q.y * q.y) - 1.0).abs() < 1e-9
                            && (q.z.abs() < 1e-9 || (q.z - 1.0).abs() < 1e-9)
                    }
                    CurvedKind::Cone { top } => {
                        let r = (q.x * q.x + q.y * q.y).sqrt();
                        (r - (1.0 - (1.0 - top) * q.z)).abs() < 1e-9
                    }
                };
                assert!(
                    on,
                    "{}: vertex {v:?} -> {q:?} not on the {:?}",
                    p.name, c.kind
                );
            }
        }
    }
}
