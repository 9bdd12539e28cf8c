//! The ground shadows' buried edges: those that lie inside the union of
//! the other ground shadows all along.
//!
//! The ground names no caster ([`Light::UNNAMED`](crate::Light::UNNAMED)):
//! where shadows overlap on it, they are one shadow, their union. An edge
//! that lies, with a margin to spare, inside the union of the other ground
//! shadows is never on that union's boundary, nor meets another edge
//! there: it can never bound a region of the picture. The exact sweep
//! leaves such edges out (no vertex events of theirs, no crossings). Under
//! a low sun nearly all are buried: each prism's shadow is longer than the
//! forest is deep, and the sweep followed every such edge across each
//! prism it passes behind (docs/performance.md, "Twenty-first session").
//!
//! The test is conservative: an edge counts as buried only when the
//! stretches of it that lie inside single other shadows, each shrunk by
//! the margin, cover it from end to end. The walk takes, at each point
//! reached, the stretch of the first shadow holding that point whose
//! stretch goes on past it (the last walk's shadow first, then the
//! shadows of the point's cell of the ground's grid, in index order).
//! Any such stretch serves: where the stretches cover the edge, one
//! holding the point reached goes on past it, until the end. (Taking
//! the farthest would save steps, but finding it reads every shadow of
//! the cell, as many as lie over one point: under a low sun, more the
//! bigger the forest.) Whether an edge counts as buried does not depend on
//! the threads or the order of anything else: the shadows are walked in
//! their fixed order, one thread.

use super::project::Edge2;
use super::scan::{EdgeRef, UGrid};
use super::ShadowPoly;

/// The margin, in band tolerances, by which a buried edge lies inside the
/// other ground shadows: wider than a region the sweep keeps, so that a
/// buried edge is never within a region's width of the shadows' union's
/// boundary.
const MARGIN: f64 = 16.0;

/// Most stretches an edge's walk may take before the edge counts as not
/// buried (a guard against a walk that creeps: each step goes on with the
/// first shadow of the point's cell that reaches past it, not the one
/// that reaches farthest). 64 until the twenty-third session: the 40 k
/// grazing forest's plot then left 13 867 of its 319 672 ground-shadow
/// edges unburied, its exact print 6 762 (the printer frame's cells order
/// the shadows otherwise); with 1024 the plot leaves 6 762 too, and took
/// 36.7 s instead of 54.7.
const MAX_STEPS: usize = 1024;

/// Per edge of `edges` (the renderer's: only the ground shadows' can be
/// `true`): whether it lies inside the union of the other ground shadows
/// `shadows` (sorted by `vmin`, as the renderer keeps them) with
/// [`MARGIN`] band tolerances `tol` to spare all along. `grid` holds the
/// shadows ([`UGrid::with_shapes`]).
pub(super) fn buried_edges(
    edges: &[Edge2],
    shadows: &[ShadowPoly],
    grid: &UGrid,
    tol: f64,
) -> Vec<bool> {
    let margin = MARGIN * tol;
    let mut buried = vec![false; edges.len()];
    if shadows.len() < 2 {
        return buried;
    }
    debug_assert!(shadows.windows(2).all(|w| w[0].vmin <= w[1].vmin));
    // Each shadow's orientation: +1 when its inside lies left of its edges
    // (in `u`, `v`), -1 right, 0 when it has no area.
    let sense: Vec<f64> = shadows
        .iter()
        .map(|s| {
            let es = &edges[s.edges[0] as usize..s.edges[1] as usize];
            let a: f64 = es.iter().map(|e| e.u0 * e.v1 - e.u1 * e.v0).sum();
            if a > 0.0 {
                1.0
            } else if a < 0.0 {
                -1.0
            } else {
                0.0
            }
        })
        .collect();
    // The shadow that took the last walk on: tried first (an edge's
    // neighbours on its polygon, and the next polygon's, mostly lie in the
    // same shadows).
    let mut hint = usize::MAX;
    let walk = Walk {
        edges,
        shadows,
        sense: &sense,
        grid,
        margin,
    };
    for (i, s) in shadows.iter().enumerate() {
        for k in s.edges[0]..s.edges[1] {
            buried[k as usize] = walk.covered(&edges[k as usize], i, &mut hint);
        }
    }
    buried
}

/// Whether edge `e` is buried, by `buried` (per edge, as [`buried_edges`]
/// gives it; empty: none is). Not an edge (the frame's sides, the
/// horizon): not buried.
#[inline]
pub(super) fn is_buried(buried: &[bool], e: EdgeRef) -> bool {
    buried.get(e as usize).copied().unwrap_or(false)
}

/// What a walk along an edge reads.
struct Walk<'a> {
    edges: &'a [Edge2],
    shadows: &'a [ShadowPoly],
    sense: &'a [f64],
    grid: &'a UGrid,
    margin: f64,
}

impl Walk<'_> {
    /// Whether the segment of `e` (an edge of shadow `own`) is covered from
    /// end to end by the stretches of it inside other shadows. `hint`: a
    /// shadow to try first at each point, updated to the one that took the
    /// walk on.
    fn covered(&self, e: &Edge2, own: usize, hint: &mut usize) -> bool {
        let (a, b) = ((e.u0, e.v0), (e.u1, e.v1));
        let mut t = 0.0;
        for _ in 0..MAX_STEPS {
            let p = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            let mut reach = t;
            let mut best = *hint;
            if *hint < self.shadows.len() && *hint != own {
                reach = reach.max(self.reach(*hint, p, t, b).unwrap_or(t));
            }
            if reach <= t {
                for &k in self.grid.cell(p.0, p.1) {
                    let k = k as usize;
                    // In increasing index, so by `vmin`: none from the
                    // first that begins below `p` holds it.
                    if self.shadows[k].vmin + self.margin > p.1 {
                        break;
                    }
                    if k == own || k == *hint {
                        continue;
                    }
                    if let Some(hi) = self.reach(k, p, t, b) {
                        if hi > reach {
                            reach = hi;
                            best = k;
                            break;
                        }
                    }
                }
            }
            *hint = best;
            if reach >= 1.0 {
                return true;
            }
            if reach <= t {
                return false;
            }
            t = reach;
        }
        false
    }

    /// With `p` (at `t` on the segment to `b`) inside shadow `k` by the
    /// margin: the last `t` up to 1 to which the segment stays so.
    #[inline]
    fn reach(&self, k: usize, p: (f64, f64), t: f64, b: (f64, f64)) -> Option<f64> {
        let s = &self.shadows[k];
        let m = self.margin;
        if self.sense[k] == 0.0
            || p.0 < s.umin + m
            || p.0 > s.umax - m
            || p.1 < s.vmin + m
            || p.1 > s.vmax - m
        {
            return None;
        }
        let es = &self.edges[s.edges[0] as usize..s.edges[1] as usize];
        reach_from(es, self.sense[k], p, t, b, m)
    }
}

/// The signed distance of `p` inside the line of edge `e` of a polygon
/// of `sense` (+1: inside left of its edges in `u`, `v`; -1: right), from
/// the edge's normalised line.
#[inline]
fn inside(e: &Edge2, sense: f64, p: (f64, f64)) -> f64 {
    let l = e.line;
    // The line's normal against the edge's left normal `(-dv, du)`.
    let left = l.b * (e.u1 - e.u0) - l.a * (e.v1 - e.v0);
    let s = if left >= 0.0 { sense } else { -sense };
    s * (l.a * p.0 + l.b * p.1 + l.c)
}

/// With `p` (at `t` on the segment to `b`) inside the convex polygon
/// `es` by at least `margin`: the last `t` up to 1 to which the segment
/// stays so; `None` when `p` is not.
fn reach_from(
    es: &[Edge2],
    sense: f64,
    p: (f64, f64),
    t: f64,
    b: (f64, f64),
    margin: f64,
) -> Option<f64> {
    let mut hi = 1.0f64;
    for e in es {
        let f0 = inside(e, sense, p) - margin;
        if f0.is_nan() || f0 < 0.0 {
            return None;
        }
        let f1 = inside(e, sense, b) - margin;
        if f1 < 0.0 {
            hi = hi.min(t + (1.0 - t) * (f0 / (f0 - f1)));
        }
    }
    Some(hi)
}

#[cfg(test)]
mod tests {
    use super::{buried_edges, reach_from};
    use crate::render::project::{line_through, Edge2};
    use crate::render::scan::Scan;
    use crate::render::{Renderer, BAND_TOLERANCE};
    use crate::{Frame, Vec3, View};
    use std::path::Path;

    /// A forest of thin prisms (the scale family's, 12 x 12) under the
    /// light `light`.
    fn forest(light: &str) -> crate::Model {
        let text = format!(
            "camera {{ eye 5.8 -2.5 3.2  look_at 1.8 1.8 0  fov 40 }}\n\
             light {{ direction {light} }}\n\
             ground {{ k 0.5 }}\n\
             grid {{ count 12 12  step 0.3 0 0  step 0 0.3 0  \
             prism {{ sides 6 radius 0.05 height 3 }} }}\n"
        );
        let scene = crate::parse_str(&text, Path::new("<test>")).unwrap();
        crate::resolve(
            &scene,
            &crate::ResolveOptions {
                frame: Frame::PLOTTER,
                tones: 20,
            },
        )
        .unwrap()
    }

    /// Every edge marked buried lies, at 33 points along it, in the shadow
    /// of a polyhedron other than its own shadow's caster, by the ray
    /// caster's test (towards the light from the ground point it shows);
    /// under the grazing sun most edges are buried, under a high one whose
    /// short shadows lie apart none is.
    #[test]
    fn buried_edges_lie_in_other_shadows() {
        let mut fractions = Vec::new();
        for light in ["-2 -3 0.3", "-0.1 -0.2 4"] {
            let model = forest(light);
            let view = View::new(&model.camera, Frame::PLOTTER);
            let r = Renderer::new(&model, &view);
            let scan = Scan::new(&r, 16, true);
            let grid = scan.ground_grid.as_ref().unwrap();
            let f = Frame::PLOTTER;
            let tol = BAND_TOLERANCE * f.width.max(f.height);
            let buried = buried_edges(&r.edges, &r.ground_shadows, grid, tol);
            let (mut all, mut hidden) = (0, 0);
            for s in &r.ground_shadows {
                for k in s.edges[0]..s.edges[1] {
                    all += 1;
                    if !buried[k as usize] {
                        continue;
                    }
                    hidden += 1;
                    let e = &r.edges[k as usize];
                    for i in 0..=32 {
                        let t = i as f64 / 32.0;
                        let (u, v) = (e.u0 + (e.u1 - e.u0) * t, e.v0 + (e.v1 - e.v0) * t);
                        let (eye, d) = (model.camera.eye, view.ray(u, v));
                        let x = eye + d * (-eye.z / d.z);
                        let c = crate::raycast::caster(
                            &model,
                            Vec3::new(x.x, x.y, 0.0),
                            Some(s.caster as usize),
                        );
                        assert!(c.is_some(), "light {light}: edge {k} at t = {t} is lit");
                    }
                }
            }
            assert_eq!(
                buried.iter().filter(|&&b| b).count(),
                hidden,
                "only ground shadows' edges are buried"
            );
            fractions.push(hidden as f64 / all as f64);
        }
        // (The forest's outer rows' shadows are not buried: 68 % here,
        // 93 % of a 63 x 63 forest's.)
        assert!(fractions[0] > 0.6, "{fractions:?}");
        assert_eq!(fractions[1], 0.0, "short shadows, apart");
    }

    /// The square `[0, 2] x [0, 2]`, counter-clockwise in (u, v).
    fn square() -> Vec<Edge2> {
        let p = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)];
        (0..4)
            .map(|i| {
                let (a, b) = (p[i], p[(i + 1) % 4]);
                Edge2 {
                    u0: a.0,
                    v0: a.1,
                    u1: b.0,
                    v1: b.1,
                    line: line_through(a.0, a.1, b.0, b.1).unwrap(),
                }
            })
            .collect()
    }

    #[test]
    fn a_segment_inside_a_square_reaches_its_side() {
        let sq = square();
        // From (0.5, 1) towards (3, 1): inside up to u = 2, t = 0.6.
        let hi = reach_from(&sq, 1.0, (0.5, 1.0), 0.0, (3.0, 1.0), 0.0).unwrap();
        assert!((hi - 0.6).abs() < 1e-12, "{hi}");
        // Shrunk by the margin: up to u = 1.5, t = 0.4.
        let hi = reach_from(&sq, 1.0, (0.5, 1.0), 0.0, (3.0, 1.0), 0.5).unwrap();
        assert!((hi - 0.4).abs() < 1e-12, "{hi}");
        // Half-way along a segment: t measured on the whole segment.
        let hi = reach_from(&sq, 1.0, (1.0, 1.0), 0.5, (3.0, 1.0), 0.0).unwrap();
        assert!((hi - 0.75).abs() < 1e-12, "{hi}");
        // Wholly inside: up to the end.
        assert_eq!(
            reach_from(&sq, 1.0, (0.5, 1.0), 0.0, (1.5, 1.0), 0.1),
            Some(1.0)
        );
        // The wrong sense: outside.
        assert!(reach_from(&sq, -1.0, (0.5, 1.0), 0.0, (3.0, 1.0), 0.0).is_none());
        // On a side: not inside by any margin.
        assert!(reach_from(&sq, 1.0, (1.0, 0.0), 0.0, (2.0, 0.0), 1e-9).is_none());
    }
}
