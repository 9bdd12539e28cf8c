//! Named robustness cases: each renders, checks the spans invariants and
//! compares with the ray-casting oracle away from span boundaries.

mod common;

use common::{agree, check_spans, cuboid, model, parallelepiped, Rng};
use halftone::{Frame, Light, Model, ScanPlan, Spans, Surface, Vec3, View};

const BOUNDARY: f64 = 1e-7;

/// Renders on the printer frame with `plan`, checks invariants and the
/// oracle; returns the spans.
fn check(m: &Model, plan: &ScanPlan, what: &str) -> Spans {
    let view = View::new(&m.camera, Frame::PRINTER);
    let spans = halftone::render(m, &view, plan);
    check_spans(&spans, plan.lines.len());
    let mut rng = Rng(1);
    let a = agree(m, &view, &spans, 135, 40, &mut rng, BOUNDARY * 180.0, what);
    assert!(a.checked > 0);
    assert!(
        (a.skipped as f64) <= 0.01 * a.checked as f64 + 2.0,
        "{what}: {a:?}"
    );
    spans
}

fn surfaces(spans: &Spans) -> Vec<Surface> {
    let mut s: Vec<Surface> = spans.spans.iter().map(|s| s.surface).collect();
    s.sort_by_key(|s| format!("{s:?}"));
    s.dedup();
    s
}

#[test]
fn cyclic_overlap_of_three_long_boxes() {
    // Fig. 5 (b): three sticks round a triangle, each high at its start
    // and low at its end, so each lies over the next at a corner.
    let corners = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(4.0, 0.0, 0.0),
        Vec3::new(2.0, 3.4, 0.0),
    ];
    let mut sticks = Vec::new();
    for i in 0..3 {
        let (a, b) = (corners[i], corners[(i + 1) % 3]);
        let d = (b - a).normalized().unwrap();
        let s = a - d * 0.8 + Vec3::new(0.0, 0.0, 1.2);
        let e = b + d * 0.8 + Vec3::new(0.0, 0.0, 0.2);
        let n1 = Vec3::new(-d.y, d.x, 0.0) * 0.15;
        let axis = (e - s).normalized().unwrap();
        let n2 = axis.cross(n1).normalized().unwrap() * 0.1;
        sticks.push(parallelepiped(&format!("stick{i}"), s, e, n1, n2));
    }
    let m = model(
        sticks,
        Vec3::new(2.0, 1.2, 12.0),
        Vec3::new(2.0, 1.2, 0.5),
        Vec3::new(0.3, 0.4, 1.0),
        true,
    );
    let spans = check(&m, &ScanPlan::cell_centres(180), "cyclic");
    // Each stick is seen in front of another somewhere.
    for i in 0..3u32 {
        assert!(surfaces(&spans)
            .iter()
            .any(|s| matches!(s, Surface::Face { polyhedron, .. } if *polyhedron == i)));
    }
}

#[test]
fn stacked_and_touching_boxes() {
    let m = model(
        vec![
            cuboid("base", Vec3::new(0.0, 0.0, 0.0), Vec3::new(2.0, 2.0, 1.0)),
            cuboid("top", Vec3::new(0.5, 0.5, 1.0), Vec3::new(1.5, 1.5, 1.8)),
            cuboid("side", Vec3::new(2.0, 0.0, 0.0), Vec3::new(3.0, 1.0, 0.7)),
            cuboid("same", Vec3::new(-1.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 1.0)),
        ],
        Vec3::new(7.0, -6.0, 5.0),
        Vec3::new(1.0, 1.0, 0.7),
        Vec3::new(-0.5, -0.3, 0.8),
        true,
    );
    let spans = check(&m, &ScanPlan::per_row(180, 2), "stacked");
    // The top box shadows the base's top face.
    assert!(spans.spans.iter().any(|s| s.surface
        == Surface::Face {
            polyhedron: 0,
            face: 1
        }
        && s.light == Light::Shadow { caster: 1 }));
}

#[test]
fn vertex_exactly_on_a_scanline() {
    let m = model(
        vec![cuboid(
            "b",
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 1.0),
        )],
        Vec3::new(3.0, -2.5, 2.2),
        Vec3::new(0.5, 0.5, 0.5),
        Vec3::new(0.2, -0.6, 0.7),
        true,
    );
    let view = View::new(&m.camera, Frame::PRINTER);
    let mut lines: Vec<f64> = m.polyhedra[0]
        .vertices
        .iter()
        .filter_map(|&p| view.project(p))
        .map(|p| p.v)
        .filter(|v| (0.0..=180.0).contains(v))
        .collect();
    lines.sort_by(f64::total_cmp);
    lines.dedup();
    assert!(lines.len() >= 6);
    let spans = check(
        &m,
        &ScanPlan {
            lines: lines.clone(),
        },
        "vertex on scanline",
    );
    // No sliver: on a scanline through a vertex, every span is wide.
    for (_, s) in spans.iter() {
        for sp in s {
            assert!(sp.x1 - sp.x0 > 1e-9 || sp.x1 == 135.0, "sliver {sp:?}");
        }
    }
}

#[test]
fn edge_along_a_scanline() {
    // Eye level with the target, looking along +y: horizontal edges
    // parallel to x project to horizontal frame lines.
    let m = model(
        vec![cuboid(
            "b",
            Vec3::new(-1.0, 4.0, 0.0),
            Vec3::new(1.0, 5.0, 1.0),
        )],
        Vec3::new(0.0, 0.0, 2.0),
        Vec3::new(0.0, 5.0, 2.0),
        Vec3::new(0.3, -0.5, 0.8),
        true,
    );
    let view = View::new(&m.camera, Frame::PRINTER);
    let top_front = view.project(Vec3::new(-1.0, 4.0, 1.0)).unwrap();
    let other = view.project(Vec3::new(1.0, 4.0, 1.0)).unwrap();
    assert_eq!(top_front.v, other.v);
    let top_back = view.project(Vec3::new(-1.0, 5.0, 1.0)).unwrap();
    let plan = ScanPlan {
        lines: vec![top_front.v - 0.25, top_back.v, top_front.v + 0.25],
    };
    check(&m, &plan, "edge along scanline");
    // On the edge's own line the samples are on the edge: either face
    // sharing it is right. The box spans exactly the edge's extent.
    let spans = halftone::render(
        &m,
        &view,
        &ScanPlan {
            lines: vec![top_front.v],
        },
    );
    check_spans(&spans, 1);
    let (_, s) = spans.line(0);
    let faces: Vec<_> = s
        .iter()
        .filter(|sp| matches!(sp.surface, Surface::Face { .. }))
        .collect();
    assert!(!faces.is_empty());
    for sp in &faces {
        assert!(
            matches!(
                sp.surface,
                Surface::Face {
                    polyhedron: 0,
                    face: 1 | 2
                }
            ),
            "{sp:?}"
        );
    }
    assert!((faces[0].x0 - top_front.u).abs() < 1e-9);
    assert!((faces[faces.len() - 1].x1 - other.u).abs() < 1e-9);
}

#[test]
fn polyhedron_behind_the_eye_and_crossing_the_near_plane() {
    // A long wall from behind the eye to far ahead, beside the eye; a box
    // entirely behind the eye.
    let m = model(
        vec![
            cuboid(
                "wall",
                Vec3::new(1.0, -30.0, 0.0),
                Vec3::new(1.5, 30.0, 2.0),
            ),
            cuboid(
                "behind",
                Vec3::new(-1.0, -8.0, 0.0),
                Vec3::new(0.0, -6.0, 1.0),
            ),
            cuboid(
                "ahead",
                Vec3::new(-1.5, 6.0, 0.0),
                Vec3::new(-0.5, 7.0, 1.5),
            ),
        ],
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.0, 10.0, 0.8),
        Vec3::new(-0.4, 0.3, 0.6),
        true,
    );
    let spans = check(&m, &ScanPlan::cell_centres(180), "near plane");
    let s = surfaces(&spans);
    assert!(s
        .iter()
        .any(|s| matches!(s, Surface::Face { polyhedron: 0, .. })));
    assert!(!s
        .iter()
        .any(|s| matches!(s, Surface::Face { polyhedron: 1, .. })));
}

#[test]
fn light_exactly_parallel_to_a_face() {
    // L.y = 0: the faces with normals +-y are grazed: shade, no shadow
    // polygon from them.
    let m = model(
        vec![
            cuboid("a", Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 1.0)),
            cuboid("b", Vec3::new(1.5, 0.2, 0.0), Vec3::new(2.2, 0.8, 2.0)),
        ],
        Vec3::new(4.0, -4.0, 3.0),
        Vec3::new(1.0, 0.5, 0.5),
        Vec3::new(0.6, 0.0, 0.8),
        true,
    );
    assert_eq!(m.light.y, 0.0);
    let spans = check(&m, &ScanPlan::cell_centres(180), "grazing face");
    // The -y face of box a (face 2) is visible and in shade.
    let f = spans
        .spans
        .iter()
        .find(|s| {
            s.surface
                == Surface::Face {
                    polyhedron: 0,
                    face: 2,
                }
        })
        .unwrap();
    assert_eq!(f.light, Light::Shade);
}

#[test]
fn light_grazing_the_ground() {
    for lz in [1e-3, 1e-6, 1e-9] {
        let l = Vec3::new(0.7, 0.7, lz);
        let m = model(
            vec![
                cuboid("a", Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 1.0)),
                cuboid("b", Vec3::new(-3.0, 2.0, 0.0), Vec3::new(-2.0, 3.0, 0.5)),
            ],
            Vec3::new(6.0, -5.0, 4.0),
            Vec3::new(0.0, 0.0, 0.0),
            l,
            true,
        );
        let spans = check(
            &m,
            &ScanPlan::cell_centres(180),
            &format!("grazing ground {lz:e}"),
        );
        // The long shadow reaches far: some ground is in shadow.
        assert!(spans
            .spans
            .iter()
            .any(|s| s.surface == Surface::Ground && matches!(s.light, Light::Shadow { .. })));
    }
}

#[test]
fn light_below_the_horizon_shades_the_ground() {
    let m = model(
        vec![cuboid(
            "a",
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 1.0),
        )],
        Vec3::new(5.0, -4.0, 3.0),
        Vec3::new(0.5, 0.5, 0.5),
        Vec3::new(0.5, 0.5, -0.2),
        true,
    );
    let spans = check(&m, &ScanPlan::cell_centres(180), "light below horizon");
    assert!(spans
        .spans
        .iter()
        .all(|s| s.surface != Surface::Ground || s.light == Light::Shade));
}

#[test]
fn view_edge_on_to_faces() {
    // The eye in the plane of the top faces and of a side face.
    let m = model(
        vec![
            cuboid("a", Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 1.0)),
            cuboid("b", Vec3::new(0.0, 2.0, 0.0), Vec3::new(1.0, 3.0, 1.0)),
        ],
        Vec3::new(1.0, -5.0, 1.0),
        Vec3::new(0.5, 1.5, 0.5),
        Vec3::new(0.3, -0.4, 0.9),
        true,
    );
    let spans = check(&m, &ScanPlan::per_row(180, 3), "edge-on");
    // Neither top face (face 1) is seen.
    assert!(spans
        .spans
        .iter()
        .all(|s| !matches!(s.surface, Surface::Face { face: 1, .. })));
}

#[test]
fn extreme_scales() {
    for s in [1e-6, 1e6] {
        let base = model(
            vec![
                cuboid("a", Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 1.0)),
                cuboid("b", Vec3::new(1.5, 0.5, 0.0), Vec3::new(2.0, 1.0, 2.0)),
            ],
            Vec3::new(5.0, -4.0, 3.0),
            Vec3::new(1.0, 0.5, 0.5),
            Vec3::new(-0.3, -0.5, 0.8),
            true,
        );
        let m = common::scaled(&base, s);
        let a = check(&base, &ScanPlan::cell_centres(180), "unit scale");
        let b = check(&m, &ScanPlan::cell_centres(180), &format!("scale {s:e}"));
        // The same picture: same spans up to rounding.
        assert_eq!(a.spans.len(), b.spans.len(), "scale {s:e}");
        for (x, y) in a.spans.iter().zip(&b.spans) {
            assert_eq!(x.surface, y.surface);
            assert!((x.x1 - y.x1).abs() < 1e-6, "{x:?} {y:?}");
        }
    }
}

#[test]
fn odd_plans_do_not_panic() {
    let m = model(
        vec![cuboid(
            "a",
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 1.0),
        )],
        Vec3::new(5.0, -4.0, 3.0),
        Vec3::new(0.5, 0.5, 0.5),
        Vec3::new(0.5, 0.5, 0.7),
        true,
    );
    let view = View::new(&m.camera, Frame::PRINTER);
    // Unsorted, repeated and outside the frame: still a partition per line,
    // in the plan's order.
    let plan = ScanPlan {
        lines: vec![120.0, 3.0, 90.0, 90.0, -5.0, 400.0, 0.0, 180.0],
    };
    let spans = halftone::render(&m, &view, &plan);
    check_spans(&spans, plan.lines.len());
    assert_eq!(spans.lines, plan.lines);
    let sorted = halftone::render(&m, &view, &ScanPlan { lines: vec![90.0] });
    assert_eq!(spans.line(2).1, sorted.line(0).1);
    let empty = halftone::render(&m, &view, &ScanPlan { lines: vec![] });
    assert!(empty.is_empty());
    // No polyhedra at all, and no ground.
    let mut bare = m.clone();
    bare.polyhedra.clear();
    bare.ground = None;
    let s = halftone::render(&bare, &view, &ScanPlan::cell_centres(10));
    check_spans(&s, 10);
    assert!(s.spans.iter().all(|s| s.surface == Surface::Background));
}
