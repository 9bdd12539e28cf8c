//! The order of two polyhedra along the rays they share (the paper's
//! Fig. 5): which one a ray meets first, either a ray from the eye (the view
//! pass) or a ray from a surface point towards the light (which of two
//! casters shadows a point).
//!
//! Two disjoint convex polyhedra are met in the same order by every ray
//! that meets both, so the answer is a property of the pair and is cached.
//! It is decided exactly when a plane separates them — an axis-aligned
//! plane between their bounding boxes, or a face plane of one with every
//! vertex of the other on or outside it (exact `side_of_plane` on three of
//! the face's own vertices) — and the side of that plane the eye (or the
//! light direction) is on. Only when no such plane exists (they are
//! separated by an edge–edge plane) are the entry distances along a shared
//! ray compared in floating point, with the relative tolerance
//! [`DEPTH_TOLERANCE`]: below it another shared ray is tried.

use crate::geom::{side_of_plane, Sign, Vec3};
use crate::model::{Face, Polyhedron};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Relative gap below which two entry distances along a ray count as equal
/// and another ray is tried (see the crate docs, "Tolerances").
pub const DEPTH_TOLERANCE: f64 = 1e-9;

/// Where the rays come from.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Source {
    /// Rays from this point (the eye).
    Point(Vec3),
    /// Rays in this direction (towards the light), from anywhere.
    Direction(Vec3),
}

/// Outcome of an exact test.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sep {
    AFirst,
    BFirst,
    /// Separated, but no ray meets both interiors: any answer will do.
    Either,
}

/// A small fast hasher for pairs of indices.
#[derive(Default)]
pub(crate) struct PairHasher(u64);

impl Hasher for PairHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8) ^ b as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0 ^ x)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .rotate_left(29);
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(x as u64);
    }
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }
}

/// A hash map keyed by pairs of indices.
pub(crate) type PairMap<V> = HashMap<(u32, u32), V, BuildHasherDefault<PairHasher>>;

/// Pairwise order with a cache.
#[derive(Default)]
pub(crate) struct Order {
    cache: PairMap<bool>,
}

/// Three vertices spread over a face, for the exact plane predicate.
pub(crate) fn face_triple(p: &Polyhedron, f: &Face) -> [Vec3; 3] {
    let n = f.vertices.len();
    let v = |i: usize| p.vertices[f.vertices[i] as usize];
    [v(0), v(n / 3), v((2 * n) / 3)]
}

#[inline]
fn aabb_test(a: &Polyhedron, b: &Polyhedron, src: Source) -> Option<Sep> {
    let axes = |p: Vec3| [p.x, p.y, p.z];
    let (amin, amax, bmin, bmax) = (axes(a.min), axes(a.max), axes(b.min), axes(b.max));
    // Where the rays come from, axis by axis: a point's coordinate, or a
    // direction's sign as a point below (towards +), above (towards -) or
    // neither (NaN: along the gap, either will do) any separating gap.
    let from = match src {
        Source::Point(e) => axes(e),
        Source::Direction(l) => axes(l).map(|c| match Sign::of(c) {
            Sign::Positive => f64::NEG_INFINITY,
            Sign::Negative => f64::INFINITY,
            Sign::Zero => f64::NAN,
        }),
    };
    let mut either = false;
    for k in 0..3 {
        // (low, high): low's max <= high's min along axis k.
        let (low_first, high_first, lo, hi) = if amax[k] <= bmin[k] {
            (Sep::AFirst, Sep::BFirst, amax[k], bmin[k])
        } else if bmax[k] <= amin[k] {
            (Sep::BFirst, Sep::AFirst, bmax[k], amin[k])
        } else {
            continue;
        };
        let e = from[k];
        if e < lo {
            return Some(low_first);
        } else if e > hi {
            return Some(high_first);
        }
        either = true;
    }
    either.then_some(Sep::Either)
}

/// Some face plane of `a` with every vertex of `b` on or outside it: who
/// comes first along rays from `src`.
fn face_test(a: &Polyhedron, b: &Polyhedron, src: Source) -> Option<Sep> {
    'faces: for (f, plane) in a.faces.iter().zip(a.planes()) {
        // Cheap float filter before the exact predicate.
        let [p, q, r] = face_triple(a, f);
        for &x in &b.vertices {
            let d = plane.distance(x);
            if d < 0.0 && side_of_plane(p, q, r, x) == Sign::Negative {
                continue 'faces;
            }
        }
        return Some(match src {
            Source::Point(e) => match side_of_plane(p, q, r, e) {
                Sign::Negative => Sep::AFirst,
                Sign::Positive => Sep::BFirst,
                Sign::Zero => Sep::Either,
            },
            Source::Direction(l) => match Sign::of(plane.normal.dot(l)) {
                Sign::Positive => Sep::AFirst,
                Sign::Negative => Sep::BFirst,
                Sign::Zero => Sep::Either,
            },
        });
    }
    None
}

/// The entry distance of the ray `o + t d` into `p` (clamped at 0), if the
/// ray meets its interior at some `t > 0`.
pub(crate) fn entry(p: &Polyhedron, o: Vec3, d: Vec3) -> Option<f64> {
    let mut t0 = f64::NEG_INFINITY;
    let mut t1 = f64::INFINITY;
    for f in p.planes() {
        let denom = f.normal.dot(d);
        let dist = f.distance(o);
        if denom == 0.0 {
            if dist > 0.0 {
                return None;
            }
        } else {
            let t = -dist / denom;
            if denom < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 < t1 && t1 > 0.0 && t0.is_finite()).then(|| t0.max(0.0))
}

impl Order {
    /// Whether polyhedron `ia` is met before `ib` along rays from `src`.
    /// `probe(s)` gives a ray `(origin, direction)` that meets both, for
    /// `s` in (0, 1) across their common part (used only when no plane
    /// separates them exactly).
    pub(crate) fn first(
        &mut self,
        polys: &[Polyhedron],
        ia: u32,
        ib: u32,
        src: Source,
        probe: impl Fn(f64) -> (Vec3, Vec3),
    ) -> bool {
        let (a, b) = (&polys[ia as usize], &polys[ib as usize]);
        if let Some(s) = aabb_test(a, b, src) {
            return s != Sep::BFirst;
        }
        let key = (ia.min(ib), ia.max(ib));
        if let Some(&low_first) = self.cache.get(&key) {
            return low_first == (ia < ib);
        }
        let a_first = match face_test(a, b, src) {
            Some(s) => s != Sep::BFirst,
            None => match face_test(b, a, src) {
                Some(s) => s == Sep::BFirst,
                None => ray_test(a, b, &probe),
            },
        };
        self.cache.insert(key, a_first == (ia < ib));
        a_first
    }
}

fn ray_test(a: &Polyhedron, b: &Polyhedron, probe: &impl Fn(f64) -> (Vec3, Vec3)) -> bool {
    for s in [0.5, 0.25, 0.75, 0.1, 0.9] {
        let (o, d) = probe(s);
        match (entry(a, o, d), entry(b, o, d)) {
            (Some(ta), Some(tb)) => {
                let gap = (ta - tb).abs();
                if gap > DEPTH_TOLERANCE * ta.abs().max(tb.abs()) {
                    return ta < tb;
                }
            }
            (Some(_), None) => return true,
            (None, Some(_)) => return false,
            (None, None) => {}
        }
    }
    // No usable ray: compare the bounding-box centres along the last ray.
    let (o, d) = probe(0.5);
    let ca = (a.min + a.max) * 0.5;
    let cb = (b.min + b.max) * 0.5;
    (ca - o).dot(d) <= (cb - o).dot(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(name: &str, min: Vec3, s: f64) -> Polyhedron {
        let v = |x: f64, y: f64, z: f64| min + Vec3::new(x, y, z) * s;
        Polyhedron::new(
            name,
            0.5,
            vec![
                v(0.0, 0.0, 0.0),
                v(1.0, 0.0, 0.0),
                v(1.0, 1.0, 0.0),
                v(0.0, 1.0, 0.0),
                v(0.0, 0.0, 1.0),
                v(1.0, 0.0, 1.0),
                v(1.0, 1.0, 1.0),
                v(0.0, 1.0, 1.0),
            ],
            vec![
                vec![0, 3, 2, 1],
                vec![4, 5, 6, 7],
                vec![0, 1, 5, 4],
                vec![1, 2, 6, 5],
                vec![2, 3, 7, 6],
                vec![3, 0, 4, 7],
            ],
        )
        .unwrap()
    }

    #[test]
    fn box_test_follows_the_direction_sign_on_the_separating_axis() {
        // Separated along x only (a below b), overlapping in y and z.
        let a = cube("a", Vec3::new(0.0, 0.0, 0.0), 1.0);
        let b = cube("b", Vec3::new(2.0, 0.5, 0.5), 1.0);
        let dir = |x: f64, y: f64, z: f64| aabb_test(&a, &b, Source::Direction(Vec3::new(x, y, z)));
        // Towards +x from anywhere: a ray meets a first; towards -x, b.
        assert_eq!(dir(1.0, 0.2, 0.0), Some(Sep::AFirst));
        assert_eq!(dir(-1e-300, 5.0, 5.0), Some(Sep::BFirst));
        // Along the gap (no x component, of either sign, or NaN): either.
        assert_eq!(dir(0.0, 1.0, 0.0), Some(Sep::Either));
        assert_eq!(dir(-0.0, 0.0, 1.0), Some(Sep::Either));
        assert_eq!(dir(f64::NAN, 1.0, 0.0), Some(Sep::Either));
        // From points: below the gap, above it, in it.
        let pt = |x: f64| aabb_test(&a, &b, Source::Point(Vec3::new(x, 9.0, 9.0)));
        assert_eq!(pt(-3.0), Some(Sep::AFirst));
        assert_eq!(pt(7.0), Some(Sep::BFirst));
        assert_eq!(pt(1.5), Some(Sep::Either));
        // Overlapping boxes: no answer from the boxes.
        let c = cube("c", Vec3::new(0.5, 0.5, 0.5), 1.0);
        assert_eq!(aabb_test(&a, &c, Source::Direction(Vec3::X)), None);
    }

    fn tetra(name: &str, pts: [Vec3; 4]) -> Polyhedron {
        Polyhedron::new(
            name,
            0.5,
            pts.to_vec(),
            vec![vec![0, 1, 2], vec![0, 1, 3], vec![1, 2, 3], vec![0, 2, 3]],
        )
        .unwrap()
    }

    #[test]
    fn boxes_in_a_row_from_either_end() {
        let polys = vec![
            cube("a", Vec3::ZERO, 1.0),
            cube("b", Vec3::new(2.0, 0.0, 0.0), 1.0),
        ];
        let probe = |_s: f64| (Vec3::new(-5.0, 0.5, 0.5), Vec3::X);
        let mut o = Order::default();
        let eye = Source::Point(Vec3::new(-5.0, 0.5, 0.5));
        assert!(o.first(&polys, 0, 1, eye, probe));
        assert!(!o.first(&polys, 1, 0, eye, probe));
        let eye = Source::Point(Vec3::new(9.0, 0.5, 0.5));
        assert!(o.first(&polys, 1, 0, eye, probe));
        assert!(!o.first(&polys, 0, 1, Source::Direction(-Vec3::X), probe));
        assert!(o.first(&polys, 0, 1, Source::Direction(Vec3::X), probe));
    }

    #[test]
    fn face_plane_and_edge_edge_separation() {
        // Two tetrahedra whose boxes overlap on every axis, separated by
        // the plane x + y = 2 (a face plane of neither: edge-edge case).
        let a = tetra(
            "a",
            [
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.02, 0.9, -1.0),
                Vec3::new(0.9, 1.02, 1.0),
                Vec3::new(0.0, 0.0, 0.5),
            ],
        );
        let b = tetra(
            "b",
            [
                Vec3::new(1.05, 1.0, -1.0),
                Vec3::new(1.0, 1.05, 1.0),
                Vec3::new(2.0, 2.0, 0.0),
                Vec3::new(2.0, 2.0, 0.3),
            ],
        );
        let polys = vec![a, b];
        let eye = Vec3::new(-3.0, -3.0, 0.2);
        let target = Vec3::new(1.0, 1.0, 0.0);
        let probe = |_s: f64| (eye, target - eye);
        let mut o = Order::default();
        assert!(o.first(&polys, 0, 1, Source::Point(eye), probe));
        let mut o = Order::default();
        assert!(o.first(
            &polys,
            1,
            0,
            Source::Point(Vec3::new(5.0, 5.0, 0.2)),
            |_s| { (Vec3::new(5.0, 5.0, 0.2), target - Vec3::new(5.0, 5.0, 0.2)) }
        ));
    }

    #[test]
    fn touching_boxes_are_ordered_by_their_common_face() {
        let polys = vec![
            cube("a", Vec3::ZERO, 1.0),
            cube("b", Vec3::new(0.0, 0.0, 1.0), 1.0),
        ];
        let mut o = Order::default();
        let probe = |_s: f64| (Vec3::new(0.5, 0.5, 9.0), -Vec3::Z);
        assert!(o.first(&polys, 1, 0, Source::Point(Vec3::new(0.5, 0.5, 9.0)), probe));
        // Rays going down meet the upper box first, rays going up the lower.
        assert!(!o.first(&polys, 0, 1, Source::Direction(-Vec3::Z), probe));
        assert!(o.first(&polys, 0, 1, Source::Direction(Vec3::Z), probe));
    }
}
