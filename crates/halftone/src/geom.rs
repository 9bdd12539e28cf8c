//! Small, dependency-free vector types and the exact predicates every
//! combinatorial decision goes through.
//!
//! All predicates here are *exact* on their (floating-point) inputs: they use
//! Shewchuk's adaptive arithmetic from the `robust` crate, so the sign they
//! return is the sign of the true determinant of the given doubles. Computed
//! coordinates (intersections, projections) are for output only; see the
//! crate docs, "Numerical robustness".

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A point or vector in world space (right-handed, z up).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vec3 {
    pub const ZERO: Vec3 = Vec3::new(0.0, 0.0, 0.0);
    pub const X: Vec3 = Vec3::new(1.0, 0.0, 0.0);
    pub const Y: Vec3 = Vec3::new(0.0, 1.0, 0.0);
    pub const Z: Vec3 = Vec3::new(0.0, 0.0, 1.0);

    pub const fn new(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3 { x, y, z }
    }
    pub fn from_array(a: [f64; 3]) -> Vec3 {
        Vec3::new(a[0], a[1], a[2])
    }
    pub fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
    pub fn dot(self, o: Vec3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    pub fn cross(self, o: Vec3) -> Vec3 {
        Vec3::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    pub fn length(self) -> f64 {
        self.dot(self).sqrt()
    }
    /// The unit vector in this direction, or `None` for a zero or
    /// non-finite vector.
    pub fn normalized(self) -> Option<Vec3> {
        let l = self.length();
        if l > 0.0 && l.is_finite() {
            Some(self / l)
        } else {
            None
        }
    }
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
    pub fn min(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x.min(o.x), self.y.min(o.y), self.z.min(o.z))
    }
    pub fn max(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x.max(o.x), self.y.max(o.y), self.z.max(o.z))
    }
    /// Largest absolute coordinate.
    pub fn max_abs(self) -> f64 {
        self.x.abs().max(self.y.abs()).max(self.z.abs())
    }
    pub fn lerp(self, o: Vec3, t: f64) -> Vec3 {
        self + (o - self) * t
    }
}

impl Add for Vec3 {
    type Output = Vec3;
    fn add(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl Sub for Vec3 {
    type Output = Vec3;
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl Mul<f64> for Vec3 {
    type Output = Vec3;
    fn mul(self, s: f64) -> Vec3 {
        Vec3::new(self.x * s, self.y * s, self.z * s)
    }
}
impl Div<f64> for Vec3 {
    type Output = Vec3;
    fn div(self, s: f64) -> Vec3 {
        Vec3::new(self.x / s, self.y / s, self.z / s)
    }
}
impl Neg for Vec3 {
    type Output = Vec3;
    fn neg(self) -> Vec3 {
        Vec3::new(-self.x, -self.y, -self.z)
    }
}

/// A point in frame coordinates: `u` left to right, `v` top to bottom.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Point2 {
    pub u: f64,
    pub v: f64,
}

impl Point2 {
    pub const fn new(u: f64, v: f64) -> Point2 {
        Point2 { u, v }
    }
}

/// A plane `normal . x = offset`, with the normal pointing out of the solid
/// it bounds. The normal has unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub normal: Vec3,
    pub offset: f64,
}

impl Plane {
    /// Signed distance of `p` from the plane, positive outside.
    pub fn distance(&self, p: Vec3) -> f64 {
        self.normal.dot(p) - self.offset
    }
}

/// A line in the frame, `a u + b v + c = 0`. Span endpoints carry the line of
/// the edge that made them, so a device can recover corners that fall
/// between scanlines.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line2 {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl Line2 {
    /// The line through two frame points.
    pub fn through(p: Point2, q: Point2) -> Line2 {
        let a = q.v - p.v;
        let b = p.u - q.u;
        Line2 {
            a,
            b,
            c: -(a * p.u + b * p.v),
        }
    }
    /// `u` where the line crosses the horizontal line at `v`, if it is not
    /// horizontal.
    pub fn u_at(&self, v: f64) -> Option<f64> {
        if self.a == 0.0 {
            None
        } else {
            Some(-(self.b * v + self.c) / self.a)
        }
    }
    /// The intersection point of two lines, if they are not parallel.
    pub fn intersect(&self, o: &Line2) -> Option<Point2> {
        let det = self.a * o.b - self.b * o.a;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let u = (self.b * o.c - self.c * o.b) / det;
        let v = (self.c * o.a - self.a * o.c) / det;
        (u.is_finite() && v.is_finite()).then_some(Point2::new(u, v))
    }
}

/// The sign of an exact predicate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sign {
    Negative,
    Zero,
    Positive,
}

impl Sign {
    /// The sign of `x`; `Zero` for a zero of either sign and for NaN.
    pub(crate) fn of(x: f64) -> Sign {
        if x > 0.0 {
            Sign::Positive
        } else if x < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }
}

fn c3(p: Vec3) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// The smaller of two numbers that are not NaN: one `minsd`, where the
/// standard `f64::min` adds the NaN handling (hot bounding-box loops).
#[inline(always)]
pub(crate) fn min_num(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// The larger of two numbers that are not NaN (see [`min_num`]).
#[inline(always)]
pub(crate) fn max_num(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// `x` clamped to `[lo, hi]` (`lo <= hi`, neither NaN); a NaN `x` stays
/// NaN. `f64::clamp` also checks its bounds, with a panic path.
#[inline(always)]
pub(crate) fn clamp_num(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// Exact orientation of `d` against the plane through `a`, `b`, `c`:
/// `Positive` when `d` lies on the side the normal `(a - b) x (c - b)`
/// points to (for a face stored clockwise from outside: outside the solid),
/// `Zero` when the four points are coplanar.
pub fn side_of_plane(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> Sign {
    // robust::orient3d is positive when d lies on the side from which a, b, c
    // appear clockwise, which is the side (a - b) x (c - b) points to.
    Sign::of(robust::orient3d(c3(a), c3(b), c3(c), c3(d)))
}

/// Exact orientation of three frame points: `Positive` when `a`, `b`, `c`
/// turn clockwise on the page (v grows downward, so this is the
/// counter-clockwise turn of the usual y-up plane).
pub fn orient2d(a: Point2, b: Point2, c: Point2) -> Sign {
    Sign::of(robust::orient2d(
        robust::Coord { x: a.u, y: a.v },
        robust::Coord { x: b.u, y: b.v },
        robust::Coord { x: c.u, y: c.v },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn side_of_plane_outside_is_along_normal() {
        // Clockwise seen from +z: normal (P1-P2)x(P3-P2) is +z.
        let a = Vec3::new(0.0, 1.0, 0.0);
        let b = Vec3::new(1.0, 0.0, 0.0);
        let c = Vec3::new(0.0, -1.0, 0.0);
        let n = (a - b).cross(c - b);
        assert!(n.z > 0.0);
        assert_eq!(
            side_of_plane(a, b, c, Vec3::new(0.0, 0.0, 1.0)),
            Sign::Positive
        );
        assert_eq!(
            side_of_plane(a, b, c, Vec3::new(0.0, 0.0, -1.0)),
            Sign::Negative
        );
        assert_eq!(side_of_plane(a, b, c, Vec3::new(5.0, 3.0, 0.0)), Sign::Zero);
    }

    #[test]
    fn orient2d_on_page() {
        // On the page (v down) a -> b -> c going right then down is clockwise.
        let s = orient2d(
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(1.0, 1.0),
        );
        let t = orient2d(
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(1.0, 0.0),
        );
        assert_ne!(s, t);
        assert_ne!(s, Sign::Zero);
    }

    #[test]
    fn line_through_and_intersect() {
        let l = Line2::through(Point2::new(0.0, 0.0), Point2::new(2.0, 2.0));
        assert_eq!(l.u_at(1.0), Some(1.0));
        let m = Line2::through(Point2::new(0.0, 2.0), Point2::new(2.0, 0.0));
        let p = l.intersect(&m).unwrap();
        assert!((p.u - 1.0).abs() < 1e-12 && (p.v - 1.0).abs() < 1e-12);
    }
}
