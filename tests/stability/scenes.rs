//! The named stability scenes: each parses, resolves and renders at the
//! printer plan (one scanline per cell centre, plus seeded random
//! scanlines) and at a plotter plan (300 scanlines); every render keeps the
//! Spans guarantees and agrees with the ray-casting oracle at every cell
//! centre and at seeded random points, except points within
//! [`check::BOUNDARY`] of a boundary (the rule of [`check`]), which are
//! counted and must be rare. Each test then asserts what makes its scene a
//! hard case.

use super::check::{self, Agreement, Rng};
use super::{index, load};
use halftone::{raycast, Frame, Light, Model, ScanPlan, Spans, Surface, Vec3, View};

/// Points not compared (near a boundary) may be at most this fraction of
/// the compared ones.
const RARE: f64 = 0.01;

/// A scene rendered for the printer, checked.
struct Printed {
    model: Model,
    view: View,
    /// At the cell centres: 180 scanlines.
    spans: Spans,
}

fn seed_of(name: &str) -> u64 {
    name.bytes().fold(0xCBF2_9CE4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01B3)
    })
}

fn render_checked(model: &Model, view: &View, plan: &ScanPlan, what: &str) -> Spans {
    let spans = halftone::render(model, view, plan);
    if let Err(e) = check::check_spans(&spans, &plan.lines) {
        panic!("{what}: {e}");
    }
    spans
}

fn agree_checked(
    model: &Model,
    view: &View,
    spans: &Spans,
    columns: usize,
    extra: usize,
    rng: &mut Rng,
    what: &str,
) -> Agreement {
    check::agree(model, view, spans, columns, extra, rng).unwrap_or_else(|e| panic!("{what}: {e}"))
}

/// Renders scene `name` at the printer and plotter plans, checks the
/// invariants and the oracle everywhere away from boundaries, and returns
/// the printer render.
fn run(name: &str) -> Printed {
    let mut rng = Rng(seed_of(name));
    let mut tally = Agreement::default();

    let model = load(name, Frame::PRINTER, 20);
    let view = View::new(&model.camera, Frame::PRINTER);
    let plan = ScanPlan::cell_centres(180);
    let spans = render_checked(&model, &view, &plan, &format!("{name} (printer)"));
    tally.add(agree_checked(
        &model,
        &view,
        &spans,
        135,
        20,
        &mut rng,
        &format!("{name} (printer)"),
    ));

    let mut lines: Vec<f64> = (0..40).map(|_| rng.range(0.0, 180.0)).collect();
    lines.sort_by(f64::total_cmp);
    lines.dedup();
    let random = ScanPlan { lines };
    let s = render_checked(
        &model,
        &view,
        &random,
        &format!("{name} (random scanlines)"),
    );
    tally.add(agree_checked(
        &model,
        &view,
        &s,
        135,
        20,
        &mut rng,
        &format!("{name} (random scanlines)"),
    ));

    let pmodel = load(name, Frame::PLOTTER, 10);
    let pview = View::new(&pmodel.camera, Frame::PLOTTER);
    let pplan = ScanPlan::uniform(Frame::PLOTTER.height, 300);
    let p = render_checked(&pmodel, &pview, &pplan, &format!("{name} (plotter)"));
    tally.add(agree_checked(
        &pmodel,
        &pview,
        &p,
        250,
        10,
        &mut rng,
        &format!("{name} (plotter)"),
    ));

    // The bands of both frames, with and without the printer's row borders.
    for (m, v, rows) in [(&model, &view, 180u32), (&pmodel, &pview, 0)] {
        let r = halftone::render::Renderer::new(m, v);
        let lines: Vec<f64> = (1..rows).map(f64::from).collect();
        let b = r.bands(&lines);
        let tol = halftone::render::BAND_TOLERANCE * v.frame.width.max(v.frame.height);
        if let Err(e) = check::check_bands(&b, tol) {
            panic!("{name} (bands): {e}");
        }
        tally.add(
            check::agree_bands(m, v, &b, 20_000, &mut rng)
                .unwrap_or_else(|e| panic!("{name} (bands): {e}")),
        );
    }

    eprintln!(
        "{name}: {} points agree with the oracle; not compared: {} within {:e} of a span boundary, {} disagreeing within it of an oracle boundary",
        tally.checked,
        tally.near_boundary,
        check::BOUNDARY,
        tally.near_oracle_boundary
    );
    assert!(tally.checked > 100_000, "{name}: {tally:?}");
    assert!(
        tally.skipped() as f64 <= RARE * tally.checked as f64,
        "{name}: too many points near boundaries: {tally:?}"
    );
    Printed { model, view, spans }
}

/// Whether some span of the render shows polyhedron `p`.
fn shows(spans: &Spans, p: u32) -> bool {
    spans
        .spans
        .iter()
        .any(|s| matches!(s.surface, Surface::Face { polyhedron, .. } if polyhedron == p))
}

/// The face of polyhedron `p` whose outward normal is closest to `n`.
fn face_towards(model: &Model, p: u32, n: Vec3) -> u32 {
    let normals = &model.polyhedra[p as usize].normals;
    (0..normals.len())
        .max_by(|&a, &b| normals[a].dot(n).total_cmp(&normals[b].dot(n)))
        .unwrap() as u32
}

/// The casters of the shadows that fall on `surface` in the render.
fn casters_on(spans: &Spans, surface: Surface) -> Vec<u32> {
    let mut c: Vec<u32> = spans
        .spans
        .iter()
        .filter(|s| s.surface == surface)
        .filter_map(|s| match s.light {
            Light::Shadow { caster } => Some(caster),
            _ => None,
        })
        .collect();
    c.sort_unstable();
    c.dedup();
    c
}

#[test]
fn touching_along_a_face() {
    let r = run("touch_face.scene");
    let (base, top, right) = (
        index(&r.model, "base"),
        index(&r.model, "top"),
        index(&r.model, "right"),
    );
    let base_top = Surface::Face {
        polyhedron: base,
        face: face_towards(&r.model, base, Vec3::Z),
    };
    assert!(
        casters_on(&r.spans, base_top).contains(&top),
        "the top box shadows the base it stands on"
    );
    assert!(shows(&r.spans, right));
}

#[test]
fn touching_along_an_edge() {
    let r = run("touch_edge.scene");
    for name in ["a", "b", "c"] {
        assert!(shows(&r.spans, index(&r.model, name)), "{name} is seen");
    }
}

#[test]
fn touching_at_a_vertex() {
    let r = run("touch_vertex.scene");
    for name in ["low", "high", "gem_low", "gem_high"] {
        assert!(shows(&r.spans, index(&r.model, name)), "{name} is seen");
    }
}

#[test]
fn coplanar_faces_of_different_polyhedra() {
    let r = run("coplanar_faces.scene");
    for name in ["left", "right", "apart"] {
        let p = index(&r.model, name);
        let top = Surface::Face {
            polyhedron: p,
            face: face_towards(&r.model, p, Vec3::Z),
        };
        let front = Surface::Face {
            polyhedron: p,
            face: face_towards(&r.model, p, -Vec3::Y),
        };
        assert!(
            r.spans.spans.iter().any(|s| s.surface == top),
            "{name}'s top is seen"
        );
        assert!(
            r.spans.spans.iter().any(|s| s.surface == front),
            "{name}'s front is seen"
        );
    }
}

#[test]
fn vertex_on_a_scanline_and_edge_along_one() {
    let r = run("scanline_vertex.scene");
    // The scene is built so that box corners land on the cell-centre
    // scanlines v = 89.5 and 90.5 (up to the rounding of tan 45 degrees).
    let vs: Vec<f64> = r
        .model
        .polyhedra
        .iter()
        .flat_map(|p| p.vertices.iter())
        .filter_map(|&x| r.view.project(x))
        .map(|q| q.v)
        .collect();
    for target in [89.5, 90.5] {
        assert!(
            vs.iter().any(|v| (v - target).abs() < 1e-9),
            "a vertex projects to v = {target}: {vs:?}"
        );
    }
    // Exactly on: scanlines through every projected vertex, as the view
    // computes it (horizontal edges then lie along the scanlines).
    let mut lines: Vec<f64> = vs.into_iter().filter(|v| *v > 0.0 && *v < 180.0).collect();
    lines.sort_by(f64::total_cmp);
    lines.dedup();
    assert!(lines.len() >= 4, "{lines:?}");
    let plan = ScanPlan { lines };
    let spans = render_checked(&r.model, &r.view, &plan, "vertex scanlines");
    let mut rng = Rng(3);
    let a = agree_checked(
        &r.model,
        &r.view,
        &spans,
        135,
        50,
        &mut rng,
        "vertex scanlines",
    );
    eprintln!("scanlines through vertices: {a:?}");
    assert!(a.checked > 1_000 && a.skipped() * 10 <= a.checked, "{a:?}");
}

#[test]
fn face_edge_on_to_the_eye() {
    let r = run("edge_on.scene");
    let cube = index(&r.model, "cube");
    let bar = index(&r.model, "bar");
    for (p, n) in [(cube, Vec3::Z), (cube, Vec3::X), (bar, Vec3::Z)] {
        let f = Surface::Face {
            polyhedron: p,
            face: face_towards(&r.model, p, n),
        };
        assert!(
            !r.spans.spans.iter().any(|s| s.surface == f),
            "edge-on face {f:?} has no span"
        );
    }
    assert!(shows(&r.spans, cube) && shows(&r.spans, bar));
}

#[test]
fn light_parallel_to_faces() {
    let r = run("light_parallel.scene");
    let mut lit = 0;
    for s in &r.spans.spans {
        match (s.surface, s.light) {
            (Surface::Ground, l) => assert_eq!(
                l,
                Light::Shade,
                "the ground is parallel to the light: {s:?}"
            ),
            (Surface::Face { polyhedron, face }, Light::Lit { cos }) => {
                let n = r.model.polyhedra[polyhedron as usize].normals[face as usize];
                assert!(n.dot(r.model.light) > 0.0 && cos > 0.0, "{s:?}");
                lit += 1;
            }
            _ => {}
        }
    }
    assert!(lit > 0, "the faces turned to the light are lit");
    for name in ["a", "b"] {
        let p = index(&r.model, name);
        let top = Surface::Face {
            polyhedron: p,
            face: face_towards(&r.model, p, Vec3::Z),
        };
        assert!(
            r.spans
                .spans
                .iter()
                .filter(|s| s.surface == top)
                .all(|s| s.light == Light::Shade),
            "{name}'s top is in shade"
        );
    }
}

#[test]
fn light_grazing_the_ground() {
    let r = run("light_grazing.scene");
    // The ground names no caster: the ray caster names the nearest at the
    // middle of every ground shadow span.
    let mut casters: Vec<u32> = (0..r.spans.len())
        .flat_map(|i| {
            let (v, line) = r.spans.line(i);
            line.iter()
                .filter(|s| s.surface == Surface::Ground && s.light == Light::GROUND_SHADOW)
                .filter_map(|s| raycast::ground_caster(&r.model, &r.view, (s.x0 + s.x1) / 2.0, v))
                .collect::<Vec<_>>()
        })
        .collect();
    casters.sort_unstable();
    casters.dedup();
    for name in ["a", "b", "p"] {
        assert!(
            casters.contains(&index(&r.model, name)),
            "{name} casts a long shadow: {casters:?}"
        );
    }
    assert!(r
        .spans
        .spans
        .iter()
        .any(|s| s.surface == Surface::Ground && matches!(s.light, Light::Lit { .. })));
    // The shadows, a thousand times longer than the objects are tall, run
    // towards a vanishing point outside the frame: some reach a border.
    let ground_shadow = |sp: &halftone::Span| {
        sp.surface == Surface::Ground && matches!(sp.light, Light::Shadow { .. })
    };
    let reach = r
        .spans
        .iter()
        .any(|(_, s)| ground_shadow(&s[0]) || ground_shadow(&s[s.len() - 1]));
    assert!(reach, "a grazing shadow leaves the frame");
}

#[test]
fn eye_close_to_a_face() {
    let r = run("eye_close.scene");
    let wall = index(&r.model, "wall");
    let front = Surface::Face {
        polyhedron: wall,
        face: face_towards(&r.model, wall, -Vec3::Y),
    };
    let covered: f64 = r
        .spans
        .spans
        .iter()
        .filter(|s| s.surface == front)
        .map(|s| s.x1 - s.x0)
        .sum();
    assert!(
        covered > 0.05 * 135.0 * 180.0,
        "the near wall fills much of the frame: {covered}"
    );
    assert!(shows(&r.spans, index(&r.model, "block")) && shows(&r.spans, index(&r.model, "far")));
}

#[test]
fn polyhedra_across_the_frame_edges_and_behind_the_eye() {
    let r = run("frame_and_behind.scene");
    assert!(
        !shows(&r.spans, index(&r.model, "behind")),
        "a box behind the eye is not seen"
    );
    for name in ["straddle", "straddle_r", "tall", "low"] {
        assert!(shows(&r.spans, index(&r.model, name)), "{name} is seen");
    }
    // Something is cut by each frame border.
    let (n, w) = (r.spans.len(), r.spans.width);
    let face = |s: &halftone::Span| matches!(s.surface, Surface::Face { .. });
    assert!(r.spans.line(0).1.iter().any(face), "top border");
    assert!(r.spans.line(n - 1).1.iter().any(face), "bottom border");
    assert!((0..n).any(|i| face(r.spans.at(i, 0.0))), "left border");
    assert!(
        (0..n).any(|i| face(r.spans.at(i, w - 1e-9))),
        "right border"
    );
}

#[test]
fn three_polyhedra_in_cyclic_overlap() {
    let r = run("cyclic_overlap.scene");
    let sticks: Vec<u32> = (0..3)
        .map(|i| index(&r.model, &format!("stick{i}")))
        .collect();
    // Where two sticks overlap in the picture (both hit by the ray, as the
    // oracle sees each alone), the render shows the front one. Each stick
    // is over the one before it at their shared corner, so the cycle
    // 1 over 0, 2 over 1, 0 over 2 admits no order of whole polyhedra.
    let alone: Vec<Model> = sticks
        .iter()
        .map(|&p| Model {
            polyhedra: vec![r.model.polyhedra[p as usize].clone()],
            ground: None,
            ..r.model.clone()
        })
        .collect();
    for i in 0..3 {
        let (under, over) = (i, (i + 1) % 3);
        let mut fronts = [0usize; 2];
        for row in 0..180 {
            for c in 0..135 {
                let (u, v) = (c as f64 + 0.5, row as f64 + 0.5);
                let hit = |m: &Model| {
                    matches!(
                        halftone::raycast::sample(m, &r.view, u, v).surface,
                        Surface::Face { .. }
                    )
                };
                if hit(&alone[under]) && hit(&alone[over]) {
                    match r.spans.at(row, u).surface {
                        Surface::Face { polyhedron, .. } if polyhedron == sticks[over] => {
                            fronts[0] += 1
                        }
                        Surface::Face { polyhedron, .. } if polyhedron == sticks[under] => {
                            fronts[1] += 1
                        }
                        s => panic!("at ({u}, {v}) both sticks are hit but the render shows {s:?}"),
                    }
                }
            }
        }
        assert!(
            fronts[0] > 0 && fronts[1] == 0,
            "stick{over} over stick{under}: {fronts:?}"
        );
    }
}

#[test]
fn light_along_a_face_normal() {
    let r = run("light_along_normal.scene");
    assert!(r
        .spans
        .spans
        .iter()
        .any(|s| matches!(s.light, Light::Lit { cos } if cos >= 1.0 - 1e-15)));
}

#[test]
fn many_shadows_stacked_on_one_face() {
    let r = run("stacked_shadows.scene");
    let slab = index(&r.model, "slab");
    let top = Surface::Face {
        polyhedron: slab,
        face: face_towards(&r.model, slab, Vec3::Z),
    };
    let casters = casters_on(&r.spans, top);
    assert!(
        casters.len() >= 12,
        "many casters shadow the slab's top: {casters:?}"
    );
}

/// Cell tones of a cell-centre render (20 tones), with the distance of
/// each cell centre to the nearest span boundary.
pub fn tones(spans: &Spans, columns: usize) -> Vec<(u32, f64)> {
    let mut out = Vec::with_capacity(columns * spans.len());
    for i in 0..spans.len() {
        let (v, s) = spans.line(i);
        for c in 0..columns {
            let u = (c as f64 + 0.5) * spans.width / columns as f64;
            let (k, sp) = check::span_at(spans, i, u);
            let t = ((20.0 * sp.darkness).floor() as u32).min(19);
            out.push((t, check::boundary_distance(s, k, u, v, spans.width)));
        }
    }
    out
}

/// A picture and where it came from.
pub struct Picture<'a> {
    pub model: &'a Model,
    pub view: &'a View,
    /// A cell-centre render.
    pub spans: &'a Spans,
}

/// The outcome of comparing two pictures cell by cell.
#[derive(Clone, Debug, Default)]
pub struct Compared {
    /// Cells compared.
    pub compared: usize,
    /// Cells not compared: the centre within `tol` of a span boundary in
    /// either render.
    pub near_span: usize,
    /// Cells whose tones differ while the centre is within `tol` of a
    /// boundary the oracle sees in either scene (an edge along the
    /// scanline, see [`check::near_oracle_boundary`]): excused.
    pub near_oracle: usize,
    /// Cells whose tones differ away from every boundary: failures.
    pub differ: usize,
    /// The first of those, described for the failure message.
    pub first: Option<String>,
}

/// Compares the cell tones of two cell-centre renders (20 tones), cells
/// near boundaries excepted (see [`Compared`]).
pub fn compare_pictures(a: &Picture, b: &Picture, tol: f64, columns: usize) -> Compared {
    let (ta, tb) = (tones(a.spans, columns), tones(b.spans, columns));
    let mut out = Compared::default();
    for (n, (x, y)) in ta.iter().zip(&tb).enumerate() {
        if x.1 < tol || y.1 < tol {
            out.near_span += 1;
            continue;
        }
        out.compared += 1;
        if x.0 != y.0 {
            let (row, c) = (n / columns, n % columns);
            let u = (c as f64 + 0.5) * a.spans.width / columns as f64;
            let v = a.spans.lines[row];
            if check::near_oracle_boundary(a.model, a.view, u, v)
                || check::near_oracle_boundary(b.model, b.view, u, v)
            {
                out.near_oracle += 1;
            } else {
                out.differ += 1;
                if out.first.is_none() {
                    let (_, sa) = check::span_at(a.spans, row, u);
                    let (_, sb) = check::span_at(b.spans, row, u);
                    out.first = Some(format!(
                        "cell ({c}, {row}): tones {} and {}\n  spans  {sa:?}\n         {sb:?}\n  oracle {:?}\n         {:?}",
                        x.0,
                        y.0,
                        halftone::raycast::sample(a.model, a.view, u, v),
                        halftone::raycast::sample(b.model, b.view, u, v)
                    ));
                }
            }
        }
    }
    out
}

#[test]
fn coordinates_at_1e_minus_6_and_1e6_scale() {
    let small = run("scale_small.scene");
    let large = run("scale_large.scene");
    // The same picture at both scales, and at unit scale (the small scene
    // scaled up by 1e6 in the model).
    let mut unit = small.model.clone();
    unit.polyhedra = small
        .model
        .polyhedra
        .iter()
        .map(|p| {
            let faces = p.faces.iter().map(|f| f.vertices.to_vec()).collect();
            halftone::Polyhedron::new(
                &p.name,
                p.k,
                p.vertices.iter().map(|&v| v * 1e6).collect(),
                faces,
            )
            .unwrap()
        })
        .collect();
    unit.camera.eye = small.model.camera.eye * 1e6;
    unit.camera.target = small.model.camera.target * 1e6;
    let uview = View::new(&unit.camera, Frame::PRINTER);
    let uspans = render_checked(&unit, &uview, &ScanPlan::cell_centres(180), "unit scale");
    let u = Picture {
        model: &unit,
        view: &uview,
        spans: &uspans,
    };
    for (what, r) in [("1e-6", &small), ("1e6", &large)] {
        let c = compare_pictures(
            &Picture {
                model: &r.model,
                view: &r.view,
                spans: &r.spans,
            },
            &u,
            check::BOUNDARY,
            135,
        );
        eprintln!("scale {what} against unit: {c:?}");
        assert_eq!(c.differ, 0, "scale {what}: {c:?}");
        assert!(
            (c.near_span + c.near_oracle) * 100 < c.compared,
            "scale {what}: {c:?}"
        );
    }
}
