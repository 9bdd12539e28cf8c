//! The paper's "figures on planes" on the printout: the cells a figure is
//! seen in are printed in the contrasting tone.
//!
//! A figure on a face (a window, a door, lettering: [`halftone::Figure`])
//! is seen exactly where its face is: its visible pieces come from
//! [`halftone::visible_figures`], which clips each projected segment
//! against the picture's regions of the face (nothing sampled). A printer
//! has no pen, so the figure is marked in the mesh: every cell that a
//! visible piece passes through (its open interior, not a corner or a cell
//! border it only touches) gets the **contrasting tone**:
//!
//! - the darkest tone, T - 1, on a cell of the lighter half of the ramp
//!   (tone t < T / 2: paper, lit faces);
//! - blank paper, tone 0, on a cell of the darker half (t >= T / 2: faces
//!   in shade and in shadow),
//!
//! so that a figure stays legible whatever its face's light, as the
//! paper's pen draws figures in shade and in shadow too. The mark is a
//! tone, so every output format (ASA, overstrike, ASCII, PGM, PNG) shows
//! it the same way. `umbra print --no-figures` leaves the mesh as it was
//! without figures, byte for byte ([`crate::render_tone_mesh`]).

use crate::mesh::ToneMesh;
use halftone::{Model, Point2, TrapezoidMap, View};

/// The contrasting tone of tone `t` with `tones` steps (see the module
/// docs): `tones - 1` below `tones / 2`, else 0.
pub fn contrast(t: u8, tones: u32) -> u8 {
    if u32::from(t) * 2 < tones {
        tones.saturating_sub(1).min(u32::from(u8::MAX)) as u8
    } else {
        0
    }
}

/// The cells `(column, row)` that the visible parts of `model`'s figures
/// pass through, in the picture `map` (rendered from `model` through
/// `view`, a printer frame of `columns` x `lines` cells); sorted, each
/// once.
pub fn figure_cells(
    model: &Model,
    view: &View,
    map: &TrapezoidMap,
    columns: u32,
    lines: u32,
) -> Vec<(u32, u32)> {
    let (mut cells, mut ts) = (Vec::new(), Vec::new());
    for piece in halftone::visible_figures(model, view, map) {
        for w in piece.points.windows(2) {
            segment_cells(w[0], w[1], columns, lines, &mut ts, &mut cells);
        }
    }
    cells.sort_unstable_by_key(|&(c, r)| (r, c));
    cells.dedup();
    cells
}

/// Pushes the cells of the mesh whose interior the segment `p q` (frame
/// coordinates, one unit a cell) passes through: the segment is cut where
/// it crosses a cell border, and each piece's midpoint names its cell.
/// `ts` is scratch (one buffer for all of a scene's segments).
fn segment_cells(
    p: Point2,
    q: Point2,
    columns: u32,
    lines: u32,
    ts: &mut Vec<f64>,
    out: &mut Vec<(u32, u32)>,
) {
    ts.clear();
    ts.extend([0.0, 1.0]);
    let mut crossings = |a: f64, b: f64, limit: u32| {
        let (lo, hi) = (a.min(b), a.max(b));
        if hi - lo <= 0.0 {
            return;
        }
        let first = lo.ceil().max(0.0);
        let last = hi.floor().min(f64::from(limit));
        let mut x = first;
        while x <= last {
            ts.push((x - a) / (b - a));
            x += 1.0;
        }
    };
    crossings(p.u, q.u, columns);
    crossings(p.v, q.v, lines);
    ts.retain(|t| (0.0..=1.0).contains(t));
    ts.sort_by(f64::total_cmp);
    for w in ts.windows(2) {
        // A piece shorter than 1e-9 of a cell is a corner or a touch.
        if w[1] - w[0] <= 1e-9 / (q.u - p.u).hypot(q.v - p.v).max(1e-300) {
            continue;
        }
        let t = 0.5 * (w[0] + w[1]);
        let (u, v) = (p.u + (q.u - p.u) * t, p.v + (q.v - p.v) * t);
        if u >= 0.0 && v >= 0.0 && u < f64::from(columns) && v < f64::from(lines) {
            out.push((u as u32, v as u32));
        }
    }
}

/// Marks the visible parts of `model`'s figures on `mesh` (the tone mesh of
/// the picture `map`, rendered from `model` through `view`): each cell they
/// pass through gets its [`contrast`] tone.
pub fn mark_figures(mesh: &mut ToneMesh, model: &Model, view: &View, map: &TrapezoidMap) {
    let cells = figure_cells(model, view, map, mesh.columns(), mesh.lines());
    mark_cells(mesh, &cells);
}

/// Gives each of `cells` (`(column, row)`, inside the mesh, as
/// [`figure_cells`] finds them) its [`contrast`] tone.
pub fn mark_cells(mesh: &mut ToneMesh, cells: &[(u32, u32)]) {
    let (columns, tones) = (mesh.columns() as usize, mesh.tones);
    for &(c, r) in cells {
        let i = r as usize * columns + c as usize;
        mesh.mesh.cells[i] = contrast(mesh.mesh.cells[i], tones);
    }
}

/// [`crate::render_tone_mesh`] with the model's figures marked
/// ([`mark_figures`]); without figures, the same mesh. `threads` as for
/// [`crate::render_tone_mesh_threads`].
pub fn render_tone_mesh_with_figures(
    model: &Model,
    view: &View,
    samples: crate::Samples,
    tones: u32,
    threads: usize,
) -> ToneMesh {
    if model.figures.is_empty() {
        return crate::render_tone_mesh_threads(model, view, samples, tones, threads);
    }
    let map = halftone::render_trapezoids(model, view);
    let mut mesh = match samples {
        crate::Samples::Exact => crate::area::tone_mesh_trapezoids(&map, tones),
        _ => crate::render_tone_mesh_threads(model, view, samples, tones, threads),
    };
    mark_figures(&mut mesh, model, view, &map);
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(p: (f64, f64), q: (f64, f64)) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        segment_cells(
            Point2::new(p.0, p.1),
            Point2::new(q.0, q.1),
            10,
            5,
            &mut Vec::new(),
            &mut out,
        );
        out
    }

    #[test]
    fn a_segment_marks_the_cells_it_passes_through() {
        // Along a row: one cell a column.
        assert_eq!(
            cells((0.5, 1.5), (3.5, 1.5)),
            vec![(0, 1), (1, 1), (2, 1), (3, 1)]
        );
        // A diagonal through cell corners: the cells it crosses, not the
        // ones it touches at a corner.
        assert_eq!(cells((0.0, 0.0), (3.0, 3.0)), vec![(0, 0), (1, 1), (2, 2)]);
        // On a cell border: the cells below it (a cell is [c, c+1) x [r, r+1)).
        assert_eq!(cells((0.5, 2.0), (1.5, 2.0)), vec![(0, 2), (1, 2)]);
        // Outside the mesh: nothing; half in: the inside half.
        assert!(cells((-3.0, -1.0), (-1.0, -2.0)).is_empty());
        assert_eq!(cells((-1.5, 4.5), (1.5, 4.5)), vec![(0, 4), (1, 4)]);
        assert!(cells((2.5, 5.5), (4.5, 5.5)).is_empty());
        // Inside one cell.
        assert_eq!(cells((2.2, 3.3), (2.6, 3.9)), vec![(2, 3)]);
    }

    #[test]
    fn the_contrast_is_the_far_end_of_the_ramp() {
        assert_eq!(contrast(0, 20), 19);
        assert_eq!(contrast(9, 20), 19);
        assert_eq!(contrast(10, 20), 0);
        assert_eq!(contrast(19, 20), 0);
        assert_eq!(contrast(0, 2), 1);
        assert_eq!(contrast(1, 2), 0);
        assert_eq!(contrast(1, 3), 2);
    }

    fn model(text: &str) -> (halftone::Model, View) {
        let scene = halftone::parse_str(text, std::path::Path::new("<test>")).unwrap();
        let model = halftone::resolve(&scene, &halftone::ResolveOptions::default()).unwrap();
        let view = View::new(&model.camera, halftone::Frame::PRINTER);
        (model, view)
    }

    #[test]
    fn figures_are_marked_where_their_face_is_seen_and_only_there() {
        let scene = "camera { eye 0 -10 3  look_at 0 0 1  fov 40 }
            light { direction -1 -2 3 }
            box { size 4 1 2  figure -y { rect 0.5 0.5  3 1 } }";
        let (m, view) = model(scene);
        let plain = crate::render_tone_mesh(&m, &view, crate::Samples::PerRow(4), 20);
        let marked = render_tone_mesh_with_figures(&m, &view, crate::Samples::PerRow(4), 20, 1);
        let changed: Vec<(u32, u32)> = (0..plain.lines())
            .flat_map(|r| (0..plain.columns()).map(move |c| (c, r)))
            .filter(|&(c, r)| plain.get(c, r) != marked.get(c, r))
            .collect();
        assert!(changed.len() > 20, "{} cells marked", changed.len());
        for &(c, r) in &changed {
            assert_eq!(marked.get(c, r), contrast(plain.get(c, r), 20));
        }
        // The same box hidden behind a wall: nothing marked.
        let hidden = format!("{scene}\nbox {{ size 6 0.2 4  at 0 -3 0 }}");
        let (m, view) = model(&hidden);
        let plain = crate::render_tone_mesh(&m, &view, crate::Samples::Exact, 20);
        let marked = render_tone_mesh_with_figures(&m, &view, crate::Samples::Exact, 20, 1);
        assert_eq!(plain, marked);
        // Without figures: the same mesh.
        let (m, view) = model("box { size 4 1 2 }");
        assert_eq!(
            crate::render_tone_mesh(&m, &view, crate::Samples::PerRow(1), 20),
            render_tone_mesh_with_figures(&m, &view, crate::Samples::PerRow(1), 20, 1)
        );
    }
}
