//! Dropping the shadow polygons that a nearer caster's shadow on the same
//! face covers (issue 13: under a grazing sun a face receives the shadows
//! of a hundred casters in a row) changes nothing in the picture: the
//! spans are the same, bit for bit, and the trapezoid map is the same
//! picture (the same area of each surface in each light, the same surface
//! and light at sample points), as with every
//! shadow polygon kept, on the paper's fixtures, the grazing forest and
//! seeded random scenes, each also under a grazing light. The scan-only
//! renderer ([`Renderer::for_scan`]), which also drops those shadows'
//! edges, gives the same spans too.

mod common;

use common::{low_sun, random_scene};
use common::{random_shape, translated, Rng};
use halftone::render::Renderer;
use halftone::{Camera, Frame, Ground, Light, Model, Polyhedron, ScanPlan, Surface, Vec3, View};
use std::collections::HashMap;

fn model(path: &str, frame: Frame) -> Model {
    let path = format!("{}/../../fixtures/{path}", env!("CARGO_MANIFEST_DIR"));
    let scene = halftone::parse_file(std::path::Path::new(&path)).unwrap();
    halftone::resolve(&scene, &halftone::ResolveOptions { frame, tones: 20 }).unwrap()
}

/// The scan-only renderer skips clipping the shadows it can tell are
/// covered before clipping them: it must keep exactly the shadows the full
/// renderer `cut` keeps after clipping them all, edge for edge.
fn same_kept_shadows(m: &Model, view: &View, cut: &Renderer, what: &str) {
    let scan_only = Renderer::for_scan(m, view);
    let (kept, want) = (scan_only.face_shadow_polygons(), cut.face_shadow_polygons());
    assert_eq!(kept.len(), want.len(), "{what}: shadows kept");
    for (a, b) in kept.iter().zip(&want) {
        let bits =
            |e: &Vec<[f64; 7]>| -> Vec<u64> { e.iter().flatten().map(|x| x.to_bits()).collect() };
        assert!(
            a.0 == b.0 && a.1 == b.1 && bits(&a.2) == bits(&b.2),
            "{what}: shadow of {} on face {} differs",
            b.1,
            b.0
        );
    }
}

/// Returns how many shadow polygons were dropped.
fn same_picture(m: &Model, frame: Frame, what: &str) -> usize {
    let view = View::new(&m.camera, frame);
    let cut = Renderer::new(m, &view);
    let all = Renderer::new_keeping_covered_shadows(m, &view);
    let plan = ScanPlan::per_row(frame.height.ceil() as u32, 4);
    let spans = format!("{:?}", cut.scan(&plan));
    assert_eq!(spans, format!("{:?}", all.scan(&plan)), "{what}: spans");
    same_kept_shadows(m, &view, &cut, what);
    // The scan-only renderer, without the covered shadows' edges: the
    // same spans again.
    assert_eq!(
        spans,
        format!("{:?}", Renderer::for_scan(m, &view).scan(&plan)),
        "{what}: spans of the compacted renderer"
    );
    // The trapezoids: the same picture. Not the same decomposition: the
    // dropped shadows' corners no longer cut bands (they cut nothing that
    // changes). So: the same area of every surface in every light, and the
    // same surface and light at sample points away from region borders.
    // (The ground's shadows are one tone and the bands name one of their
    // casters, not always the nearest: `Region::light`.)
    let (a, b) = (cut.trapezoids(), all.trapezoids());
    let tol = halftone::render::BAND_TOLERANCE * frame.width.max(frame.height);
    let key = |r: &halftone::Region| match (r.surface, r.light) {
        (Surface::Ground, Light::Shadow { .. }) => "Ground Shadow".to_string(),
        (s, l) => format!("{s:?} {l:?}"),
    };
    let areas = |m: &halftone::TrapezoidMap| {
        let mut by: HashMap<String, f64> = HashMap::new();
        for r in &m.regions {
            *by.entry(key(r)).or_default() += r.area();
        }
        by
    };
    let (aa, ab) = (areas(&a), areas(&b));
    assert_eq!(aa.len(), ab.len(), "{what}: surfaces and lights");
    for (k, x) in &aa {
        let y = ab.get(k).copied().unwrap_or(f64::NAN);
        assert!(
            (x - y).abs() <= 1e-9 * frame.width * frame.height,
            "{what}: {k}: {x} vs {y}"
        );
    }
    let sample = |m: &halftone::TrapezoidMap, u: f64, v: f64| {
        m.regions.iter().find_map(|r| {
            if v <= r.top + tol || v >= r.bottom - tol {
                return None;
            }
            let (lo, hi) = r.at(v);
            (u > lo + tol && u < hi - tol).then(|| key(r))
        })
    };
    let n = 60;
    for i in 0..n {
        for j in 0..n {
            let u = frame.width * (i as f64 + 0.37) / n as f64;
            let v = frame.height * (j as f64 + 0.61) / n as f64;
            if let (Some(x), Some(y)) = (sample(&a, u, v), sample(&b, u, v)) {
                assert_eq!(x, y, "{what}: at ({u}, {v})");
            }
        }
    }
    all.counts().1 - cut.counts().1
}

#[test]
fn fixtures_and_the_grazing_forest_draw_the_same() {
    let mut dropped = 0;
    for name in ["fig7a", "fig7b", "fig7c", "fig7d", "fig7e", "fig7f"] {
        let m = model(&format!("paper/{name}.scene"), Frame::PLOTTER);
        dropped += same_picture(&m, Frame::PLOTTER, name);
        dropped += same_picture(&low_sun(&m, 6.0), Frame::PLOTTER, name);
    }
    let m = model("scale/forest-grazing-1k.scene", Frame::PRINTER);
    let forest = same_picture(&m, Frame::PRINTER, "forest-grazing-1k");
    // The case it is for: most shadows on the forest's faces are covered.
    assert!(forest > 5_000, "dropped {forest}");
    assert!(dropped > 0);
}

#[test]
fn random_scenes_draw_the_same() {
    let mut dropped = 0;
    for seed in 0..150 {
        let m = random_scene(seed);
        for frame in [Frame::PRINTER, Frame::PLOTTER] {
            dropped += same_picture(&m, frame, &format!("scene {seed}"));
            dropped += same_picture(&low_sun(&m, 4.0), frame, &format!("scene {seed}, grazing"));
        }
    }
    assert!(dropped > 0, "no random scene exercised the dropping");
}

/// A seeded forest: `side` x `side` random convex shapes, each stretched
/// thin and tall to a random height, standing apart on a jittered grid
/// under a sun `elevation` degrees high from a random azimuth, seen from
/// above at a random bearing. A receiver here has dozens of casters whose
/// shadows on it are not nested in order of distance (their heights and
/// widths vary), so the scan-only renderer's bounds on the rest of a
/// receiver's casters (`LightPass::done_with`) must hold for every one of
/// them, not only for the next.
fn random_forest(seed: u64, side: usize, elevation: f64) -> Model {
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
    Model {
        polyhedra,
        ground: Some(Ground { k: 0.6 }),
        light,
        camera: Camera {
            eye: Vec3::new(
                mid + far * bearing.cos(),
                mid + far * bearing.sin(),
                far * 0.8,
            ),
            target: Vec3::new(mid, mid, 0.5),
            up: Vec3::Z,
            fov_deg: 45.0,
        },
        lines: Vec::new(),
        figures: Vec::new(),
    }
}

#[test]
fn random_forests_under_a_low_sun_draw_the_same() {
    // The shadows kept only (the spans follow from them: `same_picture`
    // checks that on the fixtures and the random scenes).
    let mut dropped = 0;
    for seed in 0..40 {
        let m = random_forest(seed, 14, 3.0 + (seed % 12) as f64 * 0.5);
        for frame in [Frame::PRINTER, Frame::PLOTTER] {
            let view = View::new(&m.camera, frame);
            let cut = Renderer::new(&m, &view);
            same_kept_shadows(&m, &view, &cut, &format!("forest {seed}"));
            dropped += Renderer::new_keeping_covered_shadows(&m, &view).counts().1 - cut.counts().1;
        }
    }
    assert!(dropped > 5000, "dropped {dropped}");
}
