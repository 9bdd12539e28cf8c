//! The algorithm: light pass, view pass, scanning. See `docs/algorithm.md`
//! for the map from the paper's steps and equations to this code.
//!
//! [`Renderer::new`] does everything that does not depend on the scanlines:
//! the view pass (front faces by the exact eq. (1) predicate, clipped to the
//! near plane and projected, with per-edge frame lines) and the light pass
//! (face tones by eq. (4), (5); shadow polygons on the visible lit faces and
//! on the ground, projected the same way). [`Renderer::scan`] then sweeps the
//! scan plan's lines (Fig. 3, Fig. 4). [`render`] is both in one call.
//!
//! - `clip`: convex polygon clipping with canonical edge sources.
//! - `project`: near clipping, projection, frame lines, scanline intervals.
//! - `light`: shadow volumes, broad phase, shadow polygons.
//! - `order`: which of two polyhedra a ray meets first (Fig. 5).
//! - `scan`: the scanline sweep.

mod bands;
mod bury;
mod clip;
mod light;
mod order;
mod project;
mod scan;
mod sweep;

pub use bands::BAND_TOLERANCE;
pub(crate) use order::PairHasher;
pub use order::DEPTH_TOLERANCE;
pub use scan::PARALLEL_MIN_POLYHEDRA;

use crate::bands::{Bands, TrapezoidMap};
use crate::geom::{side_of_plane, Line2, Sign, Vec3};
use crate::model::Model;
use crate::spans::{Light, ScanPlan, Spans};
use crate::view::View;
use clip::PVert;
use project::Edge2;

/// The near plane distance relative to the scene scale (see the crate
/// docs, "Tolerances").
pub const NEAR_RELATIVE: f64 = 1e-6;

/// How far the ground shadows are followed, relative to the scene scale.
pub const FAR_RELATIVE: f64 = 1e9;

/// Renders `model` seen through `view` along the scanlines of `plan`.
pub fn render(model: &Model, view: &View, plan: &ScanPlan) -> Spans {
    Renderer::for_plan(model, view, plan, 1).scan(1)
}

/// [`render`] with the scan on up to `threads` threads
/// ([`Renderer::scan_threads`]): the same spans, bit for bit; one thread
/// for scenes under [`PARALLEL_MIN_POLYHEDRA`] polyhedra in view.
pub fn render_threads(model: &Model, view: &View, plan: &ScanPlan, threads: usize) -> Spans {
    Renderer::for_plan(model, view, plan, threads).scan(threads)
}

/// Renders `model` seen through `view` as exact bands of trapezoids, with
/// band borders also at `device_lines` (see [`Renderer::bands`]).
pub fn render_bands(model: &Model, view: &View, device_lines: &[f64]) -> Bands {
    Renderer::new(model, view).bands(device_lines)
}

/// Renders `model` seen through `view` as the picture's maximal
/// trapezoids (see [`Renderer::trapezoids`]).
pub fn render_trapezoids(model: &Model, view: &View) -> TrapezoidMap {
    Renderer::new(model, view).trapezoids()
}

/// A renderer built for the lines of one scan plan ([`Renderer::for_plan`],
/// what [`render`], [`render_threads`] and `umbra print` use), which it
/// alone scans: the front faces, the shadows on faces and the ground
/// shadows that no line of the plan meets (their `v` range holds none)
/// are left out; the shadows on a face left out are never computed, and a
/// shadow left out still serves the light pass as a coverer (what it
/// covers meets no line either). A line's spans depend only on the
/// polygons it meets, and the polyhedra keep their `v` ranges (over all
/// their front faces in the frame) and so their order: the spans are
/// those of [`Renderer::for_scan_threads`], bit for bit
/// (`tests/plan_renderer.rs`). At 1 M boxes on the printer's 720 lines
/// most boxes are smaller than the space between two lines: 3.0 GB ->
/// 1.0 GB (docs/performance.md, "Eleventh session").
#[derive(Debug)]
pub struct PlanRenderer<'m> {
    renderer: Renderer<'m>,
    plan: ScanPlan,
}

impl PlanRenderer<'_> {
    /// The plan's lines scanned on up to `threads` threads
    /// ([`Renderer::scan_threads`]).
    pub fn scan(&self, threads: usize) -> Spans {
        self.renderer.scan_threads(&self.plan, threads)
    }

    /// The plan's lines `range` (indices into the plan) scanned: their
    /// spans as [`PlanRenderer::scan`] gives them, for a caller that takes
    /// the lines a batch at a time.
    pub fn scan_lines(&self, range: std::ops::Range<usize>, threads: usize) -> Spans {
        let batch = ScanPlan {
            lines: self.plan.lines[range].to_vec(),
        };
        self.renderer.scan_threads(&batch, threads)
    }

    /// The plan.
    pub fn plan(&self) -> &ScanPlan {
        &self.plan
    }

    /// [`Renderer::counts`] of what was kept.
    pub fn counts(&self) -> (usize, usize, usize) {
        self.renderer.counts()
    }
}

/// A front face, clipped and projected.
#[derive(Clone, Copy, Debug)]
struct VisFace {
    poly: u32,
    face: u32,
    edges: [u32; 2],
    vmin: f64,
    vmax: f64,
    umin: f64,
    umax: f64,
    light: Light,
    darkness: f64,
    /// Range of this face's shadow polygons in `Renderer::shadows`.
    shadows: [u32; 2],
}

/// A polyhedron with at least one face in the frame.
#[derive(Clone, Copy, Debug)]
struct VisPoly {
    index: u32,
    faces: [u32; 2],
    vmin: f64,
    vmax: f64,
    /// The frame `u` range of its front faces.
    umin: f64,
    umax: f64,
}

/// A projected shadow polygon.
#[derive(Clone, Copy, Debug)]
struct ShadowPoly {
    caster: u32,
    edges: [u32; 2],
    umin: f64,
    umax: f64,
    vmin: f64,
    vmax: f64,
}

/// The ground as seen: its light, and the frame function whose sign says
/// where rays meet it.
#[derive(Clone, Copy, Debug)]
struct GroundView {
    light: Light,
    darkness: f64,
    /// `z(u, v) = a u + b v + c` is the z component of the ray through
    /// `(u, v)`; the ground is where it is negative.
    horizon: Line2,
    /// The horizon, normalised, as a span's left edge.
    edge: Option<Line2>,
}

/// A model prepared for one view: everything but the scanlines. Build it
/// once and [`scan`](Renderer::scan) any number of plans.
#[derive(Debug)]
pub struct Renderer<'m> {
    model: &'m Model,
    view: View,
    w_near: f64,
    edges: Vec<Edge2>,
    faces: Vec<VisFace>,
    /// Sorted by `vmin`.
    polys: Vec<VisPoly>,
    shadows: Vec<ShadowPoly>,
    /// Sorted by `vmin`.
    ground_shadows: Vec<ShadowPoly>,
    ground: Option<GroundView>,
    /// The scratch of scans that ended, for the next ones
    /// ([`scan::FaceScratch`]).
    scratch: std::sync::Mutex<Vec<scan::FaceScratch>>,
}

impl<'m> Renderer<'m> {
    /// The view pass and the light pass. The shadow polygons on a face
    /// that a nearer caster's shadow there covers are dropped, their edges
    /// too (`drop_covered_shadows`): the same spans, bit for bit, and the
    /// same picture in [`Renderer::trapezoids`], with less work.
    pub fn new(model: &'m Model, view: &View) -> Renderer<'m> {
        Renderer::build(model, view, true, true, LightThreads::ONE, None)
    }

    /// [`Renderer::new`] on up to `threads` threads where a pass is
    /// heavy: the view pass, the light boxes and the ground shadows from
    /// [`VIEW_PARALLEL_MIN_POLYHEDRA`] polyhedra, the light pass's
    /// candidate pairs from [`PAIRS_PARALLEL_MIN_POLYHEDRA`] polyhedra, its
    /// shadows from [`LIGHT_PARALLEL_MIN_PAIRS`] candidate pairs and
    /// [`LIGHT_PARALLEL_MIN_PAIRS_PER_RECEIVER`] a receiver, or
    /// [`LIGHT_PARALLEL_MIN_PAIRS_ANY`]. The same renderer, edge for edge.
    pub fn for_scan_threads(model: &'m Model, view: &View, threads: usize) -> Renderer<'m> {
        Renderer::build(
            model,
            view,
            true,
            true,
            LightThreads::where_heavy(threads),
            None,
        )
    }

    /// A renderer for the lines of `plan` only ([`PlanRenderer`]), with
    /// the light pass on up to `threads` threads where it is heavy (as
    /// [`Renderer::for_scan_threads`]).
    pub fn for_plan(
        model: &'m Model,
        view: &View,
        plan: &ScanPlan,
        threads: usize,
    ) -> PlanRenderer<'m> {
        let mut lines = plan.lines.clone();
        lines.sort_by(f64::total_cmp);
        PlanRenderer {
            renderer: Renderer::build(
                model,
                view,
                true,
                true,
                LightThreads::where_heavy(threads),
                Some(&lines),
            ),
            plan: plan.clone(),
        }
    }

    /// [`Renderer::for_scan_threads`] with every pass on `threads`
    /// threads whatever its size: for tests that check that it makes the
    /// same renderer.
    #[doc(hidden)]
    pub fn for_scan_light_threads(model: &'m Model, view: &View, threads: usize) -> Renderer<'m> {
        Renderer::build(model, view, true, true, LightThreads::always(threads), None)
    }

    /// [`Renderer::new`] that clips every shadow polygon before it drops
    /// the covered ones: for the test that [`Renderer::new`], which skips
    /// clipping the shadows it can tell are covered, keeps the same ones,
    /// edge for edge.
    #[doc(hidden)]
    pub fn new_clipping_every_shadow(model: &'m Model, view: &View) -> Renderer<'m> {
        Renderer::build(model, view, true, false, LightThreads::ONE, None)
    }

    /// [`Renderer::new`] keeping every shadow polygon on a face, also those
    /// another covers (see `drop_covered_shadows`): the same picture, more
    /// work. For tests that check exactly that.
    #[doc(hidden)]
    pub fn new_keeping_covered_shadows(model: &'m Model, view: &View) -> Renderer<'m> {
        Renderer::build(model, view, false, false, LightThreads::ONE, None)
    }

    fn build(
        model: &'m Model,
        view: &View,
        drop_covered: bool,
        skip_covered: bool,
        threads: LightThreads,
        lines: Option<&[f64]>,
    ) -> Renderer<'m> {
        let eye = view.camera.eye;
        let l = model.light;
        let n = model.polyhedra.len();
        let view_threads = if n >= threads.min_polyhedra_for_view {
            threads.threads
        } else {
            1
        };
        // Scene scale: the bounding box of everything, and the eye; and a
        // lower bound of the distance from the eye to anything drawn. In
        // runs of the polyhedra on the view pass's threads (1 M boxes: 45
        // ms on one), then combined: minima and maxima, the same whatever
        // the runs.
        let bounds = |range: std::ops::Range<usize>| {
            let (mut lo, mut hi, mut dist) = (eye, eye, f64::INFINITY);
            for p in &model.polyhedra[range] {
                lo = lo.min(p.min);
                hi = hi.max(p.max);
                let d = p
                    .planes()
                    .map(|f| f.distance(eye))
                    .fold(f64::NEG_INFINITY, f64::max);
                dist = dist.min(d.max(0.0));
            }
            (lo, hi, dist)
        };
        let (lo, hi, mut dist) = in_runs(n, view_threads, bounds, bounds)
            .into_iter()
            .fold((eye, eye, f64::INFINITY), |(lo, hi, dist), (l, h, d)| {
                (lo.min(l), hi.max(h), dist.min(d))
            });
        let scale = (hi - lo).max_abs().max(f64::MIN_POSITIVE);
        let ground_visible = model.ground.is_some() && eye.z > 0.0;
        if ground_visible {
            dist = dist.min(eye.z);
        }
        let w_near = (NEAR_RELATIVE * scale)
            .min(NEAR_RELATIVE * dist)
            .max(1e-12 * scale);

        // View pass: front faces (eq. 1, exact), near clipping, projection;
        // on up to `threads` threads for a large scene, in chunks of the
        // polyhedra taken from both ends (`BothEnds`): this thread's from
        // the front into the renderer's lists (room for all), the others'
        // each numbering its faces and edges from 0, appended in order
        // after: the serial lists.
        let pass = ViewPass {
            model,
            view,
            w_near,
            lines,
        };
        let mut first = pass.part(0..n);
        let parts = if view_threads > 1 {
            BothEnds::new(n, n.div_ceil(view_threads * CHUNKS_A_THREAD)).run(
                view_threads,
                |range| {
                    pass.run(range, &mut first);
                    true
                },
                || (),
                |_, range| {
                    let mut part = pass.part(range.clone());
                    pass.run(range, &mut part);
                    part
                },
            )
        } else {
            pass.run(0..n, &mut first);
            Vec::new()
        };
        let mut r = Renderer {
            model,
            view: *view,
            w_near,
            edges: first.edges,
            faces: first.faces,
            polys: first.polys,
            shadows: Vec::new(),
            ground_shadows: Vec::with_capacity(n),
            ground: None,
            scratch: Default::default(),
        };
        for part in parts {
            let (e, f) = (r.edges.len() as u32, r.faces.len() as u32);
            r.edges.extend_from_slice(&part.edges);
            r.faces.extend(part.faces.iter().map(|&vf| VisFace {
                edges: [vf.edges[0] + e, vf.edges[1] + e],
                ..vf
            }));
            r.polys.extend(part.polys.iter().map(|&vp| VisPoly {
                faces: [vp.faces[0] + f, vp.faces[1] + f],
                ..vp
            }));
        }

        // Light pass: shadows on the visible lit faces.
        r.face_shadows(drop_covered, skip_covered, threads, lines);

        // The ground and its shadows.
        if let (Some(g), true) = (model.ground, ground_visible) {
            let (light, darkness) = if l.z > 0.0 {
                (Light::Lit { cos: l.z }, 1.0 - g.k * l.z)
            } else {
                (Light::Shade, 1.0)
            };
            let horizon = ground_line(view);
            let n = horizon.a.hypot(horizon.b);
            let edge = (n > 0.0 && n.is_finite()).then(|| Line2 {
                a: horizon.a / n,
                b: horizon.b / n,
                c: horizon.c / n,
            });
            r.ground = Some(GroundView {
                light,
                darkness,
                horizon,
                edge,
            });
            if l.z > 0.0 {
                let far = FAR_RELATIVE * scale;
                // As the view pass: runs of the polyhedra on up to
                // `view_threads` threads, the first appending to the
                // renderer's edges, the others' appended in order.
                let pass = GroundPass {
                    model,
                    view,
                    w_near,
                    lines,
                    far,
                };
                let (edges, shadows) = (&mut r.edges, &mut r.ground_shadows);
                let parts = in_runs(
                    model.polyhedra.len(),
                    view_threads,
                    |range| {
                        pass.run(range, edges, shadows);
                        (Vec::new(), Vec::new())
                    },
                    |range| {
                        let (mut edges, mut shadows) = (Vec::new(), Vec::new());
                        pass.run(range, &mut edges, &mut shadows);
                        (edges, shadows)
                    },
                );
                for (edges, shadows) in parts.into_iter().skip(1) {
                    let e = r.edges.len() as u32;
                    r.edges.extend_from_slice(&edges);
                    r.ground_shadows.extend(shadows.iter().map(|&s| ShadowPoly {
                        edges: [s.edges[0] + e, s.edges[1] + e],
                        ..s
                    }));
                }
                // (Each caster has one ground shadow, and they come in the
                // casters' order: this is the stable sort by `vmin`, without
                // its scratch of half the list, 28 MB at 1 M boxes.)
                sort_unique(&mut r.ground_shadows, view_threads, &|a, b| {
                    a.vmin.total_cmp(&b.vmin).then(a.caster.cmp(&b.caster))
                });
            }
        }
        // (They come in the order of their index: the stable sort by
        // `vmin`, without its scratch.)
        sort_unique(&mut r.polys, view_threads, &|a, b| {
            a.vmin.total_cmp(&b.vmin).then(a.index.cmp(&b.index))
        });
        // The light pass dropped the covered shadows' edges as it went.
        debug_assert!(r.every_edge_referenced());
        r
    }

    /// Whether every edge belongs to a face, a shadow polygon or a ground
    /// shadow (so: none of a covered shadow's are left), as
    /// [`Renderer::new`] promises.
    fn every_edge_referenced(&self) -> bool {
        let mut seen = vec![false; self.edges.len()];
        let ranges = self
            .faces
            .iter()
            .map(|f| f.edges)
            .chain(self.shadows.iter().map(|s| s.edges))
            .chain(self.ground_shadows.iter().map(|s| s.edges));
        for [a, b] in ranges {
            seen[a as usize..b as usize].fill(true);
        }
        seen.iter().all(|&k| k)
    }

    /// Every shadow polygon on a face: the face (its index among the
    /// front faces in view), the caster and the polygon's frame edges
    /// (`[u0, v0, u1, v1]` and the line's `[a, b, c]`), in order. For tests
    /// that compare the shadows two renderers keep.
    #[doc(hidden)]
    pub fn face_shadow_polygons(&self) -> Vec<(u32, u32, Vec<[f64; 7]>)> {
        let mut out = Vec::with_capacity(self.shadows.len());
        for (g, f) in self.faces.iter().enumerate() {
            for s in &self.shadows[f.shadows[0] as usize..f.shadows[1] as usize] {
                let edges = self.edges[s.edges[0] as usize..s.edges[1] as usize]
                    .iter()
                    .map(|e| [e.u0, e.v0, e.u1, e.v1, e.line.a, e.line.b, e.line.c])
                    .collect();
                out.push((g as u32, s.caster, edges));
            }
        }
        out
    }

    /// The near plane distance used: `w >= w_near` is kept.
    pub fn near(&self) -> f64 {
        self.w_near
    }

    /// Number of visible (front, in frame) faces, face shadow polygons and
    /// ground shadow polygons, for statistics and benchmarks.
    pub fn counts(&self) -> (usize, usize, usize) {
        (
            self.faces.len(),
            self.shadows.len(),
            self.ground_shadows.len(),
        )
    }

    fn face_shadows(
        &mut self,
        drop_covered: bool,
        skip_covered: bool,
        threads: LightThreads,
        lines: Option<&[f64]>,
    ) {
        let model = self.model;
        let l = model.light;
        let polys = &model.polyhedra;
        let mut wanted = vec![false; polys.len()];
        let mut face_range = vec![[0u32, 0u32]; polys.len()];
        for vp in &self.polys {
            let lit = (vp.faces[0]..vp.faces[1])
                .any(|g| matches!(self.faces[g as usize].light, Light::Lit { .. }));
            wanted[vp.index as usize] = lit;
            face_range[vp.index as usize] = vp.faces;
        }
        if !wanted.iter().any(|&w| w) {
            return;
        }
        let basis = light::light_basis(l);
        let box_threads = if polys.len() >= threads.min_polyhedra_for_view {
            threads.threads
        } else {
            1
        };
        let boxes_of = |range: std::ops::Range<usize>| -> Vec<light::LightBox> {
            polys[range]
                .iter()
                .map(|p| light::light_box(p.vertices.iter().copied(), basis, l))
                .collect()
        };
        let mut parts = in_runs(polys.len(), box_threads, boxes_of, boxes_of).into_iter();
        let mut boxes = parts.next().unwrap_or_default();
        for part in parts {
            boxes.extend_from_slice(&part);
        }
        // Scanning only, each receiver's casters nearest the receiver
        // first (by the low end of their light boxes along the light: see
        // `LightPass::run`), else by index.
        let nearest_first = skip_covered && drop_covered;
        let by_distance = nearest_first.then(|| {
            // Sorted with their keys beside them (not looked up: a million
            // boxes' lookups are cache misses); the order is total, so
            // unique.
            let mut keyed: Vec<(f64, u32)> = boxes
                .iter()
                .zip(0..polys.len() as u32)
                .map(|(b, i)| (b.d[0], i))
                .collect();
            sort_unique(&mut keyed, box_threads, &|x, y| {
                x.0.total_cmp(&y.0).then(x.1.cmp(&y.1))
            });
            keyed.into_iter().map(|(_, i)| i).collect::<Vec<u32>>()
        });
        // The pairs, receiver by receiver: on up to `threads` threads for
        // a large scene, each finding those of a contiguous range of the
        // receivers (so that their lists, one after the other, are the
        // serial list).
        let grid = light::PairGrid::new(&boxes, by_distance);
        let receivers: Vec<u32> = (0..polys.len() as u32)
            .filter(|&j| wanted[j as usize])
            .collect();
        let pair_threads = if polys.len() >= threads.min_polyhedra_for_pairs {
            threads.threads.clamp(1, receivers.len().max(1))
        } else {
            1
        };
        let find = |range: &[u32]| {
            // Usually a few pairs per polyhedron.
            let mut pairs = Vec::with_capacity(4 * range.len());
            let mut casters = Vec::new();
            for &j in range {
                grid.receiver_pairs(j as usize, &mut pairs, &mut casters);
            }
            pairs
        };
        let chunks: Vec<Vec<(u32, u32)>> = if pair_threads > 1 {
            let per = receivers.len().div_ceil(pair_threads);
            std::thread::scope(|scope| {
                let handles: Vec<_> = receivers
                    .chunks(per)
                    .map(|range| {
                        let find = &find;
                        scope.spawn(move || find(range))
                    })
                    .collect();
                handles.into_iter().map(joined).collect()
            })
        } else {
            vec![find(&receivers)]
        };
        drop(grid);
        drop(receivers);
        let pair_count: usize = chunks.iter().map(Vec::len).sum();
        // One run of pairs a receiver (the pairs come grouped by receiver).
        let runs: Vec<&[(u32, u32)]> = chunks
            .iter()
            .flat_map(|pairs| pairs.chunk_by(|a, b| a.1 == b.1))
            .collect();
        // Each caster's shadow volume is built when first needed and
        // dropped after the last receiver that needs it (`last_use`: the
        // index of that receiver's run, among a worker's runs), so that the
        // volumes alive at once are those of the casters around the
        // receivers being done, not of the whole scene (100 000 boxes: 33
        // MB).
        let last_use = |group: std::ops::Range<usize>| {
            let mut last = vec![0u32; polys.len()];
            for run in group {
                for &(caster, _) in runs[run] {
                    last[caster as usize] = run as u32;
                }
            }
            last
        };
        let frame = self.view.frame;
        let pass = LightPass {
            model,
            view: &self.view,
            w_near: self.w_near,
            faces: &self.faces,
            face_range: &face_range,
            boxes: &boxes,
            basis,
            margin: BAND_TOLERANCE * frame.width.abs().max(frame.height.abs()),
            drop_covered,
            skip_covered,
            lines,
        };
        let parallel = pair_count >= threads.min_pairs_any
            || (pair_count >= threads.min_pairs
                && pair_count >= threads.min_per_receiver * runs.len());
        let threads = threads.threads.clamp(1, runs.len().max(1));
        let mut found = if threads > 1 && parallel {
            // Contiguous groups of runs with about as many pairs each, four
            // a thread, taken by the threads in turn as they finish one
            // (the pairs of a grazing light's far receivers cost more than
            // the near ones'). Each group's shadow edges are numbered from 0
            // in its own list, then the lists are appended in the groups'
            // order: the same edges in the same order as one thread makes.
            let group_count = (4 * threads).min(runs.len());
            let mut groups: Vec<std::ops::Range<usize>> = Vec::with_capacity(group_count);
            let per = pair_count.div_ceil(group_count);
            let (mut from, mut count) = (0, 0);
            for (i, r) in runs.iter().enumerate() {
                count += r.len();
                if count >= per * (groups.len() + 1) && groups.len() + 1 < group_count {
                    groups.push(from..i + 1);
                    from = i + 1;
                }
            }
            groups.push(from..runs.len());
            let face_edges: &[Edge2] = &self.edges;
            let next = std::sync::atomic::AtomicUsize::new(0);
            let mut parts: Vec<(usize, Vec<Edge2>, Vec<FoundShadow>)> =
                std::thread::scope(|scope| {
                    let handles: Vec<_> = (0..threads)
                        .map(|_| {
                            let (pass, runs, groups, last_use, next) =
                                (&pass, &runs, &groups, &last_use, &next);
                            scope.spawn(move || {
                                let mut w = LightWork::new(pass.model.polyhedra.len());
                                let mut done = Vec::new();
                                loop {
                                    let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                                    let Some(g) = groups.get(k) else {
                                        break;
                                    };
                                    // A caster the next group needs too is
                                    // dropped here after this group's last use
                                    // of it (so none is left at the end).
                                    let last_use = last_use(g.clone());
                                    let mut edges = Vec::new();
                                    for run in g.clone() {
                                        pass.run(
                                            run,
                                            runs[run],
                                            &last_use,
                                            &mut w,
                                            &mut edges,
                                            Some(face_edges),
                                        );
                                    }
                                    done.push((k, edges, std::mem::take(&mut w.found)));
                                }
                                done
                            })
                        })
                        .collect();
                    handles.into_iter().flat_map(joined).collect()
                });
            parts.sort_unstable_by_key(|p| p.0);
            // The pairs are done with: freed before the parts are copied,
            // so that they and the copies are not all there at once.
            drop(runs);
            drop(chunks);
            let mut found = Vec::with_capacity(parts.iter().map(|p| p.2.len()).sum());
            self.edges
                .reserve(parts.iter().map(|p| p.1.len()).sum::<usize>());
            for (_, edges, part) in parts {
                let base = self.edges.len() as u32;
                self.edges.extend_from_slice(&edges);
                found.extend(part.into_iter().map(|(g, mut s)| {
                    s.edges = [s.edges[0] + base, s.edges[1] + base];
                    (g, s)
                }));
            }
            found
        } else {
            let mut w = LightWork::new(polys.len());
            let last_use = last_use(0..runs.len());
            for (run, receiver_pairs) in runs.iter().enumerate() {
                pass.run(
                    run,
                    receiver_pairs,
                    &last_use,
                    &mut w,
                    &mut self.edges,
                    None,
                );
            }
            w.found
        };
        // (A caster has one shadow a face: the key is unique.)
        sort_unique(&mut found, box_threads, &|a, b| {
            (a.0, a.1.caster).cmp(&(b.0, b.1.caster))
        });
        let mut k = 0;
        for g in 0..self.faces.len() {
            let start = k;
            while k < found.len() && found[k].0 as usize == g {
                k += 1;
            }
            self.faces[g].shadows = [start as u32, k as u32];
        }
        self.shadows = found.into_iter().map(|(_, s)| s).collect();
    }
}

/// From this many elements [`sort_unique`] sorts on more than one thread.
pub(crate) const PARALLEL_SORT_MIN: usize = 1 << 16;

/// Sorts `v` by `cmp`, a total order under which no two of its elements
/// are equal, so that there is one sorted order whoever sorts: from
/// [`PARALLEL_SORT_MIN`] elements on up to `threads` threads, the list
/// split at its median (`select_nth_unstable_by`: all before it less,
/// all after it greater) and each half sorted on its own thread. The
/// renderer's big lists are sorted so (a million boxes' light boxes,
/// ground shadows, polyhedra by `vmin` and shadows by face: each sort
/// 60-120 ms on one core of this VM), each by a key made unique by an
/// index.
pub(crate) fn sort_unique<T: Send, F>(v: &mut [T], threads: usize, cmp: &F)
where
    F: Fn(&T, &T) -> std::cmp::Ordering + Sync,
{
    if threads < 2 || v.len() < PARALLEL_SORT_MIN {
        v.sort_unstable_by(cmp);
        return;
    }
    let mid = v.len() / 2;
    v.select_nth_unstable_by(mid, cmp);
    let (a, b) = v.split_at_mut(mid);
    let (ta, tb) = (threads / 2, threads - threads / 2);
    std::thread::scope(|scope| {
        let h = scope.spawn(move || sort_unique(b, tb, cmp));
        sort_unique(a, ta, cmp);
        joined(h);
    });
}

/// A scoped thread's result, its panic passed on as it was.
pub(crate) fn joined<T>(h: std::thread::ScopedJoinHandle<'_, T>) -> T {
    h.join().unwrap_or_else(|e| std::panic::resume_unwind(e))
}

/// The light pass on more than one thread only from this many candidate
/// pairs of polyhedra, and this many a receiver: where each receiver's
/// shadows take many clippings (a low sun over a forest: about 80 pairs a
/// receiver). Where they take few (a box grid under a high sun: about 3),
/// appending each worker's edges costs more than the second core gives
/// (docs/performance.md, "Both cores").
pub const LIGHT_PARALLEL_MIN_PAIRS: usize = 100_000;

/// See [`LIGHT_PARALLEL_MIN_PAIRS`].
pub const LIGHT_PARALLEL_MIN_PAIRS_PER_RECEIVER: usize = 16;

/// The light pass on more than one thread from this many candidate pairs
/// however few a receiver has: 1 M boxes have 1.94 M pairs, about 6 a
/// receiver, and their shadows take 1.2 s on one thread; there the
/// workers' set-up and the copies of their lists are a few per cent
/// (docs/performance.md, "Twelfth session"). 100 k spheres (fewer pairs)
/// took 8 % longer on two threads.
pub const LIGHT_PARALLEL_MIN_PAIRS_ANY: usize = 1_000_000;

/// From this many polyhedra the light pass finds its candidate pairs on
/// all the threads it may take, whatever their number (each thread the
/// pairs of a range of receivers, kept where they are: nothing to copy).
/// Below, starting a thread costs more than the search.
pub const PAIRS_PARALLEL_MIN_POLYHEDRA: usize = 4096;

/// The view pass, the polyhedra's light boxes and their ground shadows on
/// more than one thread from this many polyhedra: each costs about a
/// microsecond a polyhedron, starting a thread some tens.
pub const VIEW_PARALLEL_MIN_POLYHEDRA: usize = 4096;

/// How many threads the renderer's passes may take, and from what size.
#[derive(Clone, Copy, Debug)]
struct LightThreads {
    threads: usize,
    min_pairs: usize,
    min_per_receiver: usize,
    /// From how many pairs on `threads` however few a receiver has.
    min_pairs_any: usize,
    /// From how many polyhedra the candidate pairs are found on `threads`.
    min_polyhedra_for_pairs: usize,
    /// From how many polyhedra the view pass, the light boxes and the
    /// ground shadows are found on `threads`.
    min_polyhedra_for_view: usize,
}

impl LightThreads {
    const ONE: LightThreads = LightThreads::always(1);

    /// Up to `threads` threads from [`LIGHT_PARALLEL_MIN_PAIRS`] pairs and
    /// [`LIGHT_PARALLEL_MIN_PAIRS_PER_RECEIVER`] a receiver.
    const fn where_heavy(threads: usize) -> LightThreads {
        LightThreads {
            threads,
            min_pairs: LIGHT_PARALLEL_MIN_PAIRS,
            min_per_receiver: LIGHT_PARALLEL_MIN_PAIRS_PER_RECEIVER,
            min_pairs_any: LIGHT_PARALLEL_MIN_PAIRS_ANY,
            min_polyhedra_for_pairs: PAIRS_PARALLEL_MIN_POLYHEDRA,
            min_polyhedra_for_view: VIEW_PARALLEL_MIN_POLYHEDRA,
        }
    }

    /// `threads` threads whatever the size.
    const fn always(threads: usize) -> LightThreads {
        LightThreads {
            threads,
            min_pairs: 0,
            min_per_receiver: 0,
            min_pairs_any: 0,
            min_polyhedra_for_pairs: 0,
            min_polyhedra_for_view: 0,
        }
    }
}

/// A shadow polygon found on a face (the face's index in
/// `Renderer::faces`).
type FoundShadow = (u32, ShadowPoly);

/// What the light pass's runs read, shared by its workers.
struct LightPass<'a> {
    model: &'a Model,
    view: &'a View,
    w_near: f64,
    faces: &'a [VisFace],
    face_range: &'a [[u32; 2]],
    boxes: &'a [light::LightBox],
    basis: (Vec3, Vec3),
    margin: f64,
    drop_covered: bool,
    skip_covered: bool,
    /// The plan's lines, sorted, when the renderer is for one plan
    /// ([`PlanRenderer`]): the shadows that none of them meets are
    /// left out (after they served as coverers).
    lines: Option<&'a [f64]>,
}

/// One worker's caches, scratch and shadows found.
struct LightWork {
    volumes: Vec<Option<light::ShadowVolume>>,
    cos: Vec<f64>,
    /// The receiver's lit faces.
    lit: Vec<LitFace>,
    poly3: Vec<PVert>,
    tmp: Vec<PVert>,
    found: Vec<FoundShadow>,
    /// Each of the run's shadows so far as a coverer (in the order of
    /// `found`), its sides in `cover_lines`.
    coverers: Vec<Coverer>,
    cover_lines: Vec<[f64; 3]>,
    /// The run's kept shadow edges, laid out again.
    kept_edges: Vec<Edge2>,
    /// The [`Tail`] of the run's casters from every [`TAIL_STEP`]-th on.
    tails: Vec<Tail>,
}

/// A lit face of the receiver of a run: its index in `Renderer::faces`,
/// its light box, when scanning its map from light space
/// ([`FaceMap`], `None`: facing away or not scanning), and of the run's
/// coverers ([`Coverer`]) there: the place of the one that last covered a
/// shadow, of the first, and the nearest far end of their casters (so
/// that a caster no coverer of the face lies wholly nearer than costs no
/// walk through the coverers of every face).
#[derive(Clone, Copy, Debug)]
struct LitFace {
    g: u32,
    bounds: light::LightBox,
    map: Option<FaceMap>,
    last_cover: u32,
    first_cover: u32,
    nearest_far: f64,
    /// No caster from here on in the run can leave a shadow on the face
    /// that is kept ([`LightPass::done_with`]).
    done: bool,
}

/// A shadow found in a receiver's run, as [`LightPass::covered_before_clipping`]
/// reads it: its face, the far end of its caster's light box along the
/// light (`d[1]`: the caster lies wholly nearer the face than a caster
/// whose box begins beyond it), and its sides in the work's
/// `cover_lines` (`None`: it covers nothing).
#[derive(Clone, Copy, Debug)]
struct Coverer {
    face: u32,
    far: f64,
    sides: Option<[u32; 2]>,
}

/// The map from light space (the coordinates across the light of
/// `light::light_basis`) through a face's plane, along the light, to the
/// frame's homogeneous coordinates: affine, `h0 + a ha + b hb`, so that
/// the covered-before-clipping test can read a side of a shadow on the
/// face as an affine function of light space ([`inward_sides`]).
#[derive(Clone, Copy, Debug)]
struct FaceMap {
    h0: [f64; 3],
    ha: [f64; 3],
    hb: [f64; 3],
}

impl FaceMap {
    /// The map through the plane of face `f`, if it faces the light
    /// (`n . l > 0`).
    fn new(
        view: &View,
        (e1, e2): (Vec3, Vec3),
        l: Vec3,
        plane: &crate::geom::Plane,
    ) -> Option<FaceMap> {
        let (n, off) = (plane.normal, plane.offset);
        let nl = n.dot(l);
        if nl.is_nan() || nl <= 0.0 {
            return None;
        }
        // The point `a e1 + b e2` moved along the light onto the plane
        // `n . q = off`: `q0 + a qa + b qb`.
        let qa = e1 - l * (n.dot(e1) / nl);
        let qb = e2 - l * (n.dot(e2) / nl);
        let q0 = l * (off / nl);
        let m = &view.projection;
        let lin = |q: Vec3| {
            let r = |k: usize| m[k][0] * q.x + m[k][1] * q.y + m[k][2] * q.z;
            [r(0), r(1), r(2)]
        };
        Some(FaceMap {
            h0: view.project_h(q0),
            ha: lin(qa),
            hb: lin(qb),
        })
    }
}

/// A caster's light box across the light, `[a0, a1, b0, b1]`, widened by
/// 1e-9 of its size (see [`LightPass::covered_before_clipping`]).
#[inline]
fn slack_box(cb: &light::LightBox) -> [f64; 4] {
    let slack = 1e-9
        * (cb.a[1] - cb.a[0])
            .max(cb.b[1] - cb.b[0])
            .max(f64::MIN_POSITIVE);
    [
        cb.a[0] - slack,
        cb.a[1] + slack,
        cb.b[0] - slack,
        cb.b[1] + slack,
    ]
}

/// The lowest value over the box `bx` (`[a0, a1, b0, b1]`) of the affine
/// function `c[0] + c[1] a + c[2] b`: at one of its corners. Monotone in
/// the box, in floating point too (each product and sum rounds
/// monotonically): over a box inside `bx` it is not lower.
#[inline]
fn lowest_over(c: &[f64; 3], bx: &[f64; 4]) -> f64 {
    let [a0, a1, b0, b1] = *bx;
    c[0] + (c[1] * a0).min(c[1] * a1) + (c[2] * b0).min(c[2] * b1)
}

/// Whether the earlier shadow `c` covers, on face `g`, the shadow of a
/// caster whose widened box is `bx` and near end `near`: on the same face,
/// its caster wholly nearer the face, and the box inside each of its sides
/// not along the face's edges (`lines`, the work's `cover_lines`).
#[inline]
fn covered_by(c: &Coverer, g: u32, near: f64, bx: &[f64; 4], lines: &[[f64; 3]]) -> bool {
    c.face == g
        && c.far < near
        && c.sides.is_some_and(|[a, b]| {
            lines[a as usize..b as usize]
                .iter()
                .all(|l| lowest_over(l, bx) >= 0.0)
        })
}

/// What the casters of a receiver's run from some place on have in common
/// ([`LightPass::run`], which tests whether a lit face has anything left
/// to gain from them): the union of their light boxes that have no NaN
/// (one with a NaN shadows nothing by [`light::may_shadow`]; the union
/// only of what that test reads of a caster: its extent across the light
/// and its end nearest the light, `d[1]`), the union
/// of their widened boxes ([`slack_box`]) and the least near end of their
/// boxes along the light, `None` when some caster's widened box is not
/// finite or its near end is NaN (its covered test then fails, so no
/// bound can stand for it).
#[derive(Clone, Copy, Debug)]
struct Tail {
    boxes: light::LightBox,
    widened: Option<([f64; 4], f64)>,
}

impl Tail {
    /// Of no caster.
    const EMPTY: Tail = Tail {
        boxes: light::LightBox {
            a: [f64::INFINITY, f64::NEG_INFINITY],
            b: [f64::INFINITY, f64::NEG_INFINITY],
            d: [f64::INFINITY, f64::NEG_INFINITY],
        },
        widened: Some((
            [
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ],
            f64::INFINITY,
        )),
    };

    /// With the caster whose light box is `cb` too.
    #[inline]
    fn with(mut self, cb: &light::LightBox) -> Tail {
        let clean = [cb.a[0], cb.a[1], cb.b[0], cb.b[1], cb.d[1]]
            .iter()
            .all(|x| !x.is_nan());
        if clean {
            let u = &mut self.boxes;
            u.a = [u.a[0].min(cb.a[0]), u.a[1].max(cb.a[1])];
            u.b = [u.b[0].min(cb.b[0]), u.b[1].max(cb.b[1])];
            u.d[1] = u.d[1].max(cb.d[1]);
        }
        self.widened = self.widened.and_then(|(w, near)| {
            let bx = slack_box(cb);
            (bx.iter().all(|x| x.is_finite()) && !cb.d[0].is_nan()).then(|| {
                (
                    [
                        w[0].min(bx[0]),
                        w[1].max(bx[1]),
                        w[2].min(bx[2]),
                        w[3].max(bx[3]),
                    ],
                    near.min(cb.d[0]),
                )
            })
        });
        self
    }
}

/// A receiver's runs of at least this many casters are bounded by
/// [`Tail`]s, one every [`TAIL_STEP`] casters: fewer are tried one by
/// one as cheaply.
const TAIL_MIN_CASTERS: usize = 16;

/// The casters between two [`Tail`] bounds of a run.
const TAIL_STEP: usize = 8;

impl LightWork {
    fn new(polyhedra: usize) -> LightWork {
        LightWork {
            volumes: vec![None; polyhedra],
            cos: Vec::new(),
            lit: Vec::new(),
            poly3: Vec::with_capacity(16),
            tmp: Vec::with_capacity(16),
            found: Vec::new(),
            coverers: Vec::new(),
            cover_lines: Vec::new(),
            kept_edges: Vec::new(),
            tails: Vec::new(),
        }
    }
}

impl LightPass<'_> {
    /// Whether the shadow of `caster` on the lit face `lit` of the
    /// receiver is covered, before it is clipped, by a shadow `earlier`
    /// on the same face whose caster lies wholly nearer the face. The
    /// caster's light box across the light, widened by 1e-9 of its size
    /// and put on the face's plane along the light, is a parallelogram
    /// that holds the shadow; if its corners are inside that shadow with
    /// twice the covered-shadow margin (the sides along the face's own
    /// edges aside, as the shadow is on the face), then so is every
    /// vertex of the shadow with the margin, and `drop_covered_shadows`
    /// would drop it. So the same shadows are kept, edge for edge
    /// (`tests/covered_shadows.rs` compares them with
    /// [`Renderer::new`]'s, which clips every pair).
    #[allow(clippy::too_many_arguments)]
    fn covered_before_clipping(
        &self,
        caster: u32,
        lit: &mut LitFace,
        earlier: &[Coverer],
        cover_lines: &[[f64; 3]],
    ) -> bool {
        let cb = &self.boxes[caster as usize];
        let (g, near, bx) = (lit.g, cb.d[0], slack_box(cb));
        if !self.coverable(lit, &bx, near) {
            return false;
        }
        let covers = |c: &Coverer| covered_by(c, g, near, &bx, cover_lines);
        // The shadow that covered the last one on this face first: one
        // near caster's shadow usually covers many.
        if earlier.get(lit.last_cover as usize).is_some_and(covers) {
            return true;
        }
        // (Those before the face's first are on other faces.)
        let first = lit.first_cover as usize;
        match earlier
            .get(first..)
            .unwrap_or_default()
            .iter()
            .position(covers)
        {
            Some(i) => {
                lit.last_cover = (first + i) as u32;
                true
            }
            None => false,
        }
    }

    /// Whether every caster of the tail `t` of a run is, for the lit face
    /// `lit`, one that [`light::may_shadow`] rules out or that
    /// [`LightPass::covered_before_clipping`] finds covered: so that the
    /// face can skip them all with the same result. The first holds for
    /// all when it holds for the union of their boxes; the second when the
    /// shadow that last covered one on the face covers their widened
    /// boxes' union, which holds each widened box (`lowest_over` is
    /// monotone in the box), with its caster wholly nearer than the
    /// least near end among them.
    fn done_with(&self, lit: &LitFace, t: &Tail, coverers: &[Coverer], lines: &[[f64; 3]]) -> bool {
        if !light::may_shadow(&t.boxes, &lit.bounds) {
            return true;
        }
        let Some((bx, near)) = t.widened else {
            return false;
        };
        self.coverable(lit, &bx, near)
            && coverers
                .get(lit.last_cover as usize)
                .is_some_and(|c| covered_by(c, lit.g, near, &bx, lines))
    }

    /// Whether a shadow on the lit face `lit` from a caster whose widened
    /// box is `bx` and near end `near` can be found covered, before it is
    /// clipped, by an earlier one ([`LightPass::covered_before_clipping`],
    /// which then looks for one with [`covered_by`]).
    fn coverable(&self, lit: &LitFace, bx: &[f64; 4], near: f64) -> bool {
        // No earlier shadow on the face whose caster lies wholly nearer
        // (a far end that is NaN is never the nearest, nor nearer).
        if lit.nearest_far.partial_cmp(&near) != Some(std::cmp::Ordering::Less) {
            return false;
        }
        // The caster's light box across the light, put on the face's plane
        // along the light: a parallelogram there that holds the shadow
        // (and more, off the face: the sides along the face's own edges are
        // not tested, and the rest holds for the part on the face). Its
        // corners are inside a side of the shadow with twice the margin
        // where that side's affine function ([`inward_sides`]) is not
        // negative at all four corners of the box, which is where its
        // lowest value over the box is: no corner is projected.
        let Some(map) = lit.map.as_ref() else {
            return false;
        };
        if !bx.iter().all(|x| x.is_finite()) {
            return false;
        }
        // Every corner in front of the near plane (`w >= w_near`).
        let w = [map.h0[2], map.ha[2], map.hb[2]];
        w.iter().all(|x| x.is_finite()) && lowest_over(&w, bx) >= self.w_near
    }

    /// The shadows of run `run` (one receiver's pairs) on the receiver's
    /// lit faces: appended to `w.found`, their edges to `edges` (numbered
    /// by their place there). The faces' own edges are in `face_edges`,
    /// or, when `None`, at the start of `edges` itself.
    fn run(
        &self,
        run: usize,
        receiver_pairs: &[(u32, u32)],
        last_use: &[u32],
        w: &mut LightWork,
        edges: &mut Vec<Edge2>,
        face_edges: Option<&[Edge2]>,
    ) {
        let l = self.model.light;
        let polys = &self.model.polyhedra;
        let found_from = w.found.len();
        let edges_from = edges.len();
        let receiver_faces = self.face_range[receiver_pairs[0].1 as usize];
        // Skipping covered shadows, the casters nearest the receiver go
        // first (the pairs come so: `Renderer::face_shadows`), and a
        // shadow that one of theirs already covers is not clipped at all
        // (`covered_before_clipping`): what `drop_covered_shadows` would
        // drop anyway. The kept shadows' edges are laid out in the order
        // of caster index at the end, as if done in it.
        let skip_covered = self.skip_covered && self.drop_covered;
        // The receiver's lit faces, with their light boxes (and maps).
        let p = &polys[receiver_pairs[0].1 as usize];
        w.lit.clear();
        for g in receiver_faces[0]..receiver_faces[1] {
            let vf = &self.faces[g as usize];
            if matches!(vf.light, Light::Lit { .. }) {
                let f = &p.faces[vf.face as usize];
                w.lit.push(LitFace {
                    g,
                    bounds: light::light_box(
                        f.vertices.iter().map(|&i| p.vertices[i as usize]),
                        self.basis,
                        l,
                    ),
                    map: skip_covered
                        .then(|| FaceMap::new(self.view, self.basis, l, &p.plane(vf.face as usize)))
                        .flatten(),
                    last_cover: u32::MAX,
                    first_cover: u32::MAX,
                    nearest_far: f64::INFINITY,
                    done: false,
                });
            }
        }
        w.coverers.clear();
        w.cover_lines.clear();
        // A long run (a thin receiver under a low sun has a hundred
        // casters and more, most of them covered by the first few's
        // shadows) is bounded every few casters by what the rest have in
        // common, so that a face none of them can gain a kept shadow on
        // skips them, and the run stops when every face does.
        let bounded = skip_covered && receiver_pairs.len() >= TAIL_MIN_CASTERS;
        if bounded {
            w.tails.clear();
            w.tails
                .resize(receiver_pairs.len().div_ceil(TAIL_STEP), Tail::EMPTY);
            let mut t = Tail::EMPTY;
            for (i, &(caster, _)) in receiver_pairs.iter().enumerate().rev() {
                t = t.with(&self.boxes[caster as usize]);
                if i % TAIL_STEP == 0 {
                    w.tails[i / TAIL_STEP] = t;
                }
            }
        }
        for (i, &(caster, _)) in receiver_pairs.iter().enumerate() {
            if bounded && i > 0 && i % TAIL_STEP == 0 {
                let t = &w.tails[i / TAIL_STEP];
                let mut open = false;
                for k in 0..w.lit.len() {
                    if !w.lit[k].done {
                        let done = self.done_with(&w.lit[k], t, &w.coverers, &w.cover_lines);
                        w.lit[k].done = done;
                        open |= !done;
                    }
                }
                if !open {
                    break;
                }
            }
            let c = &polys[caster as usize];
            let cb = &self.boxes[caster as usize];
            for k in 0..w.lit.len() {
                let LitFace {
                    g,
                    bounds,
                    map,
                    done,
                    ..
                } = w.lit[k];
                if done || !light::may_shadow(cb, &bounds) {
                    continue;
                }
                let vf = self.faces[g as usize];
                let f = &p.faces[vf.face as usize];
                // Before the caster's shadow volume is even built: a
                // caster whose shadows are all covered never needs one.
                if skip_covered
                    && self.covered_before_clipping(
                        caster,
                        &mut w.lit[k],
                        &w.coverers,
                        &w.cover_lines,
                    )
                {
                    continue;
                }
                let cos = &mut w.cos;
                let sv = w.volumes[caster as usize].get_or_insert_with(|| {
                    cos.clear();
                    cos.extend(c.planes().map(|f| f.normal.dot(l)));
                    light::shadow_volume(c, cos, l)
                });
                if light::misses_volume(sv, &p.vertices, &f.vertices) {
                    continue;
                }
                clip::polygon(
                    f.vertices.iter().map(|&i| p.vertices[i as usize]),
                    &mut w.poly3,
                );
                let [ta, tb, tc] = order::face_triple(p, f);
                let on_plane = move |x: Vec3| side_of_plane(ta, tb, tc, x) == Sign::Zero;
                let receiver_plane = light::Receiver {
                    n: p.normals[vf.face as usize],
                    off: p.offsets[vf.face as usize],
                    on_plane: &on_plane,
                };
                if !light::clip_to_volume(&mut w.poly3, &mut w.tmp, sv, l, &receiver_plane) {
                    continue;
                }
                let e0 = edges.len() as u32;
                match project::project_polygon(self.view, self.w_near, &w.poly3, &mut w.tmp, edges)
                {
                    Some(bb) => {
                        if skip_covered {
                            // Its sides as a coverer, for the covered test
                            // of later casters.
                            let fe = face_edges.unwrap_or(&edges[..]);
                            let face = &fe[vf.edges[0] as usize..vf.edges[1] as usize];
                            let from = w.cover_lines.len() as u32;
                            let ok = map.is_some_and(|map| {
                                inward_sides(
                                    face,
                                    &edges[e0 as usize..],
                                    &map,
                                    2.0 * self.margin,
                                    &mut w.cover_lines,
                                )
                            });
                            let sides = ok.then_some([from, w.cover_lines.len() as u32]);
                            if sides.is_none() {
                                w.cover_lines.truncate(from as usize);
                            }
                            let lit = &mut w.lit[k];
                            if lit.first_cover == u32::MAX {
                                lit.first_cover = w.coverers.len() as u32;
                            }
                            if cb.d[1] < lit.nearest_far {
                                lit.nearest_far = cb.d[1];
                            }
                            w.coverers.push(Coverer {
                                face: g,
                                far: cb.d[1],
                                sides,
                            });
                        }
                        if !on_a_line(self.lines, bb) {
                            // Anything it covers meets no line either.
                            edges.truncate(e0 as usize);
                            continue;
                        }
                        w.found.push((
                            g,
                            ShadowPoly {
                                caster,
                                edges: [e0, edges.len() as u32],
                                umin: bb[0],
                                umax: bb[1],
                                vmin: bb[2],
                                vmax: bb[3],
                            },
                        ));
                    }
                    None => edges.truncate(e0 as usize),
                }
            }
        }
        if self.drop_covered {
            let shadow_edges: &[Edge2] = edges;
            drop_covered_shadows(
                &mut w.found,
                found_from,
                self.faces,
                face_edges.unwrap_or(shadow_edges),
                shadow_edges,
                self.boxes,
                self.margin,
            );
        }
        if self.drop_covered {
            // This run's shadows' edges are the tail of the edge list: the
            // kept ones laid out again in the order of the pairs by index
            // (caster, then face), over the dropped ones', so that those
            // never pile up (`Renderer::every_edge_referenced`).
            w.found[found_from..].sort_by_key(|&(g, s)| (s.caster, g));
            w.kept_edges.clear();
            let mut to = edges_from;
            for (_, sh) in &mut w.found[found_from..] {
                let [a, b] = sh.edges;
                w.kept_edges
                    .extend_from_slice(&edges[a as usize..b as usize]);
                sh.edges = [to as u32, (to + (b - a) as usize) as u32];
                to += (b - a) as usize;
            }
            edges.truncate(edges_from);
            edges.extend_from_slice(&w.kept_edges);
        }
        for &(caster, _) in receiver_pairs {
            if last_use[caster as usize] == run as u32 {
                w.volumes[caster as usize] = None;
            }
        }
    }
}

/// `rest` over the contiguous runs of `0..n` after the first, one a
/// thread, while `first` does the first run on this thread: up to
/// `threads` runs of about equal length, their results in the runs'
/// order. One run (`first` over `0..n`) when `threads` is 1 or `n` is
/// under 2.
pub(crate) fn in_runs<T: Send>(
    n: usize,
    threads: usize,
    first: impl FnOnce(std::ops::Range<usize>) -> T,
    rest: impl Fn(std::ops::Range<usize>) -> T + Sync,
) -> Vec<T> {
    let threads = threads.clamp(1, n.max(1));
    if threads == 1 {
        return vec![first(0..n)];
    }
    let per = n.div_ceil(threads);
    std::thread::scope(|scope| {
        let rest = &rest;
        let handles: Vec<_> = (1..threads)
            .map(|t| {
                let range = (t * per).min(n)..((t + 1) * per).min(n);
                scope.spawn(move || rest(range))
            })
            .collect();
        let mut out = Vec::with_capacity(threads);
        out.push(first(0..per.min(n)));
        out.extend(handles.into_iter().map(joined));
        out
    })
}

/// How many chunks a thread a pass over the polyhedra is cut into where it
/// takes them from both ends ([`BothEnds`]): enough that the two ends
/// meet within a sixteenth of a thread's share, few enough that each
/// chunk's lists are long.
const CHUNKS_A_THREAD: usize = 16;

/// Chunks of `0..n` taken from both ends: the calling thread takes them
/// from the front, in order, and builds its result in place (so that the
/// front's lists grow where they stay), while other threads take them
/// from the back, each chunk's result kept apart, until the two meet. The
/// work is shared as it comes, not by count (a view of a grid has its
/// near half's faces on many lines and its far half's on few: two equal
/// runs left one thread alone for a third of the view pass), and only
/// the back's share is appended after. Whatever the threads, the front's
/// chunks followed by the back's in order are every chunk in order.
pub(crate) struct BothEnds {
    n: usize,
    chunk: usize,
    /// The next chunk the front takes, and the end of those left for the
    /// back (chunk numbers).
    ends: std::sync::Mutex<(usize, usize)>,
}

impl BothEnds {
    /// `0..n` in chunks of `chunk` items (at least one each).
    pub(crate) fn new(n: usize, chunk: usize) -> BothEnds {
        let chunk = chunk.max(1);
        BothEnds {
            n,
            chunk,
            ends: std::sync::Mutex::new((0, n.div_ceil(chunk))),
        }
    }

    fn ends(&self) -> std::sync::MutexGuard<'_, (usize, usize)> {
        self.ends
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    fn range(&self, c: usize) -> std::ops::Range<usize> {
        c * self.chunk..((c + 1) * self.chunk).min(self.n)
    }

    /// The next chunk from the front, if any is left.
    fn front(&self) -> Option<std::ops::Range<usize>> {
        let mut e = self.ends();
        (e.0 < e.1).then(|| {
            e.0 += 1;
            self.range(e.0 - 1)
        })
    }

    /// The next chunk from the back, with its number, if any is left.
    fn back(&self) -> Option<(usize, std::ops::Range<usize>)> {
        let mut e = self.ends();
        (e.0 < e.1).then(|| {
            e.1 -= 1;
            (e.1, self.range(e.1))
        })
    }

    /// Leaves nothing for either end.
    fn stop(&self) {
        let mut e = self.ends();
        e.1 = e.0;
    }

    /// `back` over chunks from the back on `threads - 1` other threads
    /// (each with its own `state()`), while `front` takes chunks from the
    /// front on this one until none is left or it returns false (then
    /// none is taken any more): the back's results in chunk order.
    pub(crate) fn run<S, T: Send>(
        &self,
        threads: usize,
        mut front: impl FnMut(std::ops::Range<usize>) -> bool,
        state: impl Fn() -> S + Sync,
        back: impl Fn(&mut S, std::ops::Range<usize>) -> T + Sync,
    ) -> Vec<T> {
        let (state, back) = (&state, &back);
        let mut done: Vec<(usize, T)> = std::thread::scope(|scope| {
            let handles: Vec<_> = (1..threads.max(1))
                .map(|_| {
                    scope.spawn(move || {
                        let mut s = state();
                        let mut mine = Vec::new();
                        while let Some((c, range)) = self.back() {
                            mine.push((c, back(&mut s, range)));
                        }
                        mine
                    })
                })
                .collect();
            while let Some(range) = self.front() {
                if !front(range) {
                    self.stop();
                }
            }
            handles.into_iter().flat_map(joined).collect()
        });
        done.sort_unstable_by_key(|&(c, _)| c);
        done.into_iter().map(|(_, t)| t).collect()
    }
}

/// What the view pass reads: a run of the polyhedra at a time.
struct ViewPass<'a> {
    model: &'a Model,
    view: &'a View,
    w_near: f64,
    /// The plan's lines, sorted (`None`: every line).
    lines: Option<&'a [f64]>,
}

/// The view pass's lists for a run of the polyhedra: faces numbered from
/// the run's first, edges from 0.
#[derive(Default)]
struct ViewPart {
    edges: Vec<Edge2>,
    faces: Vec<VisFace>,
    polys: Vec<VisPoly>,
}

impl ViewPass<'_> {
    /// Lists with room for the front faces of polyhedra `room`.
    fn part(&self, room: std::ops::Range<usize>) -> ViewPart {
        let sized = &self.model.polyhedra[room];
        ViewPart {
            edges: Vec::with_capacity(sized.iter().map(|p| p.edges.len() * 2).sum()),
            faces: Vec::with_capacity(sized.iter().map(|p| p.faces.len() / 2 + 1).sum()),
            polys: Vec::with_capacity(sized.len()),
        }
    }

    /// The front faces (eq. 1, exact) of polyhedra `range`, clipped at the
    /// near plane and projected, appended to `part`.
    fn run(&self, range: std::ops::Range<usize>, part: &mut ViewPart) {
        let (model, view, w_near) = (self.model, self.view, self.w_near);
        let eye = view.camera.eye;
        let l = model.light;
        // Scratch, sized for the usual polyhedron so that it does not regrow.
        let mut poly3: Vec<PVert> = Vec::with_capacity(16);
        let mut tmp: Vec<PVert> = Vec::with_capacity(16);
        let mut hv: Vec<[f64; 3]> = Vec::with_capacity(16);
        let mut uv: Vec<(f64, f64)> = Vec::with_capacity(16);
        let mut line_cache: Vec<Option<Option<Line2>>> = Vec::with_capacity(32);
        for pi in range {
            let p = &model.polyhedra[pi];
            let first = part.faces.len() as u32;
            let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
            let (mut umin, mut umax) = (f64::INFINITY, f64::NEG_INFINITY);
            // Fast path: the whole polyhedron in front of the near plane;
            // vertices projected and edge lines computed once.
            hv.clear();
            hv.extend(p.vertices.iter().map(|&x| view.project_h(x)));
            let whole = hv.iter().all(|h| h[2] >= w_near);
            if whole {
                uv.clear();
                uv.extend(hv.iter().map(|&h| project::from_h(h)));
                line_cache.clear();
                line_cache.resize(p.edges.len(), None);
            }
            for (fi, f) in p.faces.iter().enumerate() {
                let [a, b, c] = order::face_triple(p, f);
                if side_of_plane(a, b, c, eye) != Sign::Positive {
                    continue;
                }
                let e0 = part.edges.len() as u32;
                let (bb, on_line) = if whole {
                    // The box first (as `face_edges` finds it): a face no
                    // line meets needs no edges, only to be known to have
                    // the two that `face_edges` would keep. Two sides with
                    // distinct ends have them (their `line_through`, if
                    // not their projected line): 1 M boxes on the
                    // printer's lines keep a fifth of their front faces.
                    let bb = face_box(f, &uv);
                    if !in_frame(view, bb) {
                        continue;
                    }
                    let on_line = on_a_line(self.lines, bb);
                    let shown = (!on_line && two_sides(f, &uv))
                        || face_edges(p, f, &hv, &uv, &mut line_cache, &mut part.edges).is_some();
                    (shown.then_some(bb), on_line)
                } else {
                    clip::polygon(
                        f.vertices.iter().map(|&i| p.vertices[i as usize]),
                        &mut poly3,
                    );
                    let bb =
                        project::project_polygon(view, w_near, &poly3, &mut tmp, &mut part.edges);
                    (bb, bb.is_some_and(|bb| on_a_line(self.lines, bb)))
                };
                let Some(bb) = bb.filter(|&bb| in_frame(view, bb)) else {
                    part.edges.truncate(e0 as usize);
                    continue;
                };
                // The polyhedron's ranges take in the faces that no line
                // meets too, so that the polyhedra's order stays the same.
                vmin = vmin.min(bb[2]);
                vmax = vmax.max(bb[3]);
                umin = umin.min(bb[0]);
                umax = umax.max(bb[1]);
                if !on_line {
                    part.edges.truncate(e0 as usize);
                    continue;
                }
                // Two unit vectors: |cos| <= 1 but for rounding, which must not push
                // the darkness below 0.
                let cos = p.normals[fi].dot(l).min(1.0);
                let (light, darkness) = if cos > 0.0 {
                    (Light::Lit { cos }, 1.0 - p.k * cos)
                } else {
                    (Light::Shade, 1.0)
                };
                part.faces.push(VisFace {
                    poly: pi as u32,
                    face: fi as u32,
                    edges: [e0, part.edges.len() as u32],
                    vmin: bb[2],
                    vmax: bb[3],
                    umin: bb[0],
                    umax: bb[1],
                    light,
                    darkness,
                    shadows: [0, 0],
                });
            }
            let last = part.faces.len() as u32;
            if last > first {
                part.polys.push(VisPoly {
                    index: pi as u32,
                    faces: [first, last],
                    umin,
                    umax,
                    vmin,
                    vmax,
                });
            }
        }
    }
}

/// What the ground shadows' pass reads: a run of the polyhedra at a time.
struct GroundPass<'a> {
    model: &'a Model,
    view: &'a View,
    w_near: f64,
    /// The plan's lines, sorted (`None`: every line).
    lines: Option<&'a [f64]>,
    /// How far the shadows are followed ([`FAR_RELATIVE`] of the scene).
    far: f64,
}

impl GroundPass<'_> {
    /// The ground shadows of polyhedra `range` that can show on a line,
    /// projected: appended to `shadows`, their edges to `edges`.
    fn run(
        &self,
        range: std::ops::Range<usize>,
        edges: &mut Vec<Edge2>,
        shadows: &mut Vec<ShadowPoly>,
    ) {
        let (model, view) = (self.model, self.view);
        let eye = view.camera.eye;
        let centre = Vec3::new(eye.x, eye.y, 0.0);
        let mut pts = (Vec::with_capacity(16), Vec::with_capacity(16));
        let mut poly3: Vec<PVert> = Vec::with_capacity(16);
        let mut tmp: Vec<PVert> = Vec::with_capacity(16);
        for pi in range {
            let p = &model.polyhedra[pi];
            light::ground_shadow(
                p,
                model.light,
                self.far,
                centre,
                &mut pts,
                &mut poly3,
                &mut tmp,
            );
            if poly3.len() < 3 {
                continue;
            }
            let e0 = edges.len() as u32;
            match project::project_polygon(view, self.w_near, &poly3, &mut tmp, edges) {
                Some(bb) if in_frame(view, bb) && on_a_line(self.lines, bb) => {
                    shadows.push(ShadowPoly {
                        caster: pi as u32,
                        edges: [e0, edges.len() as u32],
                        umin: bb[0],
                        umax: bb[1],
                        vmin: bb[2],
                        vmax: bb[3],
                    })
                }
                _ => edges.truncate(e0 as usize),
            }
        }
    }
}

/// Whether frame box `bb` (`[umin, umax, vmin, vmax]`) meets the frame.
fn in_frame(view: &View, bb: [f64; 4]) -> bool {
    bb[1] >= 0.0 && bb[0] <= view.frame.width && bb[3] >= 0.0 && bb[2] <= view.frame.height
}

/// The frame box of face `f` from its vertices' frame positions `uv`
/// (the box [`face_edges`] returns).
fn face_box(f: &crate::model::Face, uv: &[(f64, f64)]) -> [f64; 4] {
    f.vertices.iter().fold(project::EMPTY_BOX, |bb, &i| {
        let (u, v) = uv[i as usize];
        project::take_in(bb, u, v)
    })
}

/// Whether two sides of face `f` have distinct ends at their frame
/// positions `uv`: then [`face_edges`] keeps at least two edges (each
/// such side has a line, [`project::line_through`]'s at least, the
/// positions being finite).
fn two_sides(f: &crate::model::Face, uv: &[(f64, f64)]) -> bool {
    let n = f.vertices.len();
    let mut count = 0;
    for i in 0..n {
        let next = if i + 1 == n { 0 } else { i + 1 };
        if uv[f.vertices[i] as usize] != uv[f.vertices[next] as usize] {
            count += 1;
            if count == 2 {
                return true;
            }
        }
    }
    false
}

/// The frame edges of face `f` of `p` (entirely in front of the near
/// plane), appended to `edges`, from the homogeneous images `hv` of its vertices and their
/// frame positions `uv`, with each
/// edge's line computed once per polyhedron (`cache`, by edge index).
fn face_edges(
    p: &crate::model::Polyhedron,
    f: &crate::model::Face,
    hv: &[[f64; 3]],
    uv: &[(f64, f64)],
    cache: &mut [Option<Option<Line2>>],
    edges: &mut Vec<Edge2>,
) -> Option<[f64; 4]> {
    let n = f.vertices.len();
    let start = edges.len();
    let mut bb = project::EMPTY_BOX;
    for i in 0..n {
        let next = if i + 1 == n { 0 } else { i + 1 };
        let (ia, ib) = (f.vertices[i] as usize, f.vertices[next] as usize);
        let (u0, v0) = uv[ia];
        let (u1, v1) = uv[ib];
        bb = project::take_in(bb, u0, v0);
        let line = *cache[f.edges[i] as usize].get_or_insert_with(|| {
            let (pa, pb) = (p.vertices[ia], p.vertices[ib]);
            if clip::lex_less(pb, pa) {
                project::line_h(hv[ib], hv[ia])
            } else {
                project::line_h(hv[ia], hv[ib])
            }
        });
        if let Some(line) = line.or_else(|| project::line_through(u0, v0, u1, v1)) {
            edges.push(Edge2 {
                u0,
                v0,
                u1,
                v1,
                line,
            });
        }
    }
    (edges.len() - start >= 2).then_some(bb)
}

/// Whether a line of `lines` (sorted; none given: every line) lies in the
/// `v` range of the frame box `bb` (`[umin, umax, vmin, vmax]`), by the
/// scan's own test `v >= vmin && v <= vmax`.
fn on_a_line(lines: Option<&[f64]>, bb: [f64; 4]) -> bool {
    lines.is_none_or(|ls| {
        let i = ls.partition_point(|&v| v < bb[2]);
        ls.get(i).is_some_and(|&v| v <= bb[3])
    })
}

/// The mean of a convex frame polygon's vertices (its edges' starts):
/// inside it, to tell each side's inner half-plane.
fn centre(edges: &[Edge2]) -> (f64, f64) {
    let n = edges.len() as f64;
    let (su, sv) = edges
        .iter()
        .fold((0.0, 0.0), |(u, v), e| (u + e.u0, v + e.v0));
    (su / n, sv / n)
}

/// Twice the signed area of a frame polygon (its edges' starts, in order).
fn twice_area(edges: &[Edge2]) -> f64 {
    let n = edges.len();
    (0..n)
        .map(|i| {
            let (a, b) = (&edges[i], &edges[(i + 1) % n]);
            a.u0 * b.v0 - b.u0 * a.v0
        })
        .sum()
}

/// Whether a shadow polygon `outer` on a face, every side of which lies
/// along one of the face's own edges `face`, is the whole face. A convex
/// polygon inside the face whose sides all lie on the face's lines is
/// either the face or degenerate: its sides on fewer than three of those
/// lines, no area (a caster's shadow that only touches the face along an
/// edge, clipped to a segment and a repeated vertex). The degenerate one
/// covers nothing; with no side of its own to test it would otherwise
/// pass for a shadow over the whole face. Told apart by area: the face's
/// against the polygon's, which is zero up to rounding or the face's.
fn whole_face(face: &[Edge2], outer: &[Edge2]) -> bool {
    twice_area(outer).abs() >= 0.5 * twice_area(face).abs()
}

/// The sides of the shadow polygon `outer` (its edges) on a face, as a
/// coverer in [`LightPass::covered_before_clipping`]: for each side not
/// along the face's own edges `face`, the affine function of light-space
/// `(a, b)` (through the face's `map`) that is the homogeneous frame point's
/// distance inside that side less `margin`, times its `w`:
/// `[c0, ca, cb]`, `c0 + ca a + cb b >= 0` where the point is inside with
/// the margin (`w > 0`). Appended to `lines`; `false` (it covers nothing)
/// where a side's line is degenerate, the polygon's centre lies on it, a
/// coefficient is not finite, or every side is along the face's edges
/// and the polygon is not the whole face ([`whole_face`]).
fn inward_sides(
    face: &[Edge2],
    outer: &[Edge2],
    map: &FaceMap,
    margin: f64,
    lines: &mut Vec<[f64; 3]>,
) -> bool {
    let (cu, cv) = centre(outer);
    let from = lines.len();
    for e in outer {
        let l = e.line;
        if face.iter().any(|f| f.line == l) {
            continue;
        }
        let norm = (l.a * l.a + l.b * l.b).sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            return false;
        }
        let side = (l.a * cu + l.b * cv + l.c).signum();
        if side == 0.0 || side.is_nan() {
            return false;
        }
        let k = side / norm;
        let (a, b, c) = (l.a * k, l.b * k, l.c * k - margin);
        let at = |h: &[f64; 3]| a * h[0] + b * h[1] + c * h[2];
        let coef = [at(&map.h0), at(&map.ha), at(&map.hb)];
        if !coef.iter().all(|x| x.is_finite()) {
            return false;
        }
        lines.push(coef);
    }
    lines.len() > from || whole_face(face, outer)
}

/// Whether the convex frame polygon with vertices `points` (and bounding
/// box `bb`, `[umin, umax, vmin, vmax]`) lies inside the shadow polygon
/// `outer` (edges in `edges`) with `margin` to spare, not counting the
/// sides of `outer` along the face's own edges `face` (both are on the
/// face: the inner polygon is inside those; an `outer` with no other side
/// covers only if it is the whole face, [`whole_face`]). The boxes are
/// compared with `margin` of slack: a quick rejection only, which rounding
/// along the face's edges must not decide.
fn covers(
    face: &[Edge2],
    outer: &ShadowPoly,
    edges: &[Edge2],
    bb: [f64; 4],
    points: impl Iterator<Item = (f64, f64)> + Clone,
    margin: f64,
    norm: impl Fn(f64, f64) -> f64,
) -> bool {
    if bb[0] < outer.umin - margin
        || bb[1] > outer.umax + margin
        || bb[2] < outer.vmin - margin
        || bb[3] > outer.vmax + margin
    {
        return false;
    }
    let oe = &edges[outer.edges[0] as usize..outer.edges[1] as usize];
    let (cu, cv) = centre(oe);
    let mut own = 0;
    let inside = oe.iter().all(|e| {
        let l = e.line;
        if face.iter().any(|f| f.line == l) {
            return true;
        }
        own += 1;
        let norm = norm(l.a, l.b);
        if !(norm > 0.0 && norm.is_finite()) {
            return false;
        }
        let side = (l.a * cu + l.b * cv + l.c).signum();
        let need = margin * norm;
        side != 0.0
            && points
                .clone()
                .all(|(u, v)| (l.a * u + l.b * v + l.c) * side >= need)
    });
    inside && (own > 0 || whole_face(face, oe))
}

/// Drops each shadow polygon on a face that another shadow on the same face
/// covers with `margin` to spare and whose caster is nearer the face along
/// the light everywhere (its light-space extent along the light lies
/// wholly below the other's): the face's shadowed area, and the caster
/// that the scan finds nearest at every point, stay the same, with fewer
/// polygons to scan. Under a grazing light a face can receive the shadows
/// of a hundred casters in a row, most of them inside a nearer one's.
/// Works on the shadows `found[from..]` (one receiver's). The dropped
/// shadows' edges stay in `edges` until [`LightPass::run`] lays the kept
/// ones' edges out again over them. (Left in, unreferenced, the exact
/// sweep took them for edges of the first face and made a window scan at
/// many of their crossings that changed nothing: docs/performance.md,
/// "Twentieth session".)
fn drop_covered_shadows(
    found: &mut Vec<(u32, ShadowPoly)>,
    from: usize,
    faces: &[VisFace],
    face_edges: &[Edge2],
    edges: &[Edge2],
    boxes: &[light::LightBox],
    margin: f64,
) {
    if found.len() - from < 2 {
        return;
    }
    found[from..].sort_by_key(|&(g, s)| (g, s.caster));
    let inside = |face: &[Edge2], outer: &ShadowPoly, inner: &ShadowPoly| -> bool {
        let ie = &edges[inner.edges[0] as usize..inner.edges[1] as usize];
        covers(
            face,
            outer,
            edges,
            [inner.umin, inner.umax, inner.vmin, inner.vmax],
            ie.iter().map(|q| (q.u0, q.v0)),
            margin,
            f64::hypot,
        )
    };
    let mut keep = vec![true; found.len() - from];
    let mut start = from;
    while start < found.len() {
        let g = found[start].0;
        let mut end = start;
        while end < found.len() && found[end].0 == g {
            end += 1;
        }
        let f = &faces[g as usize];
        let face = &face_edges[f.edges[0] as usize..f.edges[1] as usize];
        for i in start..end {
            let a = &found[i].1;
            let a_near = boxes[a.caster as usize].d[0];
            keep[i - from] = !(start..end).any(|j| {
                let b = &found[j].1;
                j != i
                    && keep[j - from]
                    && boxes[b.caster as usize].d[1] < a_near
                    && inside(face, b, a)
            });
        }
        start = end;
    }
    if keep.iter().all(|&k| k) {
        return;
    }
    // The kept ones moved down in place (only this receiver's tail: a
    // `retain` would walk every earlier receiver's shadows again).
    let mut to = from;
    for i in from..found.len() {
        if keep[i - from] {
            found[to] = found[i];
            to += 1;
        }
    }
    found.truncate(to);
}

/// The frame line where rays turn from meeting the ground to missing it:
/// `a u + b v + c` is the z component of [`View::ray`]`(u, v)`.
fn ground_line(view: &View) -> Line2 {
    let f = &view.frame;
    let half = (view.camera.fov_deg.to_radians() / 2.0).tan();
    let focal_mm = f.width * f.unit_width_mm / 2.0 / half;
    let a = view.right.z * f.unit_width_mm / focal_mm;
    let b = -view.up.z * f.unit_height_mm / focal_mm;
    let c = view.forward.z - a * f.width / 2.0 - b * f.height / 2.0;
    Line2 { a, b, c }
}

#[cfg(test)]
mod tests {
    use super::{sort_unique, BothEnds, PARALLEL_SORT_MIN};

    /// Chunks from both ends: the front's chunks (in the order it took
    /// them) followed by the back's results are every chunk once, in
    /// order, whatever the threads and sizes; a front that stops leaves
    /// the back's higher chunks, and nothing after its own.
    #[test]
    fn both_ends_meet_in_order() {
        for threads in [1, 2, 3, 8] {
            for (n, chunk) in [
                (0, 4),
                (1, 4),
                (7, 1),
                (100, 7),
                (1000, 64),
                (64, 64),
                (65, 64),
            ] {
                let ends = BothEnds::new(n, chunk);
                let mut front: Vec<usize> = Vec::new();
                let back = ends.run(
                    threads,
                    |r| {
                        front.extend(r);
                        true
                    },
                    || 0usize,
                    |taken, r| {
                        *taken += 1;
                        r.collect::<Vec<usize>>()
                    },
                );
                let all: Vec<usize> = front
                    .into_iter()
                    .chain(back.into_iter().flatten())
                    .collect();
                assert_eq!(
                    all,
                    (0..n).collect::<Vec<_>>(),
                    "{threads} threads, {n} by {chunk}"
                );
            }
            // A front that stops at its second chunk: it took two, and
            // what the back took lies above them, in order.
            let ends = BothEnds::new(1000, 10);
            let mut front: Vec<std::ops::Range<usize>> = Vec::new();
            let back = ends.run(
                threads,
                |r| {
                    front.push(r);
                    front.len() < 2
                },
                || (),
                |_, r| r,
            );
            assert!(front.len() <= 2, "{threads} threads");
            // (The back may have taken every chunk before the front took
            // one.)
            assert!(
                front.iter().zip([0..10, 10..20]).all(|(a, b)| *a == b),
                "{threads} threads"
            );
            let end = front.last().map_or(0, |r| r.end);
            assert!(
                back.windows(2).all(|w| w[0].end == w[1].start),
                "{threads} threads"
            );
            assert!(back.iter().all(|r| r.start >= end), "{threads} threads");
            if threads == 1 {
                assert_eq!(front, [0..10, 10..20]);
                assert!(back.is_empty());
            }
        }
    }

    /// The list sorted on threads is the list sorted on one, at sizes
    /// below, at and above the threshold, for several thread counts, with
    /// many equal primary keys (made unique by an index, as the
    /// renderer's are).
    #[test]
    fn sorted_on_threads_is_sorted_on_one() {
        let mut x: u64 = 0x2545_F491_4F6C_DD1D;
        let cmp = |a: &(f64, u32), b: &(f64, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        for n in [
            0,
            1,
            PARALLEL_SORT_MIN - 1,
            PARALLEL_SORT_MIN,
            3 * PARALLEL_SORT_MIN + 7,
        ] {
            let v: Vec<(f64, u32)> = (0..n as u32)
                // Few distinct values: many ties on the first key.
                .map(|i| ((crate::xorshift(&mut x) % 1000) as f64 * 0.25 - 100.0, i))
                .collect();
            let mut want = v.clone();
            want.sort_unstable_by(cmp);
            for threads in [1, 2, 3, 7] {
                let mut got = v.clone();
                sort_unique(&mut got, threads, &cmp);
                assert!(got == want, "{n} elements, {threads} threads");
            }
        }
    }
}
