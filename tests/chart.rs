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
        let r = Row::parse(row);
        assert!(r.seconds.is_finite() && r.seconds >= 0.0, "{row}");
        let errors = [r.tone_mismatch, r.tone_far, r.mean_abs_error];
        assert!(errors.iter().all(|x| (0.0..=1.0).contains(x)), "{row}");
    }
    assert!(out.contains("Pareto"));
    // The knee is computed over the same detail series in a quick run, and
    // `detail auto` uses no more planes than it.
    auto_before_knee(&csv, "curved");
    assert!(out.contains("on or before the knee"), "{out}");
    assert!(svg.contains("knee"));
}

/// One row of the chart's CSV.
struct Row {
    scene: String,
    method: String,
    setting: String,
    planes: usize,
    seconds: f64,
    tone_mismatch: f64,
    tone_far: f64,
    mean_abs_error: f64,
    knee: bool,
}

impl Row {
    /// `scene,"method","setting",planes,seconds,tone_mismatch,
    /// tone_off_by_more_than_one,mean_abs_error,pareto,knee`.
    fn parse(row: &str) -> Row {
        let q: Vec<&str> = row.split('"').collect();
        assert_eq!(q.len(), 5, "{row}");
        let n: Vec<&str> = q[4].trim_start_matches(',').split(',').collect();
        assert_eq!(n.len(), 7, "{row}");
        let num = |i: usize| -> f64 { n[i].parse().unwrap_or_else(|_| panic!("{row}")) };
        Row {
            scene: q[0].trim_end_matches(',').to_string(),
            method: q[1].to_string(),
            setting: q[3].to_string(),
            planes: n[0].parse().unwrap(),
            seconds: num(1),
            tone_mismatch: num(2),
            tone_far: num(3),
            mean_abs_error: num(4),
            knee: n[6] == "true",
        }
    }
}

/// The `detail auto` row of `scene` in a chart CSV, after asserting that
/// it has no more planes than the knee (exactly one row, of the
/// fixed-detail series).
fn auto_before_knee(csv: &str, scene: &str) -> Row {
    let header = csv.lines().next().unwrap();
    assert!(header.ends_with(",pareto,knee"), "{header}");
    let rows: Vec<Row> = csv
        .lines()
        .skip(1)
        .map(Row::parse)
        .filter(|r| r.scene == scene)
        .collect();
    let mut knees = rows.iter().filter(|r| r.knee);
    let knee = knees.next().expect("a knee row");
    assert!(knees.next().is_none(), "one knee per scene");
    assert_eq!(knee.method, "umbra spans, fixed detail");
    let knee_planes = knee.planes;
    let knee_setting = knee.setting.clone();
    let auto = rows
        .into_iter()
        .find(|r| r.method == "umbra spans, detail auto")
        .expect("a detail auto row");
    assert!(
        auto.planes <= knee_planes,
        "detail auto ({} planes) is past the knee ({knee_setting}, {knee_planes} planes)",
        auto.planes,
    );
    auto
}

/// The committed chart (`docs/speed-accuracy.csv`) is current — its
/// `detail auto` row has the plane count resolution gives today — and
/// shows `detail auto` on or before its knee.
#[test]
fn committed_chart_has_auto_on_or_before_the_knee() {
    let csv = std::fs::read_to_string(crate::util::root().join("docs/speed-accuracy.csv")).unwrap();
    let auto = auto_before_knee(&csv, "curved");
    let scene = halftone::parse_file(&fixture("scenes/curved.scene")).unwrap();
    let model = halftone::resolve(&scene, &ResolveOptions::default()).unwrap();
    assert_eq!(
        auto.planes,
        model.stats().planes,
        "docs/speed-accuracy.csv is stale: regenerate it with `umbra chart`"
    );
    assert!(auto.tone_far <= 0.01, "{}", auto.tone_far);
}

/// Issue 6: `detail auto` on a sphere, cylinder and cone is within one tone
/// step of the exact reference on at least 99% of cells (the planes against
/// the knee: the two tests above).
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
