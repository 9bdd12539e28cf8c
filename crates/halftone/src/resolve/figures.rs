//! Figures on faces: from `figure FACE { .. }` in an object's own frame to
//! [`Figure`]s in world coordinates, clipped to their face.
//!
//! # The face and its frame
//!
//! The face is found by name on the primitive's mesh ([`face_choice`]:
//! the face order of `primitives.rs`, or a `polyhedron`'s own `faces`
//! list), or by `facing X Y Z`: the face whose outward normal in the
//! object's own frame makes the smallest angle with the direction (two
//! faces within 1e-9 of each other in cosine are an error). Only the caps
//! of cylinders and cones are faces of curved primitives: every other facet
//! moves and changes with `detail`.
//!
//! The face's 2-D frame, in the object's own frame and units (so that the
//! figure scales, turns and moves with the object):
//!
//! - `V` is up the face: the direction of +z within the face's plane; on a
//!   horizontal face (outward normal within 1e-9 of ±z) +y on a face
//!   looking up, -y on a face looking down.
//! - `U` is to the right seen from outside: `U = V x N`, so that
//!   `U x V = N`, the outward normal.
//! - The origin is the lower left corner of the face's bounding rectangle
//!   in (U, V) (for the caps of cylinders and cones, of the true circle, so
//!   that the frame does not move with `detail`): the face lies in
//!   `[0, width] x [0, height]`.
//!
//! # Clipping
//!
//! Each polyline and polygon is clipped to the convex face polygon in the
//! face's frame (Cyrus–Beck; a point up to 1e-9 of the face's size outside
//! counts as on it). What is cut is reported as a [`Warning`] at the
//! element, one per element for all its copies. A polygon cut open becomes
//! polylines; one that loses nothing stays closed.

use crate::error::{Error, ErrorKind, Num, Result, Warning};
use crate::geom::{Point2, Vec3};
use crate::model::{Figure, Polyhedron};
use crate::scene::{FaceName, FaceRef, FigureElement, FigureSpec, Location, Object, Shape};

use super::expand::Leaf;
use super::primitives::{self, Facets};

/// The most figure points a scene may expand to (every point of every
/// polyline and polygon of every copy, before clipping).
pub const MAX_FIGURE_POINTS: u64 = 4_000_000;

/// How a face was named, resolved against the shape: a face index, or a
/// direction to choose by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Choice {
    Index(usize),
    Facing(Vec3),
}

/// The faces a shape offers to figures, for messages.
fn offered(shape: &Shape) -> String {
    match shape {
        Shape::Box { .. } => "+x, -x, +y, -y, top, bottom or facing X Y Z".into(),
        Shape::Wedge { .. } => "-x, +y, -y, slope, bottom or facing X Y Z".into(),
        Shape::Tetrahedron { .. } => "bottom, side 0 to 2 or facing X Y Z".into(),
        Shape::Prism { sides, .. } => {
            format!("top, bottom, side 0 to {} or facing X Y Z", sides - 1)
        }
        Shape::Pyramid { sides, .. } => format!("bottom, side 0 to {} or facing X Y Z", sides - 1),
        Shape::Frustum {
            sides, bottom, top, ..
        } => {
            let caps = match (*bottom > 0.0, *top > 0.0) {
                (true, true) => "top, bottom, ",
                (true, false) => "bottom, ",
                _ => "top, ",
            };
            format!("{caps}side 0 to {} or facing X Y Z", sides - 1)
        }
        Shape::Cylinder { .. } => "top, bottom".into(),
        Shape::Cone { top, .. } if *top > 0.0 => "top, bottom".into(),
        Shape::Cone { .. } => "bottom".into(),
        Shape::Polyhedron { faces, .. } => format!(
            "face 0 to {} or facing X Y Z",
            faces.len().saturating_sub(1)
        ),
        _ => "facing X Y Z".into(),
    }
}

/// The face `face` names on `shape`, or why it names none. The face
/// indices are those of the shape's mesh (`primitives::mesh`), which
/// [`Polyhedron::new`] keeps.
pub fn face_choice(shape: &Shape, face: &FaceRef) -> std::result::Result<Choice, String> {
    use Choice::Index;
    use FaceName as N;
    let kw = shape.keyword();
    let none = || {
        Err(format!(
            "a {kw} has no face `{face}` (its faces for figures: {})",
            offered(shape)
        ))
    };
    let side = |n: u32, sides: u32, first: usize| {
        if n < sides {
            Ok(Index(first + n as usize))
        } else {
            Err(format!(
                "a {kw} of {sides} sides has sides 0 to {}, not {n}",
                sides - 1
            ))
        }
    };
    match (shape, face) {
        (Shape::Sphere { .. }, _) => Err(
            "a sphere has no faces for figures: all its facets depend on `detail` (their number, place and size change with it)".into(),
        ),
        (Shape::Cylinder { .. } | Shape::Cone { .. }, FaceRef::Named(N::Bottom)) => Ok(Index(0)),
        (Shape::Cylinder { .. }, FaceRef::Named(N::Top)) => Ok(Index(1)),
        (Shape::Cone { top, .. }, FaceRef::Named(N::Top)) if *top > 0.0 => Ok(Index(1)),
        (Shape::Cone { .. }, FaceRef::Named(N::Top)) => {
            Err("this cone comes to a point: it has no `top` face".into())
        }
        (Shape::Cylinder { .. } | Shape::Cone { .. }, _) => Err(format!(
            "only the `top` and `bottom` of a {kw} are faces for figures: its other facets depend on `detail` (their number, place and size change with it), so `{face}` is not the same face at every detail"
        )),
        (Shape::Group { .. } | Shape::Use { .. } | Shape::Repeat { .. } | Shape::Grid { .. }, _) => {
            Err(format!("a {kw} has no faces of its own"))
        }
        (_, FaceRef::Facing(d)) => Ok(Choice::Facing(*d)),
        (Shape::Box { .. }, FaceRef::Named(n)) => match n {
            N::Bottom => Ok(Index(0)),
            N::Top => Ok(Index(1)),
            N::MinusY => Ok(Index(2)),
            N::PlusX => Ok(Index(3)),
            N::PlusY => Ok(Index(4)),
            N::MinusX => Ok(Index(5)),
            N::Slope => none(),
        },
        (Shape::Wedge { .. }, FaceRef::Named(n)) => match n {
            N::Bottom => Ok(Index(0)),
            N::MinusX => Ok(Index(1)),
            N::Slope | N::Top => Ok(Index(2)),
            N::MinusY => Ok(Index(3)),
            N::PlusY => Ok(Index(4)),
            N::PlusX => Err(
                "a wedge has no face `+x`: its slope comes down to the edge at +x (name the slope `slope`)".into(),
            ),
        },
        (Shape::Tetrahedron { .. }, FaceRef::Named(N::Bottom)) => Ok(Index(0)),
        (Shape::Tetrahedron { .. }, FaceRef::Side(n)) => side(*n, 3, 1),
        (Shape::Prism { .. }, FaceRef::Named(N::Bottom)) => Ok(Index(0)),
        (Shape::Prism { .. }, FaceRef::Named(N::Top)) => Ok(Index(1)),
        (Shape::Prism { sides, .. }, FaceRef::Side(n)) => side(*n, *sides, 2),
        (Shape::Pyramid { .. }, FaceRef::Named(N::Bottom)) => Ok(Index(0)),
        (Shape::Pyramid { .. }, FaceRef::Named(N::Top)) => {
            Err("a pyramid comes to a point: it has no `top` face".into())
        }
        (Shape::Pyramid { sides, .. }, FaceRef::Side(n)) => side(*n, *sides, 1),
        (
            Shape::Frustum {
                sides, bottom, top, ..
            },
            f,
        ) => {
            let (b, t) = (*bottom > 0.0, *top > 0.0);
            match f {
                FaceRef::Named(N::Bottom) if b => Ok(Index(0)),
                FaceRef::Named(N::Top) if t => Ok(Index(usize::from(b))),
                FaceRef::Named(N::Top) => {
                    Err("this frustum comes to a point at the top: it has no `top` face".into())
                }
                FaceRef::Named(N::Bottom) => {
                    Err("this frustum comes to a point at the bottom: it has no `bottom` face".into())
                }
                FaceRef::Side(n) => side(*n, *sides, if b && t { 2 } else { 1 }),
                _ => none(),
            }
        }
        (Shape::Polyhedron { faces, .. }, FaceRef::Index(n)) => {
            if (*n as usize) < faces.len() {
                Ok(Index(*n as usize))
            } else {
                Err(format!(
                    "this polyhedron has faces 0 to {}, not {n}",
                    faces.len().saturating_sub(1)
                ))
            }
        }
        (_, FaceRef::Index(_)) => Err(format!(
            "`face N` names a face of a `polyhedron`; a {kw}'s faces for figures are {}",
            offered(shape)
        )),
        _ => none(),
    }
}

/// Checks that `face` names a face of `shape` (the parser's check, made
/// when the object has been read); the message says why not.
pub fn check_face(shape: &Shape, face: &FaceRef) -> std::result::Result<(), String> {
    face_choice(shape, face).map(|_| ())
}

/// The points of a figure's elements, copies counted (saturating).
fn element_points(elements: &[FigureElement]) -> u64 {
    elements.iter().fold(0u64, |total, e| {
        total.saturating_add(match e {
            FigureElement::Path { points, .. } => points.len() as u64,
            FigureElement::Repeat { counts, body, .. } => counts
                .iter()
                .fold(element_points(body), |n, &c| n.saturating_mul(c)),
        })
    })
}

/// The figure points of one copy of `obj`, copies counted (saturating).
pub fn object_points(obj: &Object) -> u64 {
    obj.figures
        .iter()
        .fold(0u64, |n, f| n.saturating_add(element_points(&f.elements)))
}

/// Refuses a scene whose leaves' figures expand to more than
/// [`MAX_FIGURE_POINTS`] points, at the figure where the count is crossed.
pub fn check_limit(leaves: &[Leaf<'_>]) -> Result<()> {
    let mut total: u64 = 0;
    for leaf in leaves {
        for f in &leaf.object.figures {
            total = total.saturating_add(element_points(&f.elements));
            if total > MAX_FIGURE_POINTS {
                return Err(Error::new(
                    ErrorKind::TooLarge,
                    format!(
                        "the scene's figures expand to more than {MAX_FIGURE_POINTS} points (reached at this figure, with every copy counted)"
                    ),
                )
                .object(&*leaf.name)
                .at(f.at.clone()));
            }
        }
    }
    Ok(())
}

/// A face's 2-D frame in the object's own frame (see the module docs).
struct FaceFrame {
    /// The object-frame point of face coordinates (0, 0).
    origin: Vec3,
    u: Vec3,
    v: Vec3,
    /// The face polygon's sides in face coordinates, counter-clockwise:
    /// each one's start, direction and length (from vertex `i` to
    /// `i + 1`; none of length 0), computed once for every segment
    /// clipped to them.
    sides: Vec<(Point2, f64, f64, f64)>,
    /// The face's extent in face coordinates (width, height).
    extent: (f64, f64),
    /// Points this far outside the polygon count as on it.
    tolerance: f64,
}

impl FaceFrame {
    /// The frame of the face with these object-frame vertices and outward
    /// unit normal; `circle` is the radius of the true circle a curved
    /// primitive's cap stands for (centred on the z axis).
    fn new(points: &[Vec3], normal: Vec3, circle: Option<f64>) -> FaceFrame {
        let n = normal;
        let (u, v) = if n.x.hypot(n.y) <= 1e-9 * n.length() {
            (Vec3::X, if n.z > 0.0 { Vec3::Y } else { -Vec3::Y })
        } else {
            let up = (Vec3::Z - n * n.z).normalized().unwrap_or(Vec3::Z);
            (up.cross(n), up)
        };
        let offset = points.iter().map(|&p| p.dot(n)).sum::<f64>() / points.len().max(1) as f64;
        let raw: Vec<Point2> = points
            .iter()
            .map(|&p| Point2::new(p.dot(u), p.dot(v)))
            .collect();
        let (mut lo, mut hi) = (
            Point2::new(f64::MAX, f64::MAX),
            Point2::new(f64::MIN, f64::MIN),
        );
        for p in &raw {
            lo = Point2::new(lo.u.min(p.u), lo.v.min(p.v));
            hi = Point2::new(hi.u.max(p.u), hi.v.max(p.v));
        }
        if let Some(r) = circle {
            // The circle about the axis: the same in every cap's frame.
            let c = Point2::new(Vec3::ZERO.dot(u), Vec3::ZERO.dot(v));
            lo = Point2::new(c.u - r, c.v - r);
            hi = Point2::new(c.u + r, c.v + r);
        }
        let mut polygon: Vec<Point2> = raw
            .iter()
            .map(|p| Point2::new(p.u - lo.u, p.v - lo.v))
            .collect();
        let area: f64 = (0..polygon.len())
            .map(|i| {
                let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
                a.u * b.v - b.u * a.v
            })
            .sum();
        if area < 0.0 {
            polygon.reverse();
        }
        let extent = (hi.u - lo.u, hi.v - lo.v);
        let count = polygon.len();
        let sides = (0..count)
            .filter_map(|i| {
                let (q0, q1) = (polygon[i], polygon[(i + 1) % count]);
                let (eu, ev) = (q1.u - q0.u, q1.v - q0.v);
                let len = eu.hypot(ev);
                (len != 0.0).then_some((q0, eu, ev, len))
            })
            .collect();
        FaceFrame {
            origin: u * lo.u + v * lo.v + n * offset,
            u,
            v,
            sides,
            extent,
            tolerance: 1e-9 * extent.0.max(extent.1),
        }
    }

    /// The object-frame point at face coordinates `p`.
    fn local(&self, p: Point2) -> Vec3 {
        self.origin + self.u * p.u + self.v * p.v
    }

    /// Whether `p` is on the face polygon, within the tolerance (the test
    /// [`FaceFrame::clip`] makes of a segment's ends).
    fn holds(&self, p: Point2) -> bool {
        self.sides.iter().all(|side| {
            let f = inside(side, p);
            f.is_finite() && f >= -self.tolerance
        })
    }

    /// The part `[t0, t1]` of the segment `a b` inside the face polygon,
    /// if any (Cyrus–Beck, with the frame's tolerance).
    fn clip(&self, a: Point2, b: Point2) -> Option<(f64, f64)> {
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for side in &self.sides {
            // An end within the tolerance outside a side's line counts as
            // on the line, and a cut is made at the line itself.
            let (fa, fb) = (inside(side, a), inside(side, b));
            if !(fa.is_finite() && fb.is_finite()) {
                return None;
            }
            let tol = self.tolerance;
            if fa < -tol && fb < -tol {
                return None;
            }
            if fa < -tol {
                t0 = t0.max(fa / (fa - fb));
            } else if fb < -tol {
                t1 = t1.min(fa / (fa - fb));
            }
        }
        (t0 < t1 || (t0 == t1 && a == b)).then_some((t0, t1))
    }
}

/// How far `p` is inside a face side's line (the polygon is on its
/// left): `(start, du, dv, length)` as [`FaceFrame`] keeps it.
fn inside(&(q0, eu, ev, len): &(Point2, f64, f64, f64), p: Point2) -> f64 {
    (eu * (p.v - q0.v) - ev * (p.u - q0.u)) / len
}

/// The outward unit normal of a convex face of a solid whose vertices
/// average to `centre` (Newell's normal, turned out).
fn outward(points: &[Vec3], centre: Vec3) -> Option<Vec3> {
    let mut n = Vec3::ZERO;
    let mut c = Vec3::ZERO;
    for (a, &p) in points.iter().enumerate() {
        let q = points[(a + 1) % points.len()];
        n = n + Vec3::new(
            (p.y - q.y) * (p.z + q.z),
            (p.z - q.z) * (p.x + q.x),
            (p.x - q.x) * (p.y + q.y),
        );
        c = c + p;
    }
    let c = c / points.len().max(1) as f64;
    let n = n.normalized()?;
    Some(if n.dot(c - centre) < 0.0 { -n } else { n })
}

/// One element path, expanded: its points in face coordinates, closed or
/// not, and where it was written.
struct Path<'a> {
    points: Vec<Point2>,
    closed: bool,
    at: &'a Location,
}

/// The paths of `elements`, each copy of a `repeat` or `grid` moved by its
/// offset (the count was checked by [`check_limit`]).
fn expand<'a>(elements: &'a [FigureElement], offset: Point2, out: &mut Vec<Path<'a>>) {
    for e in elements {
        match e {
            FigureElement::Path { points, closed, at } => out.push(Path {
                points: points
                    .iter()
                    .map(|p| Point2::new(p.u + offset.u, p.v + offset.v))
                    .collect(),
                closed: *closed,
                at,
            }),
            FigureElement::Repeat {
                counts,
                steps,
                body,
                ..
            } => {
                let total: u64 = counts.iter().product();
                let mut idx = vec![0u64; counts.len()];
                for _ in 0..total {
                    let mut o = offset;
                    for (&i, s) in idx.iter().zip(steps) {
                        o = Point2::new(o.u + s.u * i as f64, o.v + s.v * i as f64);
                    }
                    expand(body, o, out);
                    for a in (0..idx.len()).rev() {
                        idx[a] += 1;
                        if idx[a] < counts[a] {
                            break;
                        }
                        idx[a] = 0;
                    }
                }
            }
        }
    }
}

/// What clipping did to one path.
struct Clipped {
    /// The pieces on the face: polylines, or one closed polygon.
    pieces: Vec<(Vec<Point2>, bool)>,
    /// Length of the path and length cut off, in face units (the
    /// length only for the warning: 0 for a closed path on the face
    /// whole, where nothing is cut).
    length: f64,
    cut: f64,
    /// The first point of the first part cut off.
    first_cut: Option<Point2>,
}

fn lerp(a: Point2, b: Point2, t: f64) -> Point2 {
    Point2::new(a.u + (b.u - a.u) * t, a.v + (b.v - a.v) * t)
}

/// A whole closed path's points as its one piece (if two or more are
/// left once repeated points are taken once), closed if three or more.
fn ring(p: &[Point2]) -> Option<(Vec<Point2>, bool)> {
    let mut ring: Vec<Point2> = Vec::with_capacity(p.len());
    for &q in p {
        if ring.last() != Some(&q) {
            ring.push(q);
        }
    }
    while ring.len() > 1 && ring.first() == ring.last() {
        ring.pop();
    }
    let closed = ring.len() >= 3;
    (ring.len() >= 2).then_some((ring, closed))
}

/// Clips a path to the face.
fn clip_path(frame: &FaceFrame, path: &Path<'_>) -> Clipped {
    let p = &path.points;
    let n = p.len();
    let mut out = Clipped {
        pieces: Vec::new(),
        length: 0.0,
        cut: 0.0,
        first_cut: None,
    };
    if n < 2 {
        return out;
    }
    // A closed path with every vertex on the face (within the tolerance)
    // is whole: each of its segments clips to all of itself (the loop
    // below would find `whole`), and nothing is cut.
    if path.closed && n > 2 && p.iter().all(|&q| frame.holds(q)) {
        out.pieces.extend(ring(p));
        return out;
    }
    clip_segments(frame, path, out)
}

/// [`clip_path`] segment by segment, into `out` (empty).
fn clip_segments(frame: &FaceFrame, path: &Path<'_>, mut out: Clipped) -> Clipped {
    let p = &path.points;
    let n = p.len();
    let segments = if path.closed && n > 2 { n } else { n - 1 };
    let mut open: Vec<Vec<Point2>> = Vec::new();
    let mut cur: Vec<Point2> = Vec::new();
    // Whether the piece being built runs on from the previous segment's end.
    let mut running = false;
    let mut whole = true;
    let mut starts_at_first = false;
    let push = |v: &mut Vec<Point2>, q: Point2| {
        if v.last() != Some(&q) {
            v.push(q);
        }
    };
    for i in 0..segments {
        let (a, b) = (p[i], p[(i + 1) % n]);
        let len = (b.u - a.u).hypot(b.v - a.v);
        let len = if len.is_finite() { len } else { f64::MAX };
        out.length += len;
        match frame.clip(a, b) {
            Some((t0, t1)) => {
                let cut = (t0 + (1.0 - t1)) * len;
                if t0 > 0.0 || t1 < 1.0 {
                    whole = false;
                    if cut > frame.tolerance {
                        out.cut += cut;
                        out.first_cut
                            .get_or_insert(if t0 > 0.0 { a } else { lerp(a, b, t1) });
                    }
                }
                if !(running && t0 == 0.0) {
                    if cur.len() >= 2 {
                        open.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    if i == 0 && t0 == 0.0 {
                        starts_at_first = true;
                    }
                }
                push(&mut cur, lerp(a, b, t0));
                push(&mut cur, lerp(a, b, t1));
                running = t1 == 1.0;
                if !running {
                    if cur.len() >= 2 {
                        open.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                }
            }
            None => {
                whole = false;
                out.cut += len;
                out.first_cut.get_or_insert(a);
                if cur.len() >= 2 {
                    open.push(std::mem::take(&mut cur));
                }
                cur.clear();
                running = false;
            }
        }
    }
    if path.closed && n > 2 && whole {
        out.pieces.extend(ring(p));
        return out;
    }
    if cur.len() >= 2 {
        open.push(cur);
    }
    // A closed path cut open: its last piece runs on into its first.
    if path.closed && n > 2 && running && starts_at_first && open.len() > 1 {
        let first = open.remove(0);
        if let Some(last) = open.last_mut() {
            last.extend(first.into_iter().skip(1));
        }
    }
    out.pieces = open.into_iter().map(|v| (v, false)).collect();
    out
}

/// The figures of one leaf, whose polyhedron (index `index`) is built:
/// clipped to their faces, in world coordinates; and the warnings about
/// what was cut.
pub fn leaf_figures(
    leaf: &Leaf<'_>,
    facets: Facets,
    index: usize,
    polyhedron: &Polyhedron,
    figures: &mut Vec<Figure>,
    warnings: &mut Vec<Warning>,
) -> Result<()> {
    let obj = leaf.object;
    if obj.figures.is_empty() {
        return Ok(());
    }
    // The faces in the object's own frame, in the polyhedron's face order.
    let local: Vec<Vec3> = match &obj.shape {
        Shape::Polyhedron { vertices, .. } => vertices.clone(),
        Shape::Hull { .. } => {
            let inv = leaf.transform().inverse().ok_or_else(|| {
                Error::new(ErrorKind::BadNumber, "its transform cannot be undone")
                    .object(&*leaf.name)
                    .at(obj.at.clone())
            })?;
            polyhedron.vertices.iter().map(|&p| inv.apply(p)).collect()
        }
        shape => primitives::mesh(shape, facets)
            .map(|m| m.vertices)
            .unwrap_or_default(),
    };
    if local.len() != polyhedron.vertices.len() {
        return Err(Error::new(
            ErrorKind::BadPolyhedron,
            "its faces could not be matched with its mesh",
        )
        .object(&*leaf.name)
        .at(obj.at.clone()));
    }
    let centre = local.iter().fold(Vec3::ZERO, |a, &p| a + p) / local.len().max(1) as f64;
    let face_points = |f: usize| -> Vec<Vec3> {
        polyhedron.faces[f]
            .vertices
            .iter()
            .map(|&i| local[i as usize])
            .collect()
    };
    for spec in &obj.figures {
        let bad = |m: String| {
            Error::new(ErrorKind::BadFace, m)
                .object(&*leaf.name)
                .at(spec.face_at.clone())
        };
        let face = match face_choice(&obj.shape, &spec.face).map_err(bad)? {
            Choice::Index(i) if i < polyhedron.faces.len() => i,
            Choice::Index(i) => {
                return Err(bad(format!(
                    "face {i} does not exist: the object has {} faces",
                    polyhedron.faces.len()
                )))
            }
            Choice::Facing(d) => facing(&spec.face, d, polyhedron.faces.len(), |f| {
                outward(&face_points(f), centre)
            })
            .map_err(bad)?,
        };
        let points = face_points(face);
        let Some(normal) = outward(&points, centre) else {
            return Err(bad(format!("face {face} has no area")));
        };
        let circle = match obj.shape {
            Shape::Cylinder { radius, .. } => Some(radius),
            Shape::Cone { radius, top, .. } => Some(if face == 0 { radius } else { top }),
            _ => None,
        };
        let frame = FaceFrame::new(&points, normal, circle);
        let mut paths = Vec::new();
        expand(&spec.elements, Point2::new(0.0, 0.0), &mut paths);
        let transform = leaf.transform();
        for path in &paths {
            let c = clip_path(&frame, path);
            if c.cut > frame.tolerance {
                warnings.push(cut_warning(leaf, spec, &frame, path, &c));
            }
            for (pts, closed) in c.pieces {
                let world: Vec<Vec3> = pts
                    .iter()
                    .map(|&q| transform.apply(frame.local(q)))
                    .collect();
                if world.iter().all(|p| p.is_finite()) {
                    figures.push(Figure {
                        polyhedron: index as u32,
                        face: face as u32,
                        points: world,
                        closed,
                    });
                }
            }
        }
    }
    Ok(())
}

/// The face `facing d` chooses among `count` faces with outward normals
/// `normal(f)`.
fn facing(
    face: &FaceRef,
    d: Vec3,
    count: usize,
    normal: impl Fn(usize) -> Option<Vec3>,
) -> std::result::Result<usize, String> {
    let d = d
        .normalized()
        .ok_or_else(|| format!("`{face}`: the direction cannot be normalised"))?;
    let mut cos: Vec<(f64, usize)> = (0..count)
        .filter_map(|f| normal(f).map(|n| (n.dot(d), f)))
        .collect();
    cos.sort_by(|a, b| b.0.total_cmp(&a.0));
    match cos.as_slice() {
        [] => Err("the object has no face to choose from".into()),
        [(c1, f1), (c2, f2), ..] if c1 - c2 <= 1e-9 => Err(format!(
            "`{face}` is as near to face {} as to face {}: give a direction nearer the one meant",
            f1.min(f2),
            f1.max(f2)
        )),
        [(_, f), ..] => Ok(*f),
    }
}

/// The warning for a path partly or wholly off its face.
fn cut_warning(
    leaf: &Leaf<'_>,
    spec: &FigureSpec,
    frame: &FaceFrame,
    path: &Path<'_>,
    c: &Clipped,
) -> Warning {
    let what = if path.closed { "polygon" } else { "polyline" };
    let face = format!(
        "face {} (it spans u 0 to {}, v 0 to {})",
        spec.face,
        Num(frame.extent.0),
        Num(frame.extent.1)
    );
    let message = if c.pieces.is_empty() {
        format!("this {what} lies wholly off {face}: nothing of it is drawn")
    } else {
        let at = c
            .first_cut
            .map(|p| format!(", the first part cut from ({}, {})", Num(p.u), Num(p.v)))
            .unwrap_or_default();
        format!(
            "part of this {what} lies off {face} and was cut: {} of its length {}{at}",
            Num(c.cut),
            Num(c.length)
        )
    };
    Warning::new(message)
        .object(&*leaf.name)
        .at(path.at.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame_of(points: &[Vec3], centre: Vec3, circle: Option<f64>) -> FaceFrame {
        FaceFrame::new(points, outward(points, centre).unwrap(), circle)
    }

    #[test]
    fn box_faces_have_their_documented_frames() {
        let m = primitives::mesh(
            &Shape::Box {
                size: Vec3::new(3.0, 2.0, 1.6),
            },
            Facets {
                around: 3,
                bands: 2,
            },
        )
        .unwrap();
        let centre = Vec3::new(0.0, 0.0, 0.8);
        let face = |i: usize| -> Vec<Vec3> {
            m.faces[i].iter().map(|&j| m.vertices[j as usize]).collect()
        };
        // -y: U = +x, V = +z, origin (-1.5, -1, 0), 3 x 1.6.
        let f = frame_of(&face(2), centre, None);
        assert_eq!((f.u, f.v), (Vec3::X, Vec3::Z));
        assert_eq!(f.local(Point2::new(0.0, 0.0)), Vec3::new(-1.5, -1.0, 0.0));
        assert_eq!(f.extent, (3.0, 1.6));
        // +x: U = +y; +y: U = -x; -x: U = -y.
        assert_eq!(frame_of(&face(3), centre, None).u, Vec3::Y);
        assert_eq!(frame_of(&face(4), centre, None).u, -Vec3::X);
        assert_eq!(frame_of(&face(5), centre, None).u, -Vec3::Y);
        // top: U = +x, V = +y from (-1.5, -1); bottom: V = -y from (-1.5, 1).
        let t = frame_of(&face(1), centre, None);
        assert_eq!((t.u, t.v), (Vec3::X, Vec3::Y));
        assert_eq!(t.local(Point2::new(0.0, 0.0)), Vec3::new(-1.5, -1.0, 1.6));
        let b = frame_of(&face(0), centre, None);
        assert_eq!((b.u, b.v), (Vec3::X, -Vec3::Y));
        assert_eq!(b.local(Point2::new(0.0, 0.0)), Vec3::new(-1.5, 1.0, 0.0));
        // U x V is the outward normal everywhere.
        for i in 0..6 {
            let f = frame_of(&face(i), centre, None);
            let n = outward(&face(i), centre).unwrap();
            assert!((f.u.cross(f.v) - n).max_abs() < 1e-15, "face {i}");
        }
    }

    #[test]
    fn clipping_keeps_what_is_on_the_face_and_counts_the_rest() {
        let square = [
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(2.0, -1.0, 0.0),
            Vec3::new(2.0, -1.0, 1.0),
            Vec3::new(0.0, -1.0, 1.0),
        ];
        let f = frame_of(&square, Vec3::new(1.0, 0.0, 0.5), None);
        let at = Location::default();
        let path = |pts: &[(f64, f64)], closed| Path {
            points: pts.iter().map(|&(u, v)| Point2::new(u, v)).collect(),
            closed,
            at: &at,
        };
        // On the face, edges included: kept whole and closed.
        let c = clip_path(
            &f,
            &path(&[(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (0.0, 1.0)], true),
        );
        assert_eq!(c.pieces.len(), 1);
        assert!(c.pieces[0].1 && c.cut == 0.0);
        // Half off to the right: one open polyline, 1.5 of its 3 units cut.
        let c = clip_path(
            &f,
            &path(&[(1.5, 0.25), (2.5, 0.25), (2.5, 0.75), (1.5, 0.75)], true),
        );
        assert_eq!(c.pieces.len(), 1, "{:?}", c.pieces);
        let (pts, closed) = &c.pieces[0];
        assert!(!closed);
        assert_eq!(
            pts,
            &vec![
                Point2::new(2.0, 0.75),
                Point2::new(1.5, 0.75),
                Point2::new(1.5, 0.25),
                Point2::new(2.0, 0.25)
            ]
        );
        assert!((c.cut - 1.5).abs() < 1e-12 && (c.length - 3.0).abs() < 1e-12);
        // Wholly off.
        let c = clip_path(&f, &path(&[(3.0, 0.0), (4.0, 1.0)], false));
        assert!(c.pieces.is_empty() && c.cut > 1.0);
        // A polyline leaving and coming back: two pieces.
        let c = clip_path(
            &f,
            &path(&[(0.5, 0.5), (0.5, 1.5), (1.5, 1.5), (1.5, 0.5)], false),
        );
        assert_eq!(c.pieces.len(), 2);
    }

    #[test]
    fn a_whole_closed_path_comes_out_as_the_segment_loop_finds_it() {
        // A hexagonal face; closed paths with points inside it, on its
        // sides, a rounding outside (held) and well outside (not), some
        // repeated: the shortcut for paths held whole gives the loop's
        // pieces, and paths not held go through the loop.
        let hexagon: Vec<Vec3> = (0..6)
            .map(|k| {
                let a = std::f64::consts::PI / 3.0 * k as f64;
                Vec3::new(a.cos(), -1.0, a.sin() + 1.0)
            })
            .collect();
        let f = frame_of(&hexagon, Vec3::new(0.0, 0.0, 1.0), None);
        let corners: Vec<Point2> = f.sides.iter().map(|s| s.0).collect();
        let at = Location::default();
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut held, mut loose) = (0, 0);
        for _ in 0..2000 {
            let n = 3 + (next() * 5.0) as usize;
            let mut points: Vec<Point2> = Vec::new();
            for _ in 0..n {
                let (a, b) = ((next() * 6.0) as usize % 6, next());
                let (p, q) = (corners[a], corners[(a + 1) % 6]);
                let on = Point2::new(p.u + (q.u - p.u) * b, p.v + (q.v - p.v) * b);
                let c = Point2::new(1.0, 0.866);
                let pull = match (next() * 4.0) as usize {
                    0 => 1.0,
                    1 => 1.0 + 1e-12,
                    2 => 1.05,
                    _ => next(),
                };
                let point = Point2::new(c.u + (on.u - c.u) * pull, c.v + (on.v - c.v) * pull);
                points.push(point);
                if next() < 0.1 {
                    points.push(point);
                }
            }
            let path = Path {
                points,
                closed: true,
                at: &at,
            };
            let empty = || Clipped {
                pieces: Vec::new(),
                length: 0.0,
                cut: 0.0,
                first_cut: None,
            };
            let fast = clip_path(&f, &path);
            let slow = clip_segments(&f, &path, empty());
            assert_eq!(fast.pieces, slow.pieces, "{:?}", path.points);
            if path.points.iter().all(|&q| f.holds(q)) {
                assert_eq!(slow.cut, 0.0);
                held += 1;
            } else {
                loose += 1;
            }
        }
        assert!(held > 100 && loose > 100, "{held} held, {loose} not");
    }

    #[test]
    fn facing_picks_the_nearest_face_or_refuses_a_tie() {
        let normals = [Vec3::X, Vec3::Y, -Vec3::X];
        let pick = |d| facing(&FaceRef::Facing(d), d, 3, |f| Some(normals[f]));
        assert_eq!(pick(Vec3::new(1.0, 0.2, 0.0)), Ok(0));
        assert_eq!(pick(Vec3::new(-1.0, 2.0, 5.0)), Ok(1));
        assert!(pick(Vec3::new(1.0, 1.0, 0.0))
            .unwrap_err()
            .contains("as near"));
    }
}
