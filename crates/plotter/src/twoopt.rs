//! 2-opt (and Or-opt) improvement of a pen's visiting order (issue 13: within 5 % of a
//! 2-opt order's pen-up travel; vpype's `linesort --two-opt` was 18 %
//! shorter than the greedy order alone).
//!
//! The order is an open path from the pen's start through every polyline,
//! each entered at one end and left at the other. A 2-opt move takes the
//! block of polylines between two pen-up moves and draws it backwards
//! (each of its polylines reversed too): the pen-up moves inside the block
//! keep their lengths, only the two at its ends change. Moves are looked
//! for from each pen-up move's ends to their [`NEIGHBOURS`] nearest
//! polyline ends (found through a k-d tree, or restricted (`Near::restrict`) from
//! another set's lists; every move when there
//! are at most [`FULL_UP_TO`] polylines), first improvement taken,
//! until a pass finds none or after [`MAX_PASSES`] passes. A neighbour at
//! least as far as the pen-up move looked from is not tried, nor any after
//! it (they come nearest first): a move that replaces the pen-up moves
//! `a-b` and `c-d` by `a-c` and `b-d` gains only if `a-c` is shorter than
//! `a-b` or `b-d` shorter than `c-d`, and the second is found looking from
//! `c-d` when `b` is among `d`'s neighbours (Bentley's neighbour-list
//! pruning; the lists are not symmetric, so a few moves the unpruned
//! search took are missed: on the fixtures' plots the pen-up travel came
//! out 0.5 % shorter on the geometric mean, -6 % to +5 % each, at a third
//! of the search's cost). With neighbour
//! lists a pass costs about n k plus the reversals; the result is a local
//! optimum for these moves, which is what "a 2-opt order" is. Then Or-opt
//! moves ([`OR_ROUNDS`] rounds, each followed by 2-opt again): one
//! polyline moved, either way round, to the pen-up move near its ends
//! where it saves most.

use halftone::Point2;

/// Up to this many polylines, [`improve`] tries every move
/// ([`full_two_opt`]): O(n^2) a pass, under a millisecond at this size.
pub const FULL_UP_TO: usize = 150;

/// How many nearest polyline ends each end is tried against. 12 (16 until
/// the eighth session): on the fixtures' plots the same pen-up travel to
/// 0.1 % on the geometric mean, and the 10 k boxes, city and forest plots
/// 0.0-0.9 % shorter, for 1.1 M fewer instructions on fig7e's plot.
pub const NEIGHBOURS: usize = 12;

/// The most improvement passes over the whole order.
pub const MAX_PASSES: usize = 30;

/// Reversal work allowed per polyline (elements moved, over all passes),
/// so that a big plot's order costs O(n) whatever the moves: beyond it,
/// moves that would reverse more than what is left are skipped.
pub const WORK_PER_POLYLINE: usize = 64;

/// A move must shorten the pen-up travel by more than this (mm), so that
/// rounding cannot make two moves undo each other forever.
const GAIN_EPS: f64 = 1e-9;

/// Distance (`sqrt` of the squares: `hypot`'s care for overflow costs
/// a third of the ordering, and plot coordinates are millimetres).
pub(crate) fn dist(a: Point2, b: Point2) -> f64 {
    let (du, dv) = (a.u - b.u, a.v - b.v);
    (du * du + dv * dv).sqrt()
}

/// Improves `order` (polyline index, entered reversed) of the polylines
/// with ends `ends[i] = [first point, last point]`, drawn from `start`,
/// by 2-opt moves. Deterministic.
pub fn improve(ends: &[[Point2; 2]], start: Point2, order: &mut [(usize, bool)]) {
    if order.len() < 2 {
        return;
    }
    improve_near(ends, start, order, &neighbours(ends));
}

/// [`improve`] with the neighbour lists `near` of `ends` given: those of
/// [`neighbours`], or [`Near::restrict`]ed from another set of ends.
pub(crate) fn improve_near(
    ends: &[[Point2; 2]],
    start: Point2,
    order: &mut [(usize, bool)],
    near: &Near,
) {
    let n = order.len();
    if n < 2 {
        return;
    }
    let mut budget = WORK_PER_POLYLINE * n + 100_000;
    let two_opt = |order: &mut [(usize, bool)], budget: &mut usize| {
        if n <= FULL_UP_TO {
            full_two_opt(ends, start, order);
        } else {
            two_opt_near(ends, start, order, near, budget);
        }
    };
    two_opt(order, &mut budget);
    // Or-opt: one polyline moved elsewhere (either way round), then 2-opt
    // again, while that finds anything.
    for _ in 0..OR_ROUNDS {
        if !or_opt(ends, start, order, near, &mut budget) {
            break;
        }
        two_opt(order, &mut budget);
    }
}

/// How many rounds of Or-opt (then 2-opt) [`improve`] makes at most. One:
/// on fig7e's plot each further round (and the 2-opt after it) cost about
/// 2 M instructions, 7 % of the whole `umbra plot`, for 0.3 % less pen-up
/// travel on the geometric mean of the fixtures' plots (at most 2.4 % on
/// one; docs/performance.md, "Bands").
pub const OR_ROUNDS: usize = 1;

/// One pass of Or-opt moves over `order`: each polyline, taken out where
/// it is, put between the two polylines (near its ends, by `near`) where
/// that shortens the travel most, entered either way. Whether anything
/// moved.
fn or_opt(
    ends: &[[Point2; 2]],
    start: Point2,
    order: &mut [(usize, bool)],
    near: &Near,
    budget: &mut usize,
) -> bool {
    let n = order.len();
    let mut pos = positions(order, ends.len());
    let entry = |o: &[(usize, bool)], p: usize| ends[o[p].0][o[p].1 as usize];
    let exit = |o: &[(usize, bool)], p: usize| ends[o[p].0][1 - o[p].1 as usize];
    let mut moved = false;
    for i in 0..ends.len() {
        let p = pos[i];
        let (sp, ep) = (entry(order, p), exit(order, p));
        let prev = if p == 0 { start } else { exit(order, p - 1) };
        let removed = match (p + 1 < n).then(|| entry(order, p + 1)) {
            Some(next) => dist(prev, sp) + dist(ep, next) - dist(prev, next),
            None => dist(prev, sp),
        };
        if removed <= GAIN_EPS {
            continue;
        }
        // The best slot: after position k (the pen-up move from k to
        // k + 1), forwards or reversed.
        let mut best: Option<(f64, usize, bool)> = None;
        let (r, _) = order[p];
        for end in [2 * r, 2 * r + 1] {
            for c in near.of(end) {
                let j = pos[c / 2];
                let c_is_exit = c % 2 == 1 - order[j].1 as usize;
                let k = if c_is_exit {
                    j
                } else if j > 0 {
                    j - 1
                } else {
                    continue;
                };
                if k == p || k + 1 == p {
                    continue;
                }
                let a = exit(order, k);
                let b = (k + 1 < n).then(|| entry(order, k + 1));
                let base = b.map_or(0.0, |b| dist(a, b));
                for reversed in [false, true] {
                    let (first, last) = if reversed { (ep, sp) } else { (sp, ep) };
                    let added = dist(a, first) + b.map_or(0.0, |b| dist(last, b)) - base;
                    let gain = removed - added;
                    if gain > GAIN_EPS && best.is_none_or(|(g, _, _)| gain > g) {
                        best = Some((gain, k, reversed));
                    }
                }
            }
        }
        let Some((_, k, reversed)) = best else {
            continue;
        };
        let span = p.abs_diff(k);
        if span > *budget {
            continue;
        }
        *budget -= span;
        let mut item = order[p];
        if reversed {
            item.1 = !item.1;
        }
        // Take it out and put it after k (k before p: at k + 1; after p:
        // at k, the others having moved up one).
        if k < p {
            order.copy_within(k + 1..p, k + 2);
            order[k + 1] = item;
            for q in k + 1..=p {
                pos[order[q].0] = q;
            }
        } else {
            order.copy_within(p + 1..=k, p);
            order[k] = item;
            for q in p..=k {
                pos[order[q].0] = q;
            }
        }
        moved = true;
    }
    moved
}

/// 2-opt over neighbour lists (see the module docs).
fn two_opt_near(
    ends: &[[Point2; 2]],
    start: Point2,
    order: &mut [(usize, bool)],
    near: &Near,
    budget: &mut usize,
) {
    let n = order.len();
    let mut pos = positions(order, ends.len());
    let mut jumps = Jumps::new(ends, start, order);
    let mut candidates: Vec<(usize, usize)> = Vec::with_capacity(4 * NEIGHBOURS);
    // Junctions still to look at ("don't-look bits"): all at first; the
    // two a move changes go back in. At most MAX_PASSES n looks.
    // A round looks at every junction; rounds go on while one moves.
    let mut queue: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
    let mut queued = vec![false; n];
    let mut looks = MAX_PASSES * n;
    let mut moved = true;
    loop {
        if queue.is_empty() {
            if !moved {
                break;
            }
            moved = false;
            queue.extend(0..n);
            queued.fill(true);
        }
        let Some(t) = queue.pop_front() else { break };
        queued[t] = false;
        if looks == 0 {
            break;
        }
        looks -= 1;
        // Junction t: the pen-up move into position t (from the start for
        // t = 0), from a to b. A move reversing lo..=hi changes the
        // junctions lo and hi + 1; junction t is one of them.
        candidates.clear();
        // Endpoint ids: 2 i + k is end k of polyline i.
        let (bi, br) = order[t];
        let b_id = 2 * bi + br as usize;
        let is_exit = |o: &[(usize, bool)], id: usize| id % 2 == 1 - o[pos[id / 2]].1 as usize;
        if t > 0 {
            let (ai, ar) = order[t - 1];
            let a_id = 2 * ai + 1 - ar as usize;
            for (c, d) in near.of_dist(a_id) {
                // Nearest first: from the junction's own length on, no
                // move from a can gain here (the module docs).
                if d >= jumps.len[t] {
                    break;
                }
                let j = pos[c / 2];
                if is_exit(order, c) {
                    if j >= t {
                        // a to a later exit: reverse t..=j (new a-c).
                        candidates.push((t, j));
                    } else if j + 1 < t {
                        // an earlier exit to a: reverse j+1..=t-1 (new c-a).
                        candidates.push((j + 1, t - 1));
                    }
                }
            }
        } else {
            // From the start: every later exit.
            candidates.extend((0..n).map(|j| (0, j)));
        }
        for (c, d) in near.of_dist(b_id) {
            if d >= jumps.len[t] {
                break;
            }
            let j = pos[c / 2];
            if !is_exit(order, c) {
                if j < t {
                    // an earlier entry to b: reverse j..=t-1 (new c-b).
                    candidates.push((j, t - 1));
                } else if j > t {
                    // b to a later entry: reverse t..=j-1 (new b-c).
                    candidates.push((t, j - 1));
                }
            }
        }
        for &(lo, hi) in &candidates {
            let len = hi + 1 - lo;
            if len > *budget || !jumps.gains(start, lo, hi) {
                continue;
            }
            *budget -= len;
            jumps.reverse(start, lo, hi);
            reverse(order, &mut pos, lo, hi);
            moved = true;
            for u in [lo, hi + 1, t] {
                if u < n && !queued[u] {
                    queued[u] = true;
                    queue.push_back(u);
                }
            }
            break;
        }
    }
}

/// The pen-up moves' lengths, kept as the order changes: `len[t]` is the
/// move into position `t` (from the start for `t = 0`). The same values
/// [`gain`] computes afresh (a distance does not depend on the direction
/// it is measured in), so that the moves taken are the same, with two
/// square roots a candidate instead of four.
struct Jumps {
    len: Vec<f64>,
    /// Each position's entry and exit points, in the order (kept with
    /// it, so that a move's test reads them in a row rather than through
    /// the order and the ends).
    at: Vec<[Point2; 2]>,
}

impl Jumps {
    fn new(ends: &[[Point2; 2]], start: Point2, o: &[(usize, bool)]) -> Jumps {
        let at: Vec<[Point2; 2]> = o
            .iter()
            .map(|&(i, r)| [ends[i][r as usize], ends[i][1 - r as usize]])
            .collect();
        let mut from = start;
        let len = at
            .iter()
            .map(|&[entry, exit]| {
                let d = dist(from, entry);
                from = exit;
                d
            })
            .collect();
        Jumps { len, at }
    }

    /// Whether drawing positions `lo..=hi` backwards shortens the travel by
    /// more than [`GAIN_EPS`]: [`gain`]'s test, the same sum in the same
    /// order, given up once the part already summed cannot pass (what is
    /// left to subtract is a distance).
    fn gains(&self, start: Point2, lo: usize, hi: usize) -> bool {
        let n = self.at.len();
        let entry = |p: usize| self.at[p][0];
        let exit = |p: usize| self.at[p][1];
        let a = if lo == 0 { start } else { exit(lo - 1) };
        let c = exit(hi);
        let old_d = if hi + 1 < n { self.len[hi + 1] } else { 0.0 };
        let part = self.len[lo] + old_d - dist(a, c);
        if part <= GAIN_EPS {
            return false;
        }
        let new_d = if hi + 1 < n {
            dist(entry(lo), entry(hi + 1))
        } else {
            0.0
        };
        part - new_d > GAIN_EPS
    }

    /// The lengths and points after positions `lo..=hi` are drawn
    /// backwards (before the order itself is reversed).
    fn reverse(&mut self, start: Point2, lo: usize, hi: usize) {
        let n = self.at.len();
        let entry = |p: usize| self.at[p][0];
        let exit = |p: usize| self.at[p][1];
        let a = if lo == 0 { start } else { exit(lo - 1) };
        let (b, c) = (entry(lo), exit(hi));
        // The moves inside the block join the same points the other way.
        self.len[lo + 1..=hi].reverse();
        self.len[lo] = dist(a, c);
        if hi + 1 < n {
            self.len[hi + 1] = dist(b, entry(hi + 1));
        }
        self.at[lo..=hi].reverse();
        for e in &mut self.at[lo..=hi] {
            e.swap(0, 1);
        }
    }
}

/// How much shorter the pen-up travel gets if positions `lo..=hi` are
/// drawn backwards, computed afresh: what [`Jumps::gains`] must agree with.
#[cfg(test)]
fn gain(ends: &[[Point2; 2]], start: Point2, o: &[(usize, bool)], lo: usize, hi: usize) -> f64 {
    let entry = |p: usize| ends[o[p].0][o[p].1 as usize];
    let exit = |p: usize| ends[o[p].0][1 - o[p].1 as usize];
    let a = if lo == 0 { start } else { exit(lo - 1) };
    let (b, c) = (entry(lo), exit(hi));
    let (old_d, new_d) = if hi + 1 < o.len() {
        let d = entry(hi + 1);
        (dist(c, d), dist(b, d))
    } else {
        (0.0, 0.0)
    };
    dist(a, b) + old_d - dist(a, c) - new_d
}

/// Where each of `len` polylines stands in `order`.
fn positions(order: &[(usize, bool)], len: usize) -> Vec<usize> {
    let mut pos = vec![0usize; len];
    for (p, &(i, _)) in order.iter().enumerate() {
        pos[i] = p;
    }
    pos
}

/// Reverses positions `lo..=hi` of the order, each polyline flipped.
fn reverse(order: &mut [(usize, bool)], pos: &mut [usize], lo: usize, hi: usize) {
    order[lo..=hi].reverse();
    for (p, o) in order[lo..=hi].iter_mut().enumerate() {
        o.1 = !o.1;
        pos[o.0] = lo + p;
    }
}

/// For each endpoint id (2 i + k), the ids of the [`NEIGHBOURS`] nearest
/// ends of other polylines, nearest first (by squared distance, ties by id).
///
/// The ends go in a k-d tree (each node's box and least id kept; split at
/// the median of the wider side, by coordinate then id, so that a heap of
/// coincident ends is split by id). Each end's search keeps the k nearest
/// so far and goes down the nearer child first; it skips a node whose box
/// is farther than the k-th, or as far with a least id past the k-th's
/// (the order is by distance, then id). A uniform grid had been used: the
/// ends of a plot pile up where its lines do (a grid of boxes seen along
/// its rows, near the horizon: thousands in a cell at 100 k boxes, and the
/// search was quadratic there, 85 % of a 207 s plot).
///
/// Ends at one point (a junction's, a closed line's two) share one search:
/// the `k + 2` nearest ends of all, from which each end's list leaves out
/// the two of its own polyline (fig7e: 3.15 M -> 2.03 M instructions).
pub(crate) fn neighbours(ends: &[[Point2; 2]]) -> Near {
    let pts: Vec<Point2> = ends.iter().flatten().copied().collect();
    let m = pts.len();
    let k = NEIGHBOURS.min(m.saturating_sub(2));
    let mut near = Near {
        k,
        ids: vec![u32::MAX; m * k],
        dist: vec![f64::INFINITY; m * k],
    };
    if k == 0 {
        return near;
    }
    let tree = KdTree::new(&pts);
    // The ends by point (bit for bit), so that coincident ones are a run.
    let mut by_point: Vec<(u64, u64, u32)> = pts
        .iter()
        .enumerate()
        .map(|(q, p)| (order_key(p.u), order_key(p.v), q as u32))
        .collect();
    by_point.sort_unstable();
    let wide = (k + 2).min(m);
    let mut found = [(0.0f64, 0u32); NEIGHBOURS + 2];
    let mut stack: Vec<(u32, f64)> = Vec::new();
    let mut start = 0;
    while start < m {
        let (u, v, first) = by_point[start];
        let end = start
            + by_point[start..]
                .iter()
                .take_while(|b| (b.0, b.1) == (u, v))
                .count();
        let p = pts[first as usize];
        let len = tree.nearest(&pts, p, wide, &mut found, &mut stack);
        // The distances as `dist` takes them from this point (`sqrt` of
        // the same squares).
        for f in &mut found[..len] {
            f.0 = f.0.sqrt();
        }
        for &(_, _, id) in &by_point[start..end] {
            let own = id / 2;
            let slots = id as usize * k..(id as usize + 1) * k;
            // Fewer than k only if there are fewer other ends (then all).
            let others = found[..len].iter().filter(|f| f.1 / 2 != own);
            for ((slot, at), f) in near.ids[slots.clone()]
                .iter_mut()
                .zip(&mut near.dist[slots])
                .zip(others)
            {
                *slot = f.1;
                *at = f.0;
            }
        }
        start = end;
    }
    near
}

/// Ends a leaf of the [`KdTree`] holds at most.
const LEAF: usize = 16;

/// A node of the [`KdTree`]: the ends `ids[lo..hi]`, their box and least
/// id, and its children (none for a leaf).
#[derive(Clone, Copy)]
struct KdNode {
    lo: u32,
    hi: u32,
    min: Point2,
    max: Point2,
    least: u32,
    children: Option<(u32, u32)>,
}

/// A k-d tree over the ends (see [`neighbours`]).
struct KdTree {
    ids: Vec<u32>,
    nodes: Vec<KdNode>,
    /// Scratch for the splits: a node's ends as (coordinate's order key,
    /// id), so that the median is found by comparing integers.
    keys: Vec<(u64, u32)>,
}

/// An integer that orders as `x.total_cmp` does.
fn order_key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | (1 << 63)
    }
}

impl KdTree {
    fn new(pts: &[Point2]) -> KdTree {
        let mut t = KdTree {
            ids: (0..pts.len() as u32).collect(),
            nodes: Vec::with_capacity(2 * pts.len() / LEAF + 1),
            keys: vec![(0, 0); pts.len()],
        };
        if !pts.is_empty() {
            t.build(pts, 0, pts.len());
        }
        t
    }

    /// Builds the node of `ids[lo..hi]` (and below it); returns its index.
    fn build(&mut self, pts: &[Point2], lo: usize, hi: usize) -> u32 {
        let ids = &mut self.ids[lo..hi];
        let (mut min, mut max) = (pts[ids[0] as usize], pts[ids[0] as usize]);
        let mut least = u32::MAX;
        for &q in ids.iter() {
            let p = pts[q as usize];
            min = Point2::new(min.u.min(p.u), min.v.min(p.v));
            max = Point2::new(max.u.max(p.u), max.v.max(p.v));
            least = least.min(q);
        }
        let at = self.nodes.len();
        self.nodes.push(KdNode {
            lo: lo as u32,
            hi: hi as u32,
            min,
            max,
            least,
            children: None,
        });
        if hi - lo > LEAF {
            let along_u = max.u - min.u >= max.v - min.v;
            // Split at the median by (coordinate, id): a total order, so
            // the halves do not depend on how the median is found.
            let keys = &mut self.keys[lo..hi];
            for (k, &q) in keys.iter_mut().zip(ids.iter()) {
                let p = pts[q as usize];
                *k = (order_key(if along_u { p.u } else { p.v }), q);
            }
            let mid = (hi - lo) / 2;
            keys.select_nth_unstable(mid);
            for (q, k) in ids.iter_mut().zip(keys.iter()) {
                *q = k.1;
            }
            let left = self.build(pts, lo, lo + mid);
            let right = self.build(pts, lo + mid, hi);
            self.nodes[at].children = Some((left, right));
        }
        at as u32
    }

    /// The squared distance from `p` to node `n`'s box.
    fn box_d2(n: &KdNode, p: Point2) -> f64 {
        let du = (n.min.u - p.u).max(p.u - n.max.u).max(0.0);
        let dv = (n.min.v - p.v).max(p.v - n.max.v).max(0.0);
        du * du + dv * dv
    }

    /// The `k` nearest ends to `p`, by (squared distance, id), into
    /// `found`; returns how many there are.
    fn nearest(
        &self,
        pts: &[Point2],
        p: Point2,
        k: usize,
        found: &mut [(f64, u32); NEIGHBOURS + 2],
        stack: &mut Vec<(u32, f64)>,
    ) -> usize {
        let mut len = 0usize;
        // Whether a node at squared distance `d2` with least id `least`
        // can hold an end that comes before the k-th found.
        let open = |d2: f64, least: u32, len: usize, found: &[(f64, u32); NEIGHBOURS + 2]| {
            len < k || d2 < found[k - 1].0 || (d2 == found[k - 1].0 && least < found[k - 1].1)
        };
        stack.clear();
        stack.push((0, Self::box_d2(&self.nodes[0], p)));
        // Each node goes on the stack with its box's distance.
        while let Some((n, d2)) = stack.pop() {
            let node = &self.nodes[n as usize];
            if !open(d2, node.least, len, found) {
                continue;
            }
            match node.children {
                Some((a, b)) => {
                    // The nearer child on top, visited first.
                    let (da, db) = (
                        Self::box_d2(&self.nodes[a as usize], p),
                        Self::box_d2(&self.nodes[b as usize], p),
                    );
                    if da <= db {
                        stack.push((b, db));
                        stack.push((a, da));
                    } else {
                        stack.push((a, da));
                        stack.push((b, db));
                    }
                }
                None => {
                    for &q in &self.ids[node.lo as usize..node.hi as usize] {
                        let (du, dv) = (p.u - pts[q as usize].u, p.v - pts[q as usize].v);
                        let d2 = du * du + dv * dv;
                        let less = |y: &(f64, u32)| d2 < y.0 || (d2 == y.0 && q < y.1);
                        let mut at = if len < k {
                            len += 1;
                            len - 1
                        } else if less(&found[k - 1]) {
                            k - 1
                        } else {
                            continue;
                        };
                        while at > 0 && less(&found[at - 1]) {
                            found[at] = found[at - 1];
                            at -= 1;
                        }
                        found[at] = (d2, q);
                    }
                }
            }
        }
        len
    }
}

/// The neighbour lists of [`neighbours`]: `k` ids an end, nearest first
/// (`u32::MAX` pads a list that has fewer).
pub(crate) struct Near {
    k: usize,
    ids: Vec<u32>,
    /// Each listed end's distance from the end whose list it is on
    /// ([`dist`], bit for bit).
    dist: Vec<f64>,
}

impl Near {
    /// The lists of a subset of these ends, renumbered: `map[id]` is end
    /// `id`'s new id (`2 j + k`: end `k` of new polyline `j`), or
    /// `u32::MAX` if it is not kept; `count` new ends in all. Each new
    /// list is the old one with the ends not kept, and those of the same
    /// new polyline, left out: still the nearest ends of other polylines,
    /// nearest first, but only as many as were among the old `k` nearest
    /// (the second pen order over joined strokes, whose ends are some of
    /// their pieces' ends, costs no second k-d tree).
    pub(crate) fn restrict(&self, map: &[u32], count: usize) -> Near {
        let k = self.k;
        let mut ids = vec![u32::MAX; count * k];
        let mut dist = vec![f64::INFINITY; count * k];
        for (old, &new) in map.iter().enumerate() {
            if new == u32::MAX {
                continue;
            }
            let slots = new as usize * k..(new as usize + 1) * k;
            let kept = self
                .of_dist(old)
                .map(|(c, d)| (map[c], d))
                .filter(|&(c, _)| c != u32::MAX && c / 2 != new / 2);
            for ((slot, at), (c, d)) in ids[slots.clone()]
                .iter_mut()
                .zip(&mut dist[slots])
                .zip(kept)
            {
                *slot = c;
                *at = d;
            }
        }
        Near { k, ids, dist }
    }

    /// The nearest ends of other polylines to end `id`, nearest first.
    pub(crate) fn of(&self, id: usize) -> impl Iterator<Item = usize> + '_ {
        self.ids[id * self.k..(id + 1) * self.k]
            .iter()
            .take_while(|&&q| q != u32::MAX)
            .map(|&q| q as usize)
    }

    /// [`Near::of`] with each end's distance.
    pub(crate) fn of_dist(&self, id: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let slots = id * self.k..(id + 1) * self.k;
        self.ids[slots.clone()]
            .iter()
            .zip(&self.dist[slots])
            .take_while(|(&q, _)| q != u32::MAX)
            .map(|(&q, &d)| (q as usize, d))
    }
}

/// The pen-up travel of `order` from `start`.
pub fn pen_up(ends: &[[Point2; 2]], start: Point2, order: &[(usize, bool)]) -> f64 {
    let mut at = start;
    let mut total = 0.0;
    for &(i, r) in order {
        total += dist(at, ends[i][r as usize]);
        at = ends[i][1 - r as usize];
    }
    total
}

/// A full 2-opt order: every pair of pen-up moves tried, no neighbour
/// lists, until no move shortens the travel or after [`MAX_PASSES`]
/// passes. O(n^2) a pass.
pub fn full_two_opt(ends: &[[Point2; 2]], start: Point2, order: &mut [(usize, bool)]) {
    let n = order.len();
    let mut pos = positions(order, ends.len());
    let mut jumps = Jumps::new(ends, start, order);
    for _ in 0..MAX_PASSES {
        let mut improved = false;
        for lo in 0..n {
            for hi in lo..n {
                if jumps.gains(start, lo, hi) {
                    jumps.reverse(start, lo, hi);
                    reverse(order, &mut pos, lo, hi);
                    improved = true;
                }
            }
        }
        if !improved {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scattered(n: usize, seed: u64) -> Vec<[Point2; 2]> {
        let mut x = seed;
        let mut f = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 200.0
        };
        (0..n)
            .map(|_| {
                let a = Point2::new(f(), f());
                let b = Point2::new(a.u + f() / 20.0, a.v + f() / 20.0);
                [a, b]
            })
            .collect()
    }

    #[test]
    fn order_keys_order_as_total_cmp() {
        let mut xs = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        xs.extend(
            scattered(50, 9)
                .iter()
                .flat_map(|e| [e[0].u - 100.0, e[1].v]),
        );
        for &a in &xs {
            for &b in &xs {
                assert_eq!(order_key(a).cmp(&order_key(b)), a.total_cmp(&b), "{a} {b}");
            }
        }
    }

    #[test]
    fn kept_jump_lengths_decide_as_the_fresh_gain_and_follow_reversals() {
        for seed in 1..6u64 {
            let ends = scattered(40, seed);
            let start = Point2::new(3.0, 4.0);
            let mut order: Vec<(usize, bool)> = (0..ends.len()).map(|i| (i, i % 2 == 0)).collect();
            let mut pos = positions(&order, ends.len());
            let mut jumps = Jumps::new(&ends, start, &order);
            let n = order.len();
            let mut x = seed;
            for _ in 0..300 {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let (p, q) = ((x >> 33) as usize % n, (x >> 13) as usize % n);
                let (lo, hi) = (p.min(q), p.max(q));
                assert_eq!(
                    jumps.gains(start, lo, hi),
                    gain(&ends, start, &order, lo, hi) > GAIN_EPS
                );
                jumps.reverse(start, lo, hi);
                reverse(&mut order, &mut pos, lo, hi);
                let fresh = Jumps::new(&ends, start, &order);
                assert_eq!(
                    jumps.at, fresh.at,
                    "seed {seed}: kept points after {lo}..={hi}"
                );
                assert!(
                    jumps
                        .len
                        .iter()
                        .zip(&fresh.len)
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "seed {seed}: kept lengths differ from fresh ones after reversing {lo}..={hi}"
                );
            }
        }
    }

    #[test]
    fn improving_never_lengthens_and_keeps_every_polyline_once() {
        for seed in 1..20 {
            let ends = scattered(50 + 10 * seed as usize, seed);
            let start = Point2::new(0.0, 0.0);
            let mut order: Vec<(usize, bool)> = (0..ends.len()).map(|i| (i, i % 3 == 0)).collect();
            let before = pen_up(&ends, start, &order);
            improve(&ends, start, &mut order);
            let after = pen_up(&ends, start, &order);
            assert!(after <= before + 1e-9, "{after} > {before}");
            let mut seen: Vec<usize> = order.iter().map(|o| o.0).collect();
            seen.sort();
            assert_eq!(seen, (0..ends.len()).collect::<Vec<_>>());
        }
    }

    /// The pruned search stops where none of its moves gains: every move
    /// from each pen-up move's ends to each of their neighbours nearer than
    /// the move itself is tried afresh on the result.
    #[test]
    fn pruned_neighbour_search_leaves_no_neighbour_move_that_gains() {
        for seed in 1..8u64 {
            let ends = scattered(300 + 40 * seed as usize, seed);
            let start = Point2::new(10.0, 20.0);
            let mut order: Vec<(usize, bool)> = (0..ends.len()).map(|i| (i, i % 2 == 1)).collect();
            let near = neighbours(&ends);
            let mut budget = usize::MAX;
            two_opt_near(&ends, start, &mut order, &near, &mut budget);
            let n = order.len();
            let pos = positions(&order, ends.len());
            let is_exit = |id: usize| id % 2 == 1 - order[pos[id / 2]].1 as usize;
            let mut tried = 0;
            for t in 0..n {
                let (bi, br) = order[t];
                let mut moves: Vec<(usize, usize)> =
                    (0..n).filter(|_| t == 0).map(|j| (0, j)).collect();
                if t > 0 {
                    let (ai, ar) = order[t - 1];
                    let a = ends[ai][1 - ar as usize];
                    let len = dist(a, ends[bi][br as usize]);
                    for c in near.of(2 * ai + 1 - ar as usize) {
                        let j = pos[c / 2];
                        if dist(a, ends[c / 2][c % 2]) >= len {
                            continue;
                        }
                        if is_exit(c) && j >= t {
                            moves.push((t, j));
                        } else if is_exit(c) && j + 1 < t {
                            moves.push((j + 1, t - 1));
                        }
                    }
                }
                let b = ends[bi][br as usize];
                let len = if t == 0 {
                    dist(start, b)
                } else {
                    let (ai, ar) = order[t - 1];
                    dist(ends[ai][1 - ar as usize], b)
                };
                for c in near.of(2 * bi + br as usize) {
                    let j = pos[c / 2];
                    if dist(b, ends[c / 2][c % 2]) >= len {
                        continue;
                    }
                    if !is_exit(c) && j < t {
                        moves.push((j, t - 1));
                    } else if !is_exit(c) && j > t {
                        moves.push((t, j - 1));
                    }
                }
                for (lo, hi) in moves {
                    tried += 1;
                    let g = gain(&ends, start, &order, lo, hi);
                    assert!(
                        g <= GAIN_EPS,
                        "seed {seed}: reversing {lo}..={hi} gains {g}"
                    );
                }
            }
            // Besides the n moves from the start, about two a pen-up move.
            assert!(tried > 2 * n, "seed {seed}: only {tried} moves tried");
        }
    }

    #[test]
    fn neighbour_lists_come_within_five_percent_of_a_full_two_opt() {
        for seed in 1..4 {
            let ends = scattered(600, seed);
            let start = Point2::new(0.0, 0.0);
            let polys: Vec<crate::Polyline> = ends
                .iter()
                .map(|e| crate::Polyline {
                    tone: 1,
                    points: e.to_vec(),
                })
                .collect();
            let greedy = crate::path::greedy(&polys, start);
            let mut ours = greedy.clone();
            improve(&ends, start, &mut ours);
            let mut full = greedy.clone();
            full_two_opt(&ends, start, &mut full);
            let g = pen_up(&ends, start, &greedy);
            let (a, b) = (pen_up(&ends, start, &ours), pen_up(&ends, start, &full));
            eprintln!("seed {seed}: greedy {g:.1}, neighbour 2-opt {a:.1}, full 2-opt {b:.1}");
            assert!(a <= 1.05 * b, "seed {seed}: {a} vs full 2-opt {b}");
        }
    }

    /// The brute-force lists: every other polyline's ends by (squared
    /// distance, id), the first [`NEIGHBOURS`].
    fn check_neighbours(ends: &[[Point2; 2]]) {
        let near = neighbours(ends);
        let pts: Vec<Point2> = ends.iter().flatten().copied().collect();
        for id in 0..pts.len() {
            let list: Vec<usize> = near.of(id).collect();
            let mut all: Vec<(f64, usize)> = (0..pts.len())
                .filter(|&q| q / 2 != id / 2)
                .map(|q| {
                    let (du, dv) = (pts[id].u - pts[q].u, pts[id].v - pts[q].v);
                    (du * du + dv * dv, q)
                })
                .collect();
            all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let want: Vec<usize> = all.iter().take(NEIGHBOURS).map(|x| x.1).collect();
            assert_eq!(list, want, "end {id} of {}", pts.len());
            for (c, d) in near.of_dist(id) {
                assert_eq!(d.to_bits(), dist(pts[id], pts[c]).to_bits(), "end {id}");
            }
        }
    }

    #[test]
    fn neighbours_of_clustered_collinear_and_coincident_ends() {
        // All on one horizontal line (a grid of zero height), many ends
        // at the same points (junctions), with ties everywhere.
        let line: Vec<[Point2; 2]> = (0..120)
            .map(|i| {
                let u = (i % 17) as f64 * 3.0;
                [Point2::new(u, 5.0), Point2::new(u + 3.0, 5.0)]
            })
            .collect();
        check_neighbours(&line);
        // Two tight clusters far apart, and a lone polyline.
        let mut clusters: Vec<[Point2; 2]> = scattered(60, 9)
            .into_iter()
            .map(|[a, b]| {
                let off = if a.u < 100.0 { 0.0 } else { 1e4 };
                [
                    Point2::new(a.u * 1e-3 + off, a.v * 1e-3),
                    Point2::new(b.u * 1e-3 + off, b.v * 1e-3),
                ]
            })
            .collect();
        clusters.push([Point2::new(-5e3, 7e3), Point2::new(-5e3, 7e3)]);
        check_neighbours(&clusters);
        // A heap of ends at one point beside a thin strip of them (a grid
        // of boxes seen along its rows, near the horizon): ties by id.
        let mut heap: Vec<[Point2; 2]> = (0..150)
            .map(|_| [Point2::new(7.0, 7.0), Point2::new(7.0, 7.0)])
            .collect();
        heap.extend((0..150).map(|i| {
            let u = i as f64 * 1e-3;
            [Point2::new(u, 7.0), Point2::new(u, 7.0 + 1e-9)]
        }));
        check_neighbours(&heap);
        // Fewer ends than a full list, and the smallest case.
        check_neighbours(&scattered(5, 4));
        check_neighbours(&scattered(2, 5));
        check_neighbours(&scattered(1, 6));
    }

    #[test]
    fn neighbours_are_the_nearest_ends_of_other_polylines() {
        check_neighbours(&scattered(200, 3));
        let ends = scattered(200, 3);
        let near = neighbours(&ends);
        let pts: Vec<Point2> = ends.iter().flatten().copied().collect();
        for id in 0..pts.len() {
            let list: Vec<usize> = near.of(id).collect();
            let mut all: Vec<(f64, usize)> = (0..pts.len())
                .filter(|&q| q / 2 != id / 2)
                .map(|q| (dist(pts[id], pts[q]), q))
                .collect();
            all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let want: Vec<usize> = all.iter().take(NEIGHBOURS).map(|x| x.1).collect();
            assert_eq!(list, want, "end {id}");
        }
    }

    /// A restricted list holds ends of other new polylines only, and its
    /// distances are the first ones of the new set's own nearest list (the
    /// same ends up to ties), as many as the old list kept: joins of
    /// random runs of consecutive polylines (the ends between two joined
    /// ones dropped), seven seeds.
    #[test]
    fn restricted_lists_are_the_nearest_of_the_kept_ends() {
        for seed in 1..=7u64 {
            let ends = scattered(300, seed);
            let near = neighbours(&ends);
            // Group polylines 3 j, 3 j + 1, ... into new polylines of 1-3
            // (by the seed), end 0 of the first and end 1 of the last kept.
            let mut map = vec![u32::MAX; 2 * ends.len()];
            let (mut i, mut j) = (0usize, 0u32);
            let mut new_pts: Vec<Point2> = Vec::new();
            while i < ends.len() {
                let len = (1 + (i as u64 * 7 + seed) % 3) as usize;
                let last = (i + len).min(ends.len()) - 1;
                map[2 * i] = 2 * j;
                map[2 * last + 1] = 2 * j + 1;
                new_pts.push(ends[i][0]);
                new_pts.push(ends[last][1]);
                i = last + 1;
                j += 1;
            }
            let count = new_pts.len();
            let r = near.restrict(&map, count);
            for (old, &new) in map.iter().enumerate() {
                if new == u32::MAX {
                    continue;
                }
                let new = new as usize;
                let list: Vec<usize> = r.of(new).collect();
                for &c in &list {
                    assert!(
                        c < count && c / 2 != new / 2,
                        "seed {seed}: end {new} lists {c}"
                    );
                }
                // As many as the old list's ends that are kept, of others.
                let kept = near
                    .of(old)
                    .filter(|&c| map[c] != u32::MAX && map[c] as usize / 2 != new / 2)
                    .count();
                assert_eq!(list.len(), kept, "seed {seed}: end {new}");
                let p = new_pts[new];
                let mut all: Vec<f64> = (0..count)
                    .filter(|&q| q / 2 != new / 2)
                    .map(|q| dist(p, new_pts[q]))
                    .collect();
                all.sort_by(f64::total_cmp);
                let got: Vec<f64> = list.iter().map(|&c| dist(p, new_pts[c])).collect();
                assert_eq!(got, all[..got.len()].to_vec(), "seed {seed}: end {new}");
                // The kept distances are `dist`'s, bit for bit.
                let kept: Vec<f64> = r.of_dist(new).map(|(_, d)| d).collect();
                assert_eq!(kept, got, "seed {seed}: end {new}");
            }
        }
    }
}
