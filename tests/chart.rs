//! End-to-end tests of `umbra chart`, and the `detail auto` acceptance
//! check against the exact curved reference.

use crate::util::{fixture, ok, tempdir};
use halftone::{exact, Frame, ResolveOptions, ScanPlan, View};
use lineprinter::mesh::{darkness_mesh, tone_of, Sampling, DEFAULT_SAMPLES};

#[test]
fn chart_quick_writes_csv_and_svg() {
    let dir = tempdir();
    let out = ok(dir.path(), &["chart", "--quick", "--out", "c.svg"]);
    let csv = std::fs::read_to_string(dir.path().join("c.csv")).unwrap();
    let svg = std::fs::read_to_string(dir.path().join("c.svg")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("scene,method,setting,planes,seconds,tone_mismatch"),
        "{header}"
    );
    for method in [
        "umbra spans",
        "ray casting",
        "z-buffer + shadow map",
        "umbra spans, detail auto",
    ] {
        assert!(
            csv.lines().any(|l| l.contains(&format!(",\"{method}\","))),
            "no {method} row:\n{csv}"
        );
        let legend = method.replace(", detail auto", "");
        assert!(svg.contains(&legend), "the chart's legend names {legend}");
    }
    assert!(svg.contains("detail auto"));
    assert!(svg.starts_with("<svg") && svg.contains("time per render"));
    // Every row has a finite time and errors in [0, 1].
    for row in csv.lines().skip(1) {
        let f: Vec<&str> = row.rsplitn(5, ',').collect();
        let nums: Vec<f64> = f[1..4].iter().map(|x| x.parse().unwrap()).collect();
        assert!(nums.iter().all(|x| (0.0..=1.0).contains(x)), "{row}");
    }
    assert!(out.contains("Pareto"));
}

/// Issue 6: `detail auto` on a sphere, cylinder and cone is within one tone
/// step of the exact reference on at least 99% of cells.
#[test]
fn detail_auto_is_within_one_tone_of_the_true_curves() {
    let scene = halftone::parse_file(&fixture("scenes/curved.scene")).unwrap();
    let frame = Frame::PRINTER;
    let model = halftone::resolve(&scene, &ResolveOptions { frame, tones: 20 }).unwrap();
    assert!(model.polyhedra.iter().all(|p| p.curved.is_some()));
    let view = View::new(&model.camera, frame);
    let spans = halftone::render(&model, &view, &ScanPlan::per_row(180, DEFAULT_SAMPLES));
    let mesh = darkness_mesh(&spans, Sampling::Area);
    let reference = exact::Reference::new(&model).darkness_mesh(&view, 135, 180, 6);
    let mut far = 0;
    for r in 0..180 {
        for c in 0..135 {
            let a = tone_of(mesh.get(c, r), 20) as i32;
            let b = tone_of(reference[(r * 135 + c) as usize], 20) as i32;
            far += usize::from((a - b).abs() > 1);
        }
    }
    let fraction = far as f64 / (135.0 * 180.0);
    assert!(
        fraction <= 0.01,
        "{far} cells ({:.2}%) are more than one tone off",
        fraction * 100.0
    );
}
