//! The light pass (the paper's k = 1, Fig. 2): shadow volumes of the
//! polyhedra, the broad phase that finds which polyhedron may shadow which,
//! and the shadow polygons on faces and on the ground.
//!
//! The shadow volume of a caster C is `SV_C = {x : x + tL meets C for some
//! t > 0}`, the extrusion of C away from the light. It is convex: the
//! half-spaces of C's faces with `N.L >= 0` and of the planes through C's
//! light silhouette edges (between a face with `N.L > 0` and one with
//! `N.L <= 0`) parallel to L. The shadow of C on a lit face F is
//! `F ∩ SV_C`, a convex polygon (F clipped by those planes; a face entirely
//! inside, the paper's `Fs`, simply survives the clipping whole). The
//! shadow on the ground is C projected along L onto z = 0: the convex hull
//! of its projected vertices.

use super::clip::{clip, PVert};
use crate::geom::{max_num, min_num, orient2d, Point2, Sign, Vec3};
use crate::model::Polyhedron;

/// One bounding plane of a shadow volume: inside is `n.x - off <= 0`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SvPlane {
    pub n: Vec3,
    pub off: f64,
    /// For a silhouette plane, the silhouette edge it goes through.
    pub edge: Option<[Vec3; 2]>,
}

/// The shadow volume of one polyhedron.
#[derive(Clone, Debug, Default)]
pub(crate) struct ShadowVolume {
    pub planes: Vec<SvPlane>,
}

/// How far from 0 `N.L` of a face may be for the shadow volume to treat the
/// face as parallel to the light (see the crate docs, "Tolerances").
pub const GRAZING: f64 = 1e-10;

/// The shadow volume of `p` under the light `l`; `cos[f]` is `N.L` of
/// face `f`.
///
/// Faces with `|N.L| <= GRAZING` count as parallel to the light: they bound
/// the volume with their own planes and no silhouette edge runs between
/// two of them. Without that margin, rounding can make one of two faces
/// parallel to the light "lit" and the other "unlit", and the plane through
/// their common edge — an edge along the light — has no defined direction.
pub(crate) fn shadow_volume(p: &Polyhedron, cos: &[f64], l: Vec3) -> ShadowVolume {
    let mut planes = Vec::with_capacity(p.faces.len() + p.edges.len() / 2);
    for (f, plane) in p.planes().enumerate() {
        if cos[f] >= -GRAZING {
            planes.push(SvPlane {
                n: plane.normal,
                off: plane.offset,
                edge: None,
            });
        }
    }
    for e in p.edges.iter() {
        let (c0, c1) = (cos[e.faces[0] as usize], cos[e.faces[1] as usize]);
        if (c0 > GRAZING) == (c1 > GRAZING) {
            continue;
        }
        let a = p.vertices[e.vertices[0] as usize];
        let b = p.vertices[e.vertices[1] as usize];
        let Some(mut n) = (b - a).cross(l).normalized() else {
            continue;
        };
        // Outward: away from the solid. The outward normals of the planes
        // through the edge that support the solid are the positive
        // combinations of the two faces' normals; the one parallel to the
        // light is `c_lit N_unlit - c_unlit N_lit` (its dot with L is 0),
        // so n must point the same way.
        let (n0, n1) = (
            p.normals[e.faces[0] as usize],
            p.normals[e.faces[1] as usize],
        );
        let outward = if c0 > GRAZING {
            n1 * c0 - n0 * c1
        } else {
            n0 * c1 - n1 * c0
        };
        if n.dot(outward) < 0.0 {
            n = -n;
        }
        planes.push(SvPlane {
            n,
            off: n.dot(a),
            edge: Some([a, b]),
        });
    }
    ShadowVolume { planes }
}

/// The receiving surface's plane, for projecting silhouette edges onto it
/// along the light (so that the shadow's edges have canonical sources).
pub(crate) struct Receiver<'a> {
    /// Outward unit normal of the surface.
    pub n: Vec3,
    pub off: f64,
    /// Exact test: the point lies on the surface's plane.
    pub on_plane: &'a dyn Fn(Vec3) -> bool,
}

impl Receiver<'_> {
    fn project(&self, p: Vec3, l: Vec3) -> Option<Vec3> {
        if (self.on_plane)(p) {
            return Some(p);
        }
        let s = (self.n.dot(p) - self.off) / self.n.dot(l);
        let q = p - l * s;
        q.is_finite().then_some(q)
    }
}

/// Quick rejection before [`clip_to_volume`]: every point (of a face) is
/// outside one plane of the volume, so the face gets no shadow from it.
pub(crate) fn misses_volume(sv: &ShadowVolume, verts: &[Vec3], idx: &[u32]) -> bool {
    sv.planes.iter().any(|pl| {
        idx.iter()
            .all(|&i| pl.n.dot(verts[i as usize]) - pl.off > 0.0)
    })
}

/// Clips `poly` (a polygon on the receiver) to the shadow volume, in
/// place; returns whether anything is left. `tmp` is scratch space.
pub(crate) fn clip_to_volume(
    poly: &mut Vec<PVert>,
    tmp: &mut Vec<PVert>,
    sv: &ShadowVolume,
    l: Vec3,
    receiver: &Receiver,
) -> bool {
    for pl in &sv.planes {
        let dist = |x: Vec3| pl.n.dot(x) - pl.off;
        if poly.iter().all(|v| dist(v.p) <= 0.0) {
            continue;
        }
        let src = pl.edge.and_then(|[a, b]| {
            let (pa, pb) = (receiver.project(a, l)?, receiver.project(b, l)?);
            (pa != pb).then_some([pa, pb])
        });
        clip(poly, dist, src, tmp);
        std::mem::swap(poly, tmp);
        if poly.len() < 3 {
            poly.clear();
            return false;
        }
    }
    true
}

/// The shadow of `p` on the ground z = 0 under the light `l` (`l.z > 0`):
/// the convex hull of its vertices projected along `l`, clipped to the
/// square of half-size `far` around `centre` when it reaches beyond (see
/// the crate docs, "Tolerances"). Written to `out`; `tmp` is scratch.
pub(crate) fn ground_shadow(
    p: &Polyhedron,
    l: Vec3,
    far: f64,
    centre: Vec3,
    pts: &mut (Vec<Point2>, Vec<Point2>),
    out: &mut Vec<PVert>,
    tmp: &mut Vec<PVert>,
) {
    out.clear();
    let (pts, hbuf) = (&mut pts.0, &mut pts.1);
    pts.clear();
    let s_max = 4.0 * far;
    for &v in &p.vertices {
        let s = if v.z == 0.0 {
            0.0
        } else {
            (v.z / l.z).min(s_max)
        };
        let q = if s == 0.0 { v } else { v - l * s };
        pts.push(Point2::new(q.x, q.y));
    }
    hull(pts, hbuf);
    if pts.len() < 3 {
        return;
    }
    super::clip::polygon(pts.iter().map(|q| Vec3::new(q.u, q.v, 0.0)), out);
    let (x0, x1, y0, y1) = (
        centre.x - far,
        centre.x + far,
        centre.y - far,
        centre.y + far,
    );
    let beyond = pts
        .iter()
        .any(|q| q.u < x0 || q.u > x1 || q.v < y0 || q.v > y1);
    if beyond {
        let walls: [&dyn Fn(Vec3) -> f64; 4] =
            [&|x| x.x - x1, &|x| x0 - x.x, &|x| x.y - y1, &|x| y0 - x.y];
        for w in walls {
            clip(out, w, None, tmp);
            std::mem::swap(out, tmp);
            if out.len() < 3 {
                out.clear();
                return;
            }
        }
    }
}

/// Convex hull in place (Andrew's monotone chain with the exact `orient2d`),
/// counter-clockwise seen from +z, no repeated or collinear points.
/// `h` is scratch space.
pub(crate) fn hull(pts: &mut Vec<Point2>, h: &mut Vec<Point2>) {
    // Unstable is enough: points that compare equal are equal, and go.
    pts.sort_unstable_by(|a, b| a.u.total_cmp(&b.u).then(a.v.total_cmp(&b.v)));
    pts.dedup();
    if pts.len() < 3 {
        return;
    }
    h.clear();
    let add = |h: &mut Vec<Point2>, start: usize, q: Point2| {
        while h.len() >= start + 2 && orient2d(h[h.len() - 2], h[h.len() - 1], q) != Sign::Positive
        {
            h.pop();
        }
        h.push(q);
    };
    for &q in pts.iter() {
        add(h, 0, q);
    }
    h.pop();
    let start = h.len();
    for &q in pts.iter().rev() {
        add(h, start, q);
    }
    h.pop();
    std::mem::swap(pts, h);
}

/// Light-space bounds of a polyhedron: two coordinates across the light
/// and the extent along it (larger is nearer the light).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LightBox {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub d: [f64; 2],
}

/// An orthonormal basis across the light.
pub(crate) fn light_basis(l: Vec3) -> (Vec3, Vec3) {
    let helper = if l.x.abs() < 0.6 { Vec3::X } else { Vec3::Y };
    let e1 = l.cross(helper).normalized().unwrap_or(Vec3::Y);
    let e2 = l.cross(e1).normalized().unwrap_or(Vec3::Z);
    (e1, e2)
}

/// Light-space bounds of a set of points.
pub(crate) fn light_box(pts: impl Iterator<Item = Vec3>, basis: (Vec3, Vec3), l: Vec3) -> LightBox {
    let mut b = LightBox {
        a: [f64::INFINITY, f64::NEG_INFINITY],
        b: [f64::INFINITY, f64::NEG_INFINITY],
        d: [f64::INFINITY, f64::NEG_INFINITY],
    };
    for p in pts {
        let (x, y, z) = (p.dot(basis.0), p.dot(basis.1), p.dot(l));
        b.a = [min_num(b.a[0], x), max_num(b.a[1], x)];
        b.b = [min_num(b.b[0], y), max_num(b.b[1], y)];
        b.d = [min_num(b.d[0], z), max_num(b.d[1], z)];
    }
    b
}

/// Whether the caster's box can shadow the receiver's: overlapping across
/// the light, and part of the caster nearer the light than part of the
/// receiver.
pub(crate) fn may_shadow(caster: &LightBox, receiver: &LightBox) -> bool {
    caster.a[0] <= receiver.a[1]
        && receiver.a[0] <= caster.a[1]
        && caster.b[0] <= receiver.b[1]
        && receiver.b[0] <= caster.b[1]
        && caster.d[1] > receiver.d[0]
}

/// Up to this many polyhedra, [`PairGrid`] is one cell: every pair is
/// tried (cheaper for small scenes than building a grid).
const ALL_PAIRS_MAX: usize = 64;

/// Puts one receiver's casters in order of `rank` (distinct ranks,
/// `by_rank` its inverse; `None`: of their own indices): plain integers
/// sorted (a run of pairs sorted by a key cost four times as much).
fn order_casters(casters: &mut [u32], rank: Option<(&[u32], &[u32])>) {
    match rank {
        None => casters.sort_unstable(),
        Some((rank, by_rank)) => {
            for c in casters.iter_mut() {
                *c = rank[*c as usize];
            }
            casters.sort_unstable();
            for c in casters.iter_mut() {
                *c = by_rank[*c as usize];
            }
        }
    }
}

/// The boxes across the light in a uniform grid, to find the pairs of
/// polyhedra whose light boxes allow a shadow receiver by receiver (no
/// all-pairs loop: cost ~ n + pairs for boxes of similar size).
///
/// Each receiver's casters are found from its own cells, so that the
/// pairs come grouped by receiver with no sort of all of them (a million
/// and more for a forest under a low sun, or a million boxes: sorting
/// them, or moving them in place to their receivers, cost a tenth of the
/// whole print), and ranges of receivers can go to different threads.
pub(crate) struct PairGrid<'b> {
    boxes: &'b [LightBox],
    /// The casters' ranks and their order (`by_rank[rank[c]] == c`), if
    /// ranked.
    rank: Option<(Vec<u32>, Vec<u32>)>,
    x0: f64,
    y0: f64,
    cell_a: f64,
    cell_b: f64,
    gx: usize,
    gy: usize,
    /// Compressed cell lists, each in four parts: part `k` of cell `c` is
    /// `items[count[4 c + k]..count[4 c + k + 1]]`, in the casters' order
    /// (rank, else index).
    count: Vec<u32>,
    items: Vec<u32>,
    /// When the ranks follow the near ends of the boxes along the light
    /// (`d[0]`, all finite: the light pass's nearest-first order), a bound
    /// on how far below a receiver's near end a caster's can lie and still
    /// reach beyond it (`d[1] > d[0]` of the receiver): twice the deepest
    /// box, and some. A part's casters below it are skipped by a binary
    /// search, none tried.
    reach: Option<f64>,
}

impl<'b> PairGrid<'b> {
    /// The grid of `boxes`; each receiver's casters will come in the order
    /// `by_rank` (every polyhedron once; `None`: of index).
    pub(crate) fn new(boxes: &'b [LightBox], by_rank: Option<Vec<u32>>) -> PairGrid<'b> {
        let n = boxes.len().max(1);
        let rank = by_rank.map(|by_rank| {
            let mut rank = vec![0u32; by_rank.len()];
            for (r, &c) in by_rank.iter().enumerate() {
                rank[c as usize] = r as u32;
            }
            (rank, by_rank)
        });
        let mut g = PairGrid {
            boxes,
            rank,
            x0: 0.0,
            y0: 0.0,
            cell_a: 1.0,
            cell_b: 1.0,
            gx: 1,
            gy: 1,
            count: Vec::new(),
            items: Vec::new(),
            reach: None,
        };
        // Few boxes: one cell, every pair tried.
        if boxes.len() > ALL_PAIRS_MAX {
            let (mut x0, mut x1, mut y0, mut y1) = (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            );
            let (mut mean_a, mut mean_b) = (0.0, 0.0);
            for b in boxes {
                x0 = x0.min(b.a[0]);
                x1 = x1.max(b.a[1]);
                y0 = y0.min(b.b[0]);
                y1 = y1.max(b.b[1]);
                mean_a += b.a[1] - b.a[0];
                mean_b += b.b[1] - b.b[0];
            }
            mean_a /= n as f64;
            mean_b /= n as f64;
            let (w, h) = ((x1 - x0).max(0.0), (y1 - y0).max(0.0));
            // Cells the boxes' mean size along each axis (thin prisms
            // under a low sun have light boxes far taller than wide:
            // square cells as tall would hold every prism of a wide strip,
            // and their pairs), made larger alike when that would make
            // more than about 4 n cells.
            let by_count = (w * h / (4.0 * n as f64)).sqrt();
            let fallback = if by_count > 0.0 && by_count.is_finite() {
                by_count
            } else {
                w.max(h).max(1.0)
            };
            let sane = |c: f64| {
                if c > 0.0 && c.is_finite() {
                    c
                } else {
                    fallback
                }
            };
            let (mut cell_a, mut cell_b) = (sane(mean_a), sane(mean_b));
            let cells = (w / cell_a + 1.0) * (h / cell_b + 1.0);
            if cells > 4.0 * n as f64 {
                let f = (cells / (4.0 * n as f64)).sqrt();
                cell_a *= f;
                cell_b *= f;
            }
            g.x0 = x0;
            g.y0 = y0;
            g.cell_a = cell_a;
            g.cell_b = cell_b;
            g.gx = ((w / cell_a).floor() as usize + 1).clamp(1, 4 * n + 1);
            g.gy = ((h / cell_b).floor() as usize + 1).clamp(1, 4 * n + 1);
        }
        // Each cell's boxes in four parts (see `receiver_pairs`): those
        // that begin in the cell's column but not its row, in both, in its
        // row but not its column, in neither.
        let part = |i: usize, j: usize, i0: usize, j0: usize| match (i == i0, j == j0) {
            (true, false) => 0,
            (true, true) => 1,
            (false, true) => 2,
            (false, false) => 3,
        };
        let cells = g.gx * g.gy;
        let mut count = vec![0u32; 4 * cells + 1];
        for b in boxes {
            let ([i0, i1], [j0, j1]) = g.cells(b);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    count[4 * (j * g.gx + i) + part(i, j, i0, j0) + 1] += 1;
                }
            }
        }
        for k in 1..count.len() {
            count[k] += count[k - 1];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; count[4 * cells] as usize];
        for (k, b) in boxes.iter().enumerate() {
            let ([i0, i1], [j0, j1]) = g.cells(b);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let slot = 4 * (j * g.gx + i) + part(i, j, i0, j0);
                    items[fill[slot] as usize] = k as u32;
                    fill[slot] += 1;
                }
            }
        }
        // Each part in the casters' order (filled in index order).
        if let Some((rank, _)) = &g.rank {
            for w in count.windows(2) {
                items[w[0] as usize..w[1] as usize].sort_unstable_by_key(|&i| rank[i as usize]);
            }
        }
        g.reach = g.rank.as_ref().and_then(|(_, by_rank)| {
            let finite = boxes
                .iter()
                .all(|b| b.d[0].is_finite() && b.d[1].is_finite());
            let by_near = by_rank
                .windows(2)
                .all(|w| boxes[w[0] as usize].d[0] <= boxes[w[1] as usize].d[0]);
            (finite && by_near).then(|| {
                let (mut deepest, mut scale) = (0.0f64, 0.0f64);
                for b in boxes {
                    deepest = deepest.max(b.d[1] - b.d[0]);
                    scale = scale.max(b.d[0].abs()).max(b.d[1].abs());
                }
                2.0 * deepest + 1e-9 * scale
            })
        });
        g.count = count;
        g.items = items;
        g
    }

    /// The column of `x`, the row of `y`. Truncation is the floor once
    /// negatives are 0 (and `floor` is a library call on baseline x86-64:
    /// 3 % of a grazing forest's print).
    #[inline]
    fn cell(&self, x: f64, y: f64) -> (usize, usize) {
        (
            (((x - self.x0) / self.cell_a).max(0.0) as usize).min(self.gx - 1),
            (((y - self.y0) / self.cell_b).max(0.0) as usize).min(self.gy - 1),
        )
    }

    /// The columns and rows a box covers.
    #[inline]
    fn cells(&self, b: &LightBox) -> ([usize; 2], [usize; 2]) {
        let (i0, j0) = self.cell(b.a[0], b.b[0]);
        let (i1, j1) = self.cell(b.a[1], b.b[1]);
        ([i0, i1], [j0, j1])
    }

    /// Appends the pairs `(caster, j)` whose light boxes allow a shadow on
    /// polyhedron `j`, its casters in order (see [`PairGrid::new`]).
    ///
    /// A pair is found once, in the cell of its overlap's corner (a cell
    /// both boxes are in, when they overlap), without computing it: in
    /// `j`'s first column the corner's column is the cell's for every box
    /// there, in a later one only for a box that begins in it (its start
    /// is the corner's); rows alike. So `j`'s first cell tries all its
    /// boxes, a cell further along a row those that begin in its column,
    /// and so on: the parts the cell lists are kept in.
    pub(crate) fn receiver_pairs(
        &self,
        j: usize,
        pairs: &mut Vec<(u32, u32)>,
        casters: &mut Vec<u32>,
    ) {
        let bj = &self.boxes[j];
        casters.clear();
        let ([i0, i1], [j0, j1]) = self.cells(bj);
        for cj in j0..=j1 {
            for ci in i0..=i1 {
                let c = 4 * (cj * self.gx + ci);
                // The parts: [begins in the column only, in both, in the
                // row only, in neither].
                let (lo, hi) = match (ci > i0, cj > j0) {
                    (false, false) => (c, c + 4),
                    (true, false) => (c, c + 2),
                    (false, true) => (c + 1, c + 3),
                    (true, true) => (c + 1, c + 2),
                };
                for k in lo..hi {
                    let mut part = &self.items[self.count[k] as usize..self.count[k + 1] as usize];
                    if let Some(reach) = self.reach {
                        // Those lying wholly farther from the light than
                        // the receiver begins cannot shadow it.
                        let below = bj.d[0] - reach;
                        let skip = part.partition_point(|&i| self.boxes[i as usize].d[0] < below);
                        part = &part[skip..];
                    }
                    for &i in part {
                        if i as usize != j && may_shadow(&self.boxes[i as usize], bj) {
                            casters.push(i);
                        }
                    }
                }
            }
        }
        order_casters(
            casters,
            self.rank
                .as_ref()
                .map(|(r, b)| (r.as_slice(), b.as_slice())),
        );
        pairs.extend(casters.iter().map(|&i| (i, j as u32)));
    }
}

/// All ordered pairs `(caster, receiver)` whose light boxes allow a shadow
/// on a receiver `j` with `wanted[j]`, as the light pass finds them:
/// grouped by receiver (in index order), each receiver's casters in the
/// order `by_rank` (see [`PairGrid::new`]).
#[cfg(test)]
pub(crate) fn candidate_pairs(
    boxes: &[LightBox],
    wanted: &[bool],
    by_rank: Option<Vec<u32>>,
) -> Vec<(u32, u32)> {
    let grid = PairGrid::new(boxes, by_rank);
    // Usually a few pairs per polyhedron.
    let mut pairs = Vec::with_capacity(4 * boxes.len());
    for j in (0..boxes.len()).filter(|&j| wanted[j]) {
        grid.receiver_pairs(j, &mut pairs, &mut Vec::new());
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_drops_inner_and_collinear_points() {
        let mut pts = vec![
            Point2::new(0.0, 0.0),
            Point2::new(2.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(2.0, 2.0),
            Point2::new(0.0, 2.0),
            Point2::new(1.0, 1.0),
            Point2::new(0.0, 0.0),
        ];
        hull(&mut pts, &mut Vec::new());
        assert_eq!(pts.len(), 4, "{pts:?}");
    }

    #[test]
    fn grid_pairs_match_all_pairs() {
        // Pseudo-random boxes; compare with the quadratic reference.
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        // Square-ish boxes, then thin ones far taller than wide (thin
        // prisms under a low sun), then flat ones: the grid's cells follow
        // the boxes' mean size on each axis.
        // 300 boxes take the grid, 40 the all-pairs loop.
        for (count, wide, tall) in [
            (300, 1.0, 1.0),
            (300, 0.02, 3.0),
            (300, 4.0, 0.01),
            (40, 1.0, 1.0),
        ] {
            let boxes: Vec<LightBox> = (0..count)
                .map(|_| {
                    let (x, y, d) = (rnd() * 50.0, rnd() * 50.0, rnd() * 10.0);
                    let s = rnd() * rnd() * 8.0;
                    LightBox {
                        a: [x, x + s * wide],
                        b: [y, y + s * rnd() * tall],
                        d: [d, d + s],
                    }
                })
                .collect();
            same_pairs(&boxes);
        }
    }

    fn same_pairs(boxes: &[LightBox]) {
        // Every third box receives nothing.
        let wanted: Vec<bool> = (0..boxes.len()).map(|k| k % 3 != 2).collect();
        let mut want = Vec::new();
        for i in 0..boxes.len() {
            for j in 0..boxes.len() {
                if i != j && wanted[j] && may_shadow(&boxes[i], &boxes[j]) {
                    want.push((i as u32, j as u32));
                }
            }
        }
        // By receiver, then caster index.
        want.sort_by_key(|&(c, p)| (p, c));
        assert_eq!(candidate_pairs(boxes, &wanted, None), want);
        // By receiver, then an order of the casters: a seeded permutation.
        let n = boxes.len();
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut seed = n as u64;
        for k in (1..n).rev() {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            order.swap(k, ((seed >> 33) % (k as u64 + 1)) as usize);
        }
        let mut by_order = want.clone();
        by_order.sort_by_key(|&(c, p)| (p, order.iter().position(|&x| x == c)));
        assert_eq!(candidate_pairs(boxes, &wanted, Some(order)), by_order);
        // By receiver, then the casters' near ends along the light (the
        // light pass's order): parts searched for where their casters can
        // reach the receiver.
        let mut near: Vec<u32> = (0..n as u32).collect();
        near.sort_by(|&x, &y| {
            boxes[x as usize].d[0]
                .total_cmp(&boxes[y as usize].d[0])
                .then(x.cmp(&y))
        });
        let grid = PairGrid::new(boxes, Some(near.clone()));
        assert!(grid.reach.is_some());
        want.sort_by_key(|&(c, p)| (p, near.iter().position(|&x| x == c)));
        assert_eq!(candidate_pairs(boxes, &wanted, Some(near)), want);
    }
}
