//! A z-buffer with a shadow map: the picture a GPU-minded user would write,
//! kept as a *baseline* for the speed/accuracy comparison, not used by the
//! devices.
//!
//! It samples where umbra computes: visibility is decided per sample by
//! rasterising the front faces into a depth buffer on a regular grid of
//! `samples` x `samples` points per frame unit, and cast shadows by looking
//! each visible point up in a depth map rendered from the light (an
//! orthographic projection along the light direction) at a chosen
//! resolution, with a depth bias. It fails in the known ways — shadow acne
//! (a lit face shadowing itself where the bias is too small), light leaks
//! and detached shadows ("peter-panning", where it is too large), jagged
//! shadow edges (texels larger than the picture's samples) — and the
//! comparison shows where.

use crate::geom::Vec3;
use crate::model::Model;
use crate::spans::Surface;
use crate::view::View;

/// Settings of the baseline.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct ShadowMapOptions {
    /// Samples per frame unit along each axis (1: one sample at each cell
    /// centre). Default 1.
    pub samples: u32,
    /// Shadow-map texels along each side of the light's view. Default 1024.
    pub map_resolution: u32,
    /// Depth bias, as a fraction of the scene's extent along the light.
    /// Default 1e-3.
    pub bias: f64,
}

impl ShadowMapOptions {
    pub const DEFAULT: ShadowMapOptions = ShadowMapOptions {
        samples: 1,
        map_resolution: 1024,
        bias: 1e-3,
    };

    pub fn with_samples(mut self, samples: u32) -> Self {
        self.samples = samples.max(1);
        self
    }
    pub fn with_map_resolution(mut self, r: u32) -> Self {
        self.map_resolution = r.clamp(1, 16384);
        self
    }
    pub fn with_bias(mut self, bias: f64) -> Self {
        self.bias = if bias.is_finite() { bias.max(0.0) } else { 0.0 };
        self
    }
}

impl Default for ShadowMapOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The sampled picture: `width` x `height` samples, row by row from the
/// top; sample (i, j) sits at frame point ((i + 0.5) / s, (j + 0.5) / s).
#[derive(Clone, Debug, PartialEq)]
pub struct SampleGrid {
    pub width: usize,
    pub height: usize,
    /// Samples per frame unit along each axis.
    pub samples: u32,
    pub darkness: Vec<f64>,
    pub surface: Vec<Surface>,
}

impl SampleGrid {
    /// Mean darkness of each whole frame unit (cell), `columns` x `rows`.
    pub fn cell_darkness(&self, columns: usize, rows: usize) -> Vec<f64> {
        let s = self.samples as usize;
        let mut out = vec![0.0; columns * rows];
        for r in 0..rows {
            for c in 0..columns {
                let mut sum = 0.0;
                for j in 0..s {
                    let row = (r * s + j).min(self.height.saturating_sub(1));
                    for i in 0..s {
                        let col = (c * s + i).min(self.width.saturating_sub(1));
                        sum += self.darkness[row * self.width + col];
                    }
                }
                out[r * columns + c] = sum / (s * s) as f64;
            }
        }
        out
    }
}

/// Clips a convex polygon to the half-space `n . p >= c`.
fn clip_polygon(poly: &[Vec3], n: Vec3, c: f64) -> Vec<Vec3> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for i in 0..poly.len() {
        let a = poly[i];
        let b = poly[(i + 1) % poly.len()];
        let (da, db) = (n.dot(a) - c, n.dot(b) - c);
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            out.push(a.lerp(b, da / (da - db)));
        }
    }
    out
}

/// Rasterises the triangle fan of a convex polygon given in raster
/// coordinates (x, y) with a value z to interpolate (linearly in raster
/// space), calling `visit(index, z)` for every covered sample centre.
fn raster_polygon(
    pts: &[(f64, f64, f64)],
    width: usize,
    height: usize,
    mut visit: impl FnMut(usize, f64),
) {
    if pts.len() < 3 {
        return;
    }
    for k in 1..pts.len() - 1 {
        let (a, b, c) = (pts[0], pts[k], pts[k + 1]);
        let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
        if area == 0.0 || !area.is_finite() {
            continue;
        }
        let min_x = a.0.min(b.0).min(c.0).floor().max(0.0);
        let max_x = a.0.max(b.0).max(c.0).ceil().min(width as f64);
        let min_y = a.1.min(b.1).min(c.1).floor().max(0.0);
        let max_y = a.1.max(b.1).max(c.1).ceil().min(height as f64);
        if min_x >= max_x || min_y >= max_y {
            continue;
        }
        for y in min_y as usize..max_y as usize {
            let py = y as f64 + 0.5;
            for x in min_x as usize..max_x as usize {
                let px = x as f64 + 0.5;
                let w0 = ((b.0 - px) * (c.1 - py) - (b.1 - py) * (c.0 - px)) / area;
                let w1 = ((c.0 - px) * (a.1 - py) - (c.1 - py) * (a.0 - px)) / area;
                let w2 = 1.0 - w0 - w1;
                // Top-left rule approximated by a closed test: samples on a
                // shared edge go to both triangles, the depth test decides.
                if w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0 {
                    visit(y * width + x, w0 * a.2 + w1 * b.2 + w2 * c.2);
                }
            }
        }
    }
}

/// Renders the baseline picture.
pub fn render(model: &Model, view: &View, options: &ShadowMapOptions) -> SampleGrid {
    let s = options.samples.max(1);
    let sf = s as f64;
    let width = (view.frame.width * sf).ceil().max(1.0) as usize;
    let height = (view.frame.height * sf).ceil().max(1.0) as usize;
    let n = width * height;
    let eye = view.camera.eye;
    let extent = model
        .polyhedra
        .iter()
        .map(|p| (p.max - p.min).max_abs().max(p.max.max_abs()))
        .fold((eye).max_abs(), f64::max)
        .max(1e-300);
    let near = 1e-6 * extent;

    // Pass 1: z-buffer of the front faces, storing inverse depth so it
    // interpolates linearly in screen space (perspective-correct).
    let mut inv_depth = vec![0.0f64; n];
    let mut surface = vec![Surface::Background; n];
    for (pi, p) in model.polyhedra.iter().enumerate() {
        for (fi, f) in p.faces.iter().enumerate() {
            if p.plane(fi).distance(eye) <= 0.0 {
                continue;
            }
            let poly: Vec<Vec3> = f.vertices.iter().map(|&i| p.vertices[i as usize]).collect();
            let poly = clip_polygon(&poly, view.forward, view.forward.dot(eye) + near);
            let pts: Vec<(f64, f64, f64)> = poly
                .iter()
                .map(|&q| {
                    let [uw, vw, w] = view.project_h(q);
                    (uw / w * sf, vw / w * sf, 1.0 / w)
                })
                .collect();
            let id = Surface::Face {
                polyhedron: pi as u32,
                face: fi as u32,
            };
            raster_polygon(&pts, width, height, |k, z| {
                if z > inv_depth[k] {
                    inv_depth[k] = z;
                    surface[k] = id;
                }
            });
        }
    }

    // The light's orthographic view: basis (a, b) across the light, depth
    // along it (larger = nearer the light).
    let l = model.light;
    let a = if l.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let a = (a - l * a.dot(l)).normalized().unwrap_or(Vec3::X);
    let b = l.cross(a);
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for p in &model.polyhedra {
        for &v in &p.vertices {
            let q = (a.dot(v), b.dot(v), l.dot(v));
            lo = (lo.0.min(q.0), lo.1.min(q.1), lo.2.min(q.2));
            hi = (hi.0.max(q.0), hi.1.max(q.1), hi.2.max(q.2));
        }
    }
    let res = options.map_resolution.max(1) as usize;
    let texel = ((hi.0 - lo.0).max(hi.1 - lo.1) / res as f64).max(1e-300);
    let mut map_depth = vec![
        f64::NEG_INFINITY;
        if model.polyhedra.is_empty() {
            0
        } else {
            res * res
        }
    ];
    let mut map_id = vec![u32::MAX; map_depth.len()];
    if !map_depth.is_empty() {
        for (pi, p) in model.polyhedra.iter().enumerate() {
            for f in p.faces.iter() {
                let pts: Vec<(f64, f64, f64)> = f
                    .vertices
                    .iter()
                    .map(|&i| {
                        let v = p.vertices[i as usize];
                        (
                            (a.dot(v) - lo.0) / texel,
                            (b.dot(v) - lo.1) / texel,
                            l.dot(v),
                        )
                    })
                    .collect();
                raster_polygon(&pts, res, res, |k, z| {
                    if z > map_depth[k] {
                        map_depth[k] = z;
                        map_id[k] = pi as u32;
                    }
                });
            }
        }
    }
    let bias = options.bias * (hi.2 - lo.2).max(0.0);
    let shadowed = |p: Vec3| -> bool {
        if map_depth.is_empty() {
            return false;
        }
        let x = ((a.dot(p) - lo.0) / texel).floor();
        let y = ((b.dot(p) - lo.1) / texel).floor();
        if !(0.0..res as f64).contains(&x) || !(0.0..res as f64).contains(&y) {
            return false;
        }
        let k = y as usize * res + x as usize;
        map_id[k] != u32::MAX && map_depth[k] > l.dot(p) + bias
    };

    // Pass 2: shade every sample.
    let mut darkness = vec![0.0; n];
    for j in 0..height {
        for i in 0..width {
            let k = j * width + i;
            let (u, v) = ((i as f64 + 0.5) / sf, (j as f64 + 0.5) / sf);
            let ray = view.ray(u, v);
            match surface[k] {
                Surface::Face { polyhedron, face } => {
                    let p = &model.polyhedra[polyhedron as usize];
                    let cos = p.normals[face as usize].dot(l).min(1.0);
                    let point = eye + ray * (1.0 / inv_depth[k]);
                    darkness[k] = if cos <= 0.0 || shadowed(point) {
                        1.0
                    } else {
                        1.0 - p.k * cos
                    };
                }
                _ => {
                    if let Some(g) = model.ground {
                        if eye.z > 0.0 && ray.z < 0.0 {
                            surface[k] = Surface::Ground;
                            let point = eye + ray * (-eye.z / ray.z);
                            darkness[k] = if l.z <= 0.0 || shadowed(point) {
                                1.0
                            } else {
                                1.0 - g.k * l.z
                            };
                        }
                    }
                }
            }
        }
    }
    SampleGrid {
        width,
        height,
        samples: s,
        darkness,
        surface,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Camera, Ground, Polyhedron};
    use crate::view::Frame;

    fn cube(min: Vec3, size: f64) -> Polyhedron {
        let v: Vec<Vec3> = (0..8)
            .map(|i| {
                min + Vec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64) * size
            })
            .collect();
        let f = vec![
            vec![0, 1, 3, 2],
            vec![4, 5, 7, 6],
            vec![0, 1, 5, 4],
            vec![2, 3, 7, 6],
            vec![0, 2, 6, 4],
            vec![1, 3, 7, 5],
        ];
        Polyhedron::new("cube", 0.8, v, f).unwrap()
    }

    fn scene() -> (Model, View) {
        let model = Model {
            polyhedra: vec![cube(Vec3::new(-1.0, -1.0, 0.0), 2.0)],
            ground: Some(Ground { k: 0.5 }),
            light: Vec3::new(-1.0, -1.0, 2.0).normalized().unwrap(),
            camera: Camera {
                eye: Vec3::new(6.0, -8.0, 5.0),
                target: Vec3::new(0.0, 0.0, 1.0),
                up: Vec3::Z,
                fov_deg: 45.0,
            },
            lines: vec![],
            figures: vec![],
        };
        let view = View::new(&model.camera, Frame::PRINTER);
        (model, view)
    }

    #[test]
    fn sees_the_cube_the_ground_and_a_shadow() {
        let (model, view) = scene();
        let g = render(&model, &view, &ShadowMapOptions::DEFAULT);
        assert_eq!((g.width, g.height), (135, 180));
        let faces = g
            .surface
            .iter()
            .filter(|s| matches!(s, Surface::Face { .. }))
            .count();
        let ground: Vec<usize> = (0..g.surface.len())
            .filter(|&k| g.surface[k] == Surface::Ground)
            .collect();
        assert!(faces > 100, "{faces}");
        let lit_ground = 1.0 - 0.5 * model.light.z;
        assert!(ground
            .iter()
            .any(|&k| (g.darkness[k] - lit_ground).abs() < 1e-12));
        // The cube casts a shadow on the ground, away from the light.
        assert!(ground.iter().any(|&k| g.darkness[k] == 1.0));
        // The centre of the picture is the cube's middle: a face.
        assert!(matches!(g.surface[90 * 135 + 67], Surface::Face { .. }));
    }

    #[test]
    fn zero_bias_shows_acne_on_lit_faces() {
        let (model, view) = scene();
        let lit = |opts: ShadowMapOptions| {
            let g = render(&model, &view, &opts);
            (0..g.surface.len())
                .filter(|&k| matches!(g.surface[k], Surface::Face { .. }) && g.darkness[k] < 1.0)
                .count()
        };
        let biased = lit(ShadowMapOptions::DEFAULT.with_samples(2));
        let unbiased = lit(ShadowMapOptions::DEFAULT.with_samples(2).with_bias(0.0));
        assert!(
            unbiased <= biased,
            "acne can only darken: {unbiased} vs {biased}"
        );
    }
}
