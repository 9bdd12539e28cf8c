//! The standard primitives as vertex and face lists in their own frame.
//!
//! # Placement and exact geometry
//!
//! Every primitive stands on the plane z = 0 with its axis on the z axis;
//! transforms then move it. Regular n-gons (the base of a prism, pyramid,
//! frustum, cylinder, cone, the rings of a sphere, the base of a
//! tetrahedron) have circumradius r, their centre on the z axis and vertex i
//! at angle `2 pi i / n` counter-clockwise from +x (so vertex 0 is on +x).
//! The bounding box is therefore centred on the z axis in y always, and in x
//! for even n; for odd n the polygon's circumcentre (the axis of the curved
//! shape it stands for) is on the z axis and the box reaches from
//! `-r cos(pi / n)` to `r` in x.
//!
//! | primitive | geometry | vertices | planes |
//! |---|---|---|---|
//! | box | `[-x/2, x/2] x [-y/2, y/2] x [0, z]` | 8 | 6 |
//! | wedge | the box's bottom, its face x = -x/2, and a slope from the top edge at x = -x/2 down to the bottom edge at x = +x/2 | 6 | 5 |
//! | tetrahedron | base triangle of circumradius r on z = 0, apex (0, 0, h); regular (h = r sqrt 2) when no height is given | 4 | 4 |
//! | octahedron | vertices (±r, 0, r), (0, ±r, r), (0, 0, 0), (0, 0, 2r) | 6 | 8 |
//! | prism n | n-gon at z = 0 and z = h | 2n | n + 2 |
//! | pyramid n | n-gon at z = 0, apex (0, 0, h) | n + 1 | n + 1 |
//! | frustum n | n-gon of radius `bottom` at z = 0 and of radius `top` at z = h; top 0 is a pyramid (bottom 0 an upside-down one) | 2n (n + 1) | n + 2 (n + 1) |
//! | cylinder | prism on `around` sides | 2n | n + 2 |
//! | cone | frustum on `around` sides | 2n or n + 1 | n + 2 or n + 1 |
//! | sphere | UV sphere inscribed in the sphere of radius r centred at (0, 0, r): poles (0, 0, 0) and (0, 0, 2r), m - 1 rings of n vertices at polar angles `pi j / m` from the bottom pole; triangles at the poles, planar trapezoids between rings | n (m - 1) + 2 | n m |
//!
//! Faces may be given in either winding: [`crate::Polyhedron::new`] orients
//! them.

use crate::error::Num;
use crate::geom::Vec3;
use crate::scene::Shape;
use std::f64::consts::PI;

/// The largest size, radius or height a primitive may have (and the largest
/// absolute coordinate after transforms).
pub const MAX_COORDINATE: f64 = 1e12;

/// A polyhedron's vertices and faces, before validation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<Vec3>,
    pub faces: Vec<Vec<u32>>,
}

/// Facet counts for a curved primitive: `around` facets about the axis and,
/// for a sphere, `bands` rings of facets from pole to pole.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Facets {
    pub around: u32,
    pub bands: u32,
}

/// Whether the shape is curved (cylinder, cone, sphere): faceted at
/// resolution, with a `detail`.
pub fn is_curved(shape: &Shape) -> bool {
    matches!(
        shape,
        Shape::Cylinder { .. } | Shape::Cone { .. } | Shape::Sphere { .. }
    )
}

fn positive(what: &str, x: f64) -> Result<(), String> {
    if !x.is_finite() || x <= 0.0 {
        Err(format!("{what} must be a positive number, not {}", Num(x)))
    } else if x > MAX_COORDINATE {
        Err(format!(
            "{what} = {} is larger than {}",
            Num(x),
            Num(MAX_COORDINATE)
        ))
    } else {
        Ok(())
    }
}

fn non_negative(what: &str, x: f64) -> Result<(), String> {
    if !x.is_finite() || x < 0.0 {
        Err(format!("{what} must be zero or positive, not {}", Num(x)))
    } else if x > MAX_COORDINATE {
        Err(format!(
            "{what} = {} is larger than {}",
            Num(x),
            Num(MAX_COORDINATE)
        ))
    } else {
        Ok(())
    }
}

fn sides_ok(n: u32) -> Result<(), String> {
    if n < 3 {
        Err(format!("a regular polygon needs at least 3 sides, not {n}"))
    } else {
        Ok(())
    }
}

/// Checks a primitive's numbers (sizes, radii and heights positive, finite
/// and at most [`MAX_COORDINATE`]; at least 3 sides). Shapes that are not
/// primitives (polyhedron, hull, generators) pass: they are checked
/// elsewhere.
pub fn check(shape: &Shape) -> Result<(), String> {
    match *shape {
        Shape::Box { size } | Shape::Wedge { size } => {
            positive("size x", size.x)?;
            positive("size y", size.y)?;
            positive("size z", size.z)
        }
        Shape::Tetrahedron { radius, height } => {
            positive("radius", radius)?;
            height.map_or(Ok(()), |h| positive("height", h))
        }
        Shape::Octahedron { radius } => positive("radius", radius),
        Shape::Prism {
            sides,
            radius,
            height,
        }
        | Shape::Pyramid {
            sides,
            radius,
            height,
        } => {
            sides_ok(sides)?;
            positive("radius", radius)?;
            positive("height", height)
        }
        Shape::Frustum {
            sides,
            bottom,
            top,
            height,
        } => {
            sides_ok(sides)?;
            frustum_radii(bottom, top)?;
            positive("height", height)
        }
        Shape::Cylinder { radius, height } => {
            positive("radius", radius)?;
            positive("height", height)
        }
        Shape::Cone {
            radius,
            height,
            top,
        } => {
            frustum_radii(radius, top)?;
            positive("height", height)
        }
        Shape::Sphere { radius } => positive("radius", radius),
        _ => Ok(()),
    }
}

fn frustum_radii(bottom: f64, top: f64) -> Result<(), String> {
    non_negative("bottom radius", bottom)?;
    non_negative("top radius", top)?;
    if bottom == 0.0 && top == 0.0 {
        return Err("the bottom and top radii cannot both be zero".to_string());
    }
    Ok(())
}

/// The number of vertices the primitive has with the given facets (which
/// only curved primitives use), or `None` for shapes that are not
/// primitives.
pub fn vertex_count(shape: &Shape, facets: Facets) -> Option<u64> {
    let n = |s: u32| s as u64;
    let frustum = |s: u64, bottom: f64, top: f64| {
        if bottom == 0.0 || top == 0.0 {
            s + 1
        } else {
            2 * s
        }
    };
    Some(match *shape {
        Shape::Box { .. } => 8,
        Shape::Wedge { .. } => 6,
        Shape::Tetrahedron { .. } => 4,
        Shape::Octahedron { .. } => 6,
        Shape::Prism { sides, .. } => 2 * n(sides),
        Shape::Pyramid { sides, .. } => n(sides) + 1,
        Shape::Frustum {
            sides, bottom, top, ..
        } => frustum(n(sides), bottom, top),
        Shape::Cylinder { .. } => 2 * n(facets.around),
        Shape::Cone { radius, top, .. } => frustum(n(facets.around), radius, top),
        Shape::Sphere { .. } => n(facets.around) * (n(facets.bands) - 1) + 2,
        Shape::Polyhedron { ref vertices, .. } => vertices.len() as u64,
        Shape::Hull { ref points } => points.len() as u64,
        _ => return None,
    })
}

/// The primitive's bounding box in its own frame `(min, max)`, from its
/// analytic shape (the faceted shape is inscribed, so it lies inside).
/// `None` for shapes that are not primitives.
pub fn local_bounds(shape: &Shape) -> Option<(Vec3, Vec3)> {
    let round = |r: f64, h: f64| (Vec3::new(-r, -r, 0.0), Vec3::new(r, r, h));
    Some(match *shape {
        Shape::Box { size } | Shape::Wedge { size } => (
            Vec3::new(-size.x / 2.0, -size.y / 2.0, 0.0),
            Vec3::new(size.x / 2.0, size.y / 2.0, size.z),
        ),
        Shape::Tetrahedron { radius, height } => {
            round(radius, height.unwrap_or(radius * 2f64.sqrt()))
        }
        Shape::Octahedron { radius } => round(radius, 2.0 * radius),
        Shape::Prism { radius, height, .. } | Shape::Pyramid { radius, height, .. } => {
            round(radius, height)
        }
        Shape::Frustum {
            bottom,
            top,
            height,
            ..
        } => round(bottom.max(top), height),
        Shape::Cylinder { radius, height } => round(radius, height),
        Shape::Cone {
            radius,
            height,
            top,
        } => round(radius.max(top), height),
        Shape::Sphere { radius } => round(radius, 2.0 * radius),
        Shape::Polyhedron {
            vertices: ref pts, ..
        }
        | Shape::Hull { points: ref pts } => {
            let first = *pts.first()?;
            pts.iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)))
        }
        _ => return None,
    })
}

/// The radius and the centre (in the primitive's frame) that `detail auto`
/// sizes a curved primitive by; `None` for other shapes.
pub fn curved_extent(shape: &Shape) -> Option<(f64, Vec3)> {
    match *shape {
        Shape::Cylinder { radius, height } => Some((radius, Vec3::new(0.0, 0.0, height / 2.0))),
        Shape::Cone {
            radius,
            height,
            top,
        } => Some((radius.max(top), Vec3::new(0.0, 0.0, height / 2.0))),
        Shape::Sphere { radius } => Some((radius, Vec3::new(0.0, 0.0, radius))),
        _ => None,
    }
}

fn ring(n: u32, r: f64, z: f64) -> impl Iterator<Item = Vec3> {
    (0..n).map(move |i| {
        let (s, c) = polygon_angle(i, n);
        Vec3::new(r * c, r * s, z)
    })
}

/// `(sin, cos)` of `2 pi i / n`, exact at multiples of a quarter turn so
/// that squares and octagons have exact axis-aligned vertices.
fn polygon_angle(i: u32, n: u32) -> (f64, f64) {
    let (i, n) = (i as u64 % n as u64, n as u64);
    if (4 * i) % n == 0 {
        match 4 * i / n {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        }
    } else {
        (2.0 * PI * i as f64 / n as f64).sin_cos()
    }
}

/// A prism (`top > 0`, `bottom > 0`), pyramid (`top == 0`) or upside-down
/// pyramid (`bottom == 0`) on an n-gon.
fn frustum(n: u32, bottom: f64, top: f64, h: f64) -> Mesh {
    let nn = n;
    let mut m = Mesh::default();
    if top == 0.0 || bottom == 0.0 {
        let (r, z_ring, z_apex) = if top == 0.0 {
            (bottom, 0.0, h)
        } else {
            (top, h, 0.0)
        };
        m.vertices.extend(ring(n, r, z_ring));
        m.vertices.push(Vec3::new(0.0, 0.0, z_apex));
        m.faces.push((0..nn).collect());
        for i in 0..nn {
            m.faces.push(vec![i, (i + 1) % nn, nn]);
        }
    } else {
        m.vertices.extend(ring(n, bottom, 0.0));
        m.vertices.extend(ring(n, top, h));
        m.faces.push((0..nn).collect());
        m.faces.push((nn..2 * nn).collect());
        for i in 0..nn {
            let j = (i + 1) % nn;
            m.faces.push(vec![i, j, nn + j, nn + i]);
        }
    }
    m
}

fn sphere(r: f64, n: u32, bands: u32) -> Mesh {
    let mut m = Mesh::default();
    m.vertices.push(Vec3::new(0.0, 0.0, 0.0));
    for j in 1..bands {
        let theta = PI * j as f64 / bands as f64;
        let (s, c) = if 2 * j == bands {
            (1.0, 0.0)
        } else {
            theta.sin_cos()
        };
        m.vertices.extend(ring(n, r * s, r - r * c));
    }
    let top = m.vertices.len() as u32;
    m.vertices.push(Vec3::new(0.0, 0.0, 2.0 * r));
    let at = |j: u32, i: u32| 1 + (j - 1) * n + i % n;
    for i in 0..n {
        m.faces.push(vec![0, at(1, i + 1), at(1, i)]);
    }
    for j in 1..bands - 1 {
        for i in 0..n {
            m.faces
                .push(vec![at(j, i), at(j, i + 1), at(j + 1, i + 1), at(j + 1, i)]);
        }
    }
    for i in 0..n {
        m.faces
            .push(vec![at(bands - 1, i), at(bands - 1, i + 1), top]);
    }
    m
}

/// The primitive's mesh with the given facets (used by curved primitives
/// only). The shape must have passed [`check`] and the facets must be at
/// least 3 around and 2 bands. `None` for shapes that are not primitives
/// or are built elsewhere (polyhedron, hull, generators).
pub fn mesh(shape: &Shape, facets: Facets) -> Option<Mesh> {
    Some(match *shape {
        Shape::Box { size } => {
            let (x, y, z) = (size.x / 2.0, size.y / 2.0, size.z);
            Mesh {
                vertices: vec![
                    Vec3::new(-x, -y, 0.0),
                    Vec3::new(x, -y, 0.0),
                    Vec3::new(x, y, 0.0),
                    Vec3::new(-x, y, 0.0),
                    Vec3::new(-x, -y, z),
                    Vec3::new(x, -y, z),
                    Vec3::new(x, y, z),
                    Vec3::new(-x, y, z),
                ],
                faces: vec![
                    vec![0, 3, 2, 1],
                    vec![4, 5, 6, 7],
                    vec![0, 1, 5, 4],
                    vec![1, 2, 6, 5],
                    vec![2, 3, 7, 6],
                    vec![3, 0, 4, 7],
                ],
            }
        }
        Shape::Wedge { size } => {
            let (x, y, z) = (size.x / 2.0, size.y / 2.0, size.z);
            Mesh {
                vertices: vec![
                    Vec3::new(-x, -y, 0.0),
                    Vec3::new(x, -y, 0.0),
                    Vec3::new(x, y, 0.0),
                    Vec3::new(-x, y, 0.0),
                    Vec3::new(-x, -y, z),
                    Vec3::new(-x, y, z),
                ],
                faces: vec![
                    vec![0, 1, 2, 3],
                    vec![0, 3, 5, 4],
                    vec![4, 5, 2, 1],
                    vec![0, 4, 1],
                    vec![3, 2, 5],
                ],
            }
        }
        Shape::Tetrahedron { radius, height } => {
            let h = height.unwrap_or(radius * 2f64.sqrt());
            frustum(3, radius, 0.0, h)
        }
        Shape::Octahedron { radius: r } => Mesh {
            vertices: vec![
                Vec3::new(r, 0.0, r),
                Vec3::new(0.0, r, r),
                Vec3::new(-r, 0.0, r),
                Vec3::new(0.0, -r, r),
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(0.0, 0.0, 2.0 * r),
            ],
            faces: (0..4u32)
                .flat_map(|i| [vec![i, (i + 1) % 4, 4], vec![i, (i + 1) % 4, 5]])
                .collect(),
        },
        Shape::Prism {
            sides,
            radius,
            height,
        } => frustum(sides, radius, radius, height),
        Shape::Pyramid {
            sides,
            radius,
            height,
        } => frustum(sides, radius, 0.0, height),
        Shape::Frustum {
            sides,
            bottom,
            top,
            height,
        } => frustum(sides, bottom, top, height),
        Shape::Cylinder { radius, height } => frustum(facets.around, radius, radius, height),
        Shape::Cone {
            radius,
            height,
            top,
        } => frustum(facets.around, radius, top, height),
        Shape::Sphere { radius } => sphere(radius, facets.around, facets.bands),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Polyhedron;

    const F: Facets = Facets {
        around: 12,
        bands: 6,
    };

    fn build(shape: &Shape, facets: Facets) -> Polyhedron {
        check(shape).unwrap();
        let m = mesh(shape, facets).unwrap();
        assert_eq!(
            m.vertices.len() as u64,
            vertex_count(shape, facets).unwrap()
        );
        Polyhedron::new("p", 0.5, m.vertices, m.faces).unwrap()
    }

    fn counts(p: &Polyhedron) -> (usize, usize) {
        (p.vertices.len(), p.faces.len())
    }

    fn assert_outward(p: &Polyhedron) {
        let c = p.vertices.iter().fold(Vec3::ZERO, |a, &v| a + v) / p.vertices.len() as f64;
        for f in p.planes() {
            assert!(f.distance(c) < 0.0);
        }
    }

    #[test]
    fn table_counts() {
        let v = |x, y, z| Vec3::new(x, y, z);
        let cases: Vec<(Shape, (usize, usize))> = vec![
            (
                Shape::Box {
                    size: v(2.0, 3.0, 1.0),
                },
                (8, 6),
            ),
            (
                Shape::Wedge {
                    size: v(2.0, 3.0, 1.0),
                },
                (6, 5),
            ),
            (
                Shape::Tetrahedron {
                    radius: 1.0,
                    height: None,
                },
                (4, 4),
            ),
            (
                Shape::Tetrahedron {
                    radius: 1.0,
                    height: Some(5.0),
                },
                (4, 4),
            ),
            (Shape::Octahedron { radius: 1.0 }, (6, 8)),
            (
                Shape::Prism {
                    sides: 5,
                    radius: 1.0,
                    height: 2.0,
                },
                (10, 7),
            ),
            (
                Shape::Pyramid {
                    sides: 7,
                    radius: 1.0,
                    height: 2.0,
                },
                (8, 8),
            ),
            (
                Shape::Frustum {
                    sides: 6,
                    bottom: 2.0,
                    top: 1.0,
                    height: 2.0,
                },
                (12, 8),
            ),
            (
                Shape::Frustum {
                    sides: 6,
                    bottom: 2.0,
                    top: 0.0,
                    height: 2.0,
                },
                (7, 7),
            ),
            (
                Shape::Frustum {
                    sides: 6,
                    bottom: 0.0,
                    top: 2.0,
                    height: 2.0,
                },
                (7, 7),
            ),
            (
                Shape::Cylinder {
                    radius: 1.0,
                    height: 3.0,
                },
                (24, 14),
            ),
            (
                Shape::Cone {
                    radius: 1.0,
                    height: 3.0,
                    top: 0.0,
                },
                (13, 13),
            ),
            (
                Shape::Cone {
                    radius: 1.0,
                    height: 3.0,
                    top: 0.5,
                },
                (24, 14),
            ),
            (Shape::Sphere { radius: 1.0 }, (12 * 5 + 2, 12 * 6)),
        ];
        for (s, want) in cases {
            let p = build(&s, F);
            assert_eq!(counts(&p), want, "{s:?}");
            assert_outward(&p);
            assert_eq!(p.min.z, 0.0, "{s:?} stands on z = 0");
            assert!((p.min.y + p.max.y).abs() < 1e-12, "{s:?} centred in y");
        }
        // Minimal sphere: two bands is a bipyramid.
        let p = build(
            &Shape::Sphere { radius: 1.0 },
            Facets {
                around: 3,
                bands: 2,
            },
        );
        assert_eq!(counts(&p), (5, 6));
    }

    #[test]
    fn placement_and_exact_geometry() {
        let p = build(
            &Shape::Box {
                size: Vec3::new(2.0, 4.0, 1.0),
            },
            F,
        );
        assert_eq!(
            (p.min, p.max),
            (Vec3::new(-1.0, -2.0, 0.0), Vec3::new(1.0, 2.0, 1.0))
        );
        let p = build(
            &Shape::Sphere { radius: 2.0 },
            Facets {
                around: 8,
                bands: 4,
            },
        );
        assert_eq!(
            (p.min, p.max),
            (Vec3::new(-2.0, -2.0, 0.0), Vec3::new(2.0, 2.0, 4.0))
        );
        // Inscribed: every vertex on the sphere.
        for v in &p.vertices {
            assert!(((*v - Vec3::new(0.0, 0.0, 2.0)).length() - 2.0).abs() < 1e-12);
        }
        let p = build(
            &Shape::Tetrahedron {
                radius: 1.0,
                height: None,
            },
            F,
        );
        // Regular: all six edges the same length.
        let l: Vec<f64> = p
            .edges
            .iter()
            .map(|e| {
                (p.vertices[e.vertices[0] as usize] - p.vertices[e.vertices[1] as usize]).length()
            })
            .collect();
        for x in &l {
            assert!((x - 3f64.sqrt()).abs() < 1e-12, "{l:?}");
        }
        assert_eq!(p.vertices[0], Vec3::new(1.0, 0.0, 0.0), "vertex 0 on +x");
        let p = build(
            &Shape::Prism {
                sides: 4,
                radius: 1.0,
                height: 1.0,
            },
            F,
        );
        assert_eq!(
            (p.min, p.max),
            (Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 1.0))
        );
        // Odd n: circumcentre on the axis.
        let p = build(
            &Shape::Prism {
                sides: 3,
                radius: 1.0,
                height: 1.0,
            },
            F,
        );
        assert!((p.min.x + 0.5).abs() < 1e-12 && p.max.x == 1.0);
        let p = build(
            &Shape::Wedge {
                size: Vec3::new(2.0, 2.0, 1.0),
            },
            F,
        );
        let top: Vec<_> = p.vertices.iter().filter(|v| v.z == 1.0).collect();
        assert!(top.iter().all(|v| v.x == -1.0) && top.len() == 2);
        let p = build(&Shape::Octahedron { radius: 1.5 }, F);
        assert_eq!(
            (p.min, p.max),
            (Vec3::new(-1.5, -1.5, 0.0), Vec3::new(1.5, 1.5, 3.0))
        );
    }

    #[test]
    fn local_bounds_contain_the_mesh() {
        let shapes = [
            Shape::Sphere { radius: 1.0 },
            Shape::Cone {
                radius: 1.0,
                height: 2.0,
                top: 1.5,
            },
            Shape::Tetrahedron {
                radius: 1.0,
                height: None,
            },
            Shape::Frustum {
                sides: 5,
                bottom: 1.0,
                top: 2.0,
                height: 1.0,
            },
        ];
        for s in &shapes {
            let (lo, hi) = local_bounds(s).unwrap();
            for v in mesh(s, F).unwrap().vertices {
                assert!(v.x >= lo.x - 1e-12 && v.y >= lo.y - 1e-12 && v.z >= lo.z - 1e-12);
                assert!(v.x <= hi.x + 1e-12 && v.y <= hi.y + 1e-12 && v.z <= hi.z + 1e-12);
            }
        }
    }

    #[test]
    fn bad_numbers_are_refused() {
        let v = |x, y, z| Vec3::new(x, y, z);
        let bad = [
            Shape::Box {
                size: v(0.0, 1.0, 1.0),
            },
            Shape::Box {
                size: v(1.0, f64::NAN, 1.0),
            },
            Shape::Wedge {
                size: v(1.0, 1.0, -1.0),
            },
            Shape::Box {
                size: v(1.0, 1.0, 1e13),
            },
            Shape::Tetrahedron {
                radius: 1.0,
                height: Some(0.0),
            },
            Shape::Octahedron {
                radius: f64::INFINITY,
            },
            Shape::Prism {
                sides: 2,
                radius: 1.0,
                height: 1.0,
            },
            Shape::Pyramid {
                sides: 5,
                radius: -1.0,
                height: 1.0,
            },
            Shape::Frustum {
                sides: 5,
                bottom: 0.0,
                top: 0.0,
                height: 1.0,
            },
            Shape::Frustum {
                sides: 5,
                bottom: 1.0,
                top: -1.0,
                height: 1.0,
            },
            Shape::Cylinder {
                radius: 1.0,
                height: 0.0,
            },
            Shape::Cone {
                radius: 0.0,
                height: 1.0,
                top: 0.0,
            },
            Shape::Sphere { radius: 0.0 },
        ];
        for s in &bad {
            assert!(check(s).is_err(), "{s:?}");
        }
    }
}
