//! The stability suite (issue 6, item 5; see `docs/stability.md`): one
//! named scene per way hidden-surface and shadow methods fail, each
//! rendered at the printer plan and at a plotter plan and checked against
//! the Spans guarantees and the ray-casting oracle; perturbation and
//! rotation tests; and the stable-Rust smoke run of the fuzz targets.
//!
//! - `check`: the invariants and the oracle agreement rule (shared with
//!   the fuzz crate).
//! - `scenes`: the named scenes (`*.scene` beside this file).
//! - `perturb`: moving and rotating whole scenes changes nothing.
//! - `fuzz_smoke`: the fuzz target bodies on seeded inputs and on the kept
//!   regression inputs of `fuzz/regressions/`.

mod check;
mod exact;
mod fuzz_smoke;
mod perturb;
mod plot_check;
mod scenes;

#[path = "../../fuzz/src/targets.rs"]
mod targets;

use halftone::{Frame, Model, ResolveOptions, Scene};
use std::path::Path;

/// Every stability scene: its file name and text.
pub const SCENES: [(&str, &str); 17] = [
    ("touch_face.scene", include_str!("touch_face.scene")),
    ("touch_edge.scene", include_str!("touch_edge.scene")),
    ("touch_vertex.scene", include_str!("touch_vertex.scene")),
    ("coplanar_faces.scene", include_str!("coplanar_faces.scene")),
    (
        "scanline_vertex.scene",
        include_str!("scanline_vertex.scene"),
    ),
    ("edge_on.scene", include_str!("edge_on.scene")),
    ("light_parallel.scene", include_str!("light_parallel.scene")),
    ("light_grazing.scene", include_str!("light_grazing.scene")),
    ("eye_close.scene", include_str!("eye_close.scene")),
    (
        "frame_and_behind.scene",
        include_str!("frame_and_behind.scene"),
    ),
    ("cyclic_overlap.scene", include_str!("cyclic_overlap.scene")),
    (
        "stacked_shadows.scene",
        include_str!("stacked_shadows.scene"),
    ),
    ("scale_small.scene", include_str!("scale_small.scene")),
    ("scale_large.scene", include_str!("scale_large.scene")),
    (
        "light_along_normal.scene",
        include_str!("light_along_normal.scene"),
    ),
    ("roof_on_box.scene", include_str!("roof_on_box.scene")),
    ("row_border.scene", include_str!("row_border.scene")),
];

/// The text of the stability scene `name`.
pub fn text(name: &str) -> &'static str {
    SCENES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .unwrap_or_else(|| panic!("no stability scene {name}"))
}

/// Parses the stability scene `name`.
pub fn parse(name: &str) -> Scene {
    let file = Path::new("tests/stability").join(name);
    halftone::parse_str(text(name), &file).unwrap_or_else(|e| panic!("{name} does not parse: {e}"))
}

/// Parses and resolves the stability scene `name` for a device frame.
pub fn load(name: &str, frame: Frame, tones: u32) -> Model {
    halftone::resolve(&parse(name), &ResolveOptions { frame, tones })
        .unwrap_or_else(|e| panic!("{name} does not resolve: {e}"))
}

/// The index of the polyhedron called `name`.
pub fn index(model: &Model, name: &str) -> u32 {
    let names: Vec<&str> = model.polyhedra.iter().map(|p| &*p.name).collect();
    names
        .iter()
        .position(|n| *n == name)
        .unwrap_or_else(|| panic!("no polyhedron {name} in {names:?}")) as u32
}
