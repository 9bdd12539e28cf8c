//! The event sweep that builds the bands (see `bands.rs` for what the
//! bands are and why the events suffice).
//!
//! The sweep keeps the current band's regions (`cells`: the edge along each
//! region's left side, and its surface) and goes down the frame from event
//! to event:
//!
//! - **Vertex events** come from the sorted ends of every frame edge. At
//!   one, the polygons with a vertex there (their *owners*) may change the
//!   picture, but only within their `u` ranges: if every such vertex lies
//!   strictly inside a region whose surface is in front of the vertex's
//!   polygon (a hidden vertex), nothing changes; otherwise the band below
//!   is scanned on its middle line only across a window that covers the
//!   owners' ranges, widened to unchanged region sides, and the window's
//!   spans replace the regions there.
//! - **Crossing events** come from a queue: whenever a pair of lines can
//!   change the picture where they cross (see [`Sweep::check`]), the `v`
//!   of their crossing below is queued. A popped crossing whose boundary
//!   is still a boundary rescans a window around the two lines.
//!
//! A pair is checked when it becomes relevant — a new region side, a new
//! edge at a vertex, a region that now shows a surface, a line that stops
//! being a side where two sides cross — for its crossing
//! anywhere below, not only in the current band; so each pair is computed
//! once, and a band costs only what changes in it. An edge that is not a
//! side is checked against the two sides around it (it can cross no other
//! first); when it crosses one without changing the picture (hidden on
//! both sides), against the two around it there. A crossing found above a
//! window's middle line means the window's regions do not hold up to it:
//! the band is cut there and the window scanned again.
//!
//! Two rules keep a window's middle line honest. It lies above the next
//! queued crossing (a change outside a window comes into it only after
//! one: a side crosses its neighbour first, an edge inside a region that
//! region's side). And a region dropped as narrower than the tolerance
//! on it (contact, not picture) whose sides part below is looked at again
//! where they are twice the tolerance apart (a wake-up): a long thin
//! ground shadow that begins at a vertex is a sliver on the middle line
//! of a band cut just below the vertex.
//!
//! Regions keep the `v` where they began: a region that goes on through
//! an event with the same sides and surface is the same region, and the
//! sweep's output is the picture's maximal trapezoids (each region from
//! where it begins to where it ends), not bands: a scene of many objects
//! costs the changes, not the width times the events.

use super::bands::BAND_TOLERANCE;
use super::bury::{buried_edges, is_buried};
use super::order::entry;
use super::order::PairHasher;
use super::project::{edge_u, interval, interval_if_kept, interval_kept, Crossing};
use super::scan::{EdgeRef, Scan, HORIZON, NO_EDGE, NO_FACE};
use super::Renderer;
use crate::geom::Vec3;
use crate::spans::{Light, Surface};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::hash::BuildHasherDefault;

/// The frame's right side, as a region side.
pub(super) const RIGHT: EdgeRef = u32::MAX - 2;

/// Most extra window scans of one render (crossings and cuts) beyond four
/// per vertex event: a guard against a pathological loop, never reached in
/// the tests; past it, crossing events are not searched any more.
const MAX_EXTRA: usize = 1 << 22;

/// The polygon a frame edge belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Owner {
    /// A front face (index into the renderer's faces).
    Face(u32),
    /// A shadow polygon on a face (index into the renderer's shadows).
    Shadow(u32),
    /// A shadow on the ground (index into the renderer's ground shadows).
    Ground(u32),
    /// The horizon, where it meets the frame's sides (or lies level).
    Horizon,
}

/// A queued crossing: its `v`, the edge, and the region side it crosses.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pending {
    v: f64,
    e: EdgeRef,
    side: EdgeRef,
}

impl Eq for Pending {}
impl PartialOrd for Pending {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Pending {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.v
            .total_cmp(&o.v)
            .then(self.e.cmp(&o.e))
            .then(self.side.cmp(&o.side))
    }
}

/// An edge as the checks see it: `u = slope v + at0` (from its ends), its
/// `u` range and its last `v`.
#[derive(Clone, Copy, Debug)]
struct Form {
    slope: f64,
    at0: f64,
    lo: f64,
    hi: f64,
    end: f64,
}

impl Form {
    fn vertical(u: f64) -> Form {
        Form {
            slope: 0.0,
            at0: u,
            lo: u,
            hi: u,
            end: f64::INFINITY,
        }
    }
}

/// The `v` where `d` (a difference of two lines' `u`, linear in `v`)
/// changes sign between `(va, da)` and `(vb, db)`, if it does by more
/// than `tol` on both sides.
#[inline]
pub(super) fn zero(va: f64, da: f64, vb: f64, db: f64, tol: f64) -> Option<f64> {
    ((da > tol && db < -tol) || (da < -tol && db > tol)).then(|| va + (vb - va) * (da / (da - db)))
}

/// A region of the current band: the edge along its left side (spanning
/// the band), its surface, the renderer's face it shows (`NO_FACE` for the
/// ground and the background), and where it began with these sides.
#[derive(Clone, Copy, Debug)]
pub(super) struct Cell {
    pub(super) edge: EdgeRef,
    pub(super) surface: Surface,
    pub(super) light: Light,
    pub(super) darkness: f64,
    pub(super) face: u32,
    pub(super) born: f64,
    /// The left side's linear form `u = slope v + at0` (kept here: the
    /// binary searches over the regions read nothing else).
    slope: f64,
    at0: f64,
}

/// A finished region: from `top` to `bottom` between the sides `left` and
/// `right` (edges, or the frame's sides [`NO_EDGE`] and [`RIGHT`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct Piece {
    pub(super) top: f64,
    pub(super) bottom: f64,
    pub(super) left: EdgeRef,
    pub(super) right: EdgeRef,
    pub(super) surface: Surface,
    pub(super) light: Light,
    pub(super) darkness: f64,
}

pub(super) struct Sweep<'r, 'm> {
    r: &'r Renderer<'m>,
    scan: Scan<'r, 'm>,
    tol: f64,
    w: f64,
    h: f64,
    /// Per edge: its polygon, its `v` range and its linear form.
    owner: Vec<Owner>,
    range: Vec<(f64, f64)>,
    forms: Vec<Form>,
    horizon: Form,
    /// Per shadow polygon: the face it lies on.
    shadow_face: Vec<u32>,
    /// Vertex events: `v`, and `ev_owners[ev_start[i]..ev_start[i + 1]]`
    /// (each owner with a vertex there, and an edge of it that ends or
    /// starts there: `HORIZON_END` for the horizon), `ev_edges[..]`
    /// likewise (the edges that start there).
    events: Vec<f64>,
    ev_start: Vec<usize>,
    ev_owners: Vec<(Owner, u32)>,
    edge_start: Vec<usize>,
    ev_edges: Vec<EdgeRef>,
    queue: BinaryHeap<Reverse<Pending>>,
    /// The pairs in the queue (a pair's crossing is one `v`: queued once).
    queued: std::collections::HashSet<(EdgeRef, EdgeRef), BuildHasherDefault<PairHasher>>,
    /// Wake-ups: where a region dropped as narrower than the tolerance
    /// (its left and right sides as `e` and `side`) has widened to twice
    /// it, the `v` at which its window is scanned again
    /// ([`Sweep::widens`]); and those of the last rescan, kept only if
    /// its band is not cut.
    wakes: BinaryHeap<Reverse<Pending>>,
    new_wakes: Vec<Pending>,
    /// The current band's regions, left to right.
    cells: Vec<Cell>,
    /// Per edge: how many regions have it as their left side (and for the
    /// horizon).
    side_mark: Vec<u32>,
    horizon_sides: u32,
    /// Scratch: a window's new regions, and the regions they replaced.
    window: Vec<Cell>,
    removed: Vec<Cell>,
    /// The side right of the last removed region.
    removed_right: EdgeRef,
    content: Vec<EdgeRef>,
    /// Edges to check against the sides around them.
    bracket: Vec<EdgeRef>,
    /// The windows of one event, and those merged where they overlap.
    windows: Vec<(f64, f64)>,
    merged: Vec<(f64, f64)>,
    /// Scratch: the edges of no window (a spare `bracket`), and the sides
    /// and beginnings of a rescan's new regions.
    spare: Vec<EdgeRef>,
    /// Scratch: the `bracket` of one window of an event (kept, so that it
    /// does not grow again from nothing each event).
    window_bracket: Vec<EdgeRef>,
    going: Vec<(EdgeRef, u64)>,
    /// Whether the ground is lit (has shadows), and scratch for a query
    /// of them.
    ground_lit: bool,
    /// Per ground shadow: whether its every edge is buried (`bury.rs`;
    /// empty when none is).
    all_buried: Vec<bool>,
    ground_list: Vec<u32>,
    /// Per side edge (the horizon last): the edges with a queued crossing
    /// of it, checked again around them when the side goes.
    watchers: Vec<Vec<EdgeRef>>,
    /// The finished regions.
    pub(super) pieces: Vec<Piece>,
    extra: usize,
    /// The `v` of the crossings of ground shadow edges with the frame's
    /// sides, in order.
    frame_cuts: Vec<f64>,
}

impl<'r, 'm> Sweep<'r, 'm> {
    pub(super) fn new(r: &'r Renderer<'m>) -> Sweep<'r, 'm> {
        let (w, h) = (r.view.frame.width, r.view.frame.height);
        let tol = BAND_TOLERANCE * w.abs().max(h.abs()).max(f64::MIN_POSITIVE);
        let mut owner = vec![Owner::Face(0); r.edges.len()];
        for (g, f) in r.faces.iter().enumerate() {
            owner[f.edges[0] as usize..f.edges[1] as usize].fill(Owner::Face(g as u32));
        }
        let mut shadow_face = vec![0u32; r.shadows.len()];
        for (g, f) in r.faces.iter().enumerate() {
            shadow_face[f.shadows[0] as usize..f.shadows[1] as usize].fill(g as u32);
        }
        for (s, sp) in r.shadows.iter().enumerate() {
            owner[sp.edges[0] as usize..sp.edges[1] as usize].fill(Owner::Shadow(s as u32));
        }
        for (s, sp) in r.ground_shadows.iter().enumerate() {
            owner[sp.edges[0] as usize..sp.edges[1] as usize].fill(Owner::Ground(s as u32));
        }
        let range: Vec<(f64, f64)> = r
            .edges
            .iter()
            .map(|e| {
                if e.v0 <= e.v1 {
                    (e.v0, e.v1)
                } else {
                    (e.v1, e.v0)
                }
            })
            .collect();
        let forms: Vec<Form> = r
            .edges
            .iter()
            .map(|e| {
                let slope = if e.v1 != e.v0 {
                    (e.u1 - e.u0) / (e.v1 - e.v0)
                } else {
                    0.0
                };
                let slope = if slope.is_finite() { slope } else { 0.0 };
                Form {
                    slope,
                    at0: e.u0 - slope * e.v0,
                    lo: e.u0.min(e.u1),
                    hi: e.u0.max(e.u1),
                    end: e.v0.max(e.v1),
                }
            })
            .collect();
        let horizon = match r.ground {
            Some(g) if g.horizon.a != 0.0 => Form {
                slope: -g.horizon.b / g.horizon.a,
                at0: -g.horizon.c / g.horizon.a,
                lo: f64::NEG_INFINITY,
                hi: f64::INFINITY,
                end: f64::INFINITY,
            },
            _ => Form::vertical(0.0),
        };
        // The ground's buried shadow edges (`bury.rs`): no events of
        // theirs; their polygons' runs are cut at the others.
        let mut scan = Scan::new(r, 16, true);
        let ground_lit = r
            .ground
            .is_some_and(|g| matches!(g.light, Light::Lit { .. }));
        if ground_lit {
            if let Some(grid) = &scan.ground_grid {
                scan.buried = buried_edges(&r.edges, &r.ground_shadows, grid, tol);
            }
        }
        let buried = &scan.buried;
        // The ground shadows whose every edge is buried: none of their
        // edges is looked for in a rescan's window (`Sweep::ground_edges`).
        let all_buried: Vec<bool> = if buried.is_empty() {
            Vec::new()
        } else {
            r.ground_shadows
                .iter()
                .map(|s| (s.edges[0]..s.edges[1]).all(|k| buried[k as usize]))
                .collect()
        };
        // Vertex events, with their owners and the edges starting there.
        let inside = |v: f64| v > 0.0 && v < h;
        let mut ends: Vec<(f64, u32, bool)> = Vec::with_capacity(2 * r.edges.len());
        for (k, &(a, b)) in range.iter().enumerate() {
            if is_buried(buried, k as EdgeRef) {
                continue;
            }
            if inside(a) {
                ends.push((a, k as u32, b > a));
            }
            if inside(b) && b > a {
                ends.push((b, k as u32, false));
            }
        }
        // Where the horizon meets the frame's sides (its own line when it
        // is level): events of the whole width.
        const HORIZON_END: u32 = u32::MAX;
        if let Some(g) = r.ground {
            let hz = g.horizon;
            if hz.b != 0.0 {
                for u in [0.0, w] {
                    let v = -(hz.a * u + hz.c) / hz.b;
                    if inside(v) {
                        ends.push((v, HORIZON_END, false));
                    }
                }
            }
        }
        ends.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
        let mut s = Sweep {
            r,
            // One line's spans at a time (each rescan clears them): sized
            // for one line, not for every event (2 per end: 1.7 GB
            // reserved for 1 k spheres at the plotter's detail).
            scan,
            tol,
            w,
            h,
            owner,
            range,
            forms,
            horizon,
            shadow_face,
            events: vec![0.0],
            ev_start: vec![0],
            ev_owners: Vec::new(),
            edge_start: vec![0],
            ev_edges: Vec::new(),
            queue: BinaryHeap::new(),
            queued: Default::default(),
            wakes: BinaryHeap::new(),
            new_wakes: Vec::new(),
            cells: Vec::new(),
            side_mark: vec![0; r.edges.len()],
            horizon_sides: 0,
            window: Vec::new(),
            removed: Vec::new(),
            removed_right: RIGHT,
            content: Vec::new(),
            bracket: Vec::new(),
            windows: Vec::new(),
            merged: Vec::new(),
            spare: Vec::new(),
            window_bracket: Vec::new(),
            going: Vec::new(),
            ground_lit,
            all_buried,
            ground_list: Vec::new(),
            watchers: vec![Vec::new(); r.edges.len() + 1],
            pieces: Vec::with_capacity(ends.len()),
            extra: 0,
            frame_cuts: Vec::new(),
        };
        // The ground's shadow edges that cross the frame's sides (which
        // never change) there: queued once, so that a band ends where one
        // comes in or goes out.
        if s.ground_lit {
            for (k, o) in s.owner.iter().enumerate() {
                if !matches!(o, Owner::Ground(_)) || s.is_buried(k as EdgeRef) {
                    continue;
                }
                let f = s.forms[k];
                let (a, b) = s.range[k];
                for (side, u) in [(NO_EDGE, 0.0), (RIGHT, w)] {
                    if !(f.lo < u && f.hi > u && f.slope != 0.0) {
                        continue;
                    }
                    let v = (u - f.at0) / f.slope;
                    if v > a.max(0.0) && v < b.min(h) && s.queued.insert((k as u32, side)) {
                        s.frame_cuts.push(v);
                        s.queue.push(Reverse(Pending {
                            v,
                            e: k as u32,
                            side,
                        }));
                    }
                }
            }
        }
        s.frame_cuts.sort_unstable_by(f64::total_cmp);
        // Edges crossing the first band start at its top.
        for (k, &(a, b)) in s.range.iter().enumerate() {
            if a <= 0.0 && b > 0.0 && !s.is_buried(k as EdgeRef) {
                s.ev_edges.push(k as u32);
            }
        }
        // Per edge (the horizon last): the last event that took it, so
        // that each is an event's owner once (a level edge has both ends
        // in one event). A grid seen along its rows has hundreds of
        // vertices at one `v`: a search of the event's owners was
        // quadratic there.
        let mut taken = vec![u32::MAX; s.range.len() + 1];
        for (v, k, starts) in ends {
            let last = *s.events.last().expect("the first event");
            if v > last + tol {
                s.events.push(v);
                s.ev_start.push(s.ev_owners.len());
                s.edge_start.push(s.ev_edges.len());
            }
            let (o, slot) = if k == HORIZON_END {
                (Owner::Horizon, s.range.len())
            } else {
                (s.owner[k as usize], k as usize)
            };
            let event = s.events.len() as u32;
            if taken[slot] != event {
                taken[slot] = event;
                s.ev_owners.push((o, k));
            }
            if starts {
                s.ev_edges.push(k);
            }
        }
        s.events.push(h);
        s.ev_start.push(s.ev_owners.len());
        s.edge_start.push(s.ev_edges.len());
        s.ev_start.push(s.ev_owners.len());
        s.edge_start.push(s.ev_edges.len());
        s
    }

    /// Whether `e` is a ground shadow's buried edge (`bury.rs`).
    fn is_buried(&self, e: EdgeRef) -> bool {
        is_buried(&self.scan.buried, e)
    }

    /// `u` of a region side or edge at `v`.
    fn u(&self, e: EdgeRef, v: f64) -> f64 {
        match e {
            NO_EDGE => 0.0,
            RIGHT => self.w,
            HORIZON => match self.r.ground {
                Some(g) => -(g.horizon.b * v + g.horizon.c) / g.horizon.a,
                None => 0.0,
            },
            _ => edge_u(&self.r.edges[e as usize], v),
        }
    }

    /// The last `v` of an edge (the frame's sides and the horizon have
    /// none).
    fn end(&self, e: EdgeRef) -> f64 {
        match e {
            NO_EDGE | RIGHT | HORIZON => f64::INFINITY,
            _ => self.range[e as usize].1,
        }
    }

    /// The side of region `k` (`k = cells.len()`: the frame's right side).
    fn side(&self, k: usize) -> EdgeRef {
        if k >= self.cells.len() {
            RIGHT
        } else if k == 0 {
            NO_EDGE
        } else {
            self.cells[k].edge
        }
    }

    /// The slot of `side` in `watchers` (the frame's sides never go).
    fn watcher_slot(&self, side: EdgeRef) -> Option<usize> {
        match side {
            NO_EDGE | RIGHT => None,
            HORIZON => Some(self.watchers.len() - 1),
            e => Some(e as usize),
        }
    }

    /// The edges waiting on sides that the last splice removed (and that
    /// are sides no more), into `bracket`.
    fn orphans(&mut self) {
        for i in 0..self.removed.len() {
            let e = self.removed[i].edge;
            if self.is_side(e) {
                continue;
            }
            if let Some(w) = self.watcher_slot(e) {
                let list = std::mem::take(&mut self.watchers[w]);
                self.bracket.extend(list);
            }
        }
    }

    fn mark(&mut self, e: EdgeRef, up: bool) {
        let slot = match e {
            NO_EDGE | RIGHT => return,
            HORIZON => &mut self.horizon_sides,
            _ => &mut self.side_mark[e as usize],
        };
        if up {
            *slot += 1;
        } else {
            *slot = slot.saturating_sub(1);
        }
    }

    /// Whether `e` is a side of the current regions.
    fn is_side(&self, e: EdgeRef) -> bool {
        match e {
            NO_EDGE | RIGHT => true,
            HORIZON => self.horizon_sides > 0,
            _ => self.side_mark[e as usize] > 0,
        }
    }

    /// The region containing `u` on the line `v` (the first whose right
    /// side is past `u`).
    fn locate(&self, u: f64, v: f64) -> usize {
        // The linear forms: one multiply-add a side (positions within
        // rounding of the edges' own, enough to find a region).
        self.cells[1..].partition_point(|c| c.slope * v + c.at0 <= u)
    }

    /// The index of side `e` on the line `v`, if it is a side.
    fn side_index(&self, e: EdgeRef, v: f64) -> Option<usize> {
        let n = self.cells.len();
        match e {
            NO_EDGE => return Some(0),
            RIGHT => return Some(n),
            _ if !self.is_side(e) => return None,
            _ => {}
        }
        let x = self.u(e, v);
        // Found by the regions' own forms (within rounding of the edges'
        // positions, well inside the tolerance), from where the edges'
        // positions reach `x` less the tolerance.
        let mut k =
            1 + self.cells[1..].partition_point(|c| c.slope * v + c.at0 < x - 2.0 * self.tol);
        while k < n && self.u(self.cells[k].edge, v) < x - self.tol {
            k += 1;
        }
        while k < n && self.u(self.cells[k].edge, v) <= x + self.tol {
            if self.cells[k].edge == e {
                return Some(k);
            }
            k += 1;
        }
        // Out of order within the tolerance: look everywhere.
        (1..n).find(|&k| self.cells[k].edge == e)
    }

    /// Checks edge `e` (its form `fe`) against region side `side` (`fs`),
    /// for the band from
    /// `top` whose regions were scanned at `m`: a crossing below `m` is
    /// queued; one between `top` and `m` (the regions do not hold above
    /// `m`) is returned.
    #[inline]
    fn check_forms(
        &mut self,
        e: EdgeRef,
        fe: &Form,
        side: EdgeRef,
        fs: &Form,
        top: f64,
        m: f64,
    ) -> Option<f64> {
        if e == side || self.extra >= MAX_EXTRA {
            return None;
        }
        if fe.hi < fs.lo - self.tol || fs.hi < fe.lo - self.tol {
            return None;
        }
        let last = fe.end.min(fs.end).min(self.h);
        if last <= m {
            return None;
        }
        // u_e - u_side, linear in v.
        let (da, db) = (fe.slope - fs.slope, fe.at0 - fs.at0);
        let d = |v: f64| da * v + db;
        let (dt, dm, dl) = (d(top), d(m), d(last));
        let below = zero(m, dm, last, dl, self.tol).filter(|&v| v < last - self.tol);
        // Above the middle line: queued too, so that the band ends there.
        let above = zero(top, dt, m, dm, self.tol).filter(|&v| v > top + self.tol);
        if let Some(v) = above.or(below) {
            if self.queued.insert((e, side)) {
                self.queue.push(Reverse(Pending { v, e, side }));
                if let Some(w) = self.watcher_slot(side) {
                    self.watchers[w].push(e);
                }
            }
        }
        above
    }

    /// The linear form of a side or an edge.
    #[inline]
    fn form(&self, e: EdgeRef) -> Form {
        match e {
            NO_EDGE => Form::vertical(0.0),
            RIGHT => Form::vertical(self.w),
            HORIZON => self.horizon,
            _ => self.forms[e as usize],
        }
    }

    /// The edges of what region `k` shows (its face's edges on `v` and the
    /// shadow edges on it; for the ground its shadows' edges), of polygons
    /// whose `u` range meets `(lo, hi)`, into `content`.
    fn content_of(&mut self, k: usize, v: f64, (lo, hi): (f64, f64)) {
        self.content.clear();
        let r = self.r;
        let c = self.cells[k];
        // (Through the face's kept crossing when given.)
        let edges_at = |range: [u32; 2], kept: Option<&mut Crossing>, out: &mut Vec<EdgeRef>| {
            let es = &r.edges[range[0] as usize..range[1] as usize];
            let got = match kept {
                Some(kept) => interval_kept(es, v, kept),
                None => interval(es, v),
            };
            if let Some((_, i0, _, i1)) = got {
                out.push(range[0] + i0 as u32);
                if i1 != i0 {
                    out.push(range[0] + i1 as u32);
                }
            }
        };
        match (c.face, c.surface) {
            // The ground's shadows: their edges in the window are all
            // checked (`Sweep::ground_edges`).
            (NO_FACE, _) => {}
            (g, _) => {
                let f = &r.faces[g as usize];
                let kept = &mut self.scan.face_crossing[g as usize];
                edges_at(f.edges, Some(kept), &mut self.content);
                for s in &r.shadows[f.shadows[0] as usize..f.shadows[1] as usize] {
                    if v >= s.vmin && v <= s.vmax && s.umax >= lo && s.umin <= hi {
                        edges_at(s.edges, None, &mut self.content);
                    }
                }
            }
        }
    }

    /// The edges of the ground's shadows that lie in `(lo, hi)` on any of
    /// the `lines` (a rescanned band's middle line and its top: an edge can
    /// come into the window from beside it between the two), into
    /// `bracket`: after a rescan of that window, each is
    /// checked against the sides around it, whatever region it lies in
    /// (lit ground, ground in another shadow, behind a face). Those outside
    /// the frame come in across its sides at queued crossings
    /// ([`Sweep::new`]).
    fn ground_edges(&mut self, [m, top]: [f64; 2], (lo, hi): (f64, f64)) {
        if !self.ground_lit {
            return;
        }
        let r = self.r;
        let (lo, hi) = (lo - self.tol, hi + self.tol);
        let mut list = std::mem::take(&mut self.ground_list);
        // The shadows in the window on `m`, then those on `top` (the same
        // list when the two lines lie in one row of the grid: one query,
        // both lines read from it).
        let one_row = self
            .scan
            .ground_grid
            .as_ref()
            .is_none_or(|g| g.same_row(m, top));
        let passes: &[&[f64]] = if one_row {
            &[&[m, top]]
        } else {
            &[&[m], &[top]]
        };
        for lines in passes {
            if let Some(grid) = self.scan.ground_grid.as_mut() {
                grid.query(lo, hi, lines[0], &mut list);
            }
            for &gi in &list {
                let s = &r.ground_shadows[gi as usize];
                if s.umax < lo
                    || s.umin > hi
                    || self.all_buried.get(gi as usize).is_some_and(|&b| b)
                {
                    continue;
                }
                let es = &r.edges[s.edges[0] as usize..s.edges[1] as usize];
                for &v in lines.iter() {
                    if v < s.vmin || v > s.vmax {
                        continue;
                    }
                    // The kept crossing follows the middle lines; on the
                    // top line it serves where it holds.
                    let kept = &mut self.scan.ground_crossing[gi as usize];
                    let got = if v == m {
                        interval_kept(es, v, kept)
                    } else {
                        interval_if_kept(es, v, kept).unwrap_or_else(|| interval(es, v))
                    };
                    if let Some((x0, i0, x1, i1)) = got {
                        for (x, i) in [(x0, i0), (x1, i1)] {
                            let e = s.edges[0] + i as u32;
                            if x >= lo && x <= hi && !self.is_buried(e) {
                                self.bracket.push(e);
                            }
                        }
                    }
                }
            }
        }
        self.ground_list = list;
    }

    /// The checks of the regions `lo..hi` (new in the band from `top`,
    /// scanned at `m`, with their neighbours), and of the `bracket` edges
    /// against the sides they pass between `top` and `m` and the two around
    /// them on `m`: returns the first crossing above `m`.
    fn check_new(&mut self, lo: usize, hi: usize, top: f64, m: f64) -> Option<f64> {
        let n = self.cells.len();
        let mut first: Option<f64> = None;
        let take = |v: Option<f64>, first: &mut Option<f64>| {
            if let Some(v) = v {
                *first = Some(first.map_or(v, |f: f64| f.min(v)));
            }
        };
        let sides = |s: &Self, k: usize| {
            let e = s.side(k);
            (e, s.form(e))
        };
        if lo < hi {
            let (lo, hi) = (lo.saturating_sub(1), (hi + 1).min(n));
            // Neighbouring sides.
            for k in lo..hi {
                let ((a, fa), (b, fb)) = (sides(self, k), sides(self, k + 1));
                let v = self.check_forms(a, &fa, b, &fb, top, m);
                take(v, &mut first);
            }
            // What each region shows, against its sides.
            for k in lo..hi {
                let ((a, fa), (b, fb)) = (sides(self, k), sides(self, k + 1));
                let span = (fa.lo.min(fb.lo) - self.tol, fa.hi.max(fb.hi) + self.tol);
                self.content_of(k, m, span);
                for i in 0..self.content.len() {
                    let e = self.content[i];
                    let fe = self.form(e);
                    let v = self.check_forms(e, &fe, a, &fa, top, m);
                    take(v, &mut first);
                    let v = self.check_forms(e, &fe, b, &fb, top, m);
                    take(v, &mut first);
                }
            }
            // The outlines of the polyhedra the scan took (those whose
            // range meets the window) and the horizon: like any edge that
            // is not a side, checked against the sides around them.
            for i in 0..self.scan.ivs.len() {
                let iv = &self.scan.ivs[i];
                for e in [iv.llo, iv.lhi] {
                    if e != NO_EDGE && e != HORIZON && self.range[e as usize].1 > m {
                        self.bracket.push(e);
                    }
                }
            }
            if self.r.ground.is_some_and(|g| g.horizon.a != 0.0) {
                self.bracket.push(HORIZON);
            }
        }
        // Edges that are not sides, against the sides around them (each
        // once).
        self.bracket.sort_unstable();
        self.bracket.dedup();
        for i in 0..self.bracket.len() {
            let e = self.bracket[i];
            // A side needs no bracket: it was checked against each side
            // next to it when they became neighbours (the neighbouring
            // sides above, in this rescan or the one that made them so).
            if self.end(e) <= m || self.is_side(e) {
                continue;
            }
            // The sides it passes between `top` and `m`, and the two
            // around it on `m`.
            let fe = self.form(e);
            let kt = self.locate(self.u(e, top), top);
            let km = self.locate(self.u(e, m), m);
            for j in kt.min(km)..=(kt.max(km) + 1).min(n) {
                let (s, fs) = sides(self, j);
                let v = self.check_forms(e, &fe, s, &fs, top, m);
                take(v, &mut first);
            }
        }
        first
    }

    /// Whether the vertex at `(u, v)` of a polygon of `o` lies strictly
    /// inside a region of the current band whose surface is in front of
    /// the polygon's plane there.
    fn hidden(&self, o: Owner, u: f64, v: f64) -> bool {
        let k = self.locate(u, v);
        let (a, b) = (self.u(self.side(k), v), self.u(self.side(k + 1), v));
        if u - a <= self.tol || b - u <= self.tol {
            return false;
        }
        self.hidden_in(k, o, u, v, true)
    }

    /// Whether the surface of region `k` is in front of the plane of a
    /// polygon of `o` along the ray through `(u, v)` (strictly, by a
    /// relative 1e-9).
    ///
    /// Where the ray meets the region's own face, the surface's depth is
    /// that face's plane's (one dot product, where the polyhedron's entry
    /// costs one per face: a sphere's hundreds). It does when `inside`
    /// (`(u, v)` strictly inside the region, on a line where the regions
    /// hold) or when `u` is inside the face's cross-section on `v`;
    /// otherwise (a probe next to a crossing may leave the region) the
    /// polyhedron's entry is taken.
    fn hidden_in(&self, k: usize, o: Owner, u: f64, v: f64, inside: bool) -> bool {
        let Surface::Face {
            polyhedron: q,
            face: qf,
        } = self.cells[k].surface
        else {
            return false;
        };
        let r = self.r;
        let (plane_poly, n_off) = match o {
            Owner::Face(g) => {
                let f = &r.faces[g as usize];
                let pl = r.model.polyhedra[f.poly as usize].plane(f.face as usize);
                (Some(f.poly), (pl.normal, pl.offset))
            }
            Owner::Shadow(s) => {
                let f = &r.faces[self.shadow_face[s as usize] as usize];
                let pl = r.model.polyhedra[f.poly as usize].plane(f.face as usize);
                (Some(f.poly), (pl.normal, pl.offset))
            }
            Owner::Ground(_) => (None, (Vec3::Z, 0.0)),
            Owner::Horizon => return false,
        };
        if plane_poly == Some(q) {
            return false;
        }
        let eye = r.view.camera.eye;
        let d = r.view.ray(u, v);
        let (nrm, off) = n_off;
        let t_plane = (off - nrm.dot(eye)) / nrm.dot(d);
        let poly = &r.model.polyhedra[q as usize];
        let on_face = inside || {
            let g = self.cells[k].face;
            g != NO_FACE && {
                let es = r.faces[g as usize].edges;
                interval(&r.edges[es[0] as usize..es[1] as usize], v)
                    .is_some_and(|(x0, _, x1, _)| u > x0 && u < x1)
            }
        };
        if on_face {
            let pl = poly.plane(qf as usize);
            let t = (pl.offset - pl.normal.dot(eye)) / pl.normal.dot(d);
            if t.is_finite() && t > 0.0 {
                return t_plane.is_finite() && t < t_plane * (1.0 - 1e-9);
            }
        }
        match entry(poly, eye, d) {
            Some(t) => t_plane.is_finite() && t < t_plane * (1.0 - 1e-9),
            None => false,
        }
    }

    /// Whether a queued crossing can change the picture: its edge is a
    /// side itself, or it is not hidden on both sides of the side it
    /// crosses (an edge behind the surfaces on either side stays hidden:
    /// it is checked again against the sides around it).
    fn matters(&self, p: &Pending) -> bool {
        let n = self.cells.len();
        if self.is_side(p.e) {
            return true;
        }
        let Some(k) = self.side_index(p.side, p.v) else {
            return true;
        };
        let o = match p.e {
            HORIZON => Owner::Horizon,
            e => self.owner[e as usize],
        };
        // Probed on the edge itself, a little above and below the
        // crossing, where it runs along its polygon: each probe lies in the
        // region on its side of the side crossed.
        let (lo_v, hi_v) = match p.e {
            HORIZON => (f64::NEG_INFINITY, f64::INFINITY),
            e => self.range[e as usize],
        };
        let dv = (1e-6 * self.h)
            .min((p.v - lo_v) / 2.0)
            .min((hi_v - p.v) / 2.0);
        if dv.partial_cmp(&0.0).is_none_or(|o| o.is_le()) {
            return true;
        }
        [p.v - dv, p.v + dv].into_iter().any(|v| {
            let (ue, us) = (self.u(p.e, v), self.u(p.side, v));
            let c = if ue < us {
                k.checked_sub(1)
            } else {
                (k < n).then_some(k)
            };
            match (c, o) {
                (None, _) => false,
                (Some(c), Owner::Horizon) => !matches!(self.cells[c].surface, Surface::Face { .. }),
                (Some(c), _) => !self.hidden_in(c, o, ue, v, false),
            }
        })
    }

    /// Whether every vertex of owner `o` at `v` is hidden.
    fn owner_hidden(&self, o: Owner, v: f64) -> bool {
        let r = self.r;
        let range = match o {
            Owner::Face(g) => r.faces[g as usize].edges,
            Owner::Shadow(s) => r.shadows[s as usize].edges,
            Owner::Ground(s) => r.ground_shadows[s as usize].edges,
            Owner::Horizon => return false,
        };
        let es = &r.edges[range[0] as usize..range[1] as usize];
        // A vertex between two buried edges lies inside the other ground
        // shadows and starts no edge that can be a side: hidden. (The
        // polygon's edges go round it in order, each starting at the point
        // where the one before ended. One that starts an edge not buried
        // is an event as any: inside the shadows' union, that edge becomes
        // a side there, `union_runs`.)
        let buried = |i: usize| self.is_buried(range[0] + i as u32);
        for (i, e) in es.iter().enumerate() {
            let before = if i == 0 { es.len() - 1 } else { i - 1 };
            let after = if i + 1 == es.len() { 0 } else { i + 1 };
            for (eu, ev, other) in [(e.u0, e.v0, before), (e.u1, e.v1, after)] {
                if (ev - v).abs() <= self.tol
                    && !(buried(i) && buried(other))
                    && !self.hidden(o, eu, ev)
                {
                    return false;
                }
            }
        }
        true
    }

    /// The `u` window that the vertex of owner `o` at `v` where its edge
    /// `k` ends or starts can change in the band down to `next`: the
    /// edge's `u` range over the band (an edge that ends at `v`: its `u`
    /// there). The rest of the owner's cross-section keeps its sides (no
    /// other vertex of it lies in the band), and the rescan widens the
    /// window to the unchanged region sides around it. A long polygon
    /// (a shadow under a grazing sun) so costs the regions near its
    /// vertices, not its whole width at each of them (issue 13).
    fn vertex_window(&self, o: Owner, k: u32, v: f64, next: f64) -> (f64, f64) {
        if !matches!(o, Owner::Ground(_) | Owner::Shadow(_)) || k as usize >= self.range.len() {
            return self.owner_window(o, v, next);
        }
        let (a, b) = self.range[k as usize];
        let e = k as EdgeRef;
        if b - a <= self.tol {
            // Level: the whole edge is at `v`.
            let f = self.form(e);
            return (f.lo, f.hi);
        }
        let (u0, u1) = (self.u(e, v.clamp(a, b)), self.u(e, next.min(b).clamp(a, b)));
        if u0.is_nan() || u1.is_nan() {
            return self.owner_window(o, v, next);
        }
        (u0.min(u1), u0.max(u1))
    }

    /// The `u` window that owner `o` (with a vertex at `v`) can change in
    /// the band down to `next`: its cross-sections on `v` and on `next` (no
    /// vertex lies between, so its sides run straight), or its whole range
    /// where it has none there.
    fn owner_window(&self, o: Owner, v: f64, next: f64) -> (f64, f64) {
        let r = self.r;
        let (range, bb, vr) = match o {
            Owner::Face(g) => {
                let f = &r.faces[g as usize];
                (f.edges, (f.umin, f.umax), (f.vmin, f.vmax))
            }
            Owner::Shadow(s) => {
                let p = &r.shadows[s as usize];
                (p.edges, (p.umin, p.umax), (p.vmin, p.vmax))
            }
            Owner::Ground(s) => {
                let p = &r.ground_shadows[s as usize];
                (p.edges, (p.umin, p.umax), (p.vmin, p.vmax))
            }
            Owner::Horizon => return (f64::NEG_INFINITY, f64::INFINITY),
        };
        let edges = &r.edges[range[0] as usize..range[1] as usize];
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for at in [v, next.min(vr.1)] {
            if let Some((x0, _, x1, _)) = interval(edges, at.clamp(vr.0, vr.1)) {
                lo = lo.min(x0);
                hi = hi.max(x1);
            }
        }
        if lo > hi {
            bb
        } else {
            (lo, hi)
        }
    }

    /// Rescans the window `(lo, hi)` of `u` (the whole frame when `full`)
    /// on the middle line of the band from `top` to `bottom`, and puts the
    /// new regions in place of the old ones there (kept in `removed`, for
    /// [`Sweep::undo`]); returns the range of regions that changed (a
    /// neighbour on each side included) and the middle line.
    fn rescan(
        &mut self,
        top: f64,
        bottom: f64,
        (lo, hi): (f64, f64),
        full: bool,
    ) -> (usize, usize, f64) {
        let m = top + (bottom - top) / 2.0;
        let n = self.cells.len();
        // Cut at region sides left and right of the window, at `top` (where
        // the old sides are in order) and at `m`, that go on past `m`.
        let alive = |s: &Self, k: usize| k == 0 || k >= n || s.end(s.cells[k].edge) > m;
        let (mut kl, mut kr) = if full || n == 0 {
            (0, n)
        } else {
            (
                self.cells[1..].partition_point(|c| self.u(c.edge, top) <= lo - self.tol),
                1 + self.cells[1..].partition_point(|c| self.u(c.edge, top) < hi + self.tol),
            )
        };
        while kl > 0 && (!alive(self, kl) || self.u(self.cells[kl].edge, m) > lo - self.tol) {
            kl -= 1;
        }
        kr = kr.clamp(kl + 1, n.max(kl + 1));
        while kr < n && (!alive(self, kr) || self.u(self.cells[kr].edge, m) < hi + self.tol) {
            kr += 1;
        }
        let (ul, ur) = (self.u(self.side(kl), m), self.u(self.side(kr), m));
        self.scan.clear_output();
        if kl == 0 && kr >= n {
            self.scan.scan_line(m);
        } else {
            self.scan.scan_window(m, ul, ur);
        }
        // The changed range: the window and a neighbour each side (which
        // the window's ends may merge with).
        let (a, b) = (kl.saturating_sub(1), (kr + 1).min(n));
        self.window.clear();
        if a < kl {
            self.window.push(self.cells[a]);
        }
        let left_side = self.side(kl);
        let spans = self.scan.out.len();
        self.new_wakes.clear();
        for i in 0..spans {
            let sp = self.scan.out[i];
            // Narrower than the tolerance on the middle line: contact, not
            // picture; the region on its left takes it (until it widens).
            let edge = if i == 0 {
                left_side
            } else {
                self.scan.out_edges[i]
            };
            if sp.x1 - sp.x0 <= self.tol && !(self.window.is_empty() && i + 1 == spans) {
                let right = if i + 1 < spans {
                    self.scan.out_edges[i + 1]
                } else {
                    self.side(kr)
                };
                self.widens(edge, right, top, m);
                continue;
            }
            let f = self.form(edge);
            let c = Cell {
                edge,
                surface: sp.surface,
                light: sp.light,
                darkness: sp.darkness,
                face: self.scan.out_faces[i],
                born: top,
                slope: f.slope,
                at0: f.at0,
            };
            self.push_window(c);
        }
        for k in kr..b {
            let c = self.cells[k];
            self.push_window(c);
        }
        if a == 0 {
            if let Some(c) = self.window.first_mut() {
                c.edge = NO_EDGE;
                (c.slope, c.at0) = (0.0, 0.0);
            }
        }
        // Regions that go on unchanged (same left side, surface, light and
        // right side) keep where they began. Old and new regions are both
        // in order: walk them together by their sides' position. (The
        // neighbours too: a region narrower than the tolerance dropped at
        // the window's end gives a neighbour another side.)
        for c in &mut self.window {
            c.born = top;
        }
        let end_side = self.side(b);
        let pos = |s: &Self, e: EdgeRef| if e == NO_EDGE { 0.0 } else { s.u(e, m) };
        let mut j = a;
        for i in 0..self.window.len() {
            let c = self.window[i];
            let x = pos(self, c.edge);
            while j < b && pos(self, self.side(j)) < x - self.tol {
                j += 1;
            }
            let mut k = j;
            while k < b && pos(self, self.side(k)) <= x + self.tol {
                let o = self.cells[k];
                let same_edge = o.edge == c.edge || (k == 0 && i == 0 && a == 0);
                if same_edge {
                    let o_right = if k + 1 < b {
                        self.cells[k + 1].edge
                    } else {
                        end_side
                    };
                    let c_right = self.window.get(i + 1).map_or(end_side, |n| n.edge);
                    if o.surface == c.surface && o.light == c.light && o_right == c_right {
                        self.window[i].born = o.born;
                    }
                    break;
                }
                k += 1;
            }
        }
        // Into place.
        self.removed_right = end_side;
        self.removed.clear();
        self.removed.extend_from_slice(&self.cells[a..b]);
        for k in a..b {
            let e = self.cells[k].edge;
            if k > 0 {
                self.mark(e, false);
            }
        }
        let new: Vec<Cell> = std::mem::take(&mut self.window);
        let len = new.len();
        for (i, c) in new.iter().enumerate() {
            if a + i > 0 {
                self.mark(c.edge, true);
            }
        }
        self.cells.splice(a..b, new.iter().copied());
        self.window = new;
        (a, a + len, m)
    }

    /// A region between the sides `l` and `r` that a rescan of the band
    /// from `top` dropped as narrower than the tolerance on its middle
    /// line `m`: if the two sides part below, a wake-up where they are
    /// twice the tolerance apart (at least that far below `top`), before
    /// either ends. Dropped, a region that opens from a vertex would
    /// otherwise stay lost until some other event rescans it: a band cut
    /// just below a vertex (a crossing found a few tolerances below it)
    /// sees a long thin ground shadow that begins at the vertex as a
    /// sliver, and nothing below looks at it again.
    fn widens(&mut self, l: EdgeRef, r: EdgeRef, top: f64, m: f64) {
        if self.extra >= MAX_EXTRA {
            return;
        }
        let dw = self.form(r).slope - self.form(l).slope;
        // (Parting, and not NaN.)
        if dw.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return;
        }
        let w = self.u(r, m) - self.u(l, m);
        let v = (m + (2.0 * self.tol - w) / dw).max(top + 2.0 * self.tol);
        if v < self.end(l).min(self.end(r)) && v < self.h {
            self.new_wakes.push(Pending { v, e: l, side: r });
        }
    }

    /// The `u` range of the lines `es` from `top` down to their `ends`:
    /// the window a crossing or a wake-up of the two rescans.
    fn pair_window(&self, es: [EdgeRef; 2], top: f64, ends: [f64; 2]) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (e, end) in es.into_iter().zip(ends) {
            for v in [top, end] {
                let u = self.u(e, v);
                lo = lo.min(u);
                hi = hi.max(u);
            }
        }
        (lo, hi)
    }

    /// Appends a region to the window, merged with the last one when both
    /// show the same surface in the same light.
    fn push_window(&mut self, c: Cell) {
        match self.window.last() {
            Some(l) if l.surface == c.surface && l.light == c.light => {}
            _ => self.window.push(c),
        }
    }

    /// Puts back the regions the last [`Sweep::rescan`] replaced.
    fn undo(&mut self, a: usize, b: usize) {
        for k in a..b {
            if k > 0 {
                let e = self.cells[k].edge;
                self.mark(e, false);
            }
        }
        let old = std::mem::take(&mut self.removed);
        for (i, c) in old.iter().enumerate() {
            if a + i > 0 {
                self.mark(c.edge, true);
            }
        }
        self.cells.splice(a..b, old.iter().copied());
        self.removed = old;
    }

    /// Builds the regions of the band from `top`, whose bottom is at most
    /// `bottom`, over `window` (or the whole frame): cuts the band at the
    /// first crossing above the middle line until there is none. The
    /// regions that ended at `top` become pieces.
    fn rebuild(&mut self, top: f64, mut bottom: f64, window: (f64, f64), full: bool) {
        loop {
            // Not past the next queued crossing: what changes outside the
            // window comes into it only after one (a side crosses its
            // neighbour first, an edge inside a region that region's
            // side), so that the middle line must lie above it. (A ground
            // shadow's edge that was a side right of a prism, taken behind
            // it by a crossing above the middle line and out into the
            // window on its left before that line: the window's region
            // there was scanned lit below the edge and kept lit above it.)
            if let Some(p) = self.next_crossing(top) {
                if p.v < bottom {
                    bottom = p.v;
                }
            }
            let (a, b, m) = self.rescan(top, bottom, window, full);
            // Where the rescan changed the regions (its window and a
            // neighbour each side).
            // (At `top` too: a ground shadow's edge can cross into the
            // changed regions between `top` and `m` from beside them.)
            let (sa, sb) = (self.side(a), self.side(b));
            let changed = (
                self.u(sa, m).min(self.u(sa, top)),
                self.u(sb, m).max(self.u(sb, top)),
            );
            self.ground_edges([m, top], changed);
            // The edges that waited on a side that is gone look again
            // (kept through a retry: checking them again does no harm).
            self.orphans();
            match self.check_new(a, b, top, m) {
                Some(v) if v > top + self.tol && v < m => {
                    self.extra += 1;
                    self.undo(a, b);
                    bottom = v;
                }
                _ => {
                    self.wakes
                        .extend(self.new_wakes.iter().map(|&p| Reverse(p)));
                    // The replaced regions that did not go on end here (a
                    // region goes on with its side and where it began).
                    let mut going = std::mem::take(&mut self.going);
                    going.clear();
                    going.extend(self.cells[a..b].iter().map(|c| (c.edge, c.born.to_bits())));
                    going.sort_unstable();
                    for i in 0..self.removed.len() {
                        let o = self.removed[i];
                        let goes_on = going.binary_search(&(o.edge, o.born.to_bits())).is_ok();
                        if !goes_on {
                            self.finish(&o, i, top);
                        }
                    }
                    self.going = going;
                    break;
                }
            }
        }
    }

    /// Ends the removed region `o` (index `i` of `removed`) at `v`.
    fn finish(&mut self, o: &Cell, i: usize, v: f64) {
        if v <= o.born {
            return;
        }
        let right = match self.removed.get(i + 1) {
            Some(c) => c.edge,
            None => self.removed_right,
        };
        self.pieces.push(Piece {
            top: o.born,
            bottom: v,
            left: o.edge,
            right,
            surface: o.surface,
            light: o.light,
            darkness: o.darkness,
        });
    }

    /// The next valid queued crossing below `v` (stale entries dropped).
    fn next_crossing(&mut self, v: f64) -> Option<Pending> {
        while let Some(&Reverse(p)) = self.queue.peek() {
            if p.v <= v + self.tol || !self.is_side(p.side) || self.end(p.e) <= p.v {
                self.queue.pop();
                self.queued.remove(&(p.e, p.side));
                continue;
            }
            return Some(p);
        }
        None
    }

    /// Runs the sweep over the whole frame.
    pub(super) fn run(mut self) -> Vec<Piece> {
        let h = self.h;
        let first_bottom = self.events.get(1).copied().unwrap_or(h);
        self.bracket.clear();
        self.bracket
            .extend_from_slice(&self.ev_edges[self.edge_start[0]..self.edge_start[1]]);
        self.rebuild(0.0, first_bottom, (0.0, self.w), true);
        let mut ei = 1;
        let mut top = 0.0;
        loop {
            let vert = self.events[ei.min(self.events.len() - 1)];
            let cross = self.next_crossing(top);
            let bottom = match cross {
                Some(p) if p.v < vert - self.tol => p.v,
                _ => vert,
            };
            let bottom = match self.wakes.peek() {
                Some(Reverse(w)) if w.v < bottom - self.tol => w.v,
                _ => bottom,
            };
            if bottom >= h {
                break;
            }
            let at_vertex = (bottom - vert).abs() <= self.tol;
            let next_vert = self.events[(ei + 1).min(self.events.len() - 1)];
            let band_bottom = if at_vertex { next_vert } else { vert };
            // The windows that change: the owners whose vertices are not
            // all hidden, and the crossings that matter.
            self.windows.clear();
            self.bracket.clear();
            if at_vertex {
                let mut last: Option<(Owner, bool)> = None;
                for j in self.ev_start[ei]..self.ev_start[ei + 1] {
                    let (o, k) = self.ev_owners[j];
                    let hidden = match last {
                        Some((lo, h)) if lo == o => h,
                        _ => self.owner_hidden(o, bottom),
                    };
                    last = Some((o, hidden));
                    if !hidden {
                        let w = self.vertex_window(o, k, bottom, band_bottom);
                        // A ground shadow's edge that stays beyond a side
                        // of the frame over the band changes nothing in it:
                        // where one comes in, it crosses the side, a queued
                        // crossing (`Sweep::new`). (Its window would be the
                        // wide region along that side, and under a low sun
                        // many long shadows end out there: 1056 rescans of
                        // a 2 k grazing forest's plot, each over 60 % of
                        // the frame.)
                        let beyond = w.0 > self.w + self.tol || w.1 < -self.tol;
                        if !(beyond && matches!(o, Owner::Ground(_))) {
                            self.windows.push(w);
                        }
                    }
                }
                let (a, b) = (self.edge_start[ei], self.edge_start[ei + 1]);
                for i in a..b {
                    let e = self.ev_edges[i];
                    self.bracket.push(e);
                }
            }
            while let Some(&Reverse(p)) = self.queue.peek() {
                if p.v > bottom + self.tol {
                    break;
                }
                self.queue.pop();
                self.queued.remove(&(p.e, p.side));
                if !self.is_side(p.side) || self.end(p.e) <= p.v {
                    continue;
                }
                if !self.matters(&p) {
                    // Crossed behind the surfaces on both sides: checked
                    // again against the sides around it.
                    self.bracket.push(p.e);
                    continue;
                }
                // Either line may stop being a side here (a shadow's edge
                // on a face that goes behind a prism in front of it): then
                // it is checked against the sides around it, as an edge
                // that is not a side (a side is left out of those checks).
                // (Not the ground's shadow edges: a rescan looks for those
                // in its window anyway, `Sweep::ground_edges`.)
                for e in [p.e, p.side] {
                    if self
                        .owner
                        .get(e as usize)
                        .is_some_and(|o| !matches!(o, Owner::Ground(_)))
                    {
                        self.bracket.push(e);
                    }
                }
                let ends = [p.e, p.side].map(|e| band_bottom.min(self.end(e)));
                let w = self.pair_window([p.e, p.side], bottom, ends);
                self.windows.push(w);
            }
            // The wake-ups due: the windows of their two sides.
            while let Some(&Reverse(p)) = self.wakes.peek() {
                if p.v > bottom + self.tol {
                    break;
                }
                self.wakes.pop();
                self.extra += 1;
                let end = self.end(p.e).min(self.end(p.side));
                if end <= bottom {
                    continue;
                }
                let w = self.pair_window([p.e, p.side], bottom, [band_bottom.min(end); 2]);
                self.windows.push(w);
            }
            // Overlapping windows are one.
            self.windows.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut merged = std::mem::take(&mut self.merged);
            merged.clear();
            for &(lo, hi) in &self.windows {
                let (lo, hi) = if lo.is_nan() || hi.is_nan() {
                    (0.0, self.w)
                } else {
                    (lo, hi)
                };
                match merged.last_mut() {
                    Some(l) if lo <= l.1 + self.tol => l.1 = l.1.max(hi),
                    _ => merged.push((lo, hi)),
                }
            }
            // The band ends at the next vertex, or where a ground shadow's
            // edge crosses a frame side before it.
            let fc = self.frame_cuts.partition_point(|&v| v <= bottom + self.tol);
            let band_bottom = match self.frame_cuts.get(fc) {
                Some(&v) if v < band_bottom => v,
                _ => band_bottom,
            };
            let m = bottom + (band_bottom - bottom) / 2.0;
            if merged.is_empty() {
                self.check_new(0, 0, bottom, m);
            } else {
                // Each window with the edges whose range meets it; the
                // others checked as if nothing changed.
                let mut all = std::mem::take(&mut self.bracket);
                let mut rest = std::mem::take(&mut self.spare);
                rest.clear();
                for &e in &all {
                    let f = self.form(e);
                    if !merged
                        .iter()
                        .any(|&(lo, hi)| f.hi >= lo - self.tol && f.lo <= hi + self.tol)
                    {
                        rest.push(e);
                    }
                }
                self.bracket = std::mem::take(&mut self.window_bracket);
                for &(lo, hi) in &merged {
                    self.bracket.clear();
                    for &e in &all {
                        let f = self.form(e);
                        if f.hi >= lo - self.tol && f.lo <= hi + self.tol {
                            self.bracket.push(e);
                        }
                    }
                    let full = lo <= 0.0 && hi >= self.w;
                    self.rebuild(bottom, band_bottom, (lo, hi), full);
                }
                self.window_bracket = std::mem::replace(&mut self.bracket, rest);
                all.clear();
                self.spare = all;
                self.check_new(0, 0, bottom, m);
            }
            self.merged = merged;
            if at_vertex {
                ei += 1;
            }
            top = bottom;
        }
        // Everything ends at the bottom of the frame.
        let n = self.cells.len();
        for k in 0..n {
            let c = self.cells[k];
            if h > c.born {
                self.pieces.push(Piece {
                    top: c.born,
                    bottom: h,
                    left: c.edge,
                    right: self.side(k + 1),
                    surface: c.surface,
                    light: c.light,
                    darkness: c.darkness,
                });
            }
        }
        self.pieces
    }
}
