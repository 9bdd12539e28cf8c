//! The bands (the exact trapezoid map) against their guarantees and the
//! independent ray-casting oracle, on the paper's fixtures and seeded
//! random scenes.

mod common;

use common::{check, random_scene, Rng};
use halftone::render::{Renderer, BAND_TOLERANCE};
use halftone::{Frame, Model, View};

fn tol(frame: &Frame) -> f64 {
    BAND_TOLERANCE * frame.width.max(frame.height)
}

fn fixture(name: &str, frame: Frame) -> Model {
    let path = format!("{}/../../fixtures/paper/{name}", env!("CARGO_MANIFEST_DIR"));
    let scene = halftone::parse_file(std::path::Path::new(&path)).unwrap();
    halftone::resolve(&scene, &halftone::ResolveOptions { frame, tones: 20 }).unwrap()
}

#[test]
fn fixtures_cover_the_frame_and_agree_with_the_oracle() {
    for name in [
        "fig7a.scene",
        "fig7b.scene",
        "fig7c.scene",
        "fig7d.scene",
        "fig7e.scene",
        "fig7f.scene",
    ] {
        for frame in [Frame::PRINTER, Frame::PLOTTER] {
            let model = fixture(name, frame);
            let view = View::new(&model.camera, frame);
            let r = Renderer::new(&model, &view);
            let rows: Vec<f64> = (1..frame.height as u32).map(|r| r as f64).collect();
            for lines in [&[][..], &rows[..]] {
                let b = r.bands(lines);
                if let Err(e) = check::check_bands(&b, tol(&frame)) {
                    panic!("{name}: {e}");
                }
                let mut rng = Rng(7);
                let a = check::agree_bands(&model, &view, &b, 20_000, &mut rng)
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
                eprintln!("{name} {:?}: {} bands, {a:?}", frame.unit, b.len());
            }
        }
    }
}

#[test]
fn random_scenes_cover_the_frame_and_agree_with_the_oracle() {
    let mut total = check::Agreement::default();
    for seed in 0..1000u64 {
        let model = random_scene(seed);
        let frame = if seed % 3 == 2 {
            Frame::PLOTTER
        } else {
            Frame::PRINTER
        };
        let view = View::new(&model.camera, frame);
        let b = Renderer::new(&model, &view).bands(&[]);
        if let Err(e) = check::check_bands(&b, tol(&frame)) {
            panic!("seed {seed}: {e}");
        }
        let mut rng = Rng(seed ^ 0xBA4D);
        let a = check::agree_bands(&model, &view, &b, 400, &mut rng)
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        total.add(a);
    }
    eprintln!("random scenes: {total:?}");
    assert!(total.checked > 350_000, "{total:?}");
    assert!(
        (total.skipped() as f64) < 1e-3 * total.checked as f64,
        "{total:?}"
    );
}

/// Each surface's darkness integral over the frame (the sum of its
/// trapezoids' area x darkness, and its area) against the ray caster's
/// Monte-Carlo estimate from uniform random points: within four standard
/// errors of the estimate, on every fixture.
#[test]
fn darkness_integrals_agree_with_monte_carlo() {
    use halftone::{raycast, Surface};
    use std::collections::HashMap;
    for name in [
        "fig7a.scene",
        "fig7b.scene",
        "fig7c.scene",
        "fig7d.scene",
        "fig7e.scene",
        "fig7f.scene",
    ] {
        let frame = Frame::PLOTTER;
        let model = fixture(name, frame);
        let view = View::new(&model.camera, frame);
        let b = halftone::render_bands(&model, &view, &[]);
        // Exact: per surface, the integral of darkness and of 1.
        let mut exact: HashMap<Surface, (f64, f64)> = HashMap::new();
        for band in b.iter() {
            for z in band.trapezoids {
                let a = z.area(band.height());
                let e = exact.entry(z.surface).or_default();
                e.0 += a * z.darkness;
                e.1 += a;
            }
        }
        let n = 200_000usize;
        let frame_area = frame.width * frame.height;
        let mut rng = Rng(0x5EED ^ name.len() as u64);
        let mut sums: HashMap<Surface, (f64, f64, f64)> = HashMap::new();
        for _ in 0..n {
            let (u, v) = (rng.f() * frame.width, rng.f() * frame.height);
            let o = raycast::sample(&model, &view, u, v);
            let e = sums.entry(o.surface).or_default();
            e.0 += o.darkness;
            e.1 += o.darkness * o.darkness;
            e.2 += 1.0;
        }
        for (surface, (d, a)) in &exact {
            let (s1, s2, c) = sums.get(surface).copied().unwrap_or_default();
            for (what, want, x1, x2) in [("darkness", *d, s1, s2), ("area", *a, c, c)] {
                // The estimate of the integral and its standard error.
                let mean = x1 / n as f64;
                let var = (x2 / n as f64 - mean * mean).max(0.0);
                let est = frame_area * mean;
                let err = frame_area * (var / n as f64).sqrt();
                assert!(
                    (est - want).abs() <= 4.0 * err + 1e-9 * frame_area,
                    "{name}: {surface:?} {what}: exact {want}, Monte Carlo {est} +- {err}"
                );
            }
        }
    }
}

/// Two ground shadows that cross in an X (a bar on the ground and a bar
/// held above it, turned the other way): the ground names no caster, so
/// the bands see one shadow where they overlap, and lit ground between
/// the arms where they part. Against the oracle, and a band shows the
/// arms apart with lit ground between. (Where two shadows part at the
/// crossing of two edges that lie inside the union, no region side
/// passes: the sweep finds such an opening only because it makes every
/// edge of the union that is not buried a side, `union_runs`. Without
/// that, fig7c and random scene 58 fail the two tests at the top of this
/// file; this X does not need it, its openings come at sides.)
#[test]
fn crossing_ground_shadows_part_and_leave_lit_ground() {
    let text = "camera { eye 0 -6 14  look_at 0 1 0  fov 50 }\n\
                light { direction 0 -1 1 }\n\
                ground { k 0.5 }\n\
                box \"low\" { size 8 0.3 0.2  rotate 25 about z  at 0 0 0 }\n\
                box \"high\" { size 8 0.3 0.2  rotate -25 about z  at 0 -1 1 }\n";
    let scene = halftone::parse_str(text, std::path::Path::new("<x>")).unwrap();
    for frame in [Frame::PRINTER, Frame::PLOTTER] {
        let model =
            halftone::resolve(&scene, &halftone::ResolveOptions { frame, tones: 20 }).unwrap();
        let view = View::new(&model.camera, frame);
        let b = Renderer::new(&model, &view).bands(&[]);
        check::check_bands(&b, tol(&frame)).unwrap();
        let mut rng = Rng(0xC0FFEE);
        let a = check::agree_bands(&model, &view, &b, 40_000, &mut rng).unwrap();
        assert!(a.checked > 39_000, "{a:?}");
        // A band with two ground shadows, lit ground between them.
        let apart = b.iter().any(|band| {
            band.trapezoids.windows(3).any(|w| {
                w.iter().all(|z| z.surface == halftone::Surface::Ground)
                    && w[0].light == halftone::Light::GROUND_SHADOW
                    && matches!(w[1].light, halftone::Light::Lit { .. })
                    && w[2].light == halftone::Light::GROUND_SHADOW
            })
        });
        assert!(apart, "{frame:?}: no band shows the two arms apart");
    }
}
