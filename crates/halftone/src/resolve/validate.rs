//! Checks of the built polyhedra against each other, the ground and the
//! camera.
//!
//! # Contact tolerance
//!
//! Objects may touch (along a face, an edge or a vertex) but not share
//! interior points. "Interior" is decided with the contact tolerance
//! `tol = CONTACT_TOLERANCE * s`, where `s` is the largest of the two
//! polyhedra's extents and absolute coordinates (so that rounding in
//! transforms of far-away objects does not count as overlap): two polyhedra
//! interpenetrate when some point lies deeper than `tol` inside both, i.e.
//! farther than `tol` inside every face plane of each. The same `tol`
//! (of one polyhedron) says how far below z = 0 a vertex may be and how
//! close to a polyhedron the eye may come.
//!
//! # Interpenetration test
//!
//! - Broad phase: sort and sweep along the axis on which the fewest pairs
//!   of bounding boxes overlap, the active set bucketed by cells (of the
//!   median box size) along a second axis, so that a grid of touching boxes
//!   costs O(n log n) rather than O(n^(5/3)). Only pairs whose boxes overlap
//!   by more than `tol` on all three axes go on to the narrow phase.
//! - Narrow phase: first the face-plane test — a face plane of one
//!   polyhedron with every vertex of the other on or outside it (within
//!   `tol`) separates them. It is skipped for pairs of large polyhedra
//!   (faces x vertices over 2^20), where the second test is faster anyway.
//! - Then a linear program decides: maximise `t` subject to
//!   `n . x + t <= d` for every face plane of both (unit normals), by
//!   Seidel's algorithm in (x, y, z, t), in coordinates normalised to the
//!   boxes' overlap. The optimum `t` is the depth of the deepest common
//!   point; they interpenetrate when it exceeds `tol`.

use crate::error::{Error, ErrorKind, Num, Result};
use crate::geom::Vec3;
use crate::model::Polyhedron;

use super::lp;
use std::collections::BTreeMap;

/// Relative contact tolerance (see the module docs).
pub const CONTACT_TOLERANCE: f64 = 1e-9;

/// The scale a polyhedron's tolerances are relative to: its largest extent
/// or absolute coordinate.
fn scale(p: &Polyhedron) -> f64 {
    (p.max - p.min)
        .max_abs()
        .max(p.min.max_abs())
        .max(p.max.max_abs())
}

/// The contact tolerance of one polyhedron.
pub fn tolerance(p: &Polyhedron) -> f64 {
    CONTACT_TOLERANCE * scale(p)
}

/// Whether a vertex of `p` is below the ground plane (beyond the
/// tolerance): the resolver refuses it ([`below_ground_error`]).
pub fn below_ground(p: &Polyhedron) -> bool {
    p.min.z < -tolerance(p)
}

/// The error of a polyhedron `p` below the ground ([`below_ground`]),
/// naming its lowest vertex.
pub fn below_ground_error(p: &Polyhedron) -> Error {
    let (i, v) = p
        .vertices
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.z.total_cmp(&b.1.z))
        .map(|(i, v)| (i, *v))
        .unwrap_or((0, p.min));
    Error::new(
        ErrorKind::BelowGround,
        format!(
            "is below the ground: vertex {i} at ({}, {}, {}) has z < 0 (turn the ground off with `ground off` to allow this)",
            Num(v.x), Num(v.y), Num(v.z)
        ),
    )
    .object(&*p.name)
}

/// Whether `eye` is inside `p` or within the tolerance of its inside:
/// the resolver refuses it ([`eye_inside_error`]).
pub fn eye_inside(eye: Vec3, p: &Polyhedron) -> bool {
    let tol = tolerance(p);
    let outside_box = eye.x < p.min.x - tol
        || eye.y < p.min.y - tol
        || eye.z < p.min.z - tol
        || eye.x > p.max.x + tol
        || eye.y > p.max.y + tol
        || eye.z > p.max.z + tol;
    !outside_box && p.planes().all(|f| f.distance(eye) <= tol)
}

/// The error of an `eye` inside `p` ([`eye_inside`]).
pub fn eye_inside_error(eye: Vec3, p: &Polyhedron) -> Error {
    Error::new(
        ErrorKind::BadCamera,
        format!(
            "the camera's eye ({}, {}, {}) is inside or on this object",
            Num(eye.x),
            Num(eye.y),
            Num(eye.z)
        ),
    )
    .object(&*p.name)
}

/// Refuses any two polyhedra that share interior points, naming both.
pub fn check_interpenetration(polyhedra: &[Polyhedron]) -> Result<()> {
    match interpenetrating_pair(polyhedra) {
        None => Ok(()),
        Some((i, j)) => {
            let (first, second) = (&polyhedra[i.min(j)], &polyhedra[i.max(j)]);
            Err(Error::new(
                ErrorKind::Interpenetrating,
                format!(
                    "objects '{}' and '{}' interpenetrate (they share interior points; objects may touch but not overlap)",
                    first.name, second.name
                ),
            )
            .object(&*first.name))
        }
    }
}

/// The indices of two polyhedra that share interior points, if any.
pub fn interpenetrating_pair(polyhedra: &[Polyhedron]) -> Option<(usize, usize)> {
    if polyhedra.len() < 2 {
        return None;
    }
    sweep(polyhedra, false).err()
}

/// The sweep of [`interpenetrating_pair`]: the first pair found as the
/// error. `sparse`: the buckets in a map whatever their cells (for tests:
/// the same pair as the dense lists).
fn sweep(polyhedra: &[Polyhedron], sparse: bool) -> std::result::Result<(), (usize, usize)> {
    let parts = if polyhedra.len() >= PARALLEL_SWEEP_MIN_BOXES {
        super::worker_threads()
    } else {
        1
    };
    sweep_in_parts(polyhedra, sparse, parts)
}

/// [`sweep`] in `parts` parts of the order, each on its own thread.
fn sweep_in_parts(
    polyhedra: &[Polyhedron],
    sparse: bool,
    parts: usize,
) -> std::result::Result<(), (usize, usize)> {
    // (The boxes and the tolerances side by side where there are parts:
    // each a pass over the polyhedra, 1 M boxes 144 MB.)
    let boxes_of = || -> Vec<[f64; 6]> {
        polyhedra
            .iter()
            .map(|p| [p.min.x, p.min.y, p.min.z, p.max.x, p.max.y, p.max.z])
            .collect()
    };
    let tols_of = || -> Vec<f64> { polyhedra.iter().map(tolerance).collect() };
    let (boxes, tols) = if parts > 1 {
        std::thread::scope(|scope| {
            let tols = scope.spawn(tols_of);
            (boxes_of(), crate::render::joined(tols))
        })
    } else {
        (boxes_of(), tols_of())
    };
    let axis = sweep_axis(&boxes);
    let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
    // By start, ties by index (as a stable sort of the indices would give),
    // sorted with the keys beside them rather than looked up (on the
    // parts' threads: no two keys are equal).
    let mut keyed: Vec<(f64, usize)> = boxes.iter().map(|b| b[axis]).zip(0..).collect();
    crate::render::sort_unique(&mut keyed, parts, &|x: &(f64, usize), y: &(f64, usize)| {
        x.0.total_cmp(&y.0).then(x.1.cmp(&y.1))
    });
    let order: Vec<usize> = keyed.into_iter().map(|(_, i)| i).collect();
    // The active boxes (those whose interval on the sweep axis may still
    // overlap the next one's), bucketed by cells along a second axis so a
    // box meets only the active boxes near it there; a box spanning many
    // cells goes to a list every box checks. Entries expire lazily: starts
    // only grow, so an entry that ended before the current start is
    // dropped when next seen.
    let mut extents: Vec<f64> = boxes.iter().map(|b| b[a1 + 3] - b[a1]).collect();
    let half = extents.len() / 2;
    let median = *extents.select_nth_unstable_by(half, f64::total_cmp).1;
    let cell = if median > 0.0 && median.is_finite() {
        median
    } else {
        1.0
    };
    let cell_of = |x: f64| (x / cell).floor().clamp(-1e15, 1e15) as i64;
    const WIDE: i64 = 8;
    // The sweep in parts of the order, on threads for a large scene
    // (`PARALLEL_SWEEP_MIN_BOXES`). A part starts with the boxes before it
    // that its first box can still meet, in order, as the lists of the one
    // sweep hold them there (entries expire only by their ends, and starts
    // only grow): so each box meets the same entries in the same order as
    // in the one sweep, and the first pair of the first part that finds
    // one is the one sweep's.
    let part = |range: std::ops::Range<usize>| -> std::result::Result<(), (usize, usize)> {
        // (Only the boxes that go into buckets, not the wide ones.)
        let cells = boxes
            .iter()
            .map(|b| (cell_of(b[a1]), cell_of(b[a1 + 3])))
            .filter(|&(c0, c1)| c1 - c0 < WIDE);
        let mut buckets = if sparse {
            Buckets::Sparse(BTreeMap::new())
        } else {
            Buckets::new(cells)
        };
        let mut wide: Vec<Entry> = Vec::new();
        let insert = |i: usize, buckets: &mut Buckets, wide: &mut Vec<Entry>| {
            let b = &boxes[i];
            let (c0, c1) = (cell_of(b[a1]), cell_of(b[a1 + 3]));
            let entry = Entry {
                id: i,
                end: b[axis + 3] - tols[i],
                tol: tols[i],
            };
            if c1 - c0 < WIDE {
                for c in c0..=c1 {
                    buckets.push(c, entry);
                }
            } else {
                wide.push(entry);
            }
        };
        if let Some(&first) = order.get(range.start) {
            let start = boxes[first][axis];
            for &i in &order[..range.start] {
                if boxes[i][axis + 3] - tols[i] > start {
                    insert(i, &mut buckets, &mut wide);
                }
            }
        }
        for &i in &order[range] {
            let b = &boxes[i];
            let start = b[axis];
            let (c0, c1) = (cell_of(b[a1]), cell_of(b[a1 + 3]));
            let check = |list: &mut Vec<Entry>| -> std::result::Result<(), (usize, usize)> {
                list.retain(|e| e.end > start);
                for e in list.iter() {
                    let c = &boxes[e.id];
                    let tol = tols[i].max(e.tol);
                    let overlaps = |a: usize| b[a + 3].min(c[a + 3]) - b[a].max(c[a]) > tol;
                    if overlaps(a1)
                        && overlaps(a2)
                        && overlaps(axis)
                        && interpenetrate(&polyhedra[e.id], &polyhedra[i], tol)
                    {
                        return Err((i.min(e.id), i.max(e.id)));
                    }
                }
                Ok(())
            };
            check(&mut wide)?;
            if c1 - c0 < WIDE {
                for c in c0..=c1 {
                    if let Some(list) = buckets.get_mut(c) {
                        check(list)?;
                    }
                }
            } else {
                // A wide box meets every active box: all buckets.
                for list in buckets.lists() {
                    check(list)?;
                }
            }
            insert(i, &mut buckets, &mut wide);
        }
        Ok(())
    };
    crate::render::in_runs(order.len(), parts, part, part)
        .into_iter()
        .collect()
}

/// The sweep's buckets of active boxes, by cell along the second axis, in
/// the cells' order: a list a cell from the lowest to the highest a box
/// begins or ends in, where those are at most a few lists a box apart
/// (a grid's rows: 1 M boxes, some 1500 cells); else a map of the cells
/// used. (The map alone was 200 ms of the sweep's 280 ms at 1 M boxes.)
enum Buckets {
    Dense { first: i64, lists: Vec<Vec<Entry>> },
    Sparse(BTreeMap<i64, Vec<Entry>>),
}

impl Buckets {
    /// Buckets for boxes whose cells run over the ranges `cells`.
    fn new(cells: impl Iterator<Item = (i64, i64)>) -> Buckets {
        let (n, lo, hi) = cells.fold((0u64, i64::MAX, i64::MIN), |(n, lo, hi), (c0, c1)| {
            (n + 1, lo.min(c0), hi.max(c1))
        });
        match hi.checked_sub(lo) {
            Some(span) if span >= 0 && (span as u64) < 4 * n + 64 => Buckets::Dense {
                first: lo,
                lists: (0..=span).map(|_| Vec::new()).collect(),
            },
            _ => Buckets::Sparse(BTreeMap::new()),
        }
    }

    /// The list of cell `c`, if a box was put there (or, dense, could be).
    fn get_mut(&mut self, c: i64) -> Option<&mut Vec<Entry>> {
        match self {
            Buckets::Dense { first, lists } => lists.get_mut(usize::try_from(c - *first).ok()?),
            Buckets::Sparse(map) => map.get_mut(&c),
        }
    }

    /// Puts `e` in the list of cell `c`.
    fn push(&mut self, c: i64, e: Entry) {
        match self {
            Buckets::Dense { first, lists } => lists[(c - *first) as usize].push(e),
            Buckets::Sparse(map) => map.entry(c).or_default().push(e),
        }
    }

    /// Every list, in the cells' order.
    fn lists(&mut self) -> Box<dyn Iterator<Item = &mut Vec<Entry>> + '_> {
        match self {
            Buckets::Dense { lists, .. } => Box::new(lists.iter_mut()),
            Buckets::Sparse(map) => Box::new(map.values_mut()),
        }
    }
}

/// An active box: which, where it ends on the sweep axis (less its
/// tolerance), and its tolerance.
#[derive(Clone, Copy)]
struct Entry {
    id: usize,
    end: f64,
    tol: f64,
}

/// The axis along which the fewest pairs of boxes overlap (counted in
/// O(n log n) from the sorted starts and ends), so the sweep meets the
/// fewest candidate pairs.
/// The three axes' counts are made on threads from
/// [`PARALLEL_SWEEP_MIN_BOXES`] boxes (six sorts: 1 M boxes, 0.3 s).
fn sweep_axis(boxes: &[[f64; 6]]) -> usize {
    let pairs_along = |a: usize| -> u128 {
        let mut starts: Vec<f64> = boxes.iter().map(|b| b[a]).collect();
        let mut ends: Vec<f64> = boxes.iter().map(|b| b[a + 3]).collect();
        // Keys equal under `total_cmp` are the same bits: an unstable sort
        // makes the same lists.
        starts.sort_unstable_by(f64::total_cmp);
        ends.sort_unstable_by(f64::total_cmp);
        // For each start, the boxes begun before it and not yet ended.
        let mut pairs: u128 = 0;
        let mut e = 0;
        for (n, &s) in starts.iter().enumerate() {
            while e < ends.len() && ends[e] <= s {
                e += 1;
            }
            pairs += n.saturating_sub(e) as u128;
        }
        pairs
    };
    let counts: [u128; 3] = if boxes.len() >= PARALLEL_SWEEP_MIN_BOXES {
        std::thread::scope(|scope| {
            let pairs_along = &pairs_along;
            let y = scope.spawn(move || pairs_along(1));
            let z = scope.spawn(move || pairs_along(2));
            let x = pairs_along(0);
            [x, crate::render::joined(y), crate::render::joined(z)]
        })
    } else {
        [0, 1, 2].map(pairs_along)
    };
    let mut best = (u128::MAX, 0);
    for (a, pairs) in counts.into_iter().enumerate() {
        if pairs < best.0 {
            best = (pairs, a);
        }
    }
    best.1
}

/// From this many polyhedra the interpenetration sweep counts the three
/// axes' overlapping pairs on threads (six sorts of the boxes' starts and
/// ends, 0.3 s at 1 M boxes), and sweeps in parts of its order, one a
/// thread (`sweep_in_parts`: 1 M boxes' `umbra check` 1.135 -> 1.096 s,
/// 11 interleaved runs).
pub const PARALLEL_SWEEP_MIN_BOXES: usize = 20_000;

/// Whether a face plane of `a` has all of `b` on or outside it.
fn separated_by_face(a: &Polyhedron, b: &Polyhedron, tol: f64) -> bool {
    let centre = (b.min + b.max) / 2.0;
    let half = (b.max - b.min) / 2.0;
    a.planes().any(|f| {
        let n = f.normal;
        // The lowest point of b's box along n first: a quick yes.
        let reach = n.x.abs() * half.x + n.y.abs() * half.y + n.z.abs() * half.z;
        if f.distance(centre) - reach >= -tol {
            return true;
        }
        b.vertices.iter().all(|&v| f.distance(v) >= -tol)
    })
}

/// Whether `a` and `b` have a common point deeper than `tol` inside both.
pub fn interpenetrate(a: &Polyhedron, b: &Polyhedron, tol: f64) -> bool {
    let cheap = |x: &Polyhedron, y: &Polyhedron| (x.faces.len() * y.vertices.len()) <= 1 << 20;
    if cheap(a, b) && separated_by_face(a, b, tol) {
        return false;
    }
    if cheap(b, a) && separated_by_face(b, a, tol) {
        return false;
    }
    deepest_common_point(a, b) > tol
}

/// The depth of the deepest point inside both polyhedra (negative when they
/// are apart), by the linear program of the module docs. When they are
/// apart the value is negative but not necessarily their distance.
pub fn deepest_common_point(a: &Polyhedron, b: &Polyhedron) -> f64 {
    // The boxes' overlap (or, when they are apart, the gap between them).
    let (p, q) = (a.min.max(b.min), a.max.min(b.max));
    let (lo, hi) = (p.min(q), p.max(q));
    let c0 = (lo + hi) / 2.0;
    let s = (hi - lo).max_abs();
    if s.is_nan() || s <= 0.0 {
        return 0.0;
    }
    let rows: Vec<Vec<f64>> = a
        .planes()
        .chain(b.planes())
        .map(|f| {
            let n = f.normal;
            vec![n.x, n.y, n.z, 1.0, (f.offset - n.dot(c0)) / s]
        })
        .collect();
    let half = (hi - lo) / (2.0 * s);
    let m = 0.01;
    let blo = [-half.x - m, -half.y - m, -half.z - m, -1e12];
    let bhi = [half.x + m, half.y + m, half.z + m, 1.0];
    match lp::maximize(&[0.0, 0.0, 0.0, 1.0], &rows, &blo, &bhi, 0x5eed) {
        Some(x) => x[3] * s,
        None => f64::NEG_INFINITY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// An axis-aligned box from `lo` to `hi` (the language's `box`).
    fn cuboid(lo: Vec3, hi: Vec3) -> Polyhedron {
        let size = hi - lo;
        let shape = crate::scene::Shape::Box { size };
        let facets = super::super::primitives::Facets {
            around: 4,
            bands: 2,
        };
        let m = super::super::primitives::mesh(&shape, facets).unwrap();
        let at = Vec3::new(lo.x + size.x / 2.0, lo.y + size.y / 2.0, lo.z);
        let vertices = m.vertices.iter().map(|&p| p + at).collect();
        Polyhedron::new("b", 0.5, vertices, m.faces).unwrap()
    }

    /// The sweep's buckets as dense lists and as a map find the same
    /// pair, and a pair exactly when some two boxes interpenetrate (all
    /// pairs tried): on random sets of boxes, from crowded (many pairs
    /// overlap) to sparse, with a few wide boxes (which go to no bucket)
    /// and, in some sets, a box far off (the dense lists then too many:
    /// the map). The sweep in 2, 3 and 7 parts finds the pair the one
    /// sweep finds.
    #[test]
    fn the_sweeps_buckets_find_what_every_pair_finds() {
        let mut runner = crate::resolve::seeded_runner(300, 11);
        // Each box: its low corner, its size, and whether it is wide.
        let sets = (2.0..40.0f64, prop::bool::weighted(0.2)).prop_flat_map(|(spread, far)| {
            let one = (
                (0.0..spread, 0.0..spread, 0.0..spread / 4.0),
                (0.2..1.5f64, 0.2..1.5f64, 0.2..1.5f64),
                prop::bool::weighted(0.06),
            );
            (
                proptest::collection::vec(one, 2..60),
                Just(spread),
                Just(far),
            )
        });
        let found = std::cell::Cell::new(0);
        runner
            .run(&sets, |(specs, spread, far)| {
                let mut boxes: Vec<Polyhedron> = specs
                    .iter()
                    .map(|&((x, y, z), (w, d, h), wide)| {
                        let lo = Vec3::new(x, y, z);
                        let w = if wide { w * spread } else { w };
                        cuboid(lo, lo + Vec3::new(w, d, h))
                    })
                    .collect();
                if far {
                    let at = Vec3::new(1e6, 1e6, 0.0);
                    boxes.push(cuboid(at, at + Vec3::new(1.0, 1.0, 1.0)));
                }
                let dense = sweep(&boxes, false);
                prop_assert_eq!(dense, sweep(&boxes, true));
                // In parts (on threads), the same first pair.
                for parts in [2, 3, 7] {
                    prop_assert_eq!(dense, sweep_in_parts(&boxes, false, parts));
                    prop_assert_eq!(dense, sweep_in_parts(&boxes, true, parts));
                }
                let meet = |a: &Polyhedron, b: &Polyhedron| {
                    let tol = tolerance(a).max(tolerance(b));
                    let overlap = |lo: f64, hi: f64| hi - lo > tol;
                    overlap(a.min.x.max(b.min.x), a.max.x.min(b.max.x))
                        && overlap(a.min.y.max(b.min.y), a.max.y.min(b.max.y))
                        && overlap(a.min.z.max(b.min.z), a.max.z.min(b.max.z))
                        && interpenetrate(a, b, tol)
                };
                let any = (0..boxes.len()).any(|i| (0..i).any(|j| meet(&boxes[i], &boxes[j])));
                prop_assert_eq!(dense.is_err(), any);
                if let Err((i, j)) = dense {
                    prop_assert!(meet(&boxes[i], &boxes[j]));
                    found.set(found.get() + 1);
                }
                Ok(())
            })
            .unwrap();
        // Both kinds of set were tried.
        let found = found.get();
        assert!(
            (50..250).contains(&found),
            "{found} of 300 sets with a pair"
        );
    }
}
