//! The span code against the independent ray-casting oracle on seeded
//! random scenes of non-interpenetrating polyhedra.

mod common;

use common::{agree, check_spans, random_scene, Agreement, Rng};
use halftone::render::Renderer;
use halftone::{Frame, ScanPlan, View};

/// Relative distance (to the frame size) within which a sample point
/// counts as on a span boundary and is not compared.
const BOUNDARY: f64 = 1e-7;

fn run_seeds(seeds: std::ops::Range<u64>, lines: u32) -> Agreement {
    let mut total = Agreement::default();
    for seed in seeds {
        let model = random_scene(seed);
        let frame = if seed % 3 == 2 { Frame::PLOTTER } else { Frame::PRINTER };
        let view = View::new(&model.camera, frame);
        let plan = ScanPlan::uniform(frame.height, lines);
        let spans = Renderer::new(&model, &view).scan(&plan);
        check_spans(&spans, lines as usize);
        let mut rng = Rng(seed ^ 0xABCD);
        let tol = BOUNDARY * frame.width.max(frame.height);
        let a = agree(&model, &view, &spans, 135, 8, &mut rng, tol, &format!("seed {seed}"));
        total.checked += a.checked;
        total.skipped += a.skipped;
    }
    total
}

#[test]
fn random_scenes_agree_with_the_oracle() {
    let a = run_seeds(0..1000, 9);
    eprintln!("oracle agreement: {} points checked, {} skipped as near a boundary", a.checked, a.skipped);
    assert!(a.checked > 1_000_000);
    assert!((a.skipped as f64) < 1e-3 * a.checked as f64, "{a:?}");
}
