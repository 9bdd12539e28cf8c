//! `camera { ... fit }`: the field of view (and the look-at point) chosen
//! so that the subject fills the device frame.
//!
//! # What counts as the subject
//!
//! Every vertex of every polyhedron, both ends of every line in space on
//! a device that draws them (the plotter: frames in millimetres; the line
//! printer does not print them), and, when the ground is on and the light
//! above the horizon (its direction has z > 0), the shadow on the ground
//! of every vertex above it: the vertex moved along the light direction
//! down to z = 0. The shadow a
//! convex polyhedron casts on the ground is the convex hull of those
//! points, a face's figures lie inside the face, and a projected convex
//! polygon lies inside the hull of its projected corners: whatever of the
//! subject the picture shows projects inside the frame when these points
//! do (lines in space cast no shadow).
//!
//! # The method
//!
//! The camera keeps its eye and up vector. A point `d` (relative to the
//! eye) projects to the picture-plane coordinates `x = d.right / d.forward`,
//! `y = d.up / d.forward` (tangents of the angles off the view axis); the
//! frame shows `|x| <= t`, `|y| <= t a` for `t = tan(fov / 2)` (the fov is
//! horizontal) and `a` the frame's physical height over its width
//! ([`crate::view::View`]).
//!
//! 1. **Direction** (when `look_at` is not given): start looking at the
//!    centre of the points' bounding box, then repeatedly turn the view
//!    axis by the mean of the extreme horizontal angles `atan(x)` and the
//!    mean of the extreme vertical angles `atan(y)`. For one axis alone one
//!    turn centres the extremes exactly; together they converge in a few
//!    turns (at most [`MAX_TURNS`], stopping when a turn is below 1e-13
//!    radians; the paper's fixtures take 7, each turn cutting the offset
//!    a hundredfold) to a direction where `max x = -min x` and `max y = -min y`:
//!    the subject's projected bounding box is centred in the frame, so its
//!    margins are equal on opposite sides. With `look_at` given, the
//!    direction is that and the subject may sit off centre.
//! 2. **Field of view**: the smallest that contains every point with the
//!    margin [`MARGIN`] (4 % of the frame's width on the left and on the
//!    right, 4 % of its height at the top and at the bottom):
//!    `t = max(max |x|, max |y| / a) / (1 - 2 MARGIN)`. The axis that sets
//!    `t` is full (the subject spans 92 % of the frame in it); the other
//!    has at least the margin.
//! 3. **Look-at point**: on the view axis, at the depth half-way between
//!    the nearest and the farthest point (it only names the direction).
//!
//! Resolution fits twice when a curved primitive's `detail auto` depends on
//! the camera: first on the corners of the objects' bounding boxes, to
//! choose facet counts, then on the exact vertices of the polyhedra built
//! with them (again if the facet counts change, at most
//! [`super::MAX_FIT_ROUNDS`] times); the camera returned is always the fit
//! of the polyhedra returned.
//!
//! # Failures
//!
//! A point not in front of the eye (behind it, or level with it, as when
//! the eye is among the objects or a grazing light throws shadows behind
//! it), a field of view that would have to exceed [`MAX_FOV_DEG`], an up
//! vector parallel to the chosen direction, or nothing to fit: resolution
//! reports each at the `camera` statement ([`FitFailure`]).

use crate::geom::Vec3;
use crate::model::{Camera, Polyhedron};
use crate::view::Frame;

/// The margin on each side of the frame, as a fraction of the frame's
/// width (left, right) and height (top, bottom): 4 %.
pub const MARGIN: f64 = 0.04;
/// The widest field of view a fit may choose, degrees (a camera's must be
/// under 180; a 1000 x 20 mm plotter strip needs about 171 for fig7d).
pub const MAX_FOV_DEG: f64 = 179.0;
/// The narrowest field of view a fit chooses (for a subject that projects
/// to a point), degrees.
pub const MIN_FOV_DEG: f64 = 1e-3;
/// The most turns of the view axis while centring.
pub const MAX_TURNS: usize = 100;

/// What a subject point is, for messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// A vertex of polyhedron i (during the first fit of
    /// [`super::resolve`], a corner of its bounding box).
    Object(usize),
    /// The ground shadow of a vertex of polyhedron i.
    Shadow(usize),
    /// An end of line in space i.
    Line(usize),
}

/// Why a fit failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FitFailure {
    /// No objects and no lines in space.
    Empty,
    /// The up vector is parallel to the direction the fit chose.
    UpParallel,
    /// This subject point is not in front of the eye.
    Behind(Part),
    /// The field of view needed, degrees, is over [`MAX_FOV_DEG`].
    TooWide(f64),
}

/// Calls `f` with each of the subject's points (see the module docs) and
/// what it is.
pub type Points<'a> = &'a dyn Fn(&mut dyn FnMut(Vec3, Part));

/// Calls `f` with `p`, a point of `part`, and, when `light` is given
/// (ground on, light above the horizon) and `p` is above the ground, with
/// its ground shadow.
pub fn with_shadow(p: Vec3, part: usize, light: Option<Vec3>, f: &mut dyn FnMut(Vec3, Part)) {
    f(p, Part::Object(part));
    if let Some(l) = light.filter(|_| p.z > 0.0) {
        f(ground_shadow(p, l), Part::Shadow(part));
    }
}

/// The light direction when it casts shadows on the ground: the ground
/// on and the light above the horizon.
pub fn shadow_light(ground: bool, light: Vec3) -> Option<Vec3> {
    (ground && light.z > 0.0).then_some(light)
}

/// The subject of resolved polyhedra and lines (see the module docs), for
/// [`fit`].
pub fn subject(
    polyhedra: &[Polyhedron],
    lines: &[[Vec3; 2]],
    light: Option<Vec3>,
    f: &mut dyn FnMut(Vec3, Part),
) {
    for (i, p) in polyhedra.iter().enumerate() {
        for &v in &p.vertices {
            with_shadow(v, i, light, f);
        }
    }
    for (i, l) in lines.iter().enumerate() {
        for &p in l {
            f(p, Part::Line(i));
        }
    }
}

/// Where `p` (above the ground) casts its shadow on the ground z = 0 under
/// a light towards `light` (z > 0).
pub fn ground_shadow(p: Vec3, light: Vec3) -> Vec3 {
    let t = p.z / light.z;
    Vec3::new(p.x - light.x * t, p.y - light.y * t, 0.0)
}

/// The camera's basis as [`crate::view::View::new`] builds it.
struct Basis {
    forward: Vec3,
    right: Vec3,
    up: Vec3,
}

impl Basis {
    fn new(forward: Vec3, up: Vec3) -> Option<Basis> {
        let right = forward.cross(up).normalized()?;
        Some(Basis {
            forward,
            right,
            up: right.cross(forward),
        })
    }

    /// The mean of the extreme horizontal angles and of the extreme
    /// vertical angles of the points seen from `eye`, radians.
    ///
    /// In front of the eye an angle grows with its tangent, so a point
    /// whose tangent is well inside the extremes' (by [`SKIP_MARGIN`] of
    /// them) cannot be an extreme and its `atan2` is not taken: the same
    /// extremes, bit for bit, at a fraction of the cost (`atan2` was a
    /// fifth of loading a small scene).
    fn angular_centre(&self, eye: Vec3, points: Points) -> (f64, f64) {
        let mut h = Extremes::new();
        let mut v = Extremes::new();
        points(&mut |p, _| {
            let d = p - eye;
            let w = d.dot(self.forward);
            h.add(d.dot(self.right), w);
            v.add(d.dot(self.up), w);
        });
        ((h.lo + h.hi) / 2.0, (v.lo + v.hi) / 2.0)
    }
}

/// How far inside the extremes' tangents (relative to `1 + |tan|`) a
/// point's tangent must be for [`Basis::angular_centre`] to skip its
/// angle: far above the rounding of a tangent (1e-16 of it) and of
/// `atan2` (under an ulp), so a skipped point's angle is surely inside.
const SKIP_MARGIN: f64 = 1e-9;

/// The least and greatest of the angles `atan2(x, w)` added, with the
/// tangents `x / w` (for `w > 0`) of those extremes.
struct Extremes {
    lo: f64,
    hi: f64,
    tan_lo: f64,
    tan_hi: f64,
}

impl Extremes {
    fn new() -> Extremes {
        Extremes {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            tan_lo: f64::NAN,
            tan_hi: f64::NAN,
        }
    }

    fn add(&mut self, x: f64, w: f64) {
        // The tangent, in front of the eye; NaN behind it. A NaN tangent
        // (this point's, or an extreme's: none yet, or behind) is never
        // inside.
        let t = if w > 0.0 { x / w } else { f64::NAN };
        let inside = |e: f64, toward: f64| (e - t) * toward > SKIP_MARGIN * (1.0 + e.abs());
        if inside(self.tan_hi, 1.0) && inside(self.tan_lo, -1.0) {
            return;
        }
        let a = x.atan2(w);
        if a < self.lo {
            self.lo = a;
            self.tan_lo = t;
        }
        if a > self.hi {
            self.hi = a;
            self.tan_hi = t;
        }
    }
}

/// Up to this many subject points, [`fit`] keeps them (40 bytes each)
/// for its turns instead of having them made again for each.
const KEEP_POINTS: usize = 1 << 16;

/// The camera at `eye` (up `up`, not zero) that fits `points` in `frame`
/// as the module docs say, looking towards `look_at` when given.
pub fn fit(
    eye: Vec3,
    look_at: Option<Vec3>,
    up: Vec3,
    frame: &Frame,
    points: Points,
) -> Result<Camera, FitFailure> {
    let mut bounds: Option<(Vec3, Vec3)> = None;
    // The points are gone over once a turn and once more: kept, when
    // there are not too many, rather than made again each time (the
    // subject transforms corners and casts shadows for each).
    let mut kept: Vec<(Vec3, Part)> = Vec::new();
    let mut keep = true;
    points(&mut |p, part| {
        bounds = Some(bounds.map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))));
        if keep && kept.len() < KEEP_POINTS {
            kept.push((p, part));
        } else if keep {
            keep = false;
            kept = Vec::new();
        }
    });
    let replay = |f: &mut dyn FnMut(Vec3, Part)| {
        for &(p, part) in &kept {
            f(p, part);
        }
    };
    let points: Points = if keep { &replay } else { points };
    let Some((lo, hi)) = bounds else {
        return Err(FitFailure::Empty);
    };
    let aspect = (frame.height * frame.unit_height_mm) / (frame.width * frame.unit_width_mm);
    let start = look_at.unwrap_or((lo + hi) / 2.0);
    let Some(mut forward) = (start - eye).normalized() else {
        let mut first = None;
        points(&mut |_, part| {
            first = first.or(Some(part));
        });
        return Err(FitFailure::Behind(first.unwrap_or(Part::Object(0))));
    };
    if look_at.is_none() {
        for _ in 0..MAX_TURNS {
            let b = Basis::new(forward, up).ok_or(FitFailure::UpParallel)?;
            let (h, v) = b.angular_centre(eye, points);
            if h.abs() < 1e-13 && v.abs() < 1e-13 {
                break;
            }
            let turn = |a: f64| a.clamp(-1.0, 1.0).tan();
            let Some(f) = (forward + b.right * turn(h) + b.up * turn(v)).normalized() else {
                break;
            };
            forward = f;
        }
    }
    let b = Basis::new(forward, up).ok_or(FitFailure::UpParallel)?;
    let (mut x, mut y) = (0.0f64, 0.0f64);
    let (mut near, mut far) = (f64::INFINITY, 0.0f64);
    let mut behind = None;
    points(&mut |p, part| {
        let d = p - eye;
        let w = d.dot(b.forward);
        if !(w > 1e-9 * d.length() && w.is_finite()) {
            behind = behind.or(Some(part));
            return;
        }
        x = x.max((d.dot(b.right) / w).abs());
        y = y.max((d.dot(b.up) / w).abs());
        near = near.min(w);
        far = far.max(w);
    });
    if let Some(part) = behind {
        return Err(FitFailure::Behind(part));
    }
    let half = x.max(y / aspect) / (1.0 - 2.0 * MARGIN);
    let fov_deg = (2.0 * half.atan()).to_degrees().max(MIN_FOV_DEG);
    // (NaN, from an infinite extent, is too wide too.)
    if fov_deg.is_nan() || fov_deg > MAX_FOV_DEG {
        return Err(FitFailure::TooWide(fov_deg));
    }
    Ok(Camera {
        eye,
        target: eye + forward * ((near + far) / 2.0),
        up,
        fov_deg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::resolve::tests::Xorshift as Rng;
    use crate::view::View;

    /// The points as a subject.
    fn each(points: &[Vec3]) -> impl Fn(&mut dyn FnMut(Vec3, Part)) + '_ {
        move |f| {
            for &p in points {
                f(p, Part::Line(0));
            }
        }
    }

    fn frames() -> [Frame; 4] {
        [
            Frame::PRINTER,
            Frame::printer(135, 180, 10.0, 8.0),
            Frame::PLOTTER,
            Frame::plotter(100.0, 100.0),
        ]
    }

    /// Every point inside the frame with the margin (to rounding), and, when
    /// `centred`, one axis full: its extremes at the margin on both sides.
    fn check(cam: &Camera, frame: Frame, points: &[Vec3], centred: bool) {
        let view = View::new(cam, frame);
        let (mut lo, mut hi) = ((f64::INFINITY, f64::INFINITY), (0.0f64, 0.0f64));
        for &p in points {
            let q = view.project(p).expect("in front of the eye");
            lo = (lo.0.min(q.u), lo.1.min(q.v));
            hi = (hi.0.max(q.u), hi.1.max(q.v));
        }
        let (w, h) = (frame.width, frame.height);
        let eps = 1e-7;
        assert!(lo.0 >= MARGIN * w * (1.0 - eps), "{lo:?} {hi:?} {frame:?}");
        assert!(lo.1 >= MARGIN * h * (1.0 - eps), "{lo:?} {hi:?} {frame:?}");
        assert!(hi.0 <= w - MARGIN * w * (1.0 - eps), "{lo:?} {hi:?}");
        assert!(hi.1 <= h - MARGIN * h * (1.0 - eps), "{lo:?} {hi:?}");
        // The axis that sets the field of view is full: one extreme at the
        // margin, and, when centred, both.
        let full = |l: f64, h: f64, size: f64| {
            let m = MARGIN * size;
            let at = |a: f64| (a - m).abs() <= 1e-6 * size;
            if centred {
                at(l) && at(size - h)
            } else {
                at(l) || at(size - h)
            }
        };
        assert!(
            full(lo.0, hi.0, w) || full(lo.1, hi.1, h),
            "no axis full: {lo:?} {hi:?} {frame:?}"
        );
    }

    #[test]
    fn random_subjects_fill_the_frame_and_stay_inside() {
        let mut rng = Rng(0x05ee_df17_u64);
        for round in 0..400 {
            let n = 2 + (rng.unit() * 40.0) as usize;
            let spread = rng.range(0.5, 8.0);
            let points: Vec<Vec3> = (0..n)
                .map(|_| {
                    Vec3::new(
                        rng.range(-spread, spread),
                        rng.range(-spread, spread),
                        rng.range(0.0, spread),
                    )
                })
                .collect();
            // An eye well outside the points, from any side, above or below.
            let az = rng.range(0.0, std::f64::consts::TAU);
            let el = rng.range(-0.6, 1.2);
            let dist = spread * rng.range(3.0, 12.0);
            let eye = Vec3::new(
                dist * el.cos() * az.cos(),
                dist * el.cos() * az.sin(),
                dist * el.sin(),
            );
            for frame in frames() {
                let cam = fit(eye, None, Vec3::Z, &frame, &each(&points))
                    .unwrap_or_else(|e| panic!("round {round}: {e:?}"));
                check(&cam, frame, &points, true);
                // With the look-at point given: inside, one side full.
                let look = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.5);
                let cam = fit(eye, Some(look), Vec3::Z, &frame, &each(&points))
                    .unwrap_or_else(|e| panic!("round {round}: {e:?}"));
                assert_eq!(cam.eye, eye);
                let dir = (cam.target - eye).normalized().unwrap();
                assert!((dir - (look - eye).normalized().unwrap()).max_abs() < 1e-12);
                check(&cam, frame, &points, false);
            }
        }
    }

    /// The angular centre with the skipped `atan2`s is the one with all
    /// of them, bit for bit: random points around and behind the eye,
    /// some with equal or near-equal tangents.
    #[test]
    fn skipping_angles_inside_the_extremes_changes_nothing() {
        let mut rng = Rng(0x0a7a_2e55);
        let b = Basis::new(Vec3::new(0.3, 1.0, -0.2).normalized().unwrap(), Vec3::Z).unwrap();
        for _ in 0..2000 {
            let n = 1 + (rng.unit() * 60.0) as usize;
            let behind = rng.unit() < 0.2;
            let mut points: Vec<Vec3> = (0..n)
                .map(|_| {
                    let w = if behind {
                        rng.range(-2.0, 5.0)
                    } else {
                        rng.range(0.1, 5.0)
                    };
                    b.forward * w + b.right * rng.range(-3.0, 3.0) + b.up * rng.range(-3.0, 3.0)
                })
                .collect();
            // Repeats and points a rounding away from another one.
            for i in 0..n / 4 {
                let p = points[i];
                points.push(p * (1.0 + 1e-15 * rng.range(-1.0, 1.0)));
                points.push(p);
            }
            let got = b.angular_centre(Vec3::ZERO, &each(&points));
            let (mut h, mut v) = (
                (f64::INFINITY, f64::NEG_INFINITY),
                (f64::INFINITY, f64::NEG_INFINITY),
            );
            for &p in &points {
                let w = p.dot(b.forward);
                let (a, c) = (p.dot(b.right).atan2(w), p.dot(b.up).atan2(w));
                h = (h.0.min(a), h.1.max(a));
                v = (v.0.min(c), v.1.max(c));
            }
            let want = ((h.0 + h.1) / 2.0, (v.0 + v.1) / 2.0);
            assert_eq!(got.0.to_bits(), want.0.to_bits());
            assert_eq!(got.1.to_bits(), want.1.to_bits());
        }
    }

    #[test]
    fn failures() {
        let pts = [Vec3::new(1.0, 0.0, 0.0), Vec3::new(-1.0, 0.0, 0.0)];
        let f = Frame::PRINTER;
        // The eye between the points: one is behind whichever way it looks.
        assert!(matches!(
            fit(Vec3::ZERO, None, Vec3::Z, &f, &each(&pts)),
            Err(FitFailure::Behind(_))
        ));
        assert_eq!(
            fit(Vec3::new(0.0, -5.0, 0.0), None, Vec3::Z, &f, &each(&[])),
            Err(FitFailure::Empty)
        );
        // Looking straight down with up +z.
        assert_eq!(
            fit(
                Vec3::new(0.0, 0.0, 9.0),
                None,
                Vec3::Z,
                &f,
                &each(&[Vec3::ZERO])
            ),
            Err(FitFailure::UpParallel)
        );
        // Nearly around the eye: wider than the widest field of view.
        let wide = [Vec3::new(10.0, 0.05, 0.0), Vec3::new(-10.0, 0.05, 0.0)];
        assert!(matches!(
            fit(Vec3::ZERO, None, Vec3::Z, &f, &each(&wide)),
            Err(FitFailure::TooWide(_))
        ));
        // One point: the narrowest field of view, looking at it.
        let c = fit(
            Vec3::new(0.0, -5.0, 0.0),
            None,
            Vec3::Z,
            &f,
            &each(&[Vec3::ZERO]),
        )
        .unwrap();
        assert_eq!(c.fov_deg, MIN_FOV_DEG);
        assert!((c.target - Vec3::ZERO).max_abs() < 1e-12);
    }

    #[test]
    fn shadows_are_on_the_ground_along_the_light() {
        let l = Vec3::new(-1.0, -2.0, 2.0);
        let p = Vec3::new(1.0, 1.0, 3.0);
        let s = ground_shadow(p, l);
        assert_eq!(s.z, 0.0);
        assert!((p - s).cross(l).max_abs() < 1e-12);
    }
}
