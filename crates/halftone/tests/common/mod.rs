//! Test helpers shared by the integration tests and the benches: scene
//! builders (boxes, tetrahedra, prisms, pyramids, random scenes of
//! non-interpenetrating polyhedra), the spans invariants check and the
//! oracle agreement check.

#![allow(dead_code)]

use halftone::raycast;
use halftone::{Camera, Figure, Ground, Model, Polyhedron, Spans, Vec3, View};

// The span checks and the seeded generator are those of the stability
// suite (shared with the fuzz targets), so that all three hold the renderer
// to the same guarantees.
#[path = "../../../../tests/stability/check.rs"]
pub mod check;
use check::boundary_distance;
pub use check::{compact, Rng};

/// `m` with its light `elevation` degrees above the horizon, same
/// azimuth (a low sun: long shadows, each face shaded by many casters).
pub fn low_sun(m: &Model, elevation: f64) -> Model {
    let l = m.light;
    let h = l.x.hypot(l.y);
    let (x, y) = if h > 0.0 {
        (l.x / h, l.y / h)
    } else {
        (1.0, 0.0)
    };
    let e = elevation.to_radians();
    let mut g = m.clone();
    g.light = Vec3::new(x * e.cos(), y * e.cos(), e.sin());
    g
}

/// An axis-aligned box.
pub fn cuboid(name: &str, min: Vec3, max: Vec3) -> Polyhedron {
    let v = |x: bool, y: bool, z: bool| {
        Vec3::new(
            if x { max.x } else { min.x },
            if y { max.y } else { min.y },
            if z { max.z } else { min.z },
        )
    };
    Polyhedron::new(
        name,
        0.5,
        vec![
            v(false, false, false),
            v(true, false, false),
            v(true, true, false),
            v(false, true, false),
            v(false, false, true),
            v(true, false, true),
            v(true, true, true),
            v(false, true, true),
        ],
        box_faces(),
    )
    .expect("valid box")
}

fn box_faces() -> Vec<Vec<u32>> {
    vec![
        vec![0, 3, 2, 1],
        vec![4, 5, 6, 7],
        vec![0, 1, 5, 4],
        vec![1, 2, 6, 5],
        vec![2, 3, 7, 6],
        vec![3, 0, 4, 7],
    ]
}

/// A rotation matrix (rows) from a random axis and angle.
pub fn rotation(axis: Vec3, angle: f64) -> [Vec3; 3] {
    let (s, c) = angle.sin_cos();
    let Vec3 { x, y, z } = axis;
    let t = 1.0 - c;
    [
        Vec3::new(t * x * x + c, t * x * y - s * z, t * x * z + s * y),
        Vec3::new(t * x * y + s * z, t * y * y + c, t * y * z - s * x),
        Vec3::new(t * x * z - s * y, t * y * z + s * x, t * z * z + c),
    ]
}

fn apply(r: &[Vec3; 3], p: Vec3) -> Vec3 {
    Vec3::new(r[0].dot(p), r[1].dot(p), r[2].dot(p))
}

/// A random convex shape inside the ball of radius `radius` about the
/// origin: a rotated box, a tetrahedron, a prism or a pyramid over a random
/// convex polygon.
pub fn random_shape(rng: &mut Rng, name: &str, radius: f64) -> Polyhedron {
    let k = rng.range(0.2, 1.0);
    let rot = rotation(rng.unit(), rng.range(0.0, std::f64::consts::TAU));
    let (verts, faces): (Vec<Vec3>, Vec<Vec<u32>>) = match rng.below(4) {
        0 => {
            let h = Vec3::new(
                rng.range(0.2, 0.57),
                rng.range(0.2, 0.57),
                rng.range(0.2, 0.57),
            ) * radius;
            let v = |x: f64, y: f64, z: f64| Vec3::new(x * h.x, y * h.y, z * h.z);
            (
                vec![
                    v(-1.0, -1.0, -1.0),
                    v(1.0, -1.0, -1.0),
                    v(1.0, 1.0, -1.0),
                    v(-1.0, 1.0, -1.0),
                    v(-1.0, -1.0, 1.0),
                    v(1.0, -1.0, 1.0),
                    v(1.0, 1.0, 1.0),
                    v(-1.0, 1.0, 1.0),
                ],
                box_faces(),
            )
        }
        1 => loop {
            let p: Vec<Vec3> = (0..4)
                .map(|_| rng.unit() * (radius * rng.range(0.5, 1.0)))
                .collect();
            let vol = (p[1] - p[0]).cross(p[2] - p[0]).dot(p[3] - p[0]).abs();
            if vol > 0.05 * radius.powi(3) {
                break (
                    p,
                    vec![vec![0, 1, 2], vec![0, 1, 3], vec![1, 2, 3], vec![0, 2, 3]],
                );
            }
        },
        kind => {
            // A convex polygon: points on an ellipse at sorted random angles.
            let n = 3 + rng.below(5);
            // Evenly spaced with jitter: sorted and distinct.
            let phase = rng.range(0.0, 1.0);
            let ang: Vec<f64> = (0..n)
                .map(|i| {
                    (i as f64 + phase + rng.range(-0.3, 0.3)) * std::f64::consts::TAU / n as f64
                })
                .collect();
            let (rx, ry) = (radius * rng.range(0.4, 0.7), radius * rng.range(0.4, 0.7));
            let hz = radius * rng.range(0.2, 0.6);
            let base: Vec<Vec3> = ang
                .iter()
                .map(|a| Vec3::new(rx * a.cos(), ry * a.sin(), -hz))
                .collect();
            let n = base.len() as u32;
            let mut verts = base.clone();
            let mut faces = vec![(0..n).collect::<Vec<u32>>()];
            if kind == 2 {
                verts.extend(base.iter().map(|b| Vec3::new(b.x, b.y, hz)));
                faces.push((n..2 * n).collect());
                for i in 0..n {
                    let j = (i + 1) % n;
                    faces.push(vec![i, j, j + n, i + n]);
                }
            } else {
                verts.push(Vec3::new(
                    rx * rng.range(-0.3, 0.3),
                    ry * rng.range(-0.3, 0.3),
                    hz,
                ));
                for i in 0..n {
                    faces.push(vec![i, (i + 1) % n, n]);
                }
            }
            (verts, faces)
        }
    };
    let verts = verts.into_iter().map(|p| apply(&rot, p)).collect();
    Polyhedron::new(name, k, verts, faces).expect("valid random shape")
}

/// Moves a polyhedron by `d`.
pub fn translated(p: &Polyhedron, d: Vec3) -> Polyhedron {
    let faces = p.faces.iter().map(|f| f.vertices.to_vec()).collect();
    Polyhedron::new(
        &p.name,
        p.k,
        p.vertices.iter().map(|&v| v + d).collect(),
        faces,
    )
    .expect("valid")
}

/// A random scene: a grid of cells, each holding a random shape, a stack
/// of two touching boxes or a pair of boxes touching side by side, or
/// nothing; ground on or off; light above the horizon; a camera outside
/// everything.
pub fn random_scene(seed: u64) -> Model {
    let mut rng = Rng(seed);
    let ground = rng.f() < 0.7;
    let (nx, ny) = (1 + rng.below(3), 1 + rng.below(3));
    let cell = 2.0;
    let mut polyhedra = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            let c = Vec3::new(
                i as f64 * cell,
                j as f64 * cell,
                if ground { 0.0 } else { rng.range(-1.0, 1.0) },
            );
            let name = format!("p{i}_{j}");
            match rng.below(10) {
                0 => {}
                1 => {
                    // Stacked: a box on a box, sharing the plane z = h.
                    let h = rng.range(0.2, 0.8);
                    let b = Vec3::new(c.x - 0.6, c.y - 0.5, c.z.max(0.0));
                    polyhedra.push(cuboid(
                        &format!("{name}a"),
                        b,
                        Vec3::new(c.x + 0.6, c.y + 0.5, b.z + h),
                    ));
                    polyhedra.push(cuboid(
                        &format!("{name}b"),
                        Vec3::new(c.x - 0.3, c.y - 0.4, b.z + h),
                        Vec3::new(c.x + 0.2, c.y + 0.3, b.z + h + rng.range(0.2, 0.7)),
                    ));
                }
                2 => {
                    // Touching side by side along the plane x = c.x.
                    let z0 = c.z.max(0.0);
                    polyhedra.push(cuboid(
                        &format!("{name}a"),
                        Vec3::new(c.x - 0.7, c.y - 0.4, z0),
                        Vec3::new(c.x, c.y + 0.5, z0 + rng.range(0.3, 0.9)),
                    ));
                    polyhedra.push(cuboid(
                        &format!("{name}b"),
                        Vec3::new(c.x, c.y - 0.6, z0),
                        Vec3::new(c.x + 0.5, c.y + 0.2, z0 + rng.range(0.3, 0.9)),
                    ));
                }
                _ => {
                    let radius = rng.range(0.5, 0.95);
                    let s = random_shape(&mut rng, &name, radius);
                    let mut d = c;
                    if ground {
                        // On the ground, or floating above it.
                        d.z = -s.min.z
                            + if rng.f() < 0.5 {
                                0.0
                            } else {
                                rng.range(0.0, 0.8)
                            };
                    }
                    let s = translated(&s, d);
                    polyhedra.push(if ground { clamp_to_ground(s) } else { s });
                }
            }
        }
    }
    if polyhedra.is_empty() {
        polyhedra.push(cuboid(
            "lone",
            Vec3::new(-0.5, -0.5, 0.0),
            Vec3::new(0.5, 0.5, 1.0),
        ));
    }
    let (mut lo, mut hi) = (polyhedra[0].min, polyhedra[0].max);
    for p in &polyhedra {
        lo = lo.min(p.min);
        hi = hi.max(p.max);
    }
    let centre = (lo + hi) * 0.5;
    let radius = (hi - lo).length() * 0.5;
    let eye = loop {
        let mut dir = rng.unit();
        if ground {
            dir.z = dir.z.abs().max(0.15);
        }
        let e = centre + dir.normalized().unwrap() * radius * rng.range(1.3, 4.0);
        if !ground || e.z > 0.05 {
            break e;
        }
    };
    let target = centre + rng.unit() * radius * 0.3;
    let up = if rng.f() < 0.7 {
        Vec3::Z
    } else {
        (Vec3::Z + rng.unit() * 0.5).normalized().unwrap()
    };
    let fov_deg = rng.range(30.0, 80.0);
    let light = loop {
        let l = rng.unit();
        if l.z > 0.05 {
            break l;
        }
    };
    Model {
        polyhedra,
        ground: ground.then_some(Ground {
            k: rng.range(0.2, 1.0),
        }),
        light,
        camera: Camera {
            eye,
            target,
            up,
            fov_deg,
        },
        lines: Vec::new(),
        figures: Vec::new(),
    }
}

/// A polyhedron whose lowest vertex may have rounded below z = 0 is
/// snapped to z >= 0 (the vertex at the bottom is exactly on the ground).
fn clamp_to_ground(p: Polyhedron) -> Polyhedron {
    if p.min.z >= 0.0 {
        return p;
    }
    translated(&p, Vec3::new(0.0, 0.0, -p.min.z))
}

/// A scene of boxes in a `n` x `n` grid on the ground, separated.
pub fn box_grid(count: usize) -> Model {
    let n = (count as f64).sqrt().ceil() as usize;
    let mut polyhedra = Vec::with_capacity(count);
    let mut rng = Rng(7);
    'outer: for i in 0..n {
        for j in 0..n {
            if polyhedra.len() == count {
                break 'outer;
            }
            let (x, y) = (i as f64 * 2.0, j as f64 * 2.0);
            let h = rng.range(0.3, 1.8);
            polyhedra.push(cuboid(
                &format!("b{i}_{j}"),
                Vec3::new(x, y, 0.0),
                Vec3::new(x + 1.0, y + 1.2, h),
            ));
        }
    }
    let extent = n as f64 * 2.0;
    let centre = Vec3::new(extent / 2.0, extent / 2.0, 0.0);
    Model {
        polyhedra,
        ground: Some(Ground { k: 0.6 }),
        light: Vec3::new(-0.4, -0.5, 0.75).normalized().unwrap(),
        camera: Camera {
            eye: centre + Vec3::new(extent * 0.9, -extent * 1.1, extent * 0.8),
            target: centre,
            up: Vec3::Z,
            fov_deg: 50.0,
        },
        lines: Vec::new(),
        figures: Vec::new(),
    }
}

/// Checks the guarantees of [`Spans`] for a render of `lines` scanlines
/// (see `tests/stability/check.rs`): partition of [0, width], order,
/// x0 < x1, shared endpoints, finiteness, darkness in [0, 1], adjacent
/// spans merged.
pub fn check_spans(spans: &Spans, lines: usize) {
    assert_eq!(spans.len(), lines);
    if let Err(e) = check::check_spans(spans, &spans.lines) {
        panic!("{e}");
    }
}

/// Counts of an agreement check.
#[derive(Clone, Copy, Debug, Default)]
pub struct Agreement {
    pub checked: usize,
    pub skipped: usize,
}

/// Compares every sample point with the oracle: the `columns` cell centres
/// of every line plus `extra` random points per line. Points within `tol`
/// (frame units) of a span boundary are skipped and counted.
#[allow(clippy::too_many_arguments)]
pub fn agree(
    model: &Model,
    view: &View,
    spans: &Spans,
    columns: usize,
    extra: usize,
    rng: &mut Rng,
    tol: f64,
    what: &str,
) -> Agreement {
    let mut a = Agreement::default();
    let w = spans.width;
    for i in 0..spans.len() {
        let (v, s) = spans.line(i);
        let us: Vec<f64> = (0..columns)
            .map(|c| (c as f64 + 0.5) * w / columns as f64)
            .chain((0..extra).map(|_| rng.f() * w))
            .collect();
        for u in us {
            let k = s.partition_point(|sp| sp.x1 <= u).min(s.len() - 1);
            let sp = &s[k];
            if boundary_distance(s, k, u, v, w) < tol {
                a.skipped += 1;
                continue;
            }
            let o = raycast::sample(model, view, u, v);
            let ok = o.surface == sp.surface
                && o.light == sp.light
                && (o.darkness - sp.darkness).abs() <= 1e-9;
            assert!(
                ok,
                "{what}: disagreement at line {i} (v = {v}), u = {u}:\n  oracle {o:?}\n  span   {sp:?}\n  line:\n{}",
                compact(s)
            );
            a.checked += 1;
        }
    }
    a
}

/// A parallelepiped: the box on the axis from `s` to `e` with half-widths
/// along `n1` and `n2` (any three independent directions).
pub fn parallelepiped(name: &str, s: Vec3, e: Vec3, n1: Vec3, n2: Vec3) -> Polyhedron {
    let v = |a: bool, b: bool, c: bool| {
        (if a { e } else { s })
            + n1 * (if b { 1.0 } else { -1.0 })
            + n2 * (if c { 1.0 } else { -1.0 })
    };
    Polyhedron::new(
        name,
        0.6,
        vec![
            v(false, false, false),
            v(true, false, false),
            v(true, true, false),
            v(false, true, false),
            v(false, false, true),
            v(true, false, true),
            v(true, true, true),
            v(false, true, true),
        ],
        box_faces(),
    )
    .expect("valid parallelepiped")
}

/// A model scaled by `s` about the origin (polyhedra, camera, lines).
pub fn scaled(m: &Model, s: f64) -> Model {
    check::mapped(m, |v| v * s, |d| d)
}

/// A model with these polyhedra, camera and light, on the ground or not.
pub fn model(
    polyhedra: Vec<Polyhedron>,
    eye: Vec3,
    target: Vec3,
    light: Vec3,
    ground: bool,
) -> Model {
    Model {
        polyhedra,
        ground: ground.then_some(Ground { k: 0.7 }),
        light: light.normalized().expect("light"),
        camera: Camera {
            eye,
            target,
            up: Vec3::Z,
            fov_deg: 45.0,
        },
        lines: Vec::new(),
        figures: Vec::new(),
    }
}

/// Adds random figures to `model`: on some faces of every polyhedron
/// (front or back, lit or not), polylines and polygons through random
/// points inside the face, and segments along the face's own edges (the
/// hardest case: on the boundary with the next face).
pub fn random_figures(model: &mut Model, seed: u64) {
    let mut rng = Rng(seed ^ 0xf16u64);
    for (pi, p) in model.polyhedra.iter().enumerate() {
        for (fi, f) in p.faces.iter().enumerate() {
            if rng.f() < 0.4 {
                continue;
            }
            let corners: Vec<Vec3> = f.vertices.iter().map(|&i| p.vertices[i as usize]).collect();
            let inside = |rng: &mut Rng| {
                // A random convex combination, pulled towards one corner
                // now and then so that points come near the edges too.
                let mut w: Vec<f64> = corners.iter().map(|_| rng.f().powi(3)).collect();
                if rng.f() < 0.3 {
                    let k = rng.below(w.len());
                    w[k] += 5.0;
                }
                let total: f64 = w.iter().sum();
                corners
                    .iter()
                    .zip(&w)
                    .fold(Vec3::ZERO, |a, (&c, &x)| a + c * (x / total))
            };
            for _ in 0..1 + rng.below(3) {
                let n = 2 + rng.below(4);
                let points: Vec<Vec3> = (0..n).map(|_| inside(&mut rng)).collect();
                model.figures.push(Figure {
                    polyhedron: pi as u32,
                    face: fi as u32,
                    closed: n > 2 && rng.f() < 0.5,
                    points,
                });
            }
            if rng.f() < 0.5 {
                let k = rng.below(corners.len());
                model.figures.push(Figure {
                    polyhedron: pi as u32,
                    face: fi as u32,
                    closed: false,
                    points: vec![corners[k], corners[(k + 1) % corners.len()]],
                });
            }
        }
    }
}

/// A seeded forest: `side` x `side` random convex shapes, each stretched
/// thin and tall to a random height, standing apart on a jittered grid
/// under a sun `elevation` degrees high from a random azimuth, seen from
/// above at a random bearing. A receiver here has dozens of casters whose
/// shadows on it are not nested in order of distance (their heights and
/// widths vary), so the renderer's bounds on the rest of a
/// receiver's casters (`LightPass::done_with`) must hold for every one of
/// them, not only for the next.
pub fn random_forest(seed: u64, side: usize, elevation: f64) -> Model {
    let mut rng = Rng(seed);
    let cell = 0.3;
    let mut polyhedra = Vec::new();
    for i in 0..side {
        for j in 0..side {
            let name = format!("t{i}_{j}");
            let s = random_shape(&mut rng, &name, 0.5);
            let (sxy, sz) = (rng.range(0.1, 0.25), rng.range(1.0, 6.0));
            let faces = s.faces.iter().map(|f| f.vertices.to_vec()).collect();
            let verts = s
                .vertices
                .iter()
                .map(|v| Vec3::new(v.x * sxy, v.y * sxy, v.z * sz))
                .collect();
            let s = Polyhedron::new(&name, s.k, verts, faces).expect("a stretched convex shape");
            let at = Vec3::new(
                i as f64 * cell + rng.range(-0.02, 0.02),
                j as f64 * cell + rng.range(-0.02, 0.02),
                -s.min.z,
            );
            polyhedra.push(translated(&s, at));
        }
    }
    let azimuth = rng.range(0.0, std::f64::consts::TAU);
    let e = elevation.to_radians();
    let light = Vec3::new(azimuth.cos() * e.cos(), azimuth.sin() * e.cos(), e.sin());
    let mid = side as f64 * cell * 0.5;
    let bearing = rng.range(0.0, std::f64::consts::TAU);
    let far = side as f64 * cell * 1.6;
    let eye = Vec3::new(
        mid + far * bearing.cos(),
        mid + far * bearing.sin(),
        far * 0.8,
    );
    on_ground(polyhedra, light, eye, Vec3::new(mid, mid, 0.5), 45.0)
}

/// A scene of `polyhedra` on a ground of k 0.6, under `light`, seen from
/// `eye` towards `target` (z up) with a field of view of `fov_deg`.
fn on_ground(
    polyhedra: Vec<Polyhedron>,
    light: Vec3,
    eye: Vec3,
    target: Vec3,
    fov_deg: f64,
) -> Model {
    Model {
        polyhedra,
        ground: Some(Ground { k: 0.6 }),
        light,
        camera: Camera {
            eye,
            target,
            up: Vec3::Z,
            fov_deg,
        },
        lines: Vec::new(),
        figures: Vec::new(),
    }
}

/// A seeded town under a low sun (1.5 to 12 degrees): a 3 x 3 to 5 x 5
/// grid of blocks, most touching their neighbours face to face, half of
/// them with a wedge roof on their top face and some with a smaller
/// block on it (shared planes everywhere), seen from 0.15 to 1 of the
/// distance up.
pub fn random_town(seed: u64) -> Model {
    let mut r = Rng(seed * 31 + 7);
    let n = 3 + r.below(3);
    let mut polyhedra = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let name = format!("b{i}_{j}");
            let (x0, y0) = (i as f64, j as f64);
            let w = if r.f() < 0.6 { 1.0 } else { r.range(0.5, 0.95) };
            let d = if r.f() < 0.6 { 1.0 } else { r.range(0.5, 0.95) };
            let h = r.range(0.3, 2.5);
            if r.f() < 0.1 {
                continue;
            }
            polyhedra.push(cuboid(
                &name,
                Vec3::new(x0, y0, 0.0),
                Vec3::new(x0 + w, y0 + d, h),
            ));
            if r.f() < 0.5 {
                let rh = r.range(0.2, 0.8);
                let v = vec![
                    Vec3::new(x0, y0, h),
                    Vec3::new(x0 + w, y0, h),
                    Vec3::new(x0 + w, y0 + d, h),
                    Vec3::new(x0, y0 + d, h),
                    Vec3::new(x0, y0 + d / 2.0, h + rh),
                    Vec3::new(x0 + w, y0 + d / 2.0, h + rh),
                ];
                let f = vec![
                    vec![0, 1, 2, 3],
                    vec![0, 1, 5, 4],
                    vec![3, 2, 5, 4],
                    vec![0, 4, 3],
                    vec![1, 2, 5],
                ];
                polyhedra.push(Polyhedron::new(&format!("{name}r"), 0.7, v, f).expect("a wedge"));
            } else if r.f() < 0.3 {
                polyhedra.push(cuboid(
                    &format!("{name}t"),
                    Vec3::new(x0 + 0.1, y0 + 0.1, h),
                    Vec3::new(x0 + w * 0.6, y0 + d * 0.7, h + r.range(0.2, 0.9)),
                ));
            }
        }
    }
    let e = r.range(1.5, 12.0).to_radians();
    let az = r.range(0.0, std::f64::consts::TAU);
    let mid = n as f64 * 0.5;
    let b = r.range(0.0, std::f64::consts::TAU);
    let far = n as f64 * r.range(1.3, 2.5);
    let up = r.range(0.15, 1.0);
    let light = Vec3::new(az.cos() * e.cos(), az.sin() * e.cos(), e.sin());
    let eye = Vec3::new(mid + far * b.cos(), mid + far * b.sin(), far * up);
    on_ground(polyhedra, light, eye, Vec3::new(mid, mid, 0.5), 50.0)
}

/// The text of a seeded scene of curved solids (spheres, cylinders and
/// cones at `detail auto` or 5 to 18 facets) in a 2 x 2 to 4 x 4 grid
/// under a sun 1.5 to 15 degrees high.
pub fn random_curved_scene(seed: u64) -> String {
    let mut r = Rng(seed * 131 + 5);
    let n = 2 + r.below(3);
    let el = r.range(1.5, 15.0).to_radians();
    let az = r.range(0.0, std::f64::consts::TAU);
    let mid = n as f64 * 1.1 * 0.5;
    let b = r.range(0.0, std::f64::consts::TAU);
    let far = n as f64 * 1.1 * r.range(1.4, 2.5);
    let mut t = format!(
        "camera {{ eye {} {} {}  look_at {mid} {mid} 0.3  fov 50 }}\n",
        mid + far * b.cos(),
        mid + far * b.sin(),
        far * r.range(0.2, 0.9)
    );
    t += &format!(
        "light {{ direction {} {} {} }}\nground {{ k 0.5 }}\n",
        az.cos() * el.cos(),
        az.sin() * el.cos(),
        el.sin()
    );
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (i as f64 * 1.1, j as f64 * 1.1);
            let d = if r.f() < 0.5 {
                "detail auto".to_string()
            } else {
                format!("detail {}", 5 + r.below(14))
            };
            t += &match r.below(3) {
                0 => format!(
                    "sphere {{ radius {:.3}  {d}  at {x} {y} {:.3} }}\n",
                    r.range(0.2, 0.5),
                    r.range(0.5, 0.9)
                ),
                1 => format!(
                    "cylinder {{ radius {:.3} height {:.3}  {d}  at {x} {y} 0 }}\n",
                    r.range(0.1, 0.5),
                    r.range(0.3, 2.5)
                ),
                _ => format!(
                    "cone {{ radius {:.3} height {:.3}  {d}  at {x} {y} 0 }}\n",
                    r.range(0.2, 0.5),
                    r.range(0.3, 2.0)
                ),
            };
        }
    }
    t
}
