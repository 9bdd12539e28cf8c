//! The independent point oracle: brute-force ray casting that shares
//! nothing with the span code but the [`Model`] and the [`View`].
//!
//! For a frame point `(u, v)`, the ray from the eye along [`View::ray`]
//! is clipped against every polyhedron's face planes (Cyrus–Beck: the
//! largest entering `t`, the smallest leaving `t`, the face of entry), after
//! a bounding-box slab test; the nearest entry wins, else the ground
//! `z = 0` (when the eye is above it), else the background. From the hit
//! point a ray towards the light is tested against every other polyhedron:
//! the first one it meets (smallest entry distance, `t > 0`) is the caster
//! (named on a face; on the ground the sample says [`Light::GROUND_SHADOW`],
//! as the renderer does).
//! Faces and ground turned away from the light (`L.N <= 0`) are in shade
//! (which takes precedence over cast shadow). Darkness as in eq. (5):
//! `1 - k cos` when lit, 1 in shade or shadow, 0 for the background.
//!
//! It is slow (every sample tests every polyhedron) but obviously right; it
//! is the reference of the agreement tests and the "ray casting" method of
//! the speed/accuracy comparison.

use crate::geom::Vec3;
use crate::model::{Model, Polyhedron};
use crate::spans::{Light, Surface};
use crate::view::View;

/// What the oracle sees at one frame point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// The surface the ray from the eye meets first.
    pub surface: Surface,
    /// How that point is lit (the caster is the polyhedron a ray from the
    /// point towards the light meets first).
    pub light: Light,
    /// The paper's H / Hmax (eq. 5).
    pub darkness: f64,
}

/// Whether the ray `o + t d`, `t > 0`, meets the box `[min, max]` (slab
/// test).
pub(crate) fn meets_box(min: Vec3, max: Vec3, o: Vec3, d: Vec3) -> bool {
    let mut t0 = f64::NEG_INFINITY;
    let mut t1 = f64::INFINITY;
    for (lo, hi, oo, dd) in [
        (min.x, max.x, o.x, d.x),
        (min.y, max.y, o.y, d.y),
        (min.z, max.z, o.z, d.z),
    ] {
        if dd == 0.0 {
            if oo < lo || oo > hi {
                return false;
            }
        } else {
            let (a, b) = ((lo - oo) / dd, (hi - oo) / dd);
            let (a, b) = if a <= b { (a, b) } else { (b, a) };
            t0 = t0.max(a);
            t1 = t1.min(b);
        }
    }
    t0 <= t1 && t1 > 0.0
}

/// The parameter interval `[t_in, t_out]` of the ray `o + t d` inside `p`
/// and the face it enters through, if the ray meets the interior.
pub(crate) fn clip_ray(p: &Polyhedron, o: Vec3, d: Vec3) -> Option<(f64, f64, usize)> {
    // Slab test against the bounding box first.
    if !meets_box(p.min, p.max, o, d) {
        return None;
    }
    let mut t_in = f64::NEG_INFINITY;
    let mut t_out = f64::INFINITY;
    let mut face = usize::MAX;
    for (i, f) in p.planes().enumerate() {
        let denom = f.normal.dot(d);
        let dist = f.distance(o);
        if denom == 0.0 {
            if dist > 0.0 {
                return None;
            }
            continue;
        }
        let t = -dist / denom;
        if denom < 0.0 {
            if t > t_in {
                t_in = t;
                face = i;
            }
        } else if t < t_out {
            t_out = t;
        }
    }
    (t_in < t_out && t_out > 0.0 && face != usize::MAX).then_some((t_in, t_out, face))
}

/// The polyhedron nearest the ground along the light at the ground point
/// seen through `(u, v)`, if the ray meets the ground there and a shadow
/// falls on it. ([`sample`] names no caster on the ground,
/// [`Light::GROUND_SHADOW`], as the renderer does.)
pub fn ground_caster(model: &Model, view: &View, u: f64, v: f64) -> Option<u32> {
    let s = sample(model, view, u, v);
    if s.surface != Surface::Ground || s.light != Light::GROUND_SHADOW {
        return None;
    }
    let (eye, d) = (view.camera.eye, view.ray(u, v));
    let x = eye + d * (-eye.z / d.z);
    caster(model, Vec3::new(x.x, x.y, 0.0), None)
}

/// The polyhedron a ray from `x` towards the light `l` meets first,
/// skipping polyhedron `skip`.
pub(crate) fn caster(model: &Model, x: Vec3, skip: Option<usize>) -> Option<u32> {
    let mut best: Option<(f64, u32)> = None;
    for (i, p) in model.polyhedra.iter().enumerate() {
        if Some(i) == skip {
            continue;
        }
        if let Some((t_in, _, _)) = clip_ray(p, x, model.light) {
            let t = t_in.max(0.0);
            if best.is_none_or(|(b, _)| t < b) {
                best = Some((t, i as u32));
            }
        }
    }
    best.map(|(_, i)| i)
}

/// Samples the scene at frame point `(u, v)`.
pub fn sample(model: &Model, view: &View, u: f64, v: f64) -> Sample {
    let eye = view.camera.eye;
    let d = view.ray(u, v);
    let mut hit: Option<(f64, usize, usize)> = None;
    for (i, p) in model.polyhedra.iter().enumerate() {
        if let Some((t_in, _, face)) = clip_ray(p, eye, d) {
            if t_in > 0.0 && hit.is_none_or(|(t, _, _)| t_in < t) {
                hit = Some((t_in, i, face));
            }
        }
    }
    let l = model.light;
    if let Some((t, i, face)) = hit {
        let p = &model.polyhedra[i];
        let cos = p.normals[face].dot(l).min(1.0);
        let surface = Surface::Face {
            polyhedron: i as u32,
            face: face as u32,
        };
        if cos <= 0.0 {
            return Sample {
                surface,
                light: Light::Shade,
                darkness: 1.0,
            };
        }
        let x = eye + d * t;
        return match caster(model, x, Some(i)) {
            Some(c) => Sample {
                surface,
                light: Light::Shadow { caster: c },
                darkness: 1.0,
            },
            None => Sample {
                surface,
                light: Light::Lit { cos },
                darkness: 1.0 - p.k * cos,
            },
        };
    }
    if let Some(g) = model.ground {
        if eye.z > 0.0 && d.z < 0.0 {
            let surface = Surface::Ground;
            if l.z <= 0.0 {
                return Sample {
                    surface,
                    light: Light::Shade,
                    darkness: 1.0,
                };
            }
            let t = -eye.z / d.z;
            let x = eye + d * t;
            let x = Vec3::new(x.x, x.y, 0.0);
            return match caster(model, x, None) {
                Some(_) => Sample {
                    surface,
                    light: Light::GROUND_SHADOW,
                    darkness: 1.0,
                },
                None => Sample {
                    surface,
                    light: Light::Lit { cos: l.z },
                    darkness: 1.0 - g.k * l.z,
                },
            };
        }
    }
    Sample {
        surface: Surface::Background,
        light: Light::None,
        darkness: 0.0,
    }
}

/// The darkness of a `columns` x `rows` mesh of unit cells on the view's
/// frame, each the mean of `n` x `n` samples spread over the cell (`n = 1`:
/// the cell centre), row after row from the top.
pub fn darkness_mesh(model: &Model, view: &View, columns: u32, rows: u32, n: u32) -> Vec<f64> {
    let n = n.max(1);
    let (sx, sy) = (
        view.frame.width / columns.max(1) as f64,
        view.frame.height / rows.max(1) as f64,
    );
    let mut out = Vec::with_capacity(columns as usize * rows as usize);
    for r in 0..rows {
        for c in 0..columns {
            let mut sum = 0.0;
            for j in 0..n {
                for i in 0..n {
                    let u = (c as f64 + (i as f64 + 0.5) / n as f64) * sx;
                    let v = (r as f64 + (j as f64 + 0.5) / n as f64) * sy;
                    sum += sample(model, view, u, v).darkness;
                }
            }
            out.push(sum / (n * n) as f64);
        }
    }
    out
}

/// The tone mesh with `tones` steps: tone `t = min(T - 1, floor(T d))` of
/// each cell's darkness `d` from [`darkness_mesh`].
pub fn tone_mesh(
    model: &Model,
    view: &View,
    columns: u32,
    rows: u32,
    n: u32,
    tones: u32,
) -> Vec<u32> {
    let t = tones.max(1);
    darkness_mesh(model, view, columns, rows, n)
        .into_iter()
        .map(|d| ((t as f64 * d).floor().max(0.0) as u32).min(t - 1))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Camera, Ground};
    use crate::view::Frame;

    fn cube(min: Vec3, s: f64) -> Polyhedron {
        let v = |x: f64, y: f64, z: f64| min + Vec3::new(x, y, z) * s;
        Polyhedron::new(
            "cube",
            0.5,
            vec![
                v(0.0, 0.0, 0.0),
                v(1.0, 0.0, 0.0),
                v(1.0, 1.0, 0.0),
                v(0.0, 1.0, 0.0),
                v(0.0, 0.0, 1.0),
                v(1.0, 0.0, 1.0),
                v(1.0, 1.0, 1.0),
                v(0.0, 1.0, 1.0),
            ],
            vec![
                vec![0, 3, 2, 1],
                vec![4, 5, 6, 7],
                vec![0, 1, 5, 4],
                vec![1, 2, 6, 5],
                vec![2, 3, 7, 6],
                vec![3, 0, 4, 7],
            ],
        )
        .unwrap()
    }

    #[test]
    fn cube_on_ground_from_above() {
        let model = Model {
            polyhedra: vec![cube(Vec3::new(-0.5, -0.5, 0.0), 1.0)],
            ground: Some(Ground { k: 0.8 }),
            light: Vec3::new(0.6, 0.0, 0.8),
            camera: Camera {
                eye: Vec3::new(0.0, 0.0, 10.0),
                target: Vec3::ZERO,
                up: Vec3::Y,
                fov_deg: 40.0,
            },
            lines: Vec::new(),
            figures: Vec::new(),
        };
        let view = View::new(&model.camera, Frame::plotter(100.0, 100.0));
        let centre = sample(&model, &view, 50.0, 50.0);
        assert_eq!(
            centre.surface,
            Surface::Face {
                polyhedron: 0,
                face: 1
            }
        );
        assert!((centre.darkness - (1.0 - 0.5 * 0.8)).abs() < 1e-12);
        // Light from +x: the shadow falls towards -x (left on the page,
        // as right = +x when looking down with up = +y).
        let p = view.project(Vec3::new(-0.7, 0.0, 0.0)).unwrap();
        let s = sample(&model, &view, p.u, p.v);
        assert_eq!(s.surface, Surface::Ground);
        assert_eq!(s.light, Light::GROUND_SHADOW);
        let p = view.project(Vec3::new(0.7, 0.0, 0.0)).unwrap();
        let s = sample(&model, &view, p.u, p.v);
        assert_eq!(s.light, Light::Lit { cos: 0.8 });
        assert_eq!(sample(&model, &view, 0.0, 0.0).surface, Surface::Ground);
        let mesh = tone_mesh(&model, &view, 10, 10, 2, 20);
        assert_eq!(mesh.len(), 100);
        assert!(mesh.iter().all(|&t| t < 20));
    }
}
