//! Dropping the shadow polygons that a nearer caster's shadow on the same
//! face covers (issue 13: under a grazing sun a face receives the shadows
//! of a hundred casters in a row) changes nothing in the picture: the
//! spans are the same, bit for bit, and the trapezoid map is the same
//! picture (the same area of each surface in each light, the same surface
//! and light at sample points), as with every
//! shadow polygon kept, on the paper's fixtures, the grazing forest and
//! seeded random scenes, each also under a grazing light. The renderer
//! that clips every shadow before it drops the covered ones
//! ([`Renderer::new_clipping_every_shadow`]) keeps the
//! same shadows as [`Renderer::new`], which skips clipping those it can
//! tell are covered, and gives the same spans.

mod common;

use common::{low_sun, random_forest, random_scene};
use halftone::render::Renderer;
use halftone::{Frame, Model, ScanPlan, View};
use std::collections::HashMap;

fn model(path: &str, frame: Frame) -> Model {
    let path = format!("{}/../../fixtures/{path}", env!("CARGO_MANIFEST_DIR"));
    let scene = halftone::parse_file(std::path::Path::new(&path)).unwrap();
    halftone::resolve(&scene, &halftone::ResolveOptions { frame, tones: 20 }).unwrap()
}

/// [`Renderer::new`] (`cut`) skips clipping the shadows it can tell are
/// covered before clipping them: it must keep exactly the shadows that
/// clipping them all and then dropping the covered ones keeps, edge for
/// edge.
fn same_kept_shadows(m: &Model, view: &View, cut: &Renderer, what: &str) {
    let clipping_all = Renderer::new_clipping_every_shadow(m, view);
    let (kept, want) = (
        cut.face_shadow_polygons(),
        clipping_all.face_shadow_polygons(),
    );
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
    // Clipping every shadow first: the same spans again.
    assert_eq!(
        spans,
        format!(
            "{:?}",
            Renderer::new_clipping_every_shadow(m, &view).scan(&plan)
        ),
        "{what}: spans of clipping every shadow first"
    );
    // The trapezoids: the same picture. Not the same decomposition: the
    // dropped shadows' corners no longer cut bands (they cut nothing that
    // changes). So: the same area of every surface in every light, and the
    // same surface and light at sample points away from region borders.
    let (a, b) = (cut.trapezoids(), all.trapezoids());
    let tol = halftone::render::BAND_TOLERANCE * frame.width.max(frame.height);
    let areas = |m: &halftone::TrapezoidMap| {
        let mut by: HashMap<String, f64> = HashMap::new();
        for r in &m.regions {
            *by.entry(format!("{:?} {:?}", r.surface, r.light))
                .or_default() += r.area();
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
            (u > lo + tol && u < hi - tol).then(|| format!("{:?} {:?}", r.surface, r.light))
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

/// A caster whose shadow only touches a face along one of its edges is
/// clipped to a segment and a repeated vertex: every side of that polygon
/// lies along the face's edges, and it covers nothing. (Taken as a shadow
/// over the whole face, it made the renderer drop the
/// tetrahedron's shadow on the upper box's side, which shows: found by the
/// fuzz smoke test's bands check once the sweep drew from that renderer.)
#[test]
fn a_shadow_along_an_edge_covers_nothing() {
    let text = "camera { eye 2.718104653 10.649573446 12.984096284  look_at 1.862745098 1.221568627 0.715686275  fit }
light { direction 0.946436580 0.070088132 0.315191137 }
ground { k 0.6588 }
tetrahedron { radius 0.785882 height 1.206667  rotate 43.058824 about z  at -0.166667 -0.441176 1.321569  k 0.0078 }
group { box { size 0.987059 0.701176 0.237647 }  box { size 0.643330 0.399808 0.494902  at 0 0 0.237647 }  rotate 60.000000 about z  at 2.974510 0.092157 0.000000  k 0.9647 }
box { size 0.298824 0.403137 1.523137  rotate 179.294118 about z  at 5.868627 0.284314 0.000000  k 0.8784 }
";
    let scene = halftone::parse_str(text, std::path::Path::new("edge-shadow.scene")).unwrap();
    let m = halftone::resolve(&scene, &halftone::ResolveOptions::default()).unwrap();
    for frame in [Frame::PRINTER, Frame::PLOTTER] {
        same_picture(&m, frame, "a shadow along an edge");
        // Its lines cross the shadow that was dropped (v 87.26-88.46 of
        // the printer's frame).
        let view = View::new(&m.camera, frame);
        let plan = ScanPlan {
            lines: (0..400)
                .map(|i| frame.height * (i as f64 + 0.5) / 400.0)
                .collect(),
        };
        assert_eq!(
            format!("{:?}", Renderer::new(&m, &view).scan(&plan)),
            format!(
                "{:?}",
                Renderer::new_keeping_covered_shadows(&m, &view).scan(&plan)
            ),
            "spans"
        );
    }
}
