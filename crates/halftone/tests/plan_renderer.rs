//! The renderer built for one scan plan ([`Renderer::for_plan`], a
//! [`halftone::render::PlanRenderer`], what
//! `render` and `umbra print` use) leaves out the front faces and ground
//! shadows that no line of the plan meets, and the shadows on those faces.
//! Scanning that plan must give the spans of the renderer that keeps them
//! all ([`Renderer::new`]), bit for bit: on the paper's fixtures, a
//! box grid whose boxes are smaller than the space between two lines,
//! the grazing forest and seeded random scenes (each also under a low
//! sun), for plans of one and four lines a row, a few lines, and lines
//! exactly at the frame heights of the vertices (where a face's `v` range
//! ends on a line).

mod common;

use common::{box_grid, cuboid, low_sun, random_scene};
use halftone::render::Renderer;
use halftone::{Frame, Model, ScanPlan, Vec3, View};

fn model(path: &str, frame: Frame) -> Model {
    let path = format!("{}/../../fixtures/{path}", env!("CARGO_MANIFEST_DIR"));
    let scene = halftone::parse_file(std::path::Path::new(&path)).unwrap();
    halftone::resolve(&scene, &halftone::ResolveOptions { frame, tones: 20 }).unwrap()
}

/// Lines at the frame heights of (some of) the vertices in the frame,
/// sorted, without repeats.
fn vertex_lines(m: &Model, view: &View, frame: Frame, most: usize) -> ScanPlan {
    let mut lines: Vec<f64> = m
        .polyhedra
        .iter()
        .flat_map(|p| p.vertices.iter())
        .filter_map(|&x| view.project(x))
        .map(|q| q.v)
        .filter(|v| (0.0..=frame.height).contains(v))
        .collect();
    lines.sort_by(f64::total_cmp);
    lines.dedup();
    let step = lines.len().div_ceil(most).max(1);
    ScanPlan {
        lines: lines.into_iter().step_by(step).collect(),
    }
}

/// Every other line of `plan`, from the `first`.
fn every_other(plan: ScanPlan, first: usize) -> ScanPlan {
    ScanPlan {
        lines: plan.lines.into_iter().skip(first).step_by(2).collect(),
    }
}

/// Returns how many of the full renderer's front faces the plan's renderer
/// left out, summed over the plans.
fn same_spans(m: &Model, frame: Frame, what: &str) -> usize {
    let view = View::new(&m.camera, frame);
    let all = Renderer::new(m, &view);
    let rows = frame.height.ceil() as u32;
    let mut few = ScanPlan::uniform(frame.height, 7);
    // Not in order: the renderer sorts its copy.
    few.lines.reverse();
    let plans = [
        ("one a row", ScanPlan::per_row(rows, 1)),
        ("four a row", ScanPlan::per_row(rows, 4)),
        ("seven", few),
        ("at vertices", vertex_lines(m, &view, frame, 400)),
        (
            "at every other vertex",
            every_other(vertex_lines(m, &view, frame, 800), 0),
        ),
        (
            "at the others",
            every_other(vertex_lines(m, &view, frame, 800), 1),
        ),
    ];
    let mut left_out = 0;
    for (name, plan) in plans {
        let cut = Renderer::for_plan(m, &view, &plan, 1);
        assert_eq!(
            format!("{:?}", cut.scan(1)),
            format!("{:?}", all.scan(&plan)),
            "{what}, {name}: spans"
        );
        left_out += all.counts().0 - cut.counts().0;
    }
    left_out
}

#[test]
fn fixtures_and_scale_scenes_scan_the_same() {
    let mut left_out = 0;
    for name in ["fig7a", "fig7b", "fig7c", "fig7d", "fig7e", "fig7f"] {
        let m = model(&format!("paper/{name}.scene"), Frame::PRINTER);
        left_out += same_spans(&m, Frame::PRINTER, name);
        left_out += same_spans(&low_sun(&m, 6.0), Frame::PRINTER, name);
    }
    let m = model("scale/forest-grazing-1k.scene", Frame::PRINTER);
    same_spans(&m, Frame::PRINTER, "forest-grazing-1k");
    // Boxes smaller than the space between two lines: the case it is for.
    let grid = box_grid(10_000);
    let grid_left_out = same_spans(&grid, Frame::PRINTER, "10 000 boxes");
    assert!(grid_left_out > 1_000, "left out {grid_left_out}");
    assert!(left_out > 0);
}

#[test]
fn random_scenes_scan_the_same() {
    let mut left_out = 0;
    for seed in 0..150 {
        let m = random_scene(seed);
        for frame in [Frame::PRINTER, Frame::PLOTTER] {
            left_out += same_spans(&m, frame, &format!("scene {seed}"));
            left_out += same_spans(&low_sun(&m, 4.0), frame, &format!("scene {seed}, low sun"));
        }
    }
    assert!(left_out > 0, "no random scene had a face between lines");
}

/// `render` and `render_threads` (which build the plan's renderer) give
/// the spans of the full renderer, on one thread and two.
#[test]
fn render_is_the_full_renderers_scan() {
    let grid = box_grid(3_000);
    let frame = Frame::PRINTER;
    let view = View::new(&grid.camera, frame);
    let plan = ScanPlan::per_row(frame.height.ceil() as u32, 4);
    let want = format!("{:?}", Renderer::new(&grid, &view).scan(&plan));
    assert_eq!(format!("{:?}", halftone::render(&grid, &view, &plan)), want);
    for threads in [1, 2] {
        assert_eq!(
            format!(
                "{:?}",
                halftone::render_threads(&grid, &view, &plan, threads)
            ),
            want,
            "{threads} threads"
        );
    }
}

/// Boxes seen square on, the eye a little above them: their edges across
/// the view are level in the frame, so the faces above and below such an
/// edge both end on it, and the plan at the vertices has lines exactly
/// there (a face must be kept when a line lies at either end of its range).
#[test]
fn level_edges_on_the_lines() {
    let mut polyhedra = Vec::new();
    for i in 0..4 {
        let x = i as f64 * 1.5;
        let h = 1.0 + 0.25 * i as f64;
        polyhedra.push(cuboid(
            &format!("b{i}"),
            Vec3::new(x, 0.0, 0.0),
            Vec3::new(x + 1.0, 1.0 + 0.5 * i as f64, h),
        ));
    }
    let mut left_out = 0;
    for eye_z in [1.7, 2.5, 4.0] {
        let m = common::model(
            polyhedra.clone(),
            Vec3::new(2.75, -9.0, eye_z),
            Vec3::new(2.75, 0.5, 0.8),
            Vec3::new(-0.3, -0.6, 1.0),
            true,
        );
        for frame in [Frame::PRINTER, Frame::PLOTTER] {
            let view = View::new(&m.camera, frame);
            let all = Renderer::new(&m, &view);
            // Each vertex level alone: the faces that end there have no
            // other line.
            let levels = vertex_lines(&m, &view, frame, usize::MAX);
            assert!(levels.lines.len() >= 8, "{:?}", levels.lines);
            for &v in &levels.lines {
                let plan = ScanPlan { lines: vec![v] };
                let cut = Renderer::for_plan(&m, &view, &plan, 1);
                assert_eq!(
                    format!("{:?}", cut.scan(1)),
                    format!("{:?}", all.scan(&plan)),
                    "eye at z {eye_z}, line at {v}"
                );
                left_out += all.counts().0 - cut.counts().0;
            }
        }
    }
    assert!(left_out > 0);
}
