//! The resolved scene: what the algorithm sees. Convex polyhedra with
//! outward planes, faces clockwise from outside, edge adjacency; the ground;
//! a unit light vector; the camera.
//!
//! # Guarantees
//!
//! A [`Polyhedron`] can only be built by [`Polyhedron::new`], which checks it:
//! every coordinate finite; at least 4 vertices, not all coplanar; no two
//! vertices closer than the merge tolerance; every face planar within the
//! planarity tolerance and stored clockwise seen from outside (so the paper's
//! `N = (P1 - P2) x (P3 - P2)` points out); the surface closed and manifold
//! (every edge shared by exactly two faces, in opposite directions); and the
//! solid convex (every vertex on the inner side of every face plane, within
//! the convexity tolerance). See the crate docs, "Tolerances".

use crate::error::{Error, ErrorKind, Num, Result};
use crate::geom::{Plane, Vec3};
use smallvec::SmallVec;
use std::sync::Arc;

/// Relative tolerance for planarity, convexity and repeated vertices,
/// scaled by the polyhedron's size (its largest bounding-box extent).
/// Documented in the crate docs, "Tolerances".
pub const SHAPE_TOLERANCE: f64 = 1e-9;

/// The indices of a face's vertices or edges: up to four kept in place
/// (the faces of boxes, prisms and most facets), more on the heap.
pub type FaceIndices = SmallVec<[u32; 4]>;

/// One face's topology: a convex polygon, clockwise seen from outside.
/// Its plane is the polyhedron's `plane(i)` for face `i` (the topology
/// is shared by every polyhedron of one shape, the normals by the copies
/// translations make of one, the offsets by none).
#[derive(Clone, Debug, PartialEq)]
pub struct Face {
    /// Indices into the polyhedron's vertices, clockwise from outside.
    pub vertices: FaceIndices,
    /// Indices into the polyhedron's edges: `edges[i]` joins `vertices[i]`
    /// and `vertices[i + 1]` (cyclically).
    pub edges: FaceIndices,
}

/// An edge between two faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edge {
    /// End vertices, `vertices[0] < vertices[1]`.
    pub vertices: [u32; 2],
    /// The two faces sharing the edge.
    pub faces: [u32; 2],
}

/// A convex polyhedron, validated (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Polyhedron {
    /// Shared with the scene's expansion (`Arc`: a grid's million copies
    /// each name their polyhedron without a string of their own, built on
    /// the resolver's worker threads). Boxed slices rather than vectors
    /// below: 8 bytes each fewer a polyhedron, and a scene may have
    /// millions.
    pub name: Arc<str>,
    /// Reflection coefficient k of eq. (5), in [0, 1].
    pub k: f64,
    pub vertices: Box<[Vec3]>,
    /// The faces' vertex and edge indices: shared (one allocation) by the
    /// copies of one shape that [`Polyhedron::like`] makes, such as a
    /// grid's boxes (issue 13, "a compact model").
    pub faces: Arc<[Face]>,
    /// `normals[i]`: face `i`'s outward unit normal. Shared (one
    /// allocation) by the copies of one template that translations make
    /// ([`Polyhedron::translated`]): a grid's million boxes keep one set
    /// of six, and six offsets each (128 MB fewer than a plane a face).
    pub normals: Arc<[Vec3]>,
    /// `offsets[i]`: face `i`'s offset, its plane `normals[i] . x =
    /// offsets[i]` ([`Polyhedron::plane`]).
    pub offsets: Box<[f64]>,
    /// The edges, shared as `faces` is.
    pub edges: Arc<[Edge]>,
    /// Axis-aligned bounding box.
    pub min: Vec3,
    pub max: Vec3,
    /// The true curved solid this polyhedron approximates, when it is a
    /// faceted sphere, cylinder or cone; `None` for plane-faced solids. The
    /// renderer never looks at it: it serves the exact reference
    /// ([`crate::exact`]) and the choice of facet counts. Boxed: most
    /// polyhedra have none, and the model should not carry 100 bytes of
    /// nothing for each of them.
    pub curved: Option<Box<Curved>>,
}

/// Which canonical curved solid, in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CurvedKind {
    /// The unit ball `x^2 + y^2 + z^2 <= 1`.
    Sphere,
    /// The unit cylinder `x^2 + y^2 <= 1`, `0 <= z <= 1`.
    Cylinder,
    /// The cone (or truncated cone) `x^2 + y^2 <= (1 - (1 - top) z)^2`,
    /// `0 <= z <= 1`, with `top` the top radius over the bottom radius,
    /// in [0, 1).
    Cone { top: f64 },
}

/// A curved solid: a canonical solid mapped to the world by an affine map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Curved {
    pub kind: CurvedKind,
    /// Rows of the 3 x 4 matrix `[L | t]` taking canonical coordinates to
    /// world coordinates (`p' = L p + t`); `L` is invertible.
    pub to_world: [[f64; 4]; 3],
}

impl Polyhedron {
    /// Builds and validates a convex polyhedron from vertices and faces given
    /// in any winding. Errors name the polyhedron and the offending face,
    /// edge or vertex.
    pub fn new(
        name: &str,
        k: f64,
        vertices: Vec<Vec3>,
        faces: Vec<Vec<u32>>,
    ) -> Result<Polyhedron> {
        let s = Draft::new(name, k, vertices, &faces)?;
        s.convex(name)?;
        s.closed(name)
    }

    /// Builds a copy of `template` (a polyhedron built by [`Polyhedron::new`]
    /// from `faces` and vertices that an affine map with positive
    /// determinant takes to `vertices`): the same checks of the vertices and
    /// faces, planes computed as [`Polyhedron::new`] computes them, but the
    /// template's convexity and edges, which such a map keeps. A face that
    /// comes out in another winding than the template's (not such a map)
    /// gets every check. Made without a draft when every check passes
    /// (`copy_of`); any fault is found and named by the draft, as
    /// [`Polyhedron::new`] names it.
    pub fn like(
        template: &Polyhedron,
        name: &Arc<str>,
        k: f64,
        vertices: Vec<Vec3>,
        faces: &[Vec<u32>],
    ) -> Result<Polyhedron> {
        let vertices = match copy_of(template, name, k, vertices, faces) {
            Ok(p) => return Ok(p),
            Err(vertices) => vertices,
        };
        let s = Draft::new(name, k, vertices, faces)?;
        let same = s.faces.len() == template.faces.len()
            && s.vertices.len() == template.vertices.len()
            && s.faces
                .iter()
                .zip(template.faces.iter())
                .all(|(a, b)| *a == b.vertices);
        if !same {
            s.convex(name)?;
            return s.closed(name);
        }
        Ok(Polyhedron {
            name: name.clone(),
            k: s.k,
            vertices: s.vertices.into(),
            faces: template.faces.clone(),
            normals: s.planes.iter().map(|q| q.normal).collect(),
            offsets: s.planes.iter().map(|q| q.offset).collect(),
            edges: template.edges.clone(),
            min: s.min,
            max: s.max,
            curved: None,
        })
    }

    /// [`Polyhedron::like`] for a copy that a translation takes `template`
    /// to (each of `vertices` a vertex of the template plus one vector,
    /// rounded): the template's unit normals, which a translation keeps,
    /// each face's offset through its own centroid (as
    /// [`Polyhedron::new`] takes it), and the same checks of the vertices
    /// and faces otherwise (`translated_copy`). Newell's normal of the
    /// moved vertices is the template's but for their rounding: taking the
    /// template's spares a grid of a million boxes six normals a box
    /// (about a fifth of its build), and gives every copy of a face the
    /// same light. Any fault, or faces not the template's, goes to
    /// [`Polyhedron::like`], which names it.
    pub fn translated(
        template: &Polyhedron,
        name: &Arc<str>,
        k: f64,
        vertices: Vec<Vec3>,
        faces: &[Vec<u32>],
    ) -> Result<Polyhedron> {
        match translated_copy(template, name, k, vertices, faces) {
            Ok(p) => Ok(p),
            Err(vertices) => Polyhedron::like(template, name, k, vertices, faces),
        }
    }

    /// The same polyhedron, recorded as the facets of a curved solid.
    pub fn with_curved(mut self, curved: Curved) -> Polyhedron {
        self.curved = Some(Box::new(curved));
        self
    }

    /// Whether `p` is strictly inside (all face planes, signed distance < 0).
    pub fn contains_strictly(&self, p: Vec3) -> bool {
        self.planes().all(|f| f.distance(p) < 0.0)
    }

    /// Face `i`'s plane: its outward unit normal and offset.
    #[inline]
    pub fn plane(&self, i: usize) -> Plane {
        Plane {
            normal: self.normals[i],
            offset: self.offsets[i],
        }
    }

    /// The faces' planes, in the faces' order.
    #[inline]
    pub fn planes(&self) -> impl ExactSizeIterator<Item = Plane> + Clone + '_ {
        self.normals
            .iter()
            .zip(self.offsets.iter())
            .map(|(&normal, &offset)| Plane { normal, offset })
    }
}

/// The bounding box of `vertices` (at least one) and the shape tolerance
/// on it.
pub(crate) fn extent(vertices: &[Vec3]) -> (Vec3, Vec3, f64) {
    let mut min = vertices[0];
    let mut max = vertices[0];
    for v in vertices {
        min = min.min(*v);
        max = max.max(*v);
    }
    let size = (max - min).max_abs();
    (min, max, SHAPE_TOLERANCE * size.max(f64::MIN_POSITIVE))
}

/// Two vertices within `tol` of each other in every coordinate, if any:
/// the pair the walk in order of `x` meets first.
pub(crate) fn repeated_pair(vertices: &[Vec3], tol: f64) -> Option<(usize, usize)> {
    // Sort by x and compare neighbours within tol. A few vertices (a box's
    // 8) are first compared pair by pair, which finds a repeat if and only
    // if the sorted walk does (a pair within `tol` in every coordinate is
    // within it in x): the walk, and its sort, only to name the pair it
    // finds. (Coordinate by coordinate: `max_abs() <= tol` for finite
    // points, most pairs settled by `x`.)
    let few = vertices.len() <= 16;
    let near = |a: Vec3, b: Vec3| {
        (b.x - a.x).abs() <= tol && (b.y - a.y).abs() <= tol && (b.z - a.z).abs() <= tol
    };
    let repeat = !few
        || vertices
            .iter()
            .enumerate()
            .any(|(i, &a)| vertices[i + 1..].iter().any(|&b| near(a, b)));
    if !repeat {
        return None;
    }
    // On the stack for the usual polyhedron (a box has 8).
    let mut order: SmallVec<[usize; 16]> = (0..vertices.len()).collect();
    order.sort_by(|&a, &b| vertices[a].x.total_cmp(&vertices[b].x));
    for (n, &i) in order.iter().enumerate() {
        for &j in &order[n + 1..] {
            if vertices[j].x - vertices[i].x > tol {
                break;
            }
            if (vertices[j] - vertices[i]).max_abs() <= tol {
                return Some((i.min(j), i.max(j)));
            }
        }
    }
    None
}

/// The outward plane of the face `f` (valid indices into `vertices`, in
/// the order given) of a solid with centroid `centroid`, and whether `f`
/// runs the other way from clockwise seen from outside (so is stored
/// reversed); `None` for a face of no area. Newell's normal about the
/// given order.
fn face_plane(vertices: &[Vec3], f: &[u32], centroid: Vec3) -> Option<(Plane, bool)> {
    let mut n = Vec3::ZERO;
    let mut c = Vec3::ZERO;
    // Each edge `p q` in turn, the last back to the first vertex (each
    // vertex read once).
    let first = vertices[*f.first()? as usize];
    let mut p = first;
    for k in 1..=f.len() {
        let q = f.get(k).map_or(first, |&j| vertices[j as usize]);
        n = n + Vec3::new(
            (p.y - q.y) * (p.z + q.z),
            (p.z - q.z) * (p.x + q.x),
            (p.x - q.x) * (p.y + q.y),
        );
        c = c + p;
        p = q;
    }
    c = c / f.len() as f64;
    let mut unit = n.normalized()?;
    // Clockwise from outside means the right-hand normal points in.
    let reversed = unit.dot(c - centroid) > 0.0;
    if !reversed {
        unit = -unit;
    }
    let offset = unit.dot(c);
    Some((
        Plane {
            normal: unit,
            offset,
        },
        reversed,
    ))
}

/// [`Polyhedron::like`] without a [`Draft`]: the copy of `template` with
/// `vertices`, when each of the draft's checks passes and every face
/// comes out in the template's winding. The same planes (the same
/// [`face_plane`]), bounds and tolerance as the draft's; the checks the
/// template's faces have passed (indices, repeats, at least three and
/// four) are not made again, as `faces` are the template's faces (each is
/// compared with the template's, either way round, first). Anything else
/// (a failed check, another winding, faces not the template's) gives the
/// vertices back, for the draft to build or name the fault. A box's copy
/// costs about 3 400 instructions here against the draft's 5 350
/// (`umbra check` of 100 k boxes: 919 M -> 728 M instructions).
fn copy_of(
    template: &Polyhedron,
    name: &Arc<str>,
    k: f64,
    vertices: Vec<Vec3>,
    faces: &[Vec<u32>],
) -> std::result::Result<Polyhedron, Vec<Vec3>> {
    let Some((min, max, tol)) = copy_bounds(template, k, &vertices, faces) else {
        return Err(vertices);
    };
    let centroid = vertices.iter().fold(Vec3::ZERO, |a, &v| a + v) / vertices.len() as f64;
    let mut planes = Vec::with_capacity(faces.len());
    for (f, t) in faces.iter().zip(template.faces.iter()) {
        let t = &t.vertices[..];
        // The template's face, as given or reversed (so every index is
        // one of its vertices').
        let forward = f[..] == *t;
        let backward = || f.len() == t.len() && f.iter().rev().eq(t.iter());
        if !(forward || backward()) {
            return Err(vertices);
        }
        let Some((plane, reversed)) = face_plane(&vertices, f, centroid) else {
            return Err(vertices);
        };
        // A face that comes out the other way round from the template's
        // gets every check (`Polyhedron::like`).
        if reversed == forward {
            return Err(vertices);
        }
        if f.iter()
            .any(|&i| plane.distance(vertices[i as usize]).abs() > tol)
        {
            return Err(vertices);
        }
        planes.push(plane);
    }
    let normals = planes.iter().map(|q| q.normal).collect();
    let offsets = planes.iter().map(|q| q.offset).collect();
    Ok(copied(
        template,
        name,
        k,
        vertices,
        normals,
        offsets,
        [min, max],
    ))
}

/// The checks of a copy's vertices that [`copy_of`] and
/// [`translated_copy`] make alike (`k`, the vertex and face counts,
/// finite coordinates, no two vertices the same point): its bounds and
/// tolerance, if they pass.
fn copy_bounds(
    template: &Polyhedron,
    k: f64,
    vertices: &[Vec3],
    faces: &[Vec<u32>],
) -> Option<(Vec3, Vec3, f64)> {
    if !(0.0..=1.0).contains(&k)
        || vertices.len() != template.vertices.len()
        || faces.len() != template.faces.len()
        || !vertices.iter().all(|v| v.is_finite())
    {
        return None;
    }
    let (min, max, tol) = extent(vertices);
    repeated_pair(vertices, tol)
        .is_none()
        .then_some((min, max, tol))
}

/// The copy of `template` with these vertices and planes and bounds.
fn copied(
    template: &Polyhedron,
    name: &Arc<str>,
    k: f64,
    vertices: Vec<Vec3>,
    normals: Arc<[Vec3]>,
    offsets: Box<[f64]>,
    [min, max]: [Vec3; 2],
) -> Polyhedron {
    Polyhedron {
        name: name.clone(),
        k,
        vertices: vertices.into(),
        faces: template.faces.clone(),
        normals,
        offsets,
        edges: template.edges.clone(),
        min,
        max,
        curved: None,
    }
}

/// [`Polyhedron::translated`] when every check passes: `copy_of`'s checks
/// with the template's normals (so no face's winding to check: a
/// translation keeps each), else the vertices back.
fn translated_copy(
    template: &Polyhedron,
    name: &Arc<str>,
    k: f64,
    vertices: Vec<Vec3>,
    faces: &[Vec<u32>],
) -> std::result::Result<Polyhedron, Vec<Vec3>> {
    let Some((min, max, tol)) = copy_bounds(template, k, &vertices, faces) else {
        return Err(vertices);
    };
    let mut offsets = Vec::with_capacity(faces.len());
    for ((f, t), &normal) in faces
        .iter()
        .zip(template.faces.iter())
        .zip(template.normals.iter())
    {
        let t = &t.vertices[..];
        // The template's face, as given or reversed.
        if !(f[..] == *t || (f.len() == t.len() && f.iter().rev().eq(t.iter()))) {
            return Err(vertices);
        }
        // The centroid as `face_plane` sums it, in the face's order.
        let c = f.iter().fold(Vec3::ZERO, |a, &i| a + vertices[i as usize]) / f.len() as f64;
        let plane = Plane {
            normal,
            offset: normal.dot(c),
        };
        if f.iter()
            .any(|&i| plane.distance(vertices[i as usize]).abs() > tol)
        {
            return Err(vertices);
        }
        offsets.push(plane.offset);
    }
    let normals = template.normals.clone();
    Ok(copied(
        template,
        name,
        k,
        vertices,
        normals,
        offsets.into(),
        [min, max],
    ))
}

/// A polyhedron being built: vertices and oriented faces with their
/// planes, checked one by one; [`Draft::convex`] and [`Draft::closed`]
/// check the whole.
struct Draft {
    k: f64,
    vertices: Vec<Vec3>,
    /// On the stack up to eight faces: a copy of a template keeps only
    /// the planes (`Polyhedron::like`).
    faces: SmallVec<[FaceIndices; 8]>,
    planes: Vec<Plane>,
    min: Vec3,
    max: Vec3,
    tol: f64,
}

impl Draft {
    fn new(name: &str, k: f64, vertices: Vec<Vec3>, faces: &[Vec<u32>]) -> Result<Draft> {
        let bad = |msg: String| Error::new(ErrorKind::BadPolyhedron, msg).object(name);
        if !(0.0..=1.0).contains(&k) {
            return Err(Error::new(
                ErrorKind::BadNumber,
                format!("reflection coefficient k = {} is not in [0, 1]", Num(k)),
            )
            .object(name));
        }
        if vertices.len() < 4 {
            return Err(bad(format!(
                "a polyhedron needs at least 4 vertices, this one has {}",
                vertices.len()
            )));
        }
        if let Some(i) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(
                Error::new(ErrorKind::BadNumber, format!("vertex {i} is not finite")).object(name),
            );
        }
        let (min, max, tol) = extent(&vertices);
        if let Some((a, b)) = repeated_pair(&vertices, tol) {
            return Err(bad(format!("vertices {a} and {b} are the same point")));
        }
        if faces.len() < 4 {
            return Err(bad(format!(
                "a polyhedron needs at least 4 faces, this one has {}",
                faces.len()
            )));
        }
        let centroid = vertices.iter().fold(Vec3::ZERO, |a, &v| a + v) / vertices.len() as f64;
        let mut out_faces: SmallVec<[FaceIndices; 8]> = SmallVec::with_capacity(faces.len());
        let mut planes = Vec::with_capacity(faces.len());
        for (fi, f) in faces.iter().enumerate() {
            if f.len() < 3 {
                return Err(bad(format!(
                    "face {fi} has {} vertices; a face needs at least 3",
                    f.len()
                )));
            }
            for &i in f {
                if i as usize >= vertices.len() {
                    return Err(bad(format!(
                        "face {fi} refers to vertex {i}, but there are only {} vertices",
                        vertices.len()
                    )));
                }
            }
            for (a, &i) in f.iter().enumerate() {
                if f[a + 1..].contains(&i) {
                    return Err(bad(format!("face {fi} uses vertex {i} twice")));
                }
            }
            let Some((plane, reversed)) = face_plane(&vertices, f, centroid) else {
                return Err(bad(format!(
                    "face {fi} has no area (its vertices are collinear)"
                )));
            };
            let mut f = FaceIndices::from_slice(f);
            if reversed {
                f.reverse();
            }
            for &i in &f {
                let d = plane.distance(vertices[i as usize]);
                if d.abs() > tol {
                    return Err(bad(format!(
                        "face {fi} is not planar: vertex {i} is {} off its plane (tolerance {})",
                        Num(d),
                        Num(tol)
                    )));
                }
            }
            out_faces.push(f);
            planes.push(plane);
        }
        Ok(Draft {
            k,
            vertices,
            faces: out_faces,
            planes,
            min,
            max,
            tol,
        })
    }

    fn convex(&self, name: &str) -> Result<()> {
        let bad = |msg: String| Error::new(ErrorKind::BadPolyhedron, msg).object(name);
        let (vertices, planes, tol) = (&self.vertices, &self.planes, self.tol);
        // Convexity: every vertex inside every face plane. Large polyhedra
        // (faceted spheres) test each plane against a box tree of the
        // vertices, skipping boxes that lie wholly inside; the verdict and
        // the message are those of the plain double loop.
        let tree = (vertices.len() * planes.len() > 1 << 14).then(|| BoxTree::new(vertices));
        for (fi, plane) in planes.iter().enumerate() {
            if tree
                .as_ref()
                .is_some_and(|t| !t.any_outside(vertices, plane, tol))
            {
                continue;
            }
            for (vi, v) in vertices.iter().enumerate() {
                let d = plane.distance(*v);
                if d > tol {
                    return Err(bad(format!(
                        "not convex: vertex {vi} lies {} outside the plane of face {fi} (faces must all bound one convex solid)", Num(d)
                    )));
                }
            }
        }
        Ok(())
    }

    fn closed(self, name: &str) -> Result<Polyhedron> {
        let bad = |msg: String| Error::new(ErrorKind::BadPolyhedron, msg).object(name);
        let Draft {
            k,
            vertices,
            faces: out_faces,
            planes,
            min,
            max,
            ..
        } = self;
        // Edges: each directed edge once, each undirected edge in two faces
        // with opposite directions.
        // (Sorted vectors rather than hash maps: this runs once per
        // polyhedron, and scenes have up to millions of them.)
        let mut directed: Vec<(u32, u32, u32)> = Vec::new();
        for (fi, f) in out_faces.iter().enumerate() {
            for a in 0..f.len() {
                directed.push((f[a], f[(a + 1) % f.len()], fi as u32));
            }
        }
        directed.sort_unstable();
        if let Some(w) = directed
            .windows(2)
            .find(|w| (w[0].0, w[0].1) == (w[1].0, w[1].1))
        {
            let (p, q) = (w[0].0, w[0].1);
            return Err(bad(format!(
                "edge {p}-{q} is used by more than two faces, or twice the same way"
            )));
        }
        let find = |p: u32, q: u32| directed.binary_search_by(|e| (e.0, e.1).cmp(&(p, q))).ok();
        let mut edges: Vec<Edge> = Vec::new();
        let mut edge_id: Vec<u32> = vec![u32::MAX; directed.len()];
        let mut faces: Vec<Face> = Vec::with_capacity(out_faces.len());
        for f in out_faces {
            let n = f.len();
            let mut face_edges = FaceIndices::with_capacity(n);
            for a in 0..n {
                let p = f[a];
                let q = f[(a + 1) % n];
                let Some(back) = find(q, p) else {
                    return Err(bad(format!(
                        "edge {p}-{q} belongs to only one face: the surface is not closed"
                    )));
                };
                let here = find(p, q).unwrap_or(back);
                if edge_id[here] == u32::MAX {
                    let (this, other) = (directed[here].2, directed[back].2);
                    let faces = if p < q { [this, other] } else { [other, this] };
                    edges.push(Edge {
                        vertices: [p.min(q), p.max(q)],
                        faces,
                    });
                    edge_id[here] = (edges.len() - 1) as u32;
                    edge_id[back] = edge_id[here];
                }
                face_edges.push(edge_id[here]);
            }
            faces.push(Face {
                vertices: f,
                edges: face_edges,
            });
        }
        let used: Vec<bool> = {
            let mut u = vec![false; vertices.len()];
            for e in &edges {
                u[e.vertices[0] as usize] = true;
                u[e.vertices[1] as usize] = true;
            }
            u
        };
        if let Some(i) = used.iter().position(|u| !u) {
            return Err(bad(format!("vertex {i} is on no face")));
        }
        let euler = vertices.len() as i64 - edges.len() as i64 + faces.len() as i64;
        if euler != 2 {
            return Err(bad(format!(
                "the faces do not form one closed convex surface (V - E + F = {euler}, not 2)"
            )));
        }
        Ok(Polyhedron {
            name: name.into(),
            k,
            vertices: vertices.into(),
            faces: faces.into(),
            normals: planes.iter().map(|q| q.normal).collect(),
            offsets: planes.iter().map(|q| q.offset).collect(),
            edges: edges.into(),
            min,
            max,
            curved: None,
        })
    }
}

/// A bounding-box tree over a polyhedron's vertices (leaves of at most
/// [`BoxTree::LEAF`] vertices, split at the median of the longest axis), to
/// find quickly whether any vertex lies outside a plane.
struct BoxTree {
    /// Vertex indices, grouped by leaf.
    order: Vec<u32>,
    /// Nodes: box, range of `order`, children (0 for a leaf).
    nodes: Vec<BoxNode>,
}

struct BoxNode {
    lo: Vec3,
    hi: Vec3,
    start: usize,
    end: usize,
    children: [usize; 2],
}

impl BoxTree {
    const LEAF: usize = 16;

    fn new(vertices: &[Vec3]) -> BoxTree {
        let mut t = BoxTree {
            order: (0..vertices.len() as u32).collect(),
            nodes: Vec::new(),
        };
        t.build(vertices, 0, vertices.len());
        t
    }

    fn build(&mut self, v: &[Vec3], start: usize, end: usize) -> usize {
        let first = v[self.order[start] as usize];
        let (mut lo, mut hi) = (first, first);
        for &i in &self.order[start..end] {
            lo = lo.min(v[i as usize]);
            hi = hi.max(v[i as usize]);
        }
        let id = self.nodes.len();
        self.nodes.push(BoxNode {
            lo,
            hi,
            start,
            end,
            children: [0, 0],
        });
        if end - start > Self::LEAF {
            let e = hi - lo;
            let key: fn(Vec3) -> f64 = if e.x >= e.y && e.x >= e.z {
                |p| p.x
            } else if e.y >= e.z {
                |p| p.y
            } else {
                |p| p.z
            };
            let mid = start + (end - start) / 2;
            self.order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
                key(v[a as usize]).total_cmp(&key(v[b as usize]))
            });
            let l = self.build(v, start, mid);
            let r = self.build(v, mid, end);
            self.nodes[id].children = [l, r];
        }
        id
    }

    /// Whether some vertex may lie more than `tol` outside `plane`: false
    /// only when every vertex is certainly within `tol` (boxes are
    /// bounded with a slack for rounding).
    fn any_outside(&self, v: &[Vec3], plane: &Plane, tol: f64) -> bool {
        let n = plane.normal;
        let mut stack = vec![0usize];
        while let Some(id) = stack.pop() {
            let node = &self.nodes[id];
            let c = (node.lo + node.hi) / 2.0;
            let h = (node.hi - node.lo) / 2.0;
            let reach = n.x.abs() * h.x + n.y.abs() * h.y + n.z.abs() * h.z;
            let centre = plane.distance(c);
            let slack = 1e-12 * (centre.abs() + reach + plane.offset.abs() + c.max_abs());
            if centre + reach + slack <= tol {
                continue;
            }
            if node.children[0] == 0 {
                if self.order[node.start..node.end]
                    .iter()
                    .any(|&i| plane.distance(v[i as usize]) > tol)
                {
                    return true;
                }
            } else {
                stack.extend_from_slice(&node.children);
            }
        }
        false
    }
}

/// The ground plane z = 0, with its own reflection coefficient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    pub k: f64,
}

/// The camera as the scene sets it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    /// Unit up vector (not necessarily perpendicular to the view direction).
    pub up: Vec3,
    /// Horizontal field of view, degrees, in (0, 180).
    pub fov_deg: f64,
}

/// The counts Table 1 of the paper gives for each figure.
///
/// Table 1 counts the items of the input: every convex polyhedron, and
/// every line in space (the paper's plotter figures (d) to (f) "treat the
/// lines in space"), each line with its 2 vertices and no plane. The ground
/// is not counted. (Table 1 (d), 15 polyhedra with 50 planes, is impossible
/// otherwise: a closed convex polyhedron has at least 4 planes.)
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Polyhedra plus lines in space.
    pub polyhedra: usize,
    /// Vertices of the polyhedra plus the ends of the lines in space.
    pub vertices: usize,
    /// Faces of the polyhedra.
    pub planes: usize,
    /// Of `polyhedra`, how many are lines in space.
    pub lines: usize,
}

/// A resolved scene, ready to render. Built by [`crate::resolve()`].
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub polyhedra: Vec<Polyhedron>,
    pub ground: Option<Ground>,
    /// Unit vector towards the light.
    pub light: Vec3,
    pub camera: Camera,
    /// Segments in space for the plotter ("lines in space").
    pub lines: Vec<[Vec3; 2]>,
    /// Figures on the faces of the polyhedra (the paper's "figures on
    /// planes"), drawn where their face is seen. Not counted in [`Stats`].
    pub figures: Vec<Figure>,
}

/// A figure on a face (`figure` in the scene language): one polyline, or
/// one closed polygon, on face `face` of polyhedron `polyhedron`.
///
/// # Guarantees
///
/// As built by [`crate::resolve()`]: at least two points, all finite, on the
/// face's plane and inside the face polygon (within the rounding of the
/// face's frame and the object's transform, and 1e-9 of the face's size
/// the clipping allows); `polyhedron` and `face` index
/// [`Model::polyhedra`] and its [`Polyhedron::faces`]. A figure the
/// renderer is handed otherwise is drawn where the face is seen all the
/// same: visibility is the face's, not the points'.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    pub polyhedron: u32,
    pub face: u32,
    /// World coordinates, in order.
    pub points: Vec<Vec3>,
    /// Whether the last point joins the first.
    pub closed: bool,
}

impl Figure {
    /// The segments, the closing one included for a closed figure.
    pub fn segments(&self) -> impl Iterator<Item = [Vec3; 2]> + '_ {
        let n = self.points.len();
        let count = if self.closed && n > 2 {
            n
        } else {
            n.saturating_sub(1)
        };
        (0..count).map(move |i| [self.points[i], self.points[(i + 1) % n]])
    }
}

impl Model {
    /// Polyhedra, vertices and planes, counted as Table 1 counts them (see
    /// [`Stats`]).
    pub fn stats(&self) -> Stats {
        Stats {
            polyhedra: self.polyhedra.len() + self.lines.len(),
            vertices: self
                .polyhedra
                .iter()
                .map(|p| p.vertices.len())
                .sum::<usize>()
                + 2 * self.lines.len(),
            planes: self.polyhedra.iter().map(|p| p.faces.len()).sum(),
            lines: self.lines.len(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn unit_cube(winding_ccw: bool) -> Polyhedron {
        let v = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(0.0, 1.0, 1.0),
        ];
        let mut f: Vec<Vec<u32>> = vec![
            vec![0, 3, 2, 1],
            vec![4, 5, 6, 7],
            vec![0, 1, 5, 4],
            vec![1, 2, 6, 5],
            vec![2, 3, 7, 6],
            vec![3, 0, 4, 7],
        ];
        if winding_ccw {
            f[1].reverse();
            f[3].reverse();
        }
        Polyhedron::new("cube", 0.5, v, f).unwrap()
    }

    /// A pseudo-random number in [-1, 1) from `seed`'s next step.
    fn unit_random(seed: &mut u64) -> f64 {
        (crate::xorshift(seed) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    /// Templates for the copy tests: a cube, two prisms, a tetrahedron,
    /// and the cube with its faces given the other way round.
    fn copy_shapes() -> Vec<(Vec<Vec3>, Vec<Vec<u32>>)> {
        let prism = |sides: u32| -> (Vec<Vec3>, Vec<Vec<u32>>) {
            let mut v = Vec::new();
            for z in [0.0, 2.0] {
                for i in 0..sides {
                    let t = std::f64::consts::TAU * i as f64 / sides as f64;
                    v.push(Vec3::new(t.cos(), t.sin(), z));
                }
            }
            let mut f: Vec<Vec<u32>> = vec![(0..sides).collect(), (sides..2 * sides).collect()];
            for i in 0..sides {
                let j = (i + 1) % sides;
                f.push(vec![i, j, sides + j, sides + i]);
            }
            (v, f)
        };
        let cube = unit_cube(true);
        let mut shapes: Vec<(Vec<Vec3>, Vec<Vec<u32>>)> = vec![
            (
                cube.vertices.to_vec(),
                cube.faces.iter().map(|f| f.vertices.to_vec()).collect(),
            ),
            prism(6),
            prism(20),
            (
                vec![
                    Vec3::new(0.0, 0.0, 0.0),
                    Vec3::new(1.0, 0.0, 0.0),
                    Vec3::new(0.0, 1.0, 0.0),
                    Vec3::new(0.0, 0.0, 1.0),
                ],
                vec![vec![0, 1, 2], vec![0, 1, 3], vec![0, 2, 3], vec![1, 2, 3]],
            ),
        ];
        // A cube's faces given the other way round from the stored ones.
        let mut flipped = shapes[0].clone();
        for f in &mut flipped.1 {
            f.reverse();
        }
        shapes.push(flipped);
        shapes
    }

    /// 3000 copies of [`copy_shapes`]' templates, each compared with what
    /// `Polyhedron::new` builds from its vertices and faces: `place` puts
    /// a template's vertices where the case wants them (with `rnd`),
    /// `copy` builds the copy, `same` compares two polyhedra built (the
    /// copy, `new`'s and the template), and errors must match word for
    /// word. Every 53 cases, a k out of range, a NaN, a vertex too few,
    /// faces not the template's. Both outcomes must be exercised.
    fn copies_against_new(
        seed: u64,
        mut place: impl FnMut(usize, &mut dyn FnMut() -> f64, &[Vec3]) -> Vec<Vec3>,
        copy: impl Fn(&Polyhedron, &Arc<str>, f64, Vec<Vec3>, &[Vec<u32>]) -> Result<Polyhedron>,
        same: impl Fn(usize, &Polyhedron, &Polyhedron, &Polyhedron),
    ) {
        let shapes = copy_shapes();
        let mut seed = seed;
        let mut rnd = || unit_random(&mut seed);
        let name: Arc<str> = Arc::from("copy");
        let (mut copied, mut refused) = (0, 0);
        for case in 0..3000 {
            let (v, f) = &shapes[case % shapes.len()];
            let template = Polyhedron::new("template", 0.5, v.clone(), f.clone()).unwrap();
            let mut verts = place(case, &mut rnd, v);
            let mut faces = f.clone();
            let mut k = 0.25;
            match case % 53 {
                11 => k = 1.5,
                23 => verts[1].y = f64::NAN,
                37 => {
                    verts.pop();
                }
                41 => faces.swap(0, 1),
                _ => {}
            }
            let got = copy(&template, &name, k, verts.clone(), &faces);
            let want = Polyhedron::new("copy", k, verts, faces);
            match (&got, &want) {
                (Ok(a), Ok(b)) => {
                    copied += 1;
                    same(case, a, b, &template);
                }
                (Err(a), Err(b)) => {
                    refused += 1;
                    assert_eq!(a.to_string(), b.to_string(), "case {case}");
                }
                _ => panic!("case {case}: copy {got:?}, new {want:?}"),
            }
        }
        assert!(
            copied > 2000 && refused > 100,
            "{copied} copied, {refused} refused"
        );
    }

    /// `Polyhedron::like` (its copy path, `copy_of`, and the draft it
    /// falls back on) against `Polyhedron::new` of the same vertices and
    /// faces: the same polyhedron bit for bit, or the same error, for
    /// templates with faces given either way round, under random affine
    /// maps (positive and negative determinants, near-singular ones that
    /// merge vertices or flatten faces, a uniform scale), bad `k`, a
    /// non-finite vertex, a vertex too few and faces not the template's.
    #[test]
    fn copies_are_what_new_builds() {
        let place = |case: usize, rnd: &mut dyn FnMut() -> f64, v: &[Vec3]| {
            let mut m = [[0.0; 3]; 3];
            for row in &mut m {
                for x in row.iter_mut() {
                    *x = rnd();
                }
            }
            match case % 7 {
                // Nearly singular: one axis squashed.
                5 => {
                    for x in &mut m[(case / 7) % 3] {
                        *x *= 1e-12;
                    }
                }
                // A uniform scale and a translation only.
                6 => m = [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]],
                _ => {}
            }
            let t = Vec3::new(rnd() * 1e3, rnd() * 1e3, rnd());
            v.iter()
                .map(|p| {
                    Vec3::new(
                        m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z,
                        m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z,
                        m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z,
                    ) + t
                })
                .collect()
        };
        let same = |case: usize, a: &Polyhedron, b: &Polyhedron, _: &Polyhedron| {
            assert_eq!(a, b, "case {case}");
            let bits = |p: &Polyhedron| -> Vec<u64> {
                p.planes()
                    .flat_map(|q| [q.normal.x, q.normal.y, q.normal.z, q.offset])
                    .map(f64::to_bits)
                    .collect()
            };
            assert_eq!(bits(a), bits(b), "case {case}");
        };
        copies_against_new(0x5eed_c0de, place, Polyhedron::like, same);
    }

    /// A translated copy is the polyhedron `Polyhedron::new` builds from
    /// its vertices but for its planes, which keep the template's normals
    /// (Newell's of the moved vertices differ only by their rounding):
    /// the same vertices, faces, edges and bounds, normals within 1e-13 of
    /// the polyhedron's scale over its size of `new`'s, the two planes
    /// within 1e-13 of the scale of each other at the face's vertices,
    /// and the same errors, word for word. Translations up to 1e6 times
    /// the shape, and a k out of range, a NaN, a vertex too few, faces not
    /// the template's.
    #[test]
    fn translated_copies_keep_the_templates_normals() {
        let place = |case: usize, rnd: &mut dyn FnMut() -> f64, v: &[Vec3]| {
            let reach = [1.0, 1e3, 1e6][case % 3];
            let t = Vec3::new(rnd() * reach, rnd() * reach, rnd() * reach);
            v.iter().map(|&p| p + t).collect()
        };
        let same = |case: usize, a: &Polyhedron, b: &Polyhedron, template: &Polyhedron| {
            assert_eq!(a.vertices, b.vertices, "case {case}");
            assert_eq!(a.faces, b.faces, "case {case}");
            assert_eq!(a.edges, b.edges, "case {case}");
            assert_eq!((a.min, a.max, a.k), (b.min, b.max, b.k), "case {case}");
            let scale = (a.max - a.min)
                .max_abs()
                .max(a.max.max_abs())
                .max(a.min.max_abs());
            for (((p, q), r), f) in a
                .planes()
                .zip(b.planes())
                .zip(template.planes())
                .zip(a.faces.iter())
            {
                if case % 53 != 41 {
                    assert_eq!(p.normal, r.normal, "case {case}");
                }
                // (The moved vertices are rounded to the scale's last
                // bits: Newell's normal of them is off by that over the
                // shape's size.)
                let size = (a.max - a.min).max_abs();
                assert!(
                    (p.normal - q.normal).max_abs() <= 1e-13 * scale / size,
                    "case {case}"
                );
                // Where the face is, the planes agree to the scale's
                // rounding.
                for &vi in &f.vertices[..] {
                    let x = a.vertices[vi as usize];
                    let d = (p.distance(x) - q.distance(x)).abs();
                    assert!(d <= 1e-13 * scale, "case {case}: {d}");
                }
            }
        };
        copies_against_new(0x7a11_5eed, place, Polyhedron::translated, same);
    }

    #[test]
    fn faces_are_clockwise_from_outside() {
        for mixed in [false, true] {
            let c = unit_cube(mixed);
            assert_eq!(c.edges.len(), 12);
            for (f, plane) in c.faces.iter().zip(c.planes()) {
                let p = |i: usize| c.vertices[f.vertices[i] as usize];
                let n = (p(0) - p(1)).cross(p(2) - p(1));
                assert!(n.dot(plane.normal) > 0.0, "paper's N must point out");
                let centre = Vec3::new(0.5, 0.5, 0.5);
                assert!(plane.distance(centre) < 0.0);
            }
        }
    }

    #[test]
    fn rejects_non_convex_and_open() {
        let c = unit_cube(false);
        let mut v = c.vertices.clone();
        v[6] = Vec3::new(0.6, 0.6, 0.4); // dent the top corner inwards
        let f: Vec<Vec<u32>> = c.faces.iter().map(|f| f.vertices.to_vec()).collect();
        let e = Polyhedron::new("dent", 0.5, v.to_vec(), f.clone()).unwrap_err();
        assert_eq!(e.kind, ErrorKind::BadPolyhedron);
        let e = Polyhedron::new("open", 0.5, c.vertices.to_vec(), f[..5].to_vec()).unwrap_err();
        assert!(e.message.contains("not closed"), "{}", e.message);
    }

    /// A repeated vertex is found pair by pair among a few vertices as
    /// by the sorted walk, and named as the walk names it: every vertex of
    /// a cube moved onto every other, within the tolerance and just beyond
    /// it; and among 20 vertices (the walk alone).
    #[test]
    fn repeated_vertices_are_found_among_few_and_many() {
        let c = unit_cube(false);
        let f: Vec<Vec<u32>> = c.faces.iter().map(|f| f.vertices.to_vec()).collect();
        let tol = SHAPE_TOLERANCE * 1.0;
        for i in 0..8 {
            for j in 0..8 {
                if i == j {
                    continue;
                }
                for (off, repeat) in [(0.5 * tol, true), (2.0 * tol, false)] {
                    let mut v = c.vertices.to_vec();
                    v[i] = v[j] + Vec3::new(off, -off, off);
                    let (a, b) = (i.min(j), i.max(j));
                    // (Beyond the tolerance the collapsed cube fails later
                    // checks, not this one.)
                    let named = match Draft::new("d", 0.5, v.clone(), &f) {
                        Err(e) if e.message.contains("same point") => Some(e.message),
                        _ => None,
                    };
                    let want = format!("vertices {a} and {b} are the same point");
                    assert_eq!(named, repeat.then_some(want), "{i} on {j} + {off}");
                }
            }
        }
        // Twenty vertices on a circle, two of them repeated: beyond the
        // pair-by-pair test's size.
        let mut v: Vec<Vec3> = (0..20)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / 20.0;
                Vec3::new(t.cos(), t.sin(), 0.0)
            })
            .collect();
        v[13] = v[4];
        let Err(e) = Draft::new("many", 0.5, v, &f) else {
            panic!("the repeat among 20 vertices was not found");
        };
        assert_eq!(e.message, "vertices 4 and 13 are the same point");
    }
}
