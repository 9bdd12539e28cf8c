//! Boundary accuracy on a scene with known geometry: a box on the ground.
//! Its visible edges and its shadow's edges are known analytically; every
//! plotted point must lie within 0.005 mm of a true edge, and every true
//! boundary must be covered by plotted lines within 0.005 mm.

use halftone::{Camera, Frame, Ground, Model, Point2, Polyhedron, Vec3, View};
use plotter::{boundary, PlotOptions};

const LO: Vec3 = Vec3::new(-1.5, -1.0, 0.0);
const HI: Vec3 = Vec3::new(1.0, 1.2, 1.3);

fn corners() -> Vec<Vec3> {
    (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { LO.x } else { HI.x },
                if i & 2 == 0 { LO.y } else { HI.y },
                if i & 4 == 0 { LO.z } else { HI.z },
            )
        })
        .collect()
}

const FACES: [[u32; 4]; 6] = [
    [0, 1, 3, 2],
    [4, 5, 7, 6],
    [0, 1, 5, 4],
    [2, 3, 7, 6],
    [0, 2, 6, 4],
    [1, 3, 7, 5],
];

fn scene(eye: Vec3, light: Vec3) -> (Model, View) {
    let faces = FACES.iter().map(|f| f.to_vec()).collect();
    let b = Polyhedron::new("box", 0.7, corners(), faces).unwrap();
    let camera = Camera {
        eye,
        target: Vec3::new(0.0, 0.0, 0.5),
        up: Vec3::Z,
        fov_deg: 40.0,
    };
    let model = Model {
        polyhedra: vec![b],
        ground: Some(Ground { k: 0.5 }),
        light: light.normalized().unwrap(),
        camera,
        lines: Vec::new(),
        figures: Vec::new(),
    };
    let view = View::new(&camera, Frame::PLOTTER);
    (model, view)
}

/// Entry of the ray `o + t d` into the box: (t, outward normal).
fn hit_box(o: Vec3, d: Vec3) -> Option<(f64, Vec3)> {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    let mut n = Vec3::ZERO;
    for (k, (lo, hi)) in [(LO.x, HI.x), (LO.y, HI.y), (LO.z, HI.z)]
        .into_iter()
        .enumerate()
    {
        let (oc, dc) = ([o.x, o.y, o.z][k], [d.x, d.y, d.z][k]);
        if dc == 0.0 {
            if oc < lo || oc > hi {
                return None;
            }
            continue;
        }
        let (mut a, mut b) = ((lo - oc) / dc, (hi - oc) / dc);
        let mut normal = [Vec3::X, Vec3::Y, Vec3::Z][k] * -1.0;
        if a > b {
            std::mem::swap(&mut a, &mut b);
            normal = -normal;
        }
        if a > t0 {
            t0 = a;
            n = normal;
        }
        t1 = t1.min(b);
    }
    (t0 <= t1 && t0 > 0.0).then_some((t0, n))
}

/// The true tone at frame point (u, v), by ray casting.
fn true_tone(model: &Model, view: &View, p: Point2, tones: u32) -> u32 {
    let e = view.camera.eye;
    let d = view.ray(p.u, p.v);
    let darkness = if let Some((_, n)) = hit_box(e, d) {
        let c = n.dot(model.light);
        if c <= 0.0 {
            1.0
        } else {
            1.0 - 0.7 * c
        }
    } else if d.z < 0.0 {
        let g = e + d * (-e.z / d.z);
        if hit_box(g + model.light * 1e-9, model.light).is_some() {
            1.0
        } else {
            1.0 - 0.5 * model.light.z
        }
    } else {
        0.0
    };
    boundary::tone(darkness, tones)
}

/// The candidate true edges: the projected edges of the box's front faces
/// and the edges of its shadow (the hull of the ground shadow of its
/// corners).
fn true_edges(model: &Model, view: &View) -> Vec<(Point2, Point2)> {
    let c = corners();
    let p = &model.polyhedra[0];
    let mut out = Vec::new();
    for (f, plane) in p.faces.iter().zip(p.planes()) {
        let first = p.vertices[f.vertices[0] as usize];
        if plane.normal.dot(view.camera.eye - first) <= 0.0 {
            continue;
        }
        for k in 0..f.vertices.len() {
            let a = p.vertices[f.vertices[k] as usize];
            let b = p.vertices[f.vertices[(k + 1) % f.vertices.len()] as usize];
            out.push((view.project(a).unwrap(), view.project(b).unwrap()));
        }
    }
    // Ground shadow: corners pushed along -light to z = 0, hull in 2-D.
    let l = model.light;
    let sh: Vec<Point2> = c
        .iter()
        .map(|q| view.project(*q - l * (q.z / l.z)).unwrap())
        .collect();
    // The horizon of the ground: where the view ray is level.
    let (f, w, h) = (view.frame, view.frame.width, view.frame.height);
    let (z0, z1) = (view.ray(0.0, 0.0).z, view.ray(0.0, f.height).z);
    if z0 != z1 {
        let vh = h * z0 / (z0 - z1);
        if (0.0..=h).contains(&vh) {
            out.push((Point2::new(0.0, vh), Point2::new(w, vh)));
        }
    }
    let hull = hull(sh);
    for k in 0..hull.len() {
        out.push((hull[k], hull[(k + 1) % hull.len()]));
    }
    out
}

fn hull(mut pts: Vec<Point2>) -> Vec<Point2> {
    pts.sort_by(|a, b| a.u.total_cmp(&b.u).then(a.v.total_cmp(&b.v)));
    let cross =
        |o: Point2, a: Point2, b: Point2| (a.u - o.u) * (b.v - o.v) - (a.v - o.v) * (b.u - o.u);
    let mut h: Vec<Point2> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let it: Box<dyn Iterator<Item = &Point2>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in it {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], p) <= 0.0 {
                h.pop();
            }
            h.push(p);
        }
        h.pop();
    }
    h
}

fn seg_dist(p: Point2, a: Point2, b: Point2) -> f64 {
    let (dx, dy) = (b.u - a.u, b.v - a.v);
    let l2 = dx * dx + dy * dy;
    let t = if l2 == 0.0 {
        0.0
    } else {
        (((p.u - a.u) * dx + (p.v - a.v) * dy) / l2).clamp(0.0, 1.0)
    };
    (p.u - a.u - t * dx).hypot(p.v - a.v - t * dy)
}

/// (max distance of a plotted point from the true edges, max distance of a
/// true boundary point from the plot).
pub fn errors(eye: Vec3, light: Vec3) -> (f64, f64) {
    let (model, view) = scene(eye, light);
    let drawing = plotter::plot(&model, &view, &PlotOptions::DEFAULT);
    assert!(!drawing.strokes.is_empty(), "nothing plotted");
    let edges = true_edges(&model, &view);
    let mut plotted = Vec::new();
    let mut worst_plot: f64 = 0.0;
    for s in &drawing.strokes {
        for w in s.points.windows(2) {
            plotted.push((w[0], w[1]));
            let n = ((w[1].u - w[0].u).hypot(w[1].v - w[0].v) / 0.02).ceil() as usize + 1;
            for k in 0..=n {
                let t = k as f64 / n as f64;
                let q = Point2::new(
                    w[0].u + (w[1].u - w[0].u) * t,
                    w[0].v + (w[1].v - w[0].v) * t,
                );
                let d = edges
                    .iter()
                    .map(|&(a, b)| seg_dist(q, a, b))
                    .fold(f64::INFINITY, f64::min);
                if d > 0.005 && std::env::var_os("UMBRA_DEBUG").is_some() {
                    eprintln!("stray {q:?} on {:?} {:?} d {d}", w[0], w[1]);
                }
                worst_plot = worst_plot.max(d);
            }
        }
    }
    // Coverage: sample the true edges away from their ends; where the true
    // tones on the two sides differ, a plotted line must be near.
    let mut worst_cover: f64 = 0.0;
    let ends: Vec<Point2> = edges.iter().flat_map(|&(a, b)| [a, b]).collect();
    for &(a, b) in &edges {
        let len = (b.u - a.u).hypot(b.v - a.v);
        let (nu, nv) = ((a.v - b.v) / len, (b.u - a.u) / len);
        let n = (len / 0.05).ceil() as usize;
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let q = Point2::new(a.u + (b.u - a.u) * t, a.v + (b.v - a.v) * t);
            let inside = q.u > 0.3
                && q.v > 0.3
                && q.u < view.frame.width - 0.3
                && q.v < view.frame.height - 0.3;
            if !inside || ends.iter().any(|e| (e.u - q.u).hypot(e.v - q.v) < 0.3) {
                continue;
            }
            let o = 0.03;
            let l = true_tone(&model, &view, Point2::new(q.u + nu * o, q.v + nv * o), 10);
            let r = true_tone(&model, &view, Point2::new(q.u - nu * o, q.v - nv * o), 10);
            if l == r {
                continue;
            }
            // Skip points where another edge is within the probe distance.
            let near_other = edges
                .iter()
                .filter(|&&(c, d)| (c, d) != (a, b) && seg_dist(q, c, d) < 2.0 * o)
                .count();
            if near_other > 0 {
                continue;
            }
            let d = plotted
                .iter()
                .map(|&(c, d)| seg_dist(q, c, d))
                .fold(f64::INFINITY, f64::min);
            if d > 0.005 && std::env::var_os("UMBRA_DEBUG").is_some() {
                eprintln!("uncovered {q:?} tones {l} {r} edge {a:?} {b:?} d {d}");
            }
            worst_cover = worst_cover.max(d);
        }
    }
    (worst_plot, worst_cover)
}

const VIEWS: [(Vec3, Vec3); 3] = [
    (Vec3::new(7.0, -9.0, 5.0), Vec3::new(-2.0, -3.0, 4.0)),
    (Vec3::new(-6.0, -8.0, 3.0), Vec3::new(3.0, -1.0, 2.0)),
    // Level camera: the box's top and bottom edges are nearly horizontal.
    (Vec3::new(0.3, -10.0, 0.6), Vec3::new(1.0, -2.0, 3.0)),
];

#[test]
fn box_on_the_ground_within_five_microns() {
    for (eye, light) in VIEWS {
        let (p, c) = errors(eye, light);
        assert!(
            p <= 0.005,
            "eye {eye:?}: a plotted point is {p} mm from every true edge"
        );
        assert!(
            c <= 0.005,
            "eye {eye:?}: a true boundary point is {c} mm from the plot"
        );
    }
}
