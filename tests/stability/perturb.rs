//! Perturbation and rotation: moving a whole scene (polyhedra, eye and
//! target) by 1e-9 changes no cell whose centre is farther than 1e-6 from a
//! span boundary, and rotating it with its camera and light (about an
//! arbitrary axis through an arbitrary point, seeded angles) leaves the
//! picture unchanged under the same rule. Built on resolved models: the
//! vertices are transformed and `Polyhedron::new` is called again.

use super::check::Rng;
use super::scenes::{compare_tones, tones};
use super::{load, SCENES};
use halftone::{Frame, Model, Polyhedron, ScanPlan, Vec3, View};

/// Cells whose centre is nearer than this to a span boundary (frame units,
/// in either render) are not compared.
const NEAR: f64 = 1e-6;

/// The scenes of the perturbation tests: all but the 1e-6 scale one, which
/// a move of 1e-9 would shift by a thousandth of its size.
fn perturbed_scenes() -> impl Iterator<Item = &'static str> {
    SCENES.iter().map(|(n, _)| *n).filter(|n| *n != "scale_small.scene")
}

/// `model` with every point (vertices, eye, target) mapped by `f` and every
/// direction (light, up) by `g`.
fn mapped(model: &Model, f: impl Fn(Vec3) -> Vec3, g: impl Fn(Vec3) -> Vec3) -> Model {
    let mut out = model.clone();
    out.polyhedra = model
        .polyhedra
        .iter()
        .map(|p| {
            let faces = p.faces.iter().map(|f| f.vertices.clone()).collect();
            Polyhedron::new(&p.name, p.k, p.vertices.iter().map(|&v| f(v)).collect(), faces)
                .unwrap_or_else(|e| panic!("{} after the move: {e}", p.name))
        })
        .collect();
    out.camera.eye = f(model.camera.eye);
    out.camera.target = f(model.camera.target);
    out.camera.up = g(model.camera.up);
    out.light = g(model.light);
    out.lines = model.lines.iter().map(|l| [f(l[0]), f(l[1])]).collect();
    out
}

/// The rotation by `angle` radians about the unit `axis` (Rodrigues).
fn rotation(axis: Vec3, angle: f64) -> impl Fn(Vec3) -> Vec3 {
    let (s, c) = angle.sin_cos();
    move |v: Vec3| v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c))
}

/// Renders both models at the printer's cell centres and asserts that no
/// cell away from boundaries differs; returns (compared, skipped).
fn same_picture(a: &Model, b: &Model, what: &str) -> (usize, usize) {
    let plan = ScanPlan::cell_centres(180);
    let ra = halftone::render(a, &View::new(&a.camera, Frame::PRINTER), &plan);
    let rb = halftone::render(b, &View::new(&b.camera, Frame::PRINTER), &plan);
    let (compared, differ, skipped) = compare_tones(&tones(&ra, 135), &tones(&rb, 135), NEAR);
    assert_eq!(differ, 0, "{what}: {differ} of {compared} cells changed");
    assert!(skipped * 100 <= compared, "{what}: {skipped} cells near boundaries");
    (compared, skipped)
}

#[test]
fn moving_the_scene_by_1e_minus_9_changes_no_cell() {
    let (mut compared, mut skipped) = (0, 0);
    for name in perturbed_scenes() {
        let m = load(name, Frame::PRINTER, 20);
        // Along the ground when there is one (the ground plane stays put).
        let d = if m.ground.is_some() { Vec3::new(1e-9, -0.6e-9, 0.0) } else { Vec3::new(0.8e-9, 0.6e-9, -1e-9) };
        for (i, d) in [d, -d, Vec3::new(-d.y, d.x, d.z)].into_iter().enumerate() {
            let moved = mapped(&m, |p| p + d, |v| v);
            let (c, s) = same_picture(&m, &moved, &format!("{name} moved by {d:?} ({i})"));
            compared += c;
            skipped += s;
        }
    }
    eprintln!("moved by 1e-9: {compared} cells compared, {skipped} skipped as near a boundary");
}

#[test]
fn rotating_the_scene_with_camera_and_light_changes_nothing() {
    let mut rng = Rng(0x5EED_0006);
    let (mut compared, mut skipped) = (0, 0);
    for name in SCENES.iter().map(|(n, _)| *n) {
        let m = load(name, Frame::PRINTER, 20);
        let scale = m.polyhedra.iter().fold(0.0f64, |a, p| a.max(p.max.max_abs()));
        for _ in 0..2 {
            // The ground plane z = 0 only turns into itself about vertical
            // axes: through an arbitrary point, by an arbitrary angle.
            let angle = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
            let through = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0) * scale;
            let r = rotation(Vec3::Z, angle);
            let turned = mapped(&m, |p| through + r(p - through), &r);
            let (c, s) = same_picture(&m, &turned, &format!("{name} turned {angle} about z"));
            compared += c;
            skipped += s;
        }
        // Without the ground, any axis: the scene floats in space.
        let mut free = m.clone();
        free.ground = None;
        for _ in 0..2 {
            let axis = loop {
                let v = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
                if v.length() > 0.2 && v.length() <= 1.0 {
                    break v.normalized().unwrap();
                }
            };
            let angle = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
            let through = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)) * scale;
            let r = rotation(axis, angle);
            let turned = mapped(&free, |p| through + r(p - through), &r);
            let (c, s) = same_picture(&free, &turned, &format!("{name} (no ground) turned {angle} about {axis:?}"));
            compared += c;
            skipped += s;
        }
    }
    eprintln!("rotated: {compared} cells compared, {skipped} skipped as near a boundary");
}
