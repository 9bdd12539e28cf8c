//! The scan on several threads gives the serial scan's spans bit for bit
//! (issue 13): on the paper's fixtures, a scale fixture and seeded random
//! scenes, with sorted and unsorted plans, on 2, 3 and 7 threads; and the
//! light pass on several threads makes the same renderer.

mod common;

use common::{low_sun, random_scene};
use halftone::render::Renderer;
use halftone::{Frame, Model, ScanPlan, Spans, View};

fn model(path: &str, frame: Frame) -> Model {
    let path = format!("{}/../../fixtures/{path}", env!("CARGO_MANIFEST_DIR"));
    let scene = halftone::parse_file(std::path::Path::new(&path)).unwrap();
    halftone::resolve(&scene, &halftone::ResolveOptions { frame, tones: 20 }).unwrap()
}

/// Every bit of the spans (`Debug` prints each float's shortest
/// round-trip form, so it tells apart any two different values, -0 and 0
/// included).
fn bits(s: &Spans) -> String {
    format!("{s:?}")
}

fn plans(frame: &Frame) -> Vec<ScanPlan> {
    let rows = frame.height.ceil() as u32;
    let mut shuffled = ScanPlan::per_row(rows, 2);
    shuffled.lines.reverse();
    shuffled.lines.swap(0, 7);
    vec![
        ScanPlan::per_row(rows, 4),
        ScanPlan::cell_centres(rows),
        ScanPlan::uniform(frame.height, 37),
        shuffled,
    ]
}

fn same_on_threads(model: &Model, frame: Frame, what: &str) {
    let view = View::new(&model.camera, frame);
    let r = Renderer::new(model, &view);
    for plan in plans(&frame) {
        let serial = bits(&r.scan(&plan));
        for threads in [2, 3, 7] {
            assert_eq!(
                bits(&r.scan_split(&plan, threads)),
                serial,
                "{what}: {threads} threads, {} lines",
                plan.lines.len()
            );
        }
        assert_eq!(bits(&r.scan_threads(&plan, 2)), serial, "{what}");
    }
}

#[test]
fn fixtures_scan_the_same_on_any_number_of_threads() {
    for name in ["fig7a", "fig7b", "fig7c", "fig7d", "fig7e", "fig7f"] {
        for frame in [Frame::PRINTER, Frame::PLOTTER] {
            let m = model(&format!("paper/{name}.scene"), frame);
            same_on_threads(&m, frame, name);
        }
    }
    let m = model("scale/boxes-1k.scene", Frame::PRINTER);
    same_on_threads(&m, Frame::PRINTER, "boxes-1k");
}

#[test]
fn random_scenes_scan_the_same_on_any_number_of_threads() {
    for seed in 0..200 {
        let m = random_scene(seed);
        same_on_threads(&m, Frame::PRINTER, &format!("random scene {seed}"));
    }
}

/// The view pass, the light pass and the ground shadows on several threads
/// ([`Renderer::for_scan_light_threads`], every size) make the one-thread
/// renderer, edge for edge and shadow for shadow (its `Debug` form, every
/// float included), and so the same spans.
fn same_light_pass_on_threads(model: &Model, frame: Frame, what: &str) {
    let view = View::new(&model.camera, frame);
    let serial = Renderer::new(model, &view);
    let want = format!("{serial:?}");
    let plan = ScanPlan::per_row(frame.height.ceil() as u32, 4);
    let spans = bits(&serial.scan(&plan));
    for threads in [2, 3, 5] {
        let r = Renderer::for_scan_light_threads(model, &view, threads);
        assert!(
            format!("{r:?}") == want,
            "{what}: light pass on {threads} threads"
        );
        assert_eq!(bits(&r.scan(&plan)), spans, "{what}: {threads} threads");
    }
}

#[test]
fn the_light_pass_makes_the_same_renderer_on_any_number_of_threads() {
    for name in ["fig7a", "fig7b", "fig7c", "fig7d", "fig7e", "fig7f"] {
        let m = model(&format!("paper/{name}.scene"), Frame::PRINTER);
        same_light_pass_on_threads(&m, Frame::PRINTER, name);
        same_light_pass_on_threads(
            &low_sun(&m, 5.0),
            Frame::PRINTER,
            &format!("{name}, low sun"),
        );
    }
    let m = model("scale/forest-grazing-1k.scene", Frame::PRINTER);
    same_light_pass_on_threads(&m, Frame::PRINTER, "forest-grazing-1k");
    for seed in 0..60 {
        let m = random_scene(seed);
        same_light_pass_on_threads(&m, Frame::PRINTER, &format!("random scene {seed}"));
        let g = low_sun(&m, 6.0);
        same_light_pass_on_threads(&g, Frame::PRINTER, &format!("random scene {seed}, low sun"));
    }
}
