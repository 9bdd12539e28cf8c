//! The convex hull of a point set, as polygon faces.
//!
//! Incremental construction with conflict lists: a first tetrahedron from
//! four non-coplanar points; every other point waits on a face it sees
//! (strictly: [`side_of_plane`] positive), or is dropped as inside; then
//! each waiting point, in input order, replaces the patch of faces it sees
//! (walked from its face) by a cone of triangles from the patch's horizon
//! to it, and the points that waited on the removed faces wait on a new
//! face they see (or, rarely, any face they see; else they are inside). Every visibility and coplanarity decision goes through the exact
//! predicate [`side_of_plane`], so the result is exactly convex on the input
//! doubles. Adjacent triangles that are exactly coplanar are then merged
//! into one polygon face (the hull of a cube's 8 corners has 6 quads), and
//! vertices exactly on a hull edge between two others are dropped. Points
//! inside the hull, or on its surface without being corners, are dropped.

use crate::geom::{side_of_plane, Sign, Vec3};
use std::collections::HashMap;

use super::primitives::Mesh;

/// Why a hull could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum HullError {
    /// Two input points (0-based indices) are the same point, within the
    /// shape tolerance.
    Duplicate(usize, usize),
    /// All points are coplanar (or there are fewer than 4).
    Flat,
    /// A coordinate is not finite.
    NotFinite(usize),
}

impl std::fmt::Display for HullError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            HullError::Duplicate(a, b) => write!(f, "hull points {a} and {b} are the same point"),
            HullError::Flat => write!(
                f,
                "a hull needs at least 4 points, and there are fewer than 4 non-coplanar points"
            ),
            HullError::NotFinite(i) => write!(f, "hull point {i} is not finite"),
        }
    }
}

fn collinear(a: Vec3, b: Vec3, c: Vec3) -> bool {
    let o = |p: (f64, f64), q: (f64, f64), r: (f64, f64)| {
        robust::orient2d(
            robust::Coord { x: p.0, y: p.1 },
            robust::Coord { x: q.0, y: q.1 },
            robust::Coord { x: r.0, y: r.1 },
        ) == 0.0
    };
    o((a.x, a.y), (b.x, b.y), (c.x, c.y))
        && o((a.y, a.z), (b.y, b.z), (c.y, c.z))
        && o((a.z, a.x), (b.z, b.x), (c.z, c.x))
}

/// Repeated points: the rule [`crate::Polyhedron::new`] applies to
/// vertices (the same tolerance, the same pair named).
fn find_duplicate(points: &[Vec3]) -> Option<(usize, usize)> {
    let (_, _, tol) = crate::model::extent(points);
    crate::model::repeated_pair(points, tol)
}

/// The convex hull of `points`: vertices (a subset of the points, in input
/// order) and polygon faces (wound clockwise seen from outside).
pub fn convex_hull(points: &[Vec3]) -> Result<Mesh, HullError> {
    if let Some(i) = points.iter().position(|p| !p.is_finite()) {
        return Err(HullError::NotFinite(i));
    }
    if points.len() < 4 {
        return Err(HullError::Flat);
    }
    if let Some((a, b)) = find_duplicate(points) {
        return Err(HullError::Duplicate(a, b));
    }
    // The first tetrahedron.
    let p = points;
    let i0 = 0;
    let i1 = 1;
    let i2 = (2..p.len())
        .find(|&i| !collinear(p[i0], p[i1], p[i]))
        .ok_or(HullError::Flat)?;
    let i3 = (2..p.len())
        .find(|&i| side_of_plane(p[i0], p[i1], p[i2], p[i]) != Sign::Zero)
        .ok_or(HullError::Flat)?;
    let mut hull = Builder::default();
    // Faces clockwise from outside: side_of_plane(face, inside) is Negative.
    let (a, b, c) = if side_of_plane(p[i0], p[i1], p[i2], p[i3]) == Sign::Negative {
        (i0, i1, i2)
    } else {
        (i0, i2, i1)
    };
    let d = i3;
    hull.add([a, b, c]);
    // The other three faces: each edge of abc reversed, with d.
    hull.add([b, a, d]);
    hull.add([c, b, d]);
    hull.add([a, c, d]);
    // Conflict lists: each point not yet on the hull waits on one face it
    // sees; a point that sees no face is inside and dropped.
    hull.waiting = vec![NONE; p.len()];
    let first: Vec<usize> = (0..4).collect();
    for i in 0..p.len() {
        if i != i0 && i != i1 && i != i2 && i != i3 {
            hull.assign(p, i, &first);
        }
    }
    for i in 0..p.len() {
        if hull.waiting[i] != NONE {
            hull.insert(p, i);
        }
    }
    Ok(hull.finish(p))
}

/// No face: a point that waits on none.
const NONE: usize = usize::MAX;

#[derive(Default)]
struct Builder {
    faces: Vec<[usize; 3]>,
    alive: Vec<bool>,
    /// Directed edge -> the live face that has it.
    edges: HashMap<(usize, usize), usize>,
    /// Per face: the points waiting on it (they see it).
    conflicts: Vec<Vec<usize>>,
    /// Per point: the face it waits on, or [`NONE`].
    waiting: Vec<usize>,
    /// Per face: the last point whose visible set included it.
    stamp: Vec<usize>,
}

impl Builder {
    fn add(&mut self, f: [usize; 3]) -> usize {
        let id = self.faces.len();
        self.faces.push(f);
        self.alive.push(true);
        self.conflicts.push(Vec::new());
        self.stamp.push(NONE);
        for k in 0..3 {
            self.edges.insert((f[k], f[(k + 1) % 3]), id);
        }
        id
    }

    fn remove(&mut self, id: usize) {
        self.alive[id] = false;
        let f = self.faces[id];
        for k in 0..3 {
            let e = (f[k], f[(k + 1) % 3]);
            if self.edges.get(&e) == Some(&id) {
                self.edges.remove(&e);
            }
        }
    }

    fn sees(&self, p: &[Vec3], f: usize, q: Vec3) -> bool {
        let [a, b, c] = self.faces[f];
        side_of_plane(p[a], p[b], p[c], q) == Sign::Positive
    }

    /// Puts point `i` on the conflict list of a face among `candidates`
    /// that it sees, else of any live face it sees, else drops it (inside).
    fn assign(&mut self, p: &[Vec3], i: usize, candidates: &[usize]) {
        let q = p[i];
        let found = candidates
            .iter()
            .copied()
            .find(|&f| self.alive[f] && self.sees(p, f, q))
            .or_else(|| (0..self.faces.len()).find(|&f| self.alive[f] && self.sees(p, f, q)));
        match found {
            Some(f) => {
                self.waiting[i] = f;
                self.conflicts[f].push(i);
            }
            None => self.waiting[i] = NONE,
        }
    }

    /// Adds point `i` (which sees the face it waits on) to the hull.
    fn insert(&mut self, p: &[Vec3], i: usize) {
        let q = p[i];
        let start = self.waiting[i];
        self.waiting[i] = NONE;
        // The faces `q` sees form a connected patch: walk it from `start`.
        let mut visible = vec![start];
        self.stamp[start] = i;
        let mut at = 0;
        while at < visible.len() {
            let t = self.faces[visible[at]];
            at += 1;
            for k in 0..3 {
                let (u, v) = (t[k], t[(k + 1) % 3]);
                if let Some(&g) = self.edges.get(&(v, u)) {
                    if self.stamp[g] != i && self.sees(p, g, q) {
                        self.stamp[g] = i;
                        visible.push(g);
                    }
                }
            }
        }
        let mut horizon = Vec::new();
        for &f in &visible {
            let t = self.faces[f];
            for k in 0..3 {
                let (u, v) = (t[k], t[(k + 1) % 3]);
                let other = self.edges.get(&(v, u)).copied();
                if other.is_none_or(|o| self.stamp[o] != i) {
                    horizon.push((u, v));
                }
            }
        }
        let mut orphans = Vec::new();
        for &f in &visible {
            orphans.append(&mut self.conflicts[f]);
            self.remove(f);
        }
        let new: Vec<usize> = horizon
            .into_iter()
            .map(|(u, v)| self.add([u, v, i]))
            .collect();
        for o in orphans {
            if o != i && self.waiting[o] != NONE {
                self.assign(p, o, &new);
            }
        }
    }

    /// Merges coplanar neighbours into polygons, drops vertices on edges,
    /// and renumbers the used points.
    fn finish(self, p: &[Vec3]) -> Mesh {
        let live: Vec<usize> = (0..self.faces.len()).filter(|&f| self.alive[f]).collect();
        let mut parent: Vec<usize> = (0..self.faces.len()).collect();
        fn root(parent: &mut [usize], mut x: usize) -> usize {
            while parent[x] != x {
                parent[x] = parent[parent[x]];
                x = parent[x];
            }
            x
        }
        for &f in &live {
            let [a, b, c] = self.faces[f];
            for k in 0..3 {
                let t = self.faces[f];
                let (u, v) = (t[k], t[(k + 1) % 3]);
                let Some(&g) = self.edges.get(&(v, u)) else {
                    continue;
                };
                let opposite = self.faces[g]
                    .iter()
                    .copied()
                    .find(|&w| w != u && w != v)
                    .unwrap_or(u);
                if side_of_plane(p[a], p[b], p[c], p[opposite]) == Sign::Zero {
                    let (rf, rg) = (root(&mut parent, f), root(&mut parent, g));
                    parent[rf] = rg;
                }
            }
        }
        // Each group's boundary: its directed edges whose reverse is not in
        // the group, chained into a cycle.
        let mut groups: HashMap<usize, Vec<usize>> = HashMap::new();
        for &f in &live {
            let r = root(&mut parent, f);
            groups.entry(r).or_default().push(f);
        }
        let mut keys: Vec<usize> = groups.keys().copied().collect();
        keys.sort_unstable();
        let mut polygons: Vec<Vec<usize>> = Vec::new();
        for key in keys {
            let members = &groups[&key];
            let mut next: HashMap<usize, usize> = HashMap::new();
            let in_group: std::collections::HashSet<usize> = members.iter().copied().collect();
            for &f in members {
                let t = self.faces[f];
                for k in 0..3 {
                    let (u, v) = (t[k], t[(k + 1) % 3]);
                    let twin = self.edges.get(&(v, u)).copied();
                    if !twin.is_some_and(|g| in_group.contains(&g)) {
                        next.insert(u, v);
                    }
                }
            }
            let start = *next.keys().min().unwrap_or(&0);
            let mut poly = vec![start];
            let mut at = start;
            while let Some(&n) = next.get(&at) {
                if n == start || poly.len() > next.len() {
                    break;
                }
                poly.push(n);
                at = n;
            }
            polygons.push(poly);
        }
        // Drop vertices exactly on the line of their two neighbours.
        let mut on_edge = vec![false; p.len()];
        for poly in &polygons {
            let n = poly.len();
            for k in 0..n {
                let (a, b, c) = (poly[(k + n - 1) % n], poly[k], poly[(k + 1) % n]);
                if collinear(p[a], p[b], p[c]) {
                    on_edge[b] = true;
                }
            }
        }
        let mut index = vec![u32::MAX; p.len()];
        let mut vertices = Vec::new();
        for poly in &polygons {
            for &v in poly {
                if !on_edge[v] && index[v] == u32::MAX {
                    index[v] = 0;
                }
            }
        }
        for (v, slot) in index.iter_mut().enumerate() {
            if *slot == 0 {
                *slot = vertices.len() as u32;
                vertices.push(p[v]);
            }
        }
        let faces = polygons
            .into_iter()
            .map(|poly| {
                poly.into_iter()
                    .filter(|&v| !on_edge[v])
                    .map(|v| index[v])
                    .collect()
            })
            .collect();
        Mesh { vertices, faces }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Polyhedron;
    use proptest::prelude::*;

    fn cube_corners() -> Vec<Vec3> {
        let mut v = Vec::new();
        for i in 0..8 {
            v.push(Vec3::new(
                (i & 1) as f64,
                ((i >> 1) & 1) as f64,
                ((i >> 2) & 1) as f64,
            ));
        }
        v
    }

    #[test]
    fn cube_corners_give_six_quads() {
        let m = convex_hull(&cube_corners()).unwrap();
        assert_eq!(m.vertices.len(), 8);
        assert_eq!(m.faces.len(), 6);
        assert!(m.faces.iter().all(|f| f.len() == 4), "{:?}", m.faces);
        let p = Polyhedron::new("hull", 0.5, m.vertices, m.faces).unwrap();
        assert_eq!(p.edges.len(), 12);
    }

    #[test]
    fn inner_and_edge_points_are_dropped() {
        let mut pts = cube_corners();
        pts.push(Vec3::new(0.5, 0.5, 0.5)); // inside
        pts.push(Vec3::new(0.5, 0.0, 0.0)); // on an edge
        pts.push(Vec3::new(0.5, 0.5, 1.0)); // on a face
        pts.insert(3, Vec3::new(0.5, 0.0, 1.0)); // on an edge, early
        let m = convex_hull(&pts).unwrap();
        assert_eq!((m.vertices.len(), m.faces.len()), (8, 6));
        Polyhedron::new("hull", 0.5, m.vertices, m.faces).unwrap();
    }

    #[test]
    fn degenerate_inputs() {
        assert_eq!(convex_hull(&cube_corners()[..3]), Err(HullError::Flat));
        let flat: Vec<Vec3> = (0..10)
            .map(|i| Vec3::new(i as f64, (i * i) as f64, 0.0))
            .collect();
        assert_eq!(convex_hull(&flat), Err(HullError::Flat));
        let line: Vec<Vec3> = (0..10)
            .map(|i| Vec3::new(i as f64, 2.0 * i as f64, 3.0 * i as f64))
            .collect();
        assert_eq!(convex_hull(&line), Err(HullError::Flat));
        let mut dup = cube_corners();
        dup.push(dup[5]);
        assert_eq!(convex_hull(&dup), Err(HullError::Duplicate(5, 8)));
        let mut nan = cube_corners();
        nan[2].y = f64::NAN;
        assert_eq!(convex_hull(&nan), Err(HullError::NotFinite(2)));
        assert!(HullError::Flat
            .to_string()
            .contains("fewer than 4 non-coplanar points"));
    }

    #[test]
    fn octahedron_and_tetrahedron() {
        let o = vec![
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 0.0, -1.0),
        ];
        let m = convex_hull(&o).unwrap();
        assert_eq!((m.vertices.len(), m.faces.len()), (6, 8));
        let t = &cube_corners()[..4];
        // (0,0,0) (1,0,0) (0,1,0) (1,1,0) are coplanar.
        assert_eq!(convex_hull(t), Err(HullError::Flat));
        let t = [
            cube_corners()[0],
            cube_corners()[1],
            cube_corners()[2],
            cube_corners()[4],
        ];
        let m = convex_hull(&t).unwrap();
        assert_eq!((m.vertices.len(), m.faces.len()), (4, 4));
    }

    /// The hull of random points contains all of them, its vertices are a
    /// subset of them, and it is a valid convex polyhedron.
    #[test]
    fn random_points_hull() {
        let mut runner = crate::resolve::seeded_runner(64, 11);
        // Small integer grids make many coplanar and collinear cases.
        let coord = prop_oneof![(-3i32..=3).prop_map(|x| x as f64), -3.0..3.0f64];
        let pt = (coord.clone(), coord.clone(), coord).prop_map(|(x, y, z)| Vec3::new(x, y, z));
        runner
            .run(&proptest::collection::vec(pt, 4..60), |pts| {
                let mut uniq: Vec<Vec3> = Vec::new();
                for p in pts {
                    if !uniq.contains(&p) {
                        uniq.push(p);
                    }
                }
                match convex_hull(&uniq) {
                    Err(HullError::Flat) => {
                        // Then all points are coplanar indeed.
                        let (a, b) = (uniq[0], uniq[1]);
                        let c = uniq.iter().copied().find(|&c| !collinear(a, b, c));
                        if let Some(c) = c {
                            prop_assert!(uniq
                                .iter()
                                .all(|&d| side_of_plane(a, b, c, d) == Sign::Zero));
                        }
                    }
                    Err(e) => prop_assert!(false, "{e}"),
                    Ok(m) => {
                        for v in &m.vertices {
                            prop_assert!(uniq.contains(v));
                        }
                        let p = Polyhedron::new("h", 0.5, m.vertices.clone(), m.faces.clone())
                            .map_err(|e| TestCaseError::fail(e.to_string()))?;
                        // Every input point inside or on every face (exact).
                        for f in p.faces.iter() {
                            let q = |i: usize| p.vertices[f.vertices[i] as usize];
                            for &d in &uniq {
                                prop_assert!(side_of_plane(q(0), q(1), q(2), d) != Sign::Positive);
                            }
                            // Faces are merged: no two adjacent faces coplanar.
                        }
                        for e in p.edges.iter() {
                            let (f, g) =
                                (&p.faces[e.faces[0] as usize], &p.faces[e.faces[1] as usize]);
                            let q = |i: usize| p.vertices[f.vertices[i] as usize];
                            let other = g
                                .vertices
                                .iter()
                                .map(|&i| p.vertices[i as usize])
                                .find(|&v| side_of_plane(q(0), q(1), q(2), v) != Sign::Zero);
                            prop_assert!(other.is_some(), "adjacent coplanar faces not merged");
                        }
                    }
                }
                Ok(())
            })
            .unwrap();
    }
}
