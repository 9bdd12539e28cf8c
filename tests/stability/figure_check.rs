//! The figures on faces of a plot against the independent ray caster
//! (`halftone::raycast`), read from the plot's SVG (coordinates to 1 µm),
//! shared by the plotter's tests:
//!
//! - every figure point that a ray sees (its face is the first surface the
//!   ray from the eye meets) is drawn: within [`REACH`] of a path of the
//!   SVG's figures layer;
//! - no drawn figure point is hidden: every point of the figures layer lies
//!   on a projected figure segment (within [`ON_LINE`]), and the point of
//!   that figure it stands for (the nearest point of the projected
//!   segment, taken back to the face's plane along its ray) is not hidden: the ray from the eye to it enters no solid
//!   before it (the solids shrunk by 1e-9 of their size, so that touching
//!   is not entering) — at the drawn point, or at a point of the line
//!   within [`REACH`] of it (the ends of a visible piece are on an
//!   occluding edge, and the SVG rounds to 1 µm). A figure on a face seen
//!   edge-on is seen along the face's edge, where a ray cast at a frame
//!   point would have to hit a sliver thinner than its rounding.

use halftone::{raycast, Frame, Model, Plane, Point2, Surface, Vec3, View};
use plotter::{svg, LineKind, PlotOptions};

/// How near a seen figure point a drawn line must be, and how near a drawn
/// point a seen one, mm (the acceptance's 0.01 mm).
pub const REACH: f64 = 0.01;
/// How near its figure segment a drawn point must be, mm: the SVG's 1 µm
/// rounding, twice over.
pub const ON_LINE: f64 = 0.002;
/// Sample spacing along figures and drawn lines, mm.
const STEP: f64 = 0.02;

/// What the check saw.
#[derive(Clone, Copy, Debug, Default)]
pub struct FigureAgreement {
    /// Figure sample points the ray caster sees, all drawn.
    pub seen: usize,
    /// Figure sample points in the frame it does not see.
    pub unseen: usize,
    /// The largest distance from a seen point to the drawn lines, mm.
    pub max_gap: f64,
    /// The same to the plot's own strokes, before the SVG rounds them.
    pub max_gap_exact: f64,
    /// Drawn sample points, none hidden.
    pub drawn: usize,
    /// Of those, how many are not hidden only near the point (within
    /// REACH), not at it.
    pub near: usize,
}

/// Whether the point `q` is hidden from `eye`: the segment between them
/// enters a solid (each shrunk by 1e-9 of its size) before `q`, or passes
/// below the ground with the eye above it.
fn hidden(model: &Model, eye: Vec3, q: Vec3) -> bool {
    let d = q - eye;
    for p in &model.polyhedra {
        let shrink = 1e-9 * (p.max - p.min).max_abs();
        let (mut t_in, mut t_out) = (0.0f64, 1.0f64 - 1e-9);
        let mut inside = true;
        for f in p.planes() {
            let n = f.normal;
            // n . (eye + t d) <= offset - shrink
            let (a, c) = (n.dot(d), f.offset - shrink - n.dot(eye));
            if a == 0.0 {
                if c < 0.0 {
                    inside = false;
                    break;
                }
            } else if a > 0.0 {
                t_out = t_out.min(c / a);
            } else {
                t_in = t_in.max(c / a);
            }
            if t_in >= t_out {
                inside = false;
                break;
            }
        }
        if inside && t_in < t_out {
            return true;
        }
    }
    model.ground.is_some() && eye.z > 0.0 && q.z < -1e-9 * eye.z.abs().max(1.0)
}

/// Where the ray through frame point `q` meets `plane`, if in front.
fn on_plane(view: &View, q: Point2, plane: &Plane) -> Option<Vec3> {
    let d = view.ray(q.u, q.v);
    let e = view.camera.eye;
    let a = plane.normal.dot(d);
    if a == 0.0 {
        return None;
    }
    let t = (plane.offset - plane.normal.dot(e)) / a;
    (t > 0.0).then(|| e + d * t)
}

/// The paths of the SVG's figures layer.
pub fn svg_figures(svg: &str) -> Vec<Vec<Point2>> {
    let Some(layer) = svg.split(r#"id="figures""#).nth(1) else {
        return Vec::new();
    };
    let layer = layer.split("</g>").next().unwrap_or("");
    layer
        .split("<path d=\"")
        .skip(1)
        .map(|p| {
            let d = p.split('"').next().unwrap_or("");
            let nums: Vec<f64> = d
                .split([' ', 'M', 'L'])
                .filter(|s| !s.is_empty())
                .map(|s| s.parse().expect("a number in a path"))
                .collect();
            nums.chunks(2).map(|c| Point2::new(c[0], c[1])).collect()
        })
        .collect()
}

/// The point of the segment `a b` nearest `p`.
fn nearest(p: Point2, a: Point2, b: Point2) -> Point2 {
    let (du, dv) = (b.u - a.u, b.v - a.v);
    let l2 = du * du + dv * dv;
    let t = if l2 > 0.0 {
        (((p.u - a.u) * du + (p.v - a.v) * dv) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    Point2::new(a.u + t * du, a.v + t * dv)
}

fn dist_to_segment(p: Point2, a: Point2, b: Point2) -> f64 {
    let n = nearest(p, a, b);
    (p.u - n.u).hypot(p.v - n.v)
}

/// Segments in a uniform grid of cells, each segment in every cell its
/// box (grown by `reach`) meets.
struct Grid {
    cell: f64,
    cells: std::collections::HashMap<(i64, i64), Vec<usize>>,
}

impl Grid {
    fn new(segments: &[(Point2, Point2)], cell: f64, reach: f64) -> Grid {
        let mut cells: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
        let key = |x: f64| (x / cell).floor() as i64;
        for (i, &(a, b)) in segments.iter().enumerate() {
            let (u0, u1) = (a.u.min(b.u) - reach, a.u.max(b.u) + reach);
            let (v0, v1) = (a.v.min(b.v) - reach, a.v.max(b.v) + reach);
            for cu in key(u0)..=key(u1) {
                for cv in key(v0)..=key(v1) {
                    cells.entry((cu, cv)).or_default().push(i);
                }
            }
        }
        Grid { cell, cells }
    }

    fn near(&self, p: Point2) -> &[usize] {
        let key = |x: f64| (x / self.cell).floor() as i64;
        self.cells
            .get(&(key(p.u), key(p.v)))
            .map_or(&[], |v| v.as_slice())
    }
}

/// The segment `a b` cut in front of the eye and projected (the figures'
/// own rule: depth at least 1e-6 of the farther end's distance).
fn project(view: &View, a: Vec3, b: Vec3) -> Option<(Point2, Point2)> {
    let eye = view.camera.eye;
    let near = 1e-6 * (a - eye).length().max((b - eye).length());
    let (da, db) = (view.depth(a), view.depth(b));
    if da < near && db < near {
        return None;
    }
    let (mut a, mut b) = (a, b);
    if da < near {
        a = a.lerp(b, (near - da) / (db - da));
    } else if db < near {
        b = b.lerp(a, (near - db) / (da - db));
    }
    Some((view.project(a)?, view.project(b)?))
}

/// Checks the figures of `model`'s plot on `frame` (see the module docs).
pub fn check_figures(model: &Model, frame: Frame, what: &str) -> FigureAgreement {
    let view = View::new(&model.camera, frame);
    let drawing = plotter::plot(model, &view, &PlotOptions::DEFAULT);
    let text = String::from_utf8(svg::to_bytes(&drawing)).expect("SVG is UTF-8");
    let paths = svg_figures(&text);
    let strokes = drawing
        .strokes
        .iter()
        .filter(|s| s.kind == LineKind::Figure)
        .count();
    assert_eq!(
        paths.len(),
        strokes,
        "{what}: the figures layer has every figure stroke"
    );
    let drawn: Vec<(Point2, Point2)> = paths
        .iter()
        .flat_map(|p| p.windows(2).map(|w| (w[0], w[1])))
        .collect();
    let drawn_grid = Grid::new(&drawn, 0.5, REACH);
    let exact: Vec<(Point2, Point2)> = drawing
        .strokes
        .iter()
        .filter(|s| s.kind == LineKind::Figure)
        .flat_map(|s| s.points.windows(2).map(|w| (w[0], w[1])))
        .collect();
    let exact_grid = Grid::new(&exact, 0.5, REACH);
    let gap_to = |grid: &Grid, segs: &[(Point2, Point2)], p: Point2| {
        grid.near(p)
            .iter()
            .map(|&k| dist_to_segment(p, segs[k].0, segs[k].1))
            .fold(f64::INFINITY, f64::min)
    };
    let mut out = FigureAgreement::default();
    let (w, h) = (frame.width, frame.height);
    let inside = |p: Point2| p.u > 0.0 && p.u < w && p.v > 0.0 && p.v < h;
    // 1. Every figure point the ray caster sees is drawn.
    let mut figure_segments: Vec<(Point2, Point2, Surface, Plane)> = Vec::new();
    for f in &model.figures {
        let plane = model.polyhedra[f.polyhedron as usize].plane(f.face as usize);
        let surface = Surface::Face {
            polyhedron: f.polyhedron,
            face: f.face,
        };
        for [a, b] in f.segments() {
            let Some((pa, pb)) = project(&view, a, b) else {
                continue;
            };
            figure_segments.push((pa, pb, surface, plane));
            let len = (pb.u - pa.u).hypot(pb.v - pa.v);
            let n = ((len / STEP).ceil() as usize).clamp(8, 20_000);
            for i in 0..=n {
                let x = a.lerp(b, i as f64 / n as f64);
                let Some(p) = view.project(x) else { continue };
                if !inside(p) || view.depth(x) <= 0.0 {
                    continue;
                }
                if raycast::sample(model, &view, p.u, p.v).surface != surface {
                    out.unseen += 1;
                    continue;
                }
                out.seen += 1;
                let gap = gap_to(&drawn_grid, &drawn, p);
                out.max_gap_exact = out.max_gap_exact.max(gap_to(&exact_grid, &exact, p));
                assert!(
                    gap <= REACH,
                    "{what}: figure point {p:?} ({x:?}) is seen on {surface:?} but the nearest drawn figure line is {gap} mm away"
                );
                out.max_gap = out.max_gap.max(gap);
            }
        }
    }
    // 2. No drawn figure point is hidden.
    let figure_grid = Grid::new(
        &figure_segments
            .iter()
            .map(|&(a, b, _, _)| (a, b))
            .collect::<Vec<_>>(),
        1.0,
        ON_LINE,
    );
    for &(a, b) in &drawn {
        let len = (b.u - a.u).hypot(b.v - a.v);
        let (du, dv) = ((b.u - a.u) / len, (b.v - a.v) / len);
        let n = ((len / STEP).ceil() as usize).max(2);
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let q = Point2::new(a.u + (b.u - a.u) * t, a.v + (b.v - a.v) * t);
            let on: Vec<usize> = figure_grid
                .near(q)
                .iter()
                .copied()
                .filter(|&k| {
                    let (s0, s1, _, _) = figure_segments[k];
                    dist_to_segment(q, s0, s1) <= ON_LINE
                })
                .collect();
            assert!(
                !on.is_empty(),
                "{what}: drawn figure point {q:?} is on no figure"
            );
            out.drawn += 1;
            let eye = view.camera.eye;
            let shown = |p: Point2| {
                on.iter().any(|&k| {
                    let (s0, s1, _, plane) = &figure_segments[k];
                    on_plane(&view, nearest(p, *s0, *s1), plane)
                        .is_some_and(|x| !hidden(model, eye, x))
                })
            };
            if shown(q) {
                continue;
            }
            // Along the line within REACH.
            let probes = [0.0005, 0.001, 0.002, 0.005, REACH];
            let found = probes.iter().any(|&s| {
                [(du, dv), (-du, -dv)]
                    .iter()
                    .any(|&(x, y)| shown(Point2::new(q.u + x * s, q.v + y * s)))
            });
            assert!(
                found,
                "{what}: drawn figure point {q:?} (segment {a:?} {b:?}) is hidden, and so is the line within {REACH} mm of it (the ray caster sees {:?} there)",
                raycast::sample(model, &view, q.u, q.v).surface
            );
            out.near += 1;
        }
    }
    out
}
