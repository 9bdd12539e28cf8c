//! Perturbation and rotation: moving a whole scene (polyhedra, eye and
//! target) by 1e-9 changes no cell whose centre is farther than 1e-6 from a
//! span boundary, and rotating it with its camera and light (about an
//! arbitrary axis through an arbitrary point, seeded angles) leaves the
//! picture unchanged under the same rule. Built on resolved models: the
//! vertices are transformed and `Polyhedron::new` is called again.

use super::check::{mapped, Rng};
use super::scenes::{compare_pictures, Picture};
use super::{load, SCENES};
use halftone::{Frame, Model, ScanPlan, Vec3, View};

/// Cells whose centre is nearer than this to a span boundary (frame units,
/// in either render) are not compared.
const NEAR: f64 = 1e-6;

/// The scenes of the perturbation tests: all but the 1e-6 scale one, which
/// a move of 1e-9 would shift by a thousandth of its size.
fn perturbed_scenes() -> impl Iterator<Item = &'static str> {
    SCENES
        .iter()
        .map(|(n, _)| *n)
        .filter(|n| *n != "scale_small.scene")
}

/// The rotation by `angle` radians about the unit `axis` (Rodrigues).
fn rotation(axis: Vec3, angle: f64) -> impl Fn(Vec3) -> Vec3 {
    let (s, c) = angle.sin_cos();
    move |v: Vec3| v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c))
}

/// Renders both models at the printer's cell centres and asserts that no
/// cell away from boundaries differs; returns (compared, skipped).
fn same_picture(a: &Model, b: &Model, what: &str) -> Result<(usize, usize), String> {
    let plan = ScanPlan::cell_centres(180);
    let (va, vb) = (
        View::new(&a.camera, Frame::PRINTER),
        View::new(&b.camera, Frame::PRINTER),
    );
    let ra = halftone::render(a, &va, &plan);
    let rb = halftone::render(b, &vb, &plan);
    let c = compare_pictures(
        &Picture {
            model: a,
            view: &va,
            spans: &ra,
        },
        &Picture {
            model: b,
            view: &vb,
            spans: &rb,
        },
        NEAR,
        135,
    );
    if c.differ > 0 {
        return Err(format!(
            "{what}: {} of {} cells changed; {}",
            c.differ,
            c.compared,
            c.first.as_deref().unwrap_or("")
        ));
    }
    let skipped = c.near_span + c.near_oracle;
    if skipped * 100 > c.compared {
        return Err(format!("{what}: too many cells near boundaries: {c:?}"));
    }
    Ok((c.compared, skipped))
}

/// Adds up the outcomes; fails with every failure listed.
#[derive(Default)]
struct Tally {
    compared: usize,
    skipped: usize,
    failures: Vec<String>,
}

impl Tally {
    fn add(&mut self, r: Result<(usize, usize), String>) {
        match r {
            Ok((c, s)) => {
                self.compared += c;
                self.skipped += s;
            }
            Err(e) => self.failures.push(e),
        }
    }
    fn finish(self, what: &str) {
        eprintln!(
            "{what}: {} cells compared, {} skipped as near a boundary",
            self.compared, self.skipped
        );
        assert!(
            self.failures.is_empty(),
            "{what}: {} failures:\n{}",
            self.failures.len(),
            self.failures.join("\n")
        );
    }
}

#[test]
fn moving_the_scene_by_1e_minus_9_changes_no_cell() {
    let mut tally = Tally::default();
    for name in perturbed_scenes() {
        let m = load(name, Frame::PRINTER, 20);
        // Along the ground when there is one (the ground plane stays put).
        let d = if m.ground.is_some() {
            Vec3::new(1e-9, -0.6e-9, 0.0)
        } else {
            Vec3::new(0.8e-9, 0.6e-9, -1e-9)
        };
        for (i, d) in [d, -d, Vec3::new(-d.y, d.x, d.z)].into_iter().enumerate() {
            let moved = mapped(&m, |p| p + d, |v| v);
            tally.add(same_picture(
                &m,
                &moved,
                &format!("{name} moved by {d:?} ({i})"),
            ));
        }
    }
    tally.finish("moved by 1e-9");
}

#[test]
fn rotating_the_scene_with_camera_and_light_changes_nothing() {
    let mut tally = Tally::default();
    for name in SCENES.iter().map(|(n, _)| *n) {
        // Seeded per scene, so each scene's angles do not depend on the others.
        let mut rng = Rng(name
            .bytes()
            .fold(0x5EED_0006, |h, b| h.rotate_left(7) ^ b as u64));
        let m = load(name, Frame::PRINTER, 20);
        let scale = m
            .polyhedra
            .iter()
            .fold(0.0f64, |a, p| a.max(p.max.max_abs()));
        for _ in 0..2 {
            // The ground plane z = 0 only turns into itself about vertical
            // axes: through an arbitrary point, by an arbitrary angle.
            let angle = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
            let through = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0) * scale;
            let r = rotation(Vec3::Z, angle);
            let turned = mapped(&m, |p| through + r(p - through), &r);
            tally.add(same_picture(
                &m,
                &turned,
                &format!("{name} turned {angle} about z through {through:?}"),
            ));
        }
        // Without the ground, any axis: the scene floats in space.
        let mut free = m.clone();
        free.ground = None;
        for _ in 0..2 {
            let axis = loop {
                let v = Vec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                );
                if v.length() > 0.2 && v.length() <= 1.0 {
                    break v.normalized().unwrap();
                }
            };
            let angle = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
            let through = Vec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ) * scale;
            let r = rotation(axis, angle);
            let turned = mapped(&free, |p| through + r(p - through), &r);
            tally.add(same_picture(
                &free,
                &turned,
                &format!("{name} (no ground) turned {angle} about {axis:?} through {through:?}"),
            ));
        }
    }
    tally.finish("rotated");
}

/// The one case the rotation sweep found (see docs/stability.md, "What
/// they found"): light_parallel.scene without ground, turned so that the
/// light, exactly parallel to four faces of each box before, is parallel
/// to them only up to rounding. Box `b`'s shadow on box `a`'s face towards
/// the light goes missing on 9 cells: the spans say lit (cos 1) where the
/// oracle, before and after the turn, says shadow of `b`.
fn light_parallel_turned() -> Model {
    let mut m = load("light_parallel.scene", Frame::PRINTER, 20);
    m.ground = None;
    let axis = Vec3::new(
        -0.5974556397102682,
        -0.7535617436362273,
        -0.2742106072097199,
    );
    let through = Vec3::new(
        -0.002436870043594608,
        0.9039314302912806,
        0.31907132158670837,
    );
    let r = rotation(axis, -0.688993226499468);
    mapped(&m, |p| through + r(p - through), &r)
}

#[test]

fn regression_rotated_parallel_light_keeps_the_shadow() {
    let m = light_parallel_turned();
    let view = View::new(&m.camera, Frame::PRINTER);
    let plan = ScanPlan::cell_centres(180);
    let spans = halftone::render(&m, &view, &plan);
    super::check::check_spans(&spans, &plan.lines).unwrap();
    let a = super::check::agree(&m, &view, &spans, 135, 0, &mut Rng(1))
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("{a:?}");
}
