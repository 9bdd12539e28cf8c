//! Affine transforms: the scene's `translate`, `rotate` and `scale`, and
//! their composition.
//!
//! An [`Affine`] is a 3 x 4 matrix `[L | t]` acting as `p' = L p + t`.
//! Composition follows the order in which transforms are written: in
//! `translate 1 0 0 rotate 90 0 0 1` the translation applies first, and the
//! transforms of an enclosing object (group, repeat, grid, use) apply after
//! those of the objects inside it. `a.then(&b)` is "a, then b", i.e. the
//! matrix product `B A`.

use crate::geom::Vec3;
use crate::scene::Transform;

/// A 3 x 4 affine matrix `[L | t]`: `p' = L p + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine {
    /// Rows of `[L | t]`.
    pub m: [[f64; 4]; 3],
}

impl Affine {
    /// The identity.
    pub const IDENTITY: Affine = Affine {
        m: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ],
    };

    /// Translation by `v`.
    pub fn translate(v: Vec3) -> Affine {
        Affine {
            m: [
                [1.0, 0.0, 0.0, v.x],
                [0.0, 1.0, 0.0, v.y],
                [0.0, 0.0, 1.0, v.z],
            ],
        }
    }

    /// Scaling about the origin by the factors of `s`.
    pub fn scale(s: Vec3) -> Affine {
        Affine {
            m: [
                [s.x, 0.0, 0.0, 0.0],
                [0.0, s.y, 0.0, 0.0],
                [0.0, 0.0, s.z, 0.0],
            ],
        }
    }

    /// Counter-clockwise rotation (right-hand rule) by `degrees` about the
    /// axis `axis` through the point `through`, by Rodrigues' formula
    /// `R = cos a I + sin a [k]x + (1 - cos a) k k^T`. Multiples of 90
    /// degrees use exact sines and cosines, so quarter turns of integer
    /// coordinates stay integer. `None` when the axis is zero or not finite.
    pub fn rotate(degrees: f64, axis: Vec3, through: Vec3) -> Option<Affine> {
        let k = axis.normalized()?;
        if !degrees.is_finite() || !through.is_finite() {
            return None;
        }
        let d = degrees.rem_euclid(360.0);
        let (s, c) = if d == 0.0 {
            (0.0, 1.0)
        } else if d == 90.0 {
            (1.0, 0.0)
        } else if d == 180.0 {
            (0.0, -1.0)
        } else if d == 270.0 {
            (-1.0, 0.0)
        } else {
            d.to_radians().sin_cos()
        };
        let v = 1.0 - c;
        let l = [
            [
                c + k.x * k.x * v,
                k.x * k.y * v - k.z * s,
                k.x * k.z * v + k.y * s,
            ],
            [
                k.y * k.x * v + k.z * s,
                c + k.y * k.y * v,
                k.y * k.z * v - k.x * s,
            ],
            [
                k.z * k.x * v - k.y * s,
                k.z * k.y * v + k.x * s,
                c + k.z * k.z * v,
            ],
        ];
        // p' = R (p - q) + q = R p + (q - R q)
        let rq = Vec3::new(
            l[0][0] * through.x + l[0][1] * through.y + l[0][2] * through.z,
            l[1][0] * through.x + l[1][1] * through.y + l[1][2] * through.z,
            l[2][0] * through.x + l[2][1] * through.y + l[2][2] * through.z,
        );
        let t = through - rq;
        Some(Affine {
            m: [
                [l[0][0], l[0][1], l[0][2], t.x],
                [l[1][0], l[1][1], l[1][2], t.y],
                [l[2][0], l[2][1], l[2][2], t.z],
            ],
        })
    }

    /// The matrix of one scene transform, or a message saying why it is
    /// invalid (non-finite numbers, zero rotation axis, scale factor not
    /// positive).
    pub fn from_transform(t: &Transform) -> Result<Affine, String> {
        match t {
            Transform::Translate(v) => {
                if !v.is_finite() {
                    return Err(format!("translate {} {} {} is not finite", v.x, v.y, v.z));
                }
                Ok(Affine::translate(*v))
            }
            Transform::Rotate {
                degrees,
                axis,
                through,
            } => {
                if !degrees.is_finite() || !axis.is_finite() || !through.is_finite() {
                    return Err("rotate has a number that is not finite".to_string());
                }
                Affine::rotate(*degrees, *axis, *through)
                    .ok_or_else(|| "rotate needs a non-zero axis".to_string())
            }
            Transform::Scale(s) => {
                let ok = |f: f64| f.is_finite() && f > 0.0;
                if !(ok(s.x) && ok(s.y) && ok(s.z)) {
                    return Err(format!(
                        "scale {} {} {}: every factor must be positive and finite",
                        s.x, s.y, s.z
                    ));
                }
                Ok(Affine::scale(*s))
            }
        }
    }

    /// The composition of `ts` in the written order (the first applies
    /// first).
    pub fn from_transforms(ts: &[Transform]) -> Result<Affine, String> {
        let mut a = Affine::IDENTITY;
        for t in ts {
            a = a.then(&Affine::from_transform(t)?);
        }
        Ok(a)
    }

    /// `self` first, then `next`: the matrix product `next * self`.
    pub fn then(&self, next: &Affine) -> Affine {
        let a = &next.m;
        let b = &self.m;
        let mut m = [[0.0; 4]; 3];
        for (r, row) in m.iter_mut().enumerate() {
            for (c, cell) in row.iter_mut().enumerate() {
                let mut s = a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c];
                if c == 3 {
                    s += a[r][3];
                }
                *cell = s;
            }
        }
        Affine { m }
    }

    /// The image of the point `p`.
    pub fn apply(&self, p: Vec3) -> Vec3 {
        let m = &self.m;
        Vec3::new(
            m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
            m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
            m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3],
        )
    }

    /// The inverse map, or `None` when `L` is singular (or not finite).
    pub fn inverse(&self) -> Option<Affine> {
        let m = &self.m;
        let (a, b, c) = (m[0][0], m[0][1], m[0][2]);
        let (d, e, f) = (m[1][0], m[1][1], m[1][2]);
        let (g, h, i) = (m[2][0], m[2][1], m[2][2]);
        let co = [e * i - f * h, f * g - d * i, d * h - e * g];
        let det = a * co[0] + b * co[1] + c * co[2];
        if !(det.is_finite() && det != 0.0) {
            return None;
        }
        let inv = [
            [co[0] / det, (c * h - b * i) / det, (b * f - c * e) / det],
            [co[1] / det, (a * i - c * g) / det, (c * d - a * f) / det],
            [co[2] / det, (b * g - a * h) / det, (a * e - b * d) / det],
        ];
        let t = Vec3::new(m[0][3], m[1][3], m[2][3]);
        let mut out = [[0.0; 4]; 3];
        for r in 0..3 {
            out[r][..3].copy_from_slice(&inv[r]);
            out[r][3] = -(inv[r][0] * t.x + inv[r][1] * t.y + inv[r][2] * t.z);
        }
        Some(Affine { m: out })
    }

    /// The largest length of the image of a unit axis vector (the longest
    /// column of `L`): how much the transform stretches a primitive's
    /// radius, used to size curved primitives for `detail auto`.
    pub fn stretch(&self) -> f64 {
        let m = &self.m;
        (0..3)
            .map(|c| Vec3::new(m[0][c], m[1][c], m[2][c]).length())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).max_abs() < 1e-9 * (1.0 + a.max_abs().max(b.max_abs()))
    }

    #[test]
    fn inverse_undoes_the_map() {
        let ts = [
            Transform::Scale(Vec3::new(2.0, 0.5, 3.0)),
            Transform::Rotate {
                degrees: 37.0,
                axis: Vec3::new(1.0, 2.0, 3.0),
                through: Vec3::new(1.0, -1.0, 0.5),
            },
            Transform::Translate(Vec3::new(4.0, 5.0, -6.0)),
        ];
        let a = Affine::from_transforms(&ts).unwrap();
        let inv = a.inverse().unwrap();
        for p in [
            Vec3::ZERO,
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(-7.0, 0.25, 9.0),
        ] {
            assert!(close(inv.apply(a.apply(p)), p));
            assert!(close(a.apply(inv.apply(p)), p));
        }
        assert!(Affine::scale(Vec3::new(1.0, 0.0, 1.0)).inverse().is_none());
    }

    #[test]
    fn written_order_first_applies_first() {
        let ts = [
            Transform::Translate(Vec3::new(1.0, 0.0, 0.0)),
            Transform::Scale(Vec3::new(2.0, 2.0, 2.0)),
        ];
        let a = Affine::from_transforms(&ts).unwrap();
        // (0,0,0) -> (1,0,0) -> (2,0,0)
        assert_eq!(a.apply(Vec3::ZERO), Vec3::new(2.0, 0.0, 0.0));
        let ts2 = [ts[1].clone(), ts[0].clone()];
        let b = Affine::from_transforms(&ts2).unwrap();
        assert_eq!(b.apply(Vec3::ZERO), Vec3::new(1.0, 0.0, 0.0));
    }

    #[test]
    fn rotation_about_a_point() {
        // A quarter turn about the z axis through (1, 0, 0) takes (2, 0, 5)
        // to (1, 1, 5), exactly.
        let r = Affine::rotate(90.0, Vec3::Z, Vec3::new(1.0, 0.0, 0.0)).unwrap();
        assert_eq!(r.apply(Vec3::new(2.0, 0.0, 5.0)), Vec3::new(1.0, 1.0, 5.0));
        // Right-hand rule about +x: +y goes to +z.
        let r = Affine::rotate(90.0, Vec3::X, Vec3::ZERO).unwrap();
        assert_eq!(r.apply(Vec3::Y), Vec3::Z);
        // 30 degrees about a tilted axis keeps points on the axis fixed.
        let axis = Vec3::new(1.0, 2.0, 3.0);
        let q = Vec3::new(-1.0, 0.5, 2.0);
        let r = Affine::rotate(30.0, axis, q).unwrap();
        assert!(close(r.apply(q + axis * 2.0), q + axis * 2.0));
        // and the angle between a perpendicular vector and its image is 30.
        let perp = axis.cross(Vec3::X).normalized().unwrap();
        let img = r.apply(q + perp) - q;
        assert!((img.dot(perp) - 30f64.to_radians().cos()).abs() < 1e-12);
        assert!(
            axis.normalized().unwrap().dot(perp.cross(img)) > 0.0,
            "counter-clockwise"
        );
    }

    #[test]
    fn invalid_transforms_are_refused() {
        assert!(Affine::from_transform(&Transform::Scale(Vec3::new(1.0, 0.0, 1.0))).is_err());
        assert!(Affine::from_transform(&Transform::Scale(Vec3::new(1.0, -1.0, 1.0))).is_err());
        assert!(
            Affine::from_transform(&Transform::Translate(Vec3::new(f64::NAN, 0.0, 0.0))).is_err()
        );
        let r = Transform::Rotate {
            degrees: 10.0,
            axis: Vec3::ZERO,
            through: Vec3::ZERO,
        };
        assert!(Affine::from_transform(&r).is_err());
        let r = Transform::Rotate {
            degrees: f64::INFINITY,
            axis: Vec3::Z,
            through: Vec3::ZERO,
        };
        assert!(Affine::from_transform(&r).is_err());
    }

    #[test]
    fn stretch_is_the_longest_axis_image() {
        let a = Affine::scale(Vec3::new(1.0, 3.0, 2.0))
            .then(&Affine::rotate(37.0, Vec3::new(1.0, 1.0, 0.0), Vec3::ZERO).unwrap());
        assert!((a.stretch() - 3.0).abs() < 1e-12);
    }

    fn arb_transform() -> impl Strategy<Value = Transform> {
        let c = -10.0..10.0f64;
        prop_oneof![
            (c.clone(), c.clone(), c.clone())
                .prop_map(|(x, y, z)| Transform::Translate(Vec3::new(x, y, z))),
            (0.1..5.0f64, 0.1..5.0f64, 0.1..5.0f64)
                .prop_map(|(x, y, z)| Transform::Scale(Vec3::new(x, y, z))),
            (
                -720.0..720.0f64,
                (c.clone(), c.clone(), c.clone()),
                (c.clone(), c.clone(), c)
            )
                .prop_filter("non-zero axis", |(_, a, _)| a.0.abs()
                    + a.1.abs()
                    + a.2.abs()
                    > 0.1)
                .prop_map(|(d, a, t)| Transform::Rotate {
                    degrees: d,
                    axis: Vec3::new(a.0, a.1, a.2),
                    through: Vec3::new(t.0, t.1, t.2),
                }),
        ]
    }

    /// Composition equals applying the transforms one after the other, and
    /// equals the matrix product.
    #[test]
    fn composition_is_the_matrix_product() {
        let mut runner = crate::resolve::seeded_runner(256, 7);
        let strat = (
            proptest::collection::vec(arb_transform(), 0..6),
            (-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64),
        );
        runner
            .run(&strat, |(ts, (x, y, z))| {
                let p = Vec3::new(x, y, z);
                let all = Affine::from_transforms(&ts).unwrap();
                let mut q = p;
                for t in &ts {
                    q = Affine::from_transform(t).unwrap().apply(q);
                }
                prop_assert!(close(all.apply(p), q), "{:?} vs {:?}", all.apply(p), q);
                // Associativity of `then` over a split point.
                let mid = ts.len() / 2;
                let a = Affine::from_transforms(&ts[..mid]).unwrap();
                let b = Affine::from_transforms(&ts[mid..]).unwrap();
                prop_assert!(close(a.then(&b).apply(p), q));
                Ok(())
            })
            .unwrap();
    }
}
