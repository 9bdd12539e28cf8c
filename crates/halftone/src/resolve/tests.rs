//! Tests of resolution as a whole, on scene ASTs built directly.

use super::*;
use crate::error::ErrorKind;
use crate::geom::{side_of_plane, Sign};
use crate::scene::{
    CameraSpec, Defaults, Definition, Detail, GroundSpec, LightSpec, Location, Object, SpaceLine,
    Transform,
};
use proptest::prelude::*;
use std::time::Instant;

fn v(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x, y, z)
}

fn loc(line: u32, column: u32) -> Location {
    Location {
        file: Default::default(),
        line,
        column,
    }
}

fn obj(shape: Shape) -> Object {
    Object {
        name: None,
        shape,
        k: None,
        detail: None,
        transforms: vec![],
        figures: vec![],
        at: loc(1, 1),
    }
}

fn cube(size: f64) -> Object {
    obj(Shape::Box {
        size: v(size, size, size),
    })
}

fn named(mut o: Object, name: &str) -> Object {
    o.name = Some(name.to_string());
    o
}

fn at(mut o: Object, line: u32, column: u32) -> Object {
    o.at = loc(line, column);
    o
}

fn moved(mut o: Object, t: Vec3) -> Object {
    o.transforms.push(Transform::Translate(t));
    o
}

fn far_camera() -> Option<CameraSpec> {
    Some(CameraSpec::fixed(
        v(60.0, -80.0, 50.0),
        v(0.0, 0.0, 0.0),
        Vec3::Z,
        40.0,
        loc(1, 1),
    ))
}

fn scene(objects: Vec<Object>) -> Scene {
    Scene {
        camera: far_camera(),
        objects,
        ..Default::default()
    }
}

fn run(s: &Scene) -> Result<Model> {
    resolve(s, &ResolveOptions::default())
}

fn kind_and_object(s: &Scene) -> (ErrorKind, Option<String>) {
    let e = run(s).unwrap_err();
    (e.kind, e.object)
}

// ---- primitives through resolve -------------------------------------------

#[test]
fn one_box_resolves_with_defaults() {
    let s = Scene {
        objects: vec![cube(2.0)],
        ..Default::default()
    };
    let m = run(&s).unwrap();
    assert_eq!(
        m.stats(),
        crate::Stats {
            polyhedra: 1,
            vertices: 8,
            planes: 6,
            lines: 0
        }
    );
    let p = &m.polyhedra[0];
    assert_eq!(&*p.name, "box@1:1");
    assert_eq!(p.k, crate::scene::DEFAULT_K);
    assert_eq!((p.min, p.max), (v(-1.0, -1.0, 0.0), v(1.0, 1.0, 2.0)));
    assert_eq!(
        m.ground,
        Some(crate::Ground {
            k: crate::scene::DEFAULT_GROUND_K
        })
    );
    assert!((m.light - camera::DEFAULT_LIGHT.normalized().unwrap()).max_abs() < 1e-15);
    assert_eq!(m.camera.target, v(0.0, 0.0, 1.0));
    assert_eq!(m.camera.up, Vec3::Z);
    assert!(m.lines.is_empty());
}

#[test]
fn curved_primitives_with_fixed_detail() {
    let mut s = obj(Shape::Sphere { radius: 1.0 });
    s.detail = Some(Detail::Fixed {
        around: 10,
        bands: None,
    });
    let mut c = moved(
        obj(Shape::Cylinder {
            radius: 1.0,
            height: 2.0,
        }),
        v(5.0, 0.0, 0.0),
    );
    c.detail = Some(Detail::Fixed {
        around: 7,
        bands: None,
    });
    let mut k = moved(
        obj(Shape::Cone {
            radius: 1.0,
            height: 2.0,
            top: 0.0,
        }),
        v(-5.0, 0.0, 0.0),
    );
    k.detail = Some(Detail::Fixed {
        around: 9,
        bands: Some(3),
    });
    let mut f = moved(
        obj(Shape::Cone {
            radius: 1.0,
            height: 2.0,
            top: 0.5,
        }),
        v(0.0, 5.0, 0.0),
    );
    f.detail = Some(Detail::Fixed {
        around: 9,
        bands: None,
    });
    let m = run(&scene(vec![s, c, k, f])).unwrap();
    let counts: Vec<(usize, usize)> = m
        .polyhedra
        .iter()
        .map(|p| (p.vertices.len(), p.faces.len()))
        .collect();
    assert_eq!(
        counts,
        vec![(10 * 4 + 2, 10 * 5), (14, 9), (10, 10), (18, 11)]
    );
}

#[test]
fn explicit_polyhedron_any_winding() {
    let vertices = vec![
        v(0.0, 0.0, 0.0),
        v(1.0, 0.0, 0.0),
        v(0.0, 1.0, 0.0),
        v(0.0, 0.0, 1.0),
    ];
    // Mixed windings.
    let faces = vec![vec![0, 1, 2], vec![0, 3, 1], vec![0, 2, 3], vec![1, 3, 2]];
    let m = run(&scene(vec![obj(Shape::Polyhedron {
        vertices: vertices.clone(),
        faces,
    })]))
    .unwrap();
    assert_eq!(m.polyhedra[0].faces.len(), 4);
    let bad = vec![vec![0, 1, 2], vec![0, 3, 1], vec![0, 2, 3]];
    let (k, o) = kind_and_object(&scene(vec![named(
        obj(Shape::Polyhedron {
            vertices,
            faces: bad,
        }),
        "tet",
    )]));
    assert_eq!((k, o.as_deref()), (ErrorKind::BadPolyhedron, Some("tet")));
}

#[test]
fn hull_through_resolve() {
    let mut pts = Vec::new();
    for i in 0..8 {
        pts.push(v(
            (i & 1) as f64,
            ((i >> 1) & 1) as f64,
            ((i >> 2) & 1) as f64,
        ));
    }
    pts.push(v(0.5, 0.5, 0.5));
    let m = run(&scene(vec![obj(Shape::Hull {
        points: pts.clone(),
    })]))
    .unwrap();
    assert_eq!(
        m.stats(),
        crate::Stats {
            polyhedra: 1,
            vertices: 8,
            planes: 6,
            lines: 0
        }
    );
    let (k, o) = kind_and_object(&scene(vec![obj(Shape::Hull {
        points: pts[..3].to_vec(),
    })]));
    assert_eq!(
        (k, o.as_deref()),
        (ErrorKind::BadPolyhedron, Some("hull@1:1"))
    );
    let e = run(&scene(vec![obj(Shape::Hull {
        points: pts[..4].to_vec(),
    })]))
    .unwrap_err();
    assert!(
        e.message.contains("fewer than 4 non-coplanar points"),
        "{e}"
    );
    let mut dup = pts.clone();
    dup.push(pts[2]);
    let e = run(&scene(vec![obj(Shape::Hull { points: dup })])).unwrap_err();
    assert!(e.message.contains("points 2 and 9"), "{e}");
}

// ---- transforms -----------------------------------------------------------

#[test]
fn transforms_apply_in_written_order_and_outer_after_inner() {
    let mut b = cube(1.0);
    b.transforms = vec![
        Transform::Translate(v(2.0, 0.0, 0.0)),
        Transform::Rotate {
            degrees: 90.0,
            axis: Vec3::Z,
            through: Vec3::ZERO,
        },
    ];
    let m = run(&scene(vec![b.clone()])).unwrap();
    // Moved to x in [1.5, 2.5], then turned to y in [1.5, 2.5].
    assert_eq!(
        (m.polyhedra[0].min, m.polyhedra[0].max),
        (v(-0.5, 1.5, 0.0), v(0.5, 2.5, 1.0))
    );
    let mut g = obj(Shape::Group { children: vec![b] });
    g.transforms = vec![Transform::Scale(v(2.0, 2.0, 2.0))];
    let m = run(&scene(vec![g])).unwrap();
    assert_eq!(
        (m.polyhedra[0].min, m.polyhedra[0].max),
        (v(-1.0, 3.0, 0.0), v(1.0, 5.0, 2.0))
    );
}

#[test]
fn non_uniform_scale_of_a_sphere() {
    let mut s = obj(Shape::Sphere { radius: 1.0 });
    s.detail = Some(Detail::Fixed {
        around: 8,
        bands: None,
    });
    s.transforms = vec![Transform::Scale(v(3.0, 1.0, 0.5))];
    let m = run(&scene(vec![s])).unwrap();
    let p = &m.polyhedra[0];
    assert_eq!((p.min, p.max), (v(-3.0, -1.0, 0.0), v(3.0, 1.0, 1.0)));
}

#[test]
fn bad_transforms_name_the_object() {
    let mut b = named(cube(1.0), "flat");
    b.transforms = vec![Transform::Scale(v(1.0, 0.0, 1.0))];
    assert_eq!(
        kind_and_object(&scene(vec![b])),
        (ErrorKind::BadNumber, Some("flat".into()))
    );
    let mut b = named(cube(1.0), "far");
    b.transforms = vec![
        Transform::Scale(v(1e10, 1e10, 1e10)),
        Transform::Scale(v(1e10, 1.0, 1.0)),
    ];
    let e = run(&scene(vec![b])).unwrap_err();
    assert_eq!(
        (e.kind, e.object.as_deref()),
        (ErrorKind::BadNumber, Some("far"))
    );
    assert!(e.message.contains("beyond"), "{e}");
}

// ---- generators, names, inheritance ---------------------------------------

#[test]
fn repeat_and_grid_counts_and_names() {
    let r = at(
        obj(Shape::Repeat {
            count: 3,
            step: v(2.0, 0.0, 0.0),
            body: Box::new(at(cube(1.0), 2, 5)),
        }),
        2,
        1,
    );
    let m = run(&scene(vec![r])).unwrap();
    let names: Vec<&str> = m.polyhedra.iter().map(|p| &*p.name).collect();
    assert_eq!(names, ["box@2:5[0]", "box@2:5[1]", "box@2:5[2]"]);
    assert_eq!(m.polyhedra[2].min.x, 3.5);
    let g = named(
        obj(Shape::Grid {
            counts: vec![2, 3],
            steps: vec![v(2.0, 0.0, 0.0), v(0.0, 2.0, 0.0)],
            body: Box::new(cube(1.0)),
        }),
        "g",
    );
    let m = run(&scene(vec![g])).unwrap();
    assert_eq!(m.polyhedra.len(), 6);
    assert_eq!(&*m.polyhedra[5].name, "g[1,2]");
    assert_eq!(m.polyhedra[5].min, v(1.5, 3.5, 0.0));
    // Groups and nesting.
    let grp = named(
        obj(Shape::Group {
            children: vec![
                named(cube(1.0), "a"),
                named(moved(cube(1.0), v(0.0, 0.0, 1.0)), "b"),
            ],
        }),
        "pile",
    );
    let rep = obj(Shape::Repeat {
        count: 2,
        step: v(3.0, 0.0, 0.0),
        body: Box::new(grp),
    });
    let outer = obj(Shape::Repeat {
        count: 2,
        step: v(0.0, 3.0, 0.0),
        body: Box::new(rep),
    });
    let m = run(&scene(vec![outer])).unwrap();
    let names: Vec<&str> = m.polyhedra.iter().map(|p| &*p.name).collect();
    assert_eq!(
        names,
        [
            "pile[0][0]/a",
            "pile[0][0]/b",
            "pile[0][1]/a",
            "pile[0][1]/b",
            "pile[1][0]/a",
            "pile[1][0]/b",
            "pile[1][1]/a",
            "pile[1][1]/b"
        ]
    );
    assert_eq!(m.polyhedra[7].min, v(2.5, 2.5, 1.0));
    // Empty generators.
    let empty = obj(Shape::Repeat {
        count: 0,
        step: Vec3::X,
        body: Box::new(cube(1.0)),
    });
    assert_eq!(
        run(&scene(vec![empty, cube(1.0)])).unwrap().polyhedra.len(),
        1
    );
}

#[test]
fn definitions_and_use() {
    let mut pillar = obj(Shape::Cylinder {
        radius: 0.5,
        height: 3.0,
    });
    pillar.k = Some(0.3);
    pillar.detail = Some(Detail::Fixed {
        around: 8,
        bands: None,
    });
    let defs = vec![Definition {
        name: "pillar".into(),
        body: pillar,
        at: loc(1, 1),
    }];
    let mut u1 = at(
        obj(Shape::Use {
            name: "pillar".into(),
        }),
        5,
        1,
    );
    u1.transforms = vec![Transform::Translate(v(3.0, 0.0, 0.0))];
    let mut u2 = at(
        obj(Shape::Use {
            name: "pillar".into(),
        }),
        6,
        1,
    );
    u2.k = Some(0.9);
    u2.detail = Some(Detail::Fixed {
        around: 12,
        bands: None,
    });
    let s = Scene {
        definitions: defs,
        objects: vec![u1, u2],
        camera: far_camera(),
        ..Default::default()
    };
    let m = run(&s).unwrap();
    assert_eq!(&*m.polyhedra[0].name, "pillar@5:1");
    assert_eq!((m.polyhedra[0].k, m.polyhedra[0].vertices.len()), (0.3, 16));
    assert_eq!(m.polyhedra[0].min.x, 2.5);
    assert_eq!((m.polyhedra[1].k, m.polyhedra[1].vertices.len()), (0.9, 24));
    // Unknown name, at the use's location.
    let u = at(
        obj(Shape::Use {
            name: "nothing".into(),
        }),
        7,
        3,
    );
    let e = run(&scene(vec![u])).unwrap_err();
    assert_eq!(e.kind, ErrorKind::UnknownName);
    assert_eq!(
        (
            e.location.as_ref().unwrap().line,
            e.location.as_ref().unwrap().column
        ),
        (7, 3)
    );
    // Recursion, direct and indirect.
    let a = obj(Shape::Group {
        children: vec![obj(Shape::Use { name: "b".into() })],
    });
    let b = obj(Shape::Group {
        children: vec![cube(1.0), obj(Shape::Use { name: "a".into() })],
    });
    let defs = vec![
        Definition {
            name: "a".into(),
            body: a,
            at: loc(1, 1),
        },
        Definition {
            name: "b".into(),
            body: b,
            at: loc(2, 1),
        },
    ];
    let s = Scene {
        definitions: defs,
        objects: vec![obj(Shape::Use { name: "a".into() })],
        camera: far_camera(),
        ..Default::default()
    };
    let e = run(&s).unwrap_err();
    assert_eq!(e.kind, ErrorKind::UnknownName);
    assert!(e.message.contains("uses itself"), "{e}");
}

#[test]
fn k_and_detail_inheritance() {
    let sphere = |k: Option<f64>, d: Option<Detail>| {
        let mut s = obj(Shape::Sphere { radius: 1.0 });
        s.k = k;
        s.detail = d;
        s
    };
    let f = |n| {
        Some(Detail::Fixed {
            around: n,
            bands: None,
        })
    };
    let mut g = obj(Shape::Group {
        children: vec![
            sphere(None, None),
            moved(sphere(Some(0.2), f(6)), v(3.0, 0.0, 0.0)),
        ],
    });
    g.k = Some(0.5);
    g.detail = f(8);
    let loose = moved(sphere(None, None), v(-3.0, 0.0, 0.0));
    let mut s = scene(vec![g, loose]);
    s.defaults = Defaults {
        k: Some(0.7),
        detail: f(4),
    };
    let m = run(&s).unwrap();
    let got: Vec<(f64, usize)> = m
        .polyhedra
        .iter()
        .map(|p| (p.k, p.vertices.len()))
        .collect();
    assert_eq!(got, vec![(0.5, 8 * 3 + 2), (0.2, 6 * 2 + 2), (0.7, 4 + 2)]);
    // No defaults: DEFAULT_K and auto detail (at least 6 around).
    let m = run(&scene(vec![sphere(None, None)])).unwrap();
    assert_eq!(m.polyhedra[0].k, crate::scene::DEFAULT_K);
    assert!(m.polyhedra[0].vertices.len() >= 6 * 2 + 2);
}

#[test]
fn detail_auto_follows_projected_size() {
    // The same sphere near and far: the near one gets more facets.
    let near = obj(Shape::Sphere { radius: 1.0 });
    let far = moved(obj(Shape::Sphere { radius: 1.0 }), v(-40.0, 60.0, 0.0));
    let m = run(&scene(vec![near, far])).unwrap();
    assert!(m.polyhedra[0].faces.len() > m.polyhedra[1].faces.len());
    // A matt sphere needs only the silhouette criterion: fewer facets.
    let mut matt = obj(Shape::Sphere { radius: 1.0 });
    matt.k = Some(0.0);
    let m2 = run(&scene(vec![matt])).unwrap();
    assert!(m2.polyhedra[0].faces.len() < m.polyhedra[0].faces.len());
    // The plotter (10 tones) needs fewer than the printer (20) for shading.
    let plot = ResolveOptions {
        frame: Frame::PLOTTER,
        tones: 10,
    };
    let printer = run(&scene(vec![obj(Shape::Sphere { radius: 1.0 })])).unwrap();
    let plotter = resolve(&scene(vec![obj(Shape::Sphere { radius: 1.0 })]), &plot).unwrap();
    assert_ne!(
        printer.polyhedra[0].faces.len(),
        plotter.polyhedra[0].faces.len()
    );
}

// ---- validation -----------------------------------------------------------

#[test]
fn bad_numbers_name_the_object() {
    let b = named(
        obj(Shape::Box {
            size: v(1.0, 0.0, 1.0),
        }),
        "thin",
    );
    assert_eq!(
        kind_and_object(&scene(vec![b])),
        (ErrorKind::BadNumber, Some("thin".into()))
    );
    let mut b = at(cube(1.0), 4, 2);
    b.k = Some(1.5);
    assert_eq!(
        kind_and_object(&scene(vec![b])),
        (ErrorKind::BadNumber, Some("box@4:2".into()))
    );
    let mut s = obj(Shape::Sphere { radius: 1.0 });
    s.detail = Some(Detail::Fixed {
        around: 2,
        bands: None,
    });
    assert_eq!(kind_and_object(&scene(vec![s])).0, ErrorKind::BadNumber);
    let g = obj(Shape::Grid {
        counts: vec![2],
        steps: vec![],
        body: Box::new(cube(1.0)),
    });
    assert_eq!(kind_and_object(&scene(vec![g])).0, ErrorKind::BadNumber);
    let mut s = scene(vec![cube(1.0)]);
    s.defaults.k = Some(-0.1);
    assert_eq!(run(&s).unwrap_err().kind, ErrorKind::BadNumber);
    let mut s = scene(vec![cube(1.0)]);
    s.lines.push(SpaceLine {
        from: Vec3::ZERO,
        to: v(f64::NAN, 0.0, 0.0),
        at: loc(9, 1),
    });
    assert_eq!(run(&s).unwrap_err().kind, ErrorKind::BadNumber);
}

#[test]
fn below_ground() {
    let b = named(moved(cube(1.0), v(0.0, 0.0, -0.5)), "sunk");
    assert_eq!(
        kind_and_object(&scene(vec![b.clone()])),
        (ErrorKind::BelowGround, Some("sunk".into()))
    );
    let mut s = scene(vec![b]);
    s.ground = Some(GroundSpec {
        on: false,
        k: 0.5,
        at: loc(1, 1),
    });
    let m = run(&s).unwrap();
    assert_eq!(m.ground, None);
    // Rounding of a rotation does not count as below ground.
    let mut r = cube(1.0);
    r.transforms = vec![Transform::Rotate {
        degrees: 33.0,
        axis: Vec3::Z,
        through: v(0.3, 0.1, 0.0),
    }];
    run(&scene(vec![r])).unwrap();
}

#[test]
fn camera_and_light_errors() {
    let mut s = scene(vec![named(cube(10.0), "room")]);
    s.camera = Some(CameraSpec::fixed(
        v(1.0, 1.0, 5.0),
        v(0.0, 0.0, 0.0),
        Vec3::Z,
        40.0,
        loc(3, 1),
    ));
    let e = run(&s).unwrap_err();
    assert_eq!(
        (e.kind, e.object.as_deref()),
        (ErrorKind::BadCamera, Some("room"))
    );
    // On the surface counts as inside.
    s.camera = Some(CameraSpec::fixed(
        v(5.0, 0.0, 5.0),
        v(20.0, 0.0, 5.0),
        Vec3::Z,
        40.0,
        loc(3, 1),
    ));
    assert_eq!(run(&s).unwrap_err().kind, ErrorKind::BadCamera);
    s.camera = Some(CameraSpec::fixed(
        v(20.0, 0.0, -1.0),
        v(0.0, 0.0, 0.0),
        Vec3::Z,
        40.0,
        loc(3, 1),
    ));
    assert_eq!(
        run(&s).unwrap_err().kind,
        ErrorKind::BadCamera,
        "eye below ground"
    );
    s.ground = Some(GroundSpec {
        on: false,
        k: 0.0,
        at: loc(1, 1),
    });
    run(&s).unwrap();
    s.camera = Some(CameraSpec::fixed(
        v(20.0, 0.0, 0.0),
        v(20.0, 0.0, 0.0),
        Vec3::Z,
        40.0,
        loc(3, 1),
    ));
    assert_eq!(run(&s).unwrap_err().kind, ErrorKind::BadCamera);
    s.camera = far_camera();
    s.light = Some(LightSpec {
        direction: Vec3::ZERO,
        at: loc(2, 1),
    });
    assert_eq!(run(&s).unwrap_err().kind, ErrorKind::BadLight);
    s.light = Some(LightSpec {
        direction: v(0.0, 3.0, 4.0),
        at: loc(2, 1),
    });
    assert_eq!(run(&s).unwrap().light, v(0.0, 0.6, 0.8));
}

fn pair(a: Object, b: Object) -> Result<Model> {
    run(&scene(vec![named(a, "A"), named(b, "B")]))
}

#[test]
fn interpenetration() {
    // Overlapping boxes: error naming both.
    let e = pair(cube(1.0), moved(cube(1.0), v(0.5, 0.5, 0.0))).unwrap_err();
    assert_eq!(
        (e.kind, e.object.as_deref()),
        (ErrorKind::Interpenetrating, Some("A"))
    );
    assert!(
        e.message.contains("'A'") && e.message.contains("'B'"),
        "{e}"
    );
    // One inside the other.
    assert!(pair(cube(3.0), moved(cube(1.0), v(0.0, 0.0, 1.0))).is_err());
    // Touching face to face, edge to edge, vertex to vertex.
    pair(cube(1.0), moved(cube(1.0), v(1.0, 0.0, 0.0))).unwrap();
    pair(cube(1.0), moved(cube(1.0), v(0.0, 0.0, 1.0))).unwrap();
    pair(cube(1.0), moved(cube(1.0), v(1.0, 1.0, 0.0))).unwrap();
    pair(cube(1.0), moved(cube(1.0), v(1.0, 1.0, 1.0))).unwrap();
    // Face to face but offset, and a rotated box on a box.
    pair(cube(2.0), moved(cube(1.0), v(0.3, 0.2, 2.0))).unwrap();
    let mut r = cube(1.0);
    r.transforms = vec![
        Transform::Rotate {
            degrees: 45.0,
            axis: Vec3::Z,
            through: Vec3::ZERO,
        },
        Transform::Translate(v(0.0, 0.0, 2.0)),
    ];
    pair(cube(2.0), r.clone()).unwrap();
    r.transforms.push(Transform::Translate(v(0.0, 0.0, -0.01)));
    assert_eq!(
        pair(cube(2.0), r).unwrap_err().kind,
        ErrorKind::Interpenetrating
    );
    // A tilted box whose corner dips into a box (no face plane separates
    // the pair cleanly: the LP decides).
    let mut t = cube(1.0);
    t.transforms = vec![
        Transform::Rotate {
            degrees: 45.0,
            axis: Vec3::X,
            through: Vec3::ZERO,
        },
        Transform::Rotate {
            degrees: 35.0,
            axis: Vec3::Y,
            through: Vec3::ZERO,
        },
        Transform::Translate(v(0.0, 0.0, 1.95)),
    ];
    assert_eq!(
        pair(cube(2.0), t).unwrap_err().kind,
        ErrorKind::Interpenetrating
    );
}

#[test]
fn spheres_resting_and_sunk() {
    let sphere = |d: u32| {
        let mut s = obj(Shape::Sphere { radius: 1.0 });
        s.detail = Some(Detail::Fixed {
            around: d,
            bands: None,
        });
        s
    };
    // Resting on a box: bottom pole on its top face.
    for d in [6, 16, 64] {
        pair(cube(2.0), moved(sphere(d), v(0.2, -0.3, 2.0))).unwrap();
        let e = pair(cube(2.0), moved(sphere(d), v(0.2, -0.3, 1.9))).unwrap_err();
        assert_eq!(e.kind, ErrorKind::Interpenetrating);
    }
    // Two faceted spheres side by side, touching at the equator vertex.
    pair(sphere(32), moved(sphere(32), v(2.0, 0.0, 0.0))).unwrap();
    assert!(pair(sphere(32), moved(sphere(32), v(1.99, 0.0, 0.0))).is_err());
    // Stacked: pole on pole.
    pair(sphere(24), moved(sphere(24), v(0.0, 0.0, 2.0))).unwrap();
    assert!(pair(sphere(24), moved(sphere(24), v(0.0, 0.0, 1.99))).is_err());
}

#[test]
fn lp_agrees_with_face_planes_on_boxes() {
    // The LP alone (no face-plane shortcut) decides the same as the exact
    // answer for axis-aligned boxes at many offsets.
    let build = |o: Vec3| {
        let m = run(&scene(vec![moved(cube(1.0), o)])).unwrap();
        m.polyhedra.into_iter().next().unwrap()
    };
    let a = build(Vec3::ZERO);
    for &dx in &[0.0, 0.3, 0.999, 1.0, 1.001] {
        for &dz in &[0.0, 0.5, 1.0, 1.2] {
            let b = build(v(dx, 0.2, dz));
            let depth = validate::deepest_common_point(&a, &b);
            let exact = ((1.0 - dx) / 2.0).min((1.0 - dz) / 2.0).min(0.4);
            assert!(
                (depth - exact).abs() < 1e-9,
                "dx {dx} dz {dz}: {depth} vs {exact}"
            );
        }
    }
}

#[test]
fn broad_phase_finds_the_one_overlapping_pair() {
    let grid = |body: Object| {
        obj(Shape::Grid {
            counts: vec![20, 20, 3],
            steps: vec![v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0), v(0.0, 0.0, 1.0)],
            body: Box::new(body),
        })
    };
    // A slab under a grid of touching boxes: the slab spans every cell.
    let slab = named(
        moved(
            obj(Shape::Box {
                size: v(30.0, 30.0, 1.0),
            }),
            v(9.5, 9.5, 0.0),
        ),
        "slab",
    );
    let boxes = moved(named(cube(1.0), "b"), v(0.0, 0.0, 1.0));
    let ok = scene(vec![slab.clone(), grid(boxes.clone())]);
    assert_eq!(run(&ok).unwrap().polyhedra.len(), 1201);
    // One intruder in the middle of the grid.
    let intruder = named(
        moved(
            obj(Shape::Box {
                size: v(0.2, 0.2, 0.2),
            }),
            v(7.0, 11.0, 2.4),
        ),
        "intruder",
    );
    let e = run(&scene(vec![slab.clone(), grid(boxes.clone()), intruder])).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Interpenetrating);
    assert!(
        e.message.contains("'b[7,11,1]'") && e.message.contains("'intruder'"),
        "{e}"
    );
    // The slab raised into the grid's first layer.
    let high = moved(slab, v(0.0, 0.0, 0.25));
    let e = run(&scene(vec![high, grid(boxes)])).unwrap_err();
    assert_eq!(
        (e.kind, e.object.as_deref()),
        (ErrorKind::Interpenetrating, Some("slab"))
    );
}

#[test]
fn use_of_a_group_and_chained_uses() {
    let house = obj(Shape::Group {
        children: vec![
            named(cube(2.0), "walls"),
            named(
                moved(
                    obj(Shape::Wedge {
                        size: v(2.0, 2.0, 1.0),
                    }),
                    v(0.0, 0.0, 2.0),
                ),
                "roof",
            ),
        ],
    });
    let mut alias = obj(Shape::Use {
        name: "house".into(),
    });
    alias.k = Some(0.4);
    let defs = vec![
        Definition {
            name: "house".into(),
            body: house,
            at: loc(1, 1),
        },
        Definition {
            name: "cottage".into(),
            body: alias,
            at: loc(2, 1),
        },
    ];
    let mut u = at(
        obj(Shape::Use {
            name: "cottage".into(),
        }),
        9,
        1,
    );
    u.transforms = vec![Transform::Translate(v(5.0, 0.0, 0.0))];
    let mut w = named(
        obj(Shape::Use {
            name: "cottage".into(),
        }),
        "mine",
    );
    w.k = Some(0.1);
    let s = Scene {
        definitions: defs,
        objects: vec![
            named(
                obj(Shape::Use {
                    name: "house".into(),
                }),
                "h",
            ),
            u,
            w.clone(),
        ],
        camera: far_camera(),
        ..Default::default()
    };
    // w overlaps h (same place): the error names them.
    let e = run(&s).unwrap_err();
    assert!(
        e.message.contains("'h/walls'") && e.message.contains("'mine/walls'"),
        "{e}"
    );
    w.transforms = vec![Transform::Translate(v(-5.0, 0.0, 0.0))];
    let s = Scene {
        objects: vec![s.objects[0].clone(), s.objects[1].clone(), w],
        ..s
    };
    let m = run(&s).unwrap();
    let got: Vec<(&str, f64)> = m.polyhedra.iter().map(|p| (&*p.name, p.k)).collect();
    assert_eq!(
        got,
        [
            ("h/walls", 0.8),
            ("h/roof", 0.8),
            ("cottage@9:1/walls", 0.4),
            ("cottage@9:1/roof", 0.4),
            ("mine/walls", 0.1),
            ("mine/roof", 0.1)
        ]
    );
    assert_eq!(m.polyhedra[3].min, v(4.0, -1.0, 2.0));
}

// ---- limits ---------------------------------------------------------------

#[test]
fn limits_refuse_huge_scenes_instantly() {
    let t = Instant::now();
    let r = named(
        obj(Shape::Repeat {
            count: 1_000_000_000,
            step: Vec3::X,
            body: Box::new(cube(1.0)),
        }),
        "many",
    );
    let e = run(&scene(vec![r])).unwrap_err();
    assert_eq!(
        (e.kind, e.object.as_deref()),
        (ErrorKind::TooLarge, Some("many"))
    );
    let nest = |b: Object| {
        obj(Shape::Repeat {
            count: 1000,
            step: Vec3::Y,
            body: Box::new(b),
        })
    };
    let e = run(&scene(vec![nest(nest(nest(cube(1.0))))])).unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge);
    let g = obj(Shape::Grid {
        counts: vec![u64::MAX, u64::MAX, 2],
        steps: vec![Vec3::X, Vec3::Y, Vec3::Z],
        body: Box::new(cube(1.0)),
    });
    assert_eq!(run(&scene(vec![g])).unwrap_err().kind, ErrorKind::TooLarge);
    // Vertices: few polyhedra, each big.
    let mut s = obj(Shape::Sphere { radius: 1.0 });
    s.detail = Some(Detail::Fixed {
        around: 4000,
        bands: Some(4000),
    });
    assert_eq!(run(&scene(vec![s])).unwrap_err().kind, ErrorKind::TooLarge);
    let mut s = obj(Shape::Sphere { radius: 1.0 });
    s.detail = Some(Detail::Fixed {
        around: 300,
        bands: Some(300),
    });
    let r = obj(Shape::Repeat {
        count: 500,
        step: v(3.0, 0.0, 0.0),
        body: Box::new(s),
    });
    assert_eq!(run(&scene(vec![r])).unwrap_err().kind, ErrorKind::TooLarge);
    // Exponential definitions refused without expanding them.
    let mut defs = vec![Definition {
        name: "d0".into(),
        body: cube(1.0),
        at: loc(1, 1),
    }];
    for i in 1..64 {
        let u = || {
            obj(Shape::Use {
                name: format!("d{}", i - 1),
            })
        };
        defs.push(Definition {
            name: format!("d{i}"),
            body: obj(Shape::Group {
                children: vec![u(), u()],
            }),
            at: loc(1, 1),
        });
    }
    let s = Scene {
        definitions: defs,
        objects: vec![obj(Shape::Use { name: "d63".into() })],
        camera: far_camera(),
        ..Default::default()
    };
    assert_eq!(run(&s).unwrap_err().kind, ErrorKind::TooLarge);
    assert!(
        t.elapsed().as_secs_f64() < 2.0,
        "refusals must be instant: {:?}",
        t.elapsed()
    );
}

/// The benchmark scene: a grid of 100 000 boxes that touch face to face.
#[test]
fn hundred_thousand_boxes() {
    let g = obj(Shape::Grid {
        counts: vec![100, 100, 10],
        steps: vec![v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0), v(0.0, 0.0, 1.0)],
        body: Box::new(cube(1.0)),
    });
    let s = Scene {
        objects: vec![g],
        ..Default::default()
    };
    let m = run(&s).unwrap();
    assert_eq!(
        m.stats(),
        crate::Stats {
            polyhedra: 100_000,
            vertices: 800_000,
            planes: 600_000,
            lines: 0
        }
    );
    assert_eq!(&*m.polyhedra[99_999].name, "box@1:1[99,99,9]");
}

// ---- properties -----------------------------------------------------------

fn arb_primitive() -> impl Strategy<Value = Shape> {
    let len = 0.2..5.0f64;
    let sides = 3u32..12;
    prop_oneof![
        (len.clone(), len.clone(), len.clone())
            .prop_map(|(x, y, z)| Shape::Box { size: v(x, y, z) }),
        (len.clone(), len.clone(), len.clone())
            .prop_map(|(x, y, z)| Shape::Wedge { size: v(x, y, z) }),
        (len.clone(), proptest::option::of(len.clone())).prop_map(|(r, h)| Shape::Tetrahedron {
            radius: r,
            height: h
        }),
        len.clone().prop_map(|r| Shape::Octahedron { radius: r }),
        (sides.clone(), len.clone(), len.clone()).prop_map(|(n, r, h)| Shape::Prism {
            sides: n,
            radius: r,
            height: h
        }),
        (sides.clone(), len.clone(), len.clone()).prop_map(|(n, r, h)| Shape::Pyramid {
            sides: n,
            radius: r,
            height: h
        }),
        (sides, len.clone(), 0.0..5.0f64, len.clone()).prop_map(|(n, b, t, h)| Shape::Frustum {
            sides: n,
            bottom: b,
            top: t,
            height: h
        }),
        (len.clone(), len.clone()).prop_map(|(r, h)| Shape::Cylinder {
            radius: r,
            height: h
        }),
        (len.clone(), len.clone(), 0.0..3.0f64).prop_map(|(r, h, t)| Shape::Cone {
            radius: r,
            height: h,
            top: t
        }),
        len.prop_map(|r| Shape::Sphere { radius: r }),
    ]
}

fn arb_transforms() -> impl Strategy<Value = Vec<Transform>> {
    let c = -10.0..10.0f64;
    let t = prop_oneof![
        (c.clone(), c.clone(), 0.0..10.0f64).prop_map(|(x, y, z)| Transform::Translate(v(x, y, z))),
        (0.2..4.0f64, 0.2..4.0f64, 0.2..4.0f64).prop_map(|(x, y, z)| Transform::Scale(v(x, y, z))),
        (
            -360.0..360.0f64,
            (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64),
            (c.clone(), c.clone(), c)
        )
            .prop_filter("axis", |(_, a, _)| a.0.abs() + a.1.abs() + a.2.abs() > 0.1)
            .prop_map(|(d, a, p)| Transform::Rotate {
                degrees: d,
                axis: v(a.0, a.1, a.2),
                through: v(p.0, p.1, p.2)
            }),
    ];
    proptest::collection::vec(t, 0..5)
}

/// Random primitives with random transforms resolve (ground off, so they
/// may go anywhere) to polyhedra whose faces are planar, outward and
/// convex.
#[test]
fn random_primitives_are_valid_convex_polyhedra() {
    let mut runner = crate::resolve::seeded_runner(200, 3);
    let detail = prop_oneof![
        Just(None),
        (3u32..20, proptest::option::of(2u32..12)).prop_map(|(a, b)| Some(Detail::Fixed {
            around: a,
            bands: b
        }))
    ];
    runner
        .run(
            &(arb_primitive(), arb_transforms(), detail),
            |(shape, ts, d)| {
                let mut o = obj(shape);
                o.transforms = ts;
                o.detail = d;
                let s = Scene {
                    objects: vec![o],
                    ground: Some(GroundSpec {
                        on: false,
                        k: 0.0,
                        at: loc(1, 1),
                    }),
                    camera: Some(CameraSpec::fixed(
                        v(500.0, -700.0, 400.0),
                        Vec3::ZERO,
                        Vec3::Z,
                        40.0,
                        loc(1, 1),
                    )),
                    ..Default::default()
                };
                let m = run(&s).map_err(|e| TestCaseError::fail(e.to_string()))?;
                let p = &m.polyhedra[0];
                let c = p.vertices.iter().fold(Vec3::ZERO, |a, &x| a + x) / p.vertices.len() as f64;
                let size = (p.max - p.min).max_abs();
                for (f, plane) in p.faces.iter().zip(p.planes()) {
                    prop_assert!(plane.distance(c) < 0.0, "centroid strictly inside");
                    for &i in &f.vertices {
                        prop_assert!(
                            plane.distance(p.vertices[i as usize]).abs() <= 1e-9 * size,
                            "planar"
                        );
                    }
                    for x in &p.vertices {
                        prop_assert!(plane.distance(*x) <= 1e-9 * size, "convex");
                    }
                    // The paper's normal from the first three vertices points out.
                    let q = |i: usize| p.vertices[f.vertices[i] as usize];
                    let n = (q(0) - q(1)).cross(q(2) - q(1));
                    prop_assert!(n.dot(plane.normal) > 0.0);
                    let _ = side_of_plane(q(0), q(1), q(2), c) == Sign::Negative;
                }
                Ok(())
            },
        )
        .unwrap();
}

/// Random boxes on the ground never panic, and the interpenetration verdict
/// agrees with the exact answer for axis-aligned boxes.
#[test]
fn random_box_pairs_agree_with_the_exact_answer() {
    let mut runner = crate::resolve::seeded_runner(300, 5);
    // Half-integer offsets make exact touching common.
    let off = prop_oneof![(-4i32..=4).prop_map(|x| x as f64 / 2.0), -2.0..2.0f64];
    let z = prop_oneof![(0i32..=4).prop_map(|x| x as f64 / 2.0), 0.0..2.0f64];
    runner
        .run(&(off.clone(), off, z), |(dx, dy, dz)| {
            let r = pair(
                obj(Shape::Box {
                    size: v(2.0, 2.0, 2.0),
                }),
                moved(cube(1.0), v(dx, dy, dz)),
            );
            let overlap =
                |lo_a: f64, hi_a: f64, lo_b: f64, hi_b: f64| hi_a.min(hi_b) - lo_a.max(lo_b);
            let inside = overlap(-1.0, 1.0, dx - 0.5, dx + 0.5) > 1e-6
                && overlap(-1.0, 1.0, dy - 0.5, dy + 0.5) > 1e-6
                && overlap(0.0, 2.0, dz, dz + 1.0) > 1e-6;
            prop_assert_eq!(r.is_err(), inside, "{:?}", r.err());
            Ok(())
        })
        .unwrap();
}

// ---- through the scene language -------------------------------------------

fn parse(text: &str) -> Scene {
    crate::parse_str(text, std::path::Path::new("<test>")).unwrap()
}

#[test]
fn parsed_scenes_resolve() {
    let s = parse(
        "sphere { radius 1 }\n\
         box \"slab\" { size 2 at 3 0 0 }\n\
         repeat { count 3 step 0 3 0 cylinder { radius 0.5 height 1 detail 12 } at 0 3 0 }\n",
    );
    let m = run(&s).unwrap();
    let names: Vec<&str> = m.polyhedra.iter().map(|p| &*p.name).collect();
    assert_eq!(names[..2], ["sphere@1:1", "slab"]);
    assert!(
        names[2].starts_with("cylinder@3:") && names[2].ends_with("[0]"),
        "{names:?}"
    );
    assert_eq!(m.polyhedra[4].vertices.len(), 24);
    assert_eq!(m.polyhedra[4].min.y, 8.5);
}

#[test]
fn parsed_scene_errors() {
    let e = run(&parse(
        "box \"a\" { size 1 }\nbox \"b\" { size 1 at 0.5 0 0 }\n",
    ))
    .unwrap_err();
    assert_eq!(
        (e.kind, e.object.as_deref()),
        (ErrorKind::Interpenetrating, Some("a"))
    );
    assert!(e.message.contains("'b'"), "{e}");
    let e = run(&parse("box { size 1 }\nuse nothing\n")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::UnknownName);
    assert_eq!(e.location.map(|l| l.line), Some(2));
    let t = Instant::now();
    let e = run(&parse(
        "repeat { count 1000 step 1 0 0 repeat { count 1000 step 0 1 0 repeat { count 1000 step 0 0 1 box { size 1 } } } }\n",
    ))
    .unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge);
    assert!(t.elapsed().as_secs_f64() < 1.0);
    let e = run(&parse("box \"low\" { size 1 at 0 0 -0.5 }\n")).unwrap_err();
    assert_eq!(
        (e.kind, e.object.as_deref()),
        (ErrorKind::BelowGround, Some("low"))
    );
}

/// The kind, location and caret line of a resolution error of `text`.
fn located(text: &str) -> (ErrorKind, u32, u32, String) {
    let e = run(&parse(text)).unwrap_err();
    let l = e
        .location
        .clone()
        .unwrap_or_else(|| panic!("no location: {e}"));
    let shown = e.to_string();
    assert!(
        shown.starts_with(&format!(
            "<test>:{}:{}: error[{}]",
            l.line, l.column, e.kind
        )),
        "{shown}"
    );
    let lines: Vec<&str> = shown.lines().collect();
    assert_eq!(lines.len(), 3, "a source line and a caret: {shown}");
    assert_eq!(lines[2].find('^'), Some(5 + l.column as usize), "{shown}");
    (e.kind, l.line, l.column, shown)
}

/// Issue 12, item 18: overlap, non-convex and below-ground errors name
/// the line and column of the object's statement (or of the `use` that
/// placed the copy) and show it with a caret.
#[test]
fn issue_12_resolution_errors_are_located_with_a_caret() {
    let (kind, line, column, shown) =
        located("box \"a\" { size 1 }\n  box \"b\" { size 1 at 0.5 0 0 }\n");
    assert_eq!((kind, line, column), (ErrorKind::Interpenetrating, 1, 1));
    assert!(shown.contains("'b' is at <test>:2:3"), "{shown}");
    let (kind, line, column, _) =
        located("box { size 1 }\n   box \"low\" { size 1 at 5 0 -0.5 }\n");
    assert_eq!((kind, line, column), (ErrorKind::BelowGround, 2, 4));
    let (kind, line, _, _) = located(
        "box { size 1 }\npolyhedron \"notch\" { vertices { 0 0 0, 2 0 0, 2 2 0, 0 2 0, 0 0 2, 2 0 2, 2 2 2, 0 2 2, 1 1 1.5 }\n\
         faces { 0 3 2 1; 4 5 8; 5 6 8; 6 7 8; 7 4 8; 0 1 5 4; 1 2 6 5; 2 3 7 6; 3 0 4 7 } at 5 0 0 }\n",
    );
    assert_eq!((kind, line), (ErrorKind::BadPolyhedron, 2));
    // A copy placed by a `use` is located at the `use`.
    let (kind, line, column, _) =
        located("define post box { size 1 }\nuse post\n  use post { at 0.5 0 0 }\n");
    assert_eq!((kind, line, column), (ErrorKind::Interpenetrating, 2, 1));
    let (kind, line, column, _) =
        located("define post box { size 1 }\nbox { size 1 at 5 0 0 }\n use post { at 0 0 -1 }\n");
    assert_eq!((kind, line, column), (ErrorKind::BelowGround, 3, 2));
}

/// Issue 12, item 18: an overlap caused in an included file points into
/// the included file, not at the including one.
#[test]
fn issue_12_errors_in_included_files_point_into_them() {
    let dir = tempfile::tempdir().unwrap();
    let inc = dir.path().join("part.inc");
    std::fs::write(&inc, "box { size 1 }\n\nbox \"b\" { size 1 at 0.5 0 0 }\n").unwrap();
    let main = dir.path().join("m.scene");
    std::fs::write(&main, "include \"part.inc\"\n").unwrap();
    let e = run(&crate::parse_file(&main).unwrap()).unwrap_err();
    let l = e.location.clone().unwrap();
    assert_eq!((l.file.as_path(), l.line), (inc.as_path(), 1), "{e}");
    assert!(e.message.contains(&format!("{}:3:1", inc.display())), "{e}");
    assert_eq!(e.snippet.as_deref(), Some("box { size 1 }"));
}

/// Issue 12, item 19: with no camera, an object below the ground is
/// reported, not the default eye the user never set.
#[test]
fn issue_12_without_a_camera_the_object_below_the_ground_is_named() {
    let (kind, line, column, shown) = located("box { size 1 at 0 0 -5 }\n");
    assert_eq!((kind, line, column), (ErrorKind::BelowGround, 1, 1));
    assert!(
        shown.contains("box@1:1") && !shown.contains("eye"),
        "{shown}"
    );
    // An eye the user put below the ground is still refused at the camera.
    let (kind, line, _, _) = located("box { size 1 }\ncamera { eye 5 5 -1 look_at 0 0 0 }\n");
    assert_eq!((kind, line), (ErrorKind::BadCamera, 2));
}

/// Issue 12, item 20: numbers in messages are short.
#[test]
fn issue_12_numbers_in_messages_are_short() {
    let e = run(&parse("box { size 1 at 0 0 -1e300 }\n")).unwrap_err();
    assert!(e.message.contains("-1e300"), "{e}");
    assert!(e.to_string().len() < 400, "{e}");
    let e = run(&parse(
        "polyhedron \"warp\" { vertices { 0 0 0, 1 0 0, 1 1 0.3, 0 1 0, 0 0 1, 1 0 1, 1 1 1, 0 1 1 }\n\
         faces { 0 1 2 3; 4 5 6 7; 0 1 5 4; 1 2 6 5; 2 3 7 6; 3 0 4 7 } }\n",
    ))
    .unwrap_err();
    assert!(!e.message.contains("e-1"), "{e}");
    let digits = e
        .message
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .map(str::len)
        .max()
        .unwrap();
    assert!(digits <= 10, "{e}");
}

/// Issue 12, item 2: lines in space count among the polyhedra against
/// the limit of resolution.
#[test]
fn issue_12_lines_in_space_count_against_the_polyhedra_limit() {
    let line = SpaceLine {
        from: v(0.0, 0.0, 1.0),
        to: v(1.0, 0.0, 1.0),
        at: loc(3, 1),
    };
    let s = Scene {
        lines: vec![line; MAX_POLYHEDRA as usize + 1],
        camera: far_camera(),
        ..Default::default()
    };
    let e = run(&s).unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge, "{e}");
    assert_eq!(e.location.map(|l| l.line), Some(3));
}

// ---- figures on faces -------------------------------------------------------

fn with_warnings(text: &str) -> (Model, Vec<Warning>) {
    resolve_with_warnings(&parse(text), &ResolveOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn close3(a: Vec3, b: Vec3) -> bool {
    (a - b).max_abs() < 1e-12
}

/// A figure's points are on its face's plane and inside the face.
fn on_its_face(m: &Model, f: &crate::model::Figure) {
    let p = &m.polyhedra[f.polyhedron as usize];
    let face = &p.plane(f.face as usize);
    for &q in &f.points {
        assert!(
            face.distance(q).abs() < 1e-9,
            "{q:?} off the plane of {f:?}"
        );
        for g in p.planes() {
            assert!(g.distance(q) < 1e-9, "{q:?} outside {}", p.name);
        }
    }
}

#[test]
fn figures_move_with_their_object() {
    let (m, w) = with_warnings(
        "box \"b\" { size 3 2 1.6  figure -y { rect 0.5 0.2 1 0.5 }  rotate 90 about z  at 1 2 0 }",
    );
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(m.figures.len(), 1);
    let f = &m.figures[0];
    assert_eq!((f.polyhedron, f.face, f.closed), (0, 2, true));
    // -y face: U = +x, V = +z from (-1.5, -1, 0); turned to face +x, moved.
    let want = [
        v(2.0, 1.0, 0.2),
        v(2.0, 2.0, 0.2),
        v(2.0, 2.0, 0.7),
        v(2.0, 1.0, 0.7),
    ];
    for (g, e) in f.points.iter().zip(want) {
        assert!(close3(*g, e), "{:?}", f.points);
    }
    let n = m.polyhedra[0].normals[2];
    assert!(close3(n, Vec3::X), "{n:?}");
    on_its_face(&m, f);
    // The stats of Table 1 do not count figures.
    assert_eq!(m.stats().polyhedra, 1);
}

#[test]
fn every_named_face_is_the_face_it_names() {
    // (object, face, outward normal of that face in the object's frame)
    let s2 = std::f64::consts::FRAC_1_SQRT_2;
    let cases: Vec<(&str, &str, Vec3)> = vec![
        ("box { size 2 3 4", "+x", Vec3::X),
        ("box { size 2 3 4", "-x", -Vec3::X),
        ("box { size 2 3 4", "+y", Vec3::Y),
        ("box { size 2 3 4", "-y", -Vec3::Y),
        ("box { size 2 3 4", "top", Vec3::Z),
        ("box { size 2 3 4", "bottom", -Vec3::Z),
        ("wedge { size 2 2 2", "-x", -Vec3::X),
        ("wedge { size 2 2 2", "slope", v(s2, 0.0, s2)),
        ("wedge { size 2 2 2", "+y", Vec3::Y),
        ("wedge { size 2 2 2", "-y", -Vec3::Y),
        (
            "prism { sides 4 radius 1 height 2",
            "side 0",
            v(s2, s2, 0.0),
        ),
        (
            "prism { sides 4 radius 1 height 2",
            "side 3",
            v(s2, -s2, 0.0),
        ),
        ("prism { sides 6 radius 1 height 2", "top", Vec3::Z),
        (
            "frustum { sides 4 bottom 2 top 0 height 1",
            "bottom",
            -Vec3::Z,
        ),
        ("frustum { sides 4 bottom 2 top 1 height 1", "top", Vec3::Z),
        ("cylinder { radius 1 height 2 detail 7", "top", Vec3::Z),
        ("cone { radius 1 height 2 top 0.5 detail 9", "top", Vec3::Z),
        ("cone { radius 1 height 2 detail 9", "bottom", -Vec3::Z),
        (
            "octahedron { radius 1",
            "facing 1 1 1",
            v(1.0, 1.0, 1.0).normalized().unwrap(),
        ),
        (
            "hull { points { 0 0 0, 1 0 0, 0 1 0, 0 0 1 }",
            "facing 1 1 1",
            v(1.0, 1.0, 1.0).normalized().unwrap(),
        ),
        ("box { size 1", "facing 0.9 0.1 0.2", Vec3::X),
    ];
    for (object, face, normal) in cases {
        // Lines across the face, far wider than it: cut to chords.
        let text = format!(
            "{object}  figure {face} {{ repeat {{ count 100 step 0 0.05  polyline {{ -100 0.01, 100 0.01 }} }} }}  at 5 5 0 }}"
        );
        let (m, w) = with_warnings(&text);
        assert_eq!(w.len(), 1, "{text}: {w:?}");
        assert!(!m.figures.is_empty(), "{text}");
        for f in &m.figures {
            let got = m.polyhedra[0].normals[f.face as usize];
            assert!(
                (got - normal).max_abs() < 1e-9,
                "{text}: face {} normal {got:?}",
                f.face
            );
            on_its_face(&m, f);
            assert_eq!(f.points.len(), 2);
        }
    }
}

#[test]
fn face_frames_have_their_documented_origins() {
    // A prism side: U along the side seen from outside, V up, from the
    // lower left corner. Side 0 of a square prism runs from (1, 0) to (0, 1).
    let (m, _) = with_warnings(
        "prism { sides 4 radius 1 height 2  figure side 0 { polyline { 0 0, 0.5 1 } } }",
    );
    let f = &m.figures[0];
    assert!(close3(f.points[0], v(1.0, 0.0, 0.0)), "{:?}", f.points);
    let s2 = std::f64::consts::FRAC_1_SQRT_2;
    assert!(
        close3(f.points[1], v(1.0 - 0.5 * s2, 0.5 * s2, 1.0)),
        "{:?}",
        f.points
    );
    // A cylinder's top: the circle's bounding square, the same at every
    // detail.
    let at = |detail: u32| {
        let (m, w) = with_warnings(&format!(
            "cylinder {{ radius 2 height 1 detail {detail}  figure top {{ polyline {{ 1 2, 3 2 }} }} }}"
        ));
        assert!(w.is_empty(), "{w:?}");
        m.figures[0].points.clone()
    };
    assert_eq!(at(5), vec![v(-1.0, 0.0, 1.0), v(1.0, 0.0, 1.0)]);
    assert_eq!(at(64), at(5));
    // A wedge's slope: V up the slope, true lengths.
    let (m, _) = with_warnings(
        "wedge { size 2 2 2  figure slope { polyline { 1 0, 1 2.8284271247461903 } } }",
    );
    let f = &m.figures[0];
    assert!(close3(f.points[0], v(1.0, 0.0, 0.0)), "{:?}", f.points);
    assert!(close3(f.points[1], v(-1.0, 0.0, 2.0)), "{:?}", f.points);
}

#[test]
fn figures_are_copied_with_their_object() {
    let (m, w) = with_warnings(
        "define hut box { size 1  figure -y { repeat { count 2 step 0.5 0  rect 0.1 0.1 0.3 0.3 } } }\n\
         use hut\nuse hut { at 3 0 0 }\nrepeat { count 3 step 0 3 0  use hut  at 0 3 0 }\n",
    );
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(m.polyhedra.len(), 5);
    assert_eq!(m.figures.len(), 10);
    for (i, f) in m.figures.iter().enumerate() {
        assert_eq!(f.polyhedron as usize, i / 2);
        on_its_face(&m, f);
    }
}

#[test]
fn figures_off_their_face_are_cut_with_a_warning() {
    let text = "box { size 2 2 1\n  figure -y {\n    rect 1.5 0.25 1 0.5\n    polyline { 5 5, 6 6 }\n    repeat { count 3 step 0 0  rect 1.8 0.5 0.4 0.1 }\n  }\n}";
    let (m, w) = with_warnings(text);
    assert_eq!(w.len(), 3, "{w:?}");
    let shown: Vec<String> = w.iter().map(|w| w.to_string()).collect();
    assert!(shown[0].starts_with("<test>:3:5: warning: object 'box@1:1': part of this polygon lies off face -y (it spans u 0 to 2, v 0 to 1) and was cut: 1.5 of its length 3, the first part cut from (2, 0.25)"), "{}", shown[0]);
    assert!(
        shown[0].ends_with("    |     rect 1.5 0.25 1 0.5\n    |     ^"),
        "{}",
        shown[0]
    );
    assert!(
        shown[1].contains("4:5: warning")
            && shown[1].contains(
                "wholly off face -y (it spans u 0 to 2, v 0 to 1): nothing of it is drawn"
            ),
        "{}",
        shown[1]
    );
    assert!(shown[2].contains("5:32: warning") && shown[2].ends_with("(and the same on 2 more copies)\n    |     repeat { count 3 step 0 0  rect 1.8 0.5 0.4 0.1 }\n    |                                ^"), "{}", shown[2]);
    // What is on the face is kept: the rect cut open, three copies cut.
    assert_eq!(m.figures.len(), 4);
    assert!(m.figures.iter().all(|f| !f.closed));
    for f in &m.figures {
        on_its_face(&m, f);
    }
    // `resolve` resolves the same, quietly.
    assert_eq!(run(&parse(text)).unwrap(), m);
}

#[test]
fn figure_errors_found_in_resolution_are_located() {
    // `facing` between two faces.
    let (kind, line, column, shown) =
        located("box { size 1\n  figure facing 1 1 0 { rect 0 0 1 1 } }");
    assert_eq!((kind, line, column), (ErrorKind::BadFace, 2, 10));
    assert!(
        shown.contains("is as near to face 3 as to face 4"),
        "{shown}"
    );
    // Too many figure points, counted before anything is drawn.
    let t = Instant::now();
    let (kind, line, column, shown) = located(
        "repeat { count 10 step 2 0 0\n  box { size 1  figure top { grid { count 1000 1000 step 0 0 step 0 0  rect 0 0 1 1 } } } }",
    );
    assert_eq!((kind, line, column), (ErrorKind::TooLarge, 2, 17));
    assert!(shown.contains("more than 4000000 points"), "{shown}");
    assert!(t.elapsed().as_secs_f64() < 2.0);
}

/// A small deterministic generator (xorshift64*), for fixed-seed scenes
/// (here and in [`super::fit`]'s tests).
pub(super) struct Xorshift(pub u64);

impl Xorshift {
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// Issue 15: with `fit`, every vertex of every polyhedron and every ground
/// shadow of one projects inside the frame with the margin, and the
/// subject is centred in one axis at the margin on both sides, on the
/// printer's tall frames (6 and 8 lpi) and the plotter's wide one; random
/// scenes of boxes and `detail auto` spheres (whose facets follow the
/// fitted camera), a fixed seed.
#[test]
fn issue15_fit_frames_the_objects_and_their_ground_shadows() {
    let frames = [
        Frame::PRINTER,
        Frame::printer(135, 180, 10.0, 8.0),
        Frame::PLOTTER,
    ];
    let mut rng = Xorshift(0x0001_5f17);
    for round in 0..60 {
        let mut text = String::new();
        let n = 1 + (rng.unit() * 6.0) as usize;
        for i in 0..n {
            // One object per cell of a 3 x 3 grid 4 apart: no overlaps.
            let (x, y) = ((i % 3) as f64 * 4.0 - 4.0, (i / 3) as f64 * 4.0 - 4.0);
            if rng.unit() < 0.5 {
                text += &format!(
                    "box {{ size {} {} {}  at {x} {y} 0 }}\n",
                    rng.range(0.3, 3.0),
                    rng.range(0.3, 3.0),
                    rng.range(0.2, 4.0)
                );
            } else {
                text += &format!(
                    "sphere {{ radius {}  detail auto  at {x} {y} {} }}\n",
                    rng.range(0.3, 1.5),
                    rng.range(0.0, 2.0)
                );
            }
        }
        let (az, el) = (rng.range(0.0, std::f64::consts::TAU), rng.range(0.15, 1.2));
        let d = rng.range(20.0, 45.0);
        let eye = v(
            d * el.cos() * az.cos(),
            d * el.cos() * az.sin(),
            d * el.sin(),
        );
        let light = v(
            rng.range(-3.0, 3.0),
            rng.range(-3.0, 3.0),
            rng.range(0.8, 5.0),
        );
        text += &format!(
            "camera {{ eye {} {} {}  fit }}\nlight {{ direction {} {} {} }}\n",
            eye.x, eye.y, eye.z, light.x, light.y, light.z
        );
        let scene = parse(&text);
        for frame in frames {
            let options = ResolveOptions { frame, tones: 20 };
            let m = resolve(&scene, &options).unwrap_or_else(|e| panic!("{text}\n{e}"));
            assert_eq!(m.camera.eye, eye);
            let view = View::new(&m.camera, frame);
            let l = m.light;
            let (mut lo, mut hi) = ((f64::INFINITY, f64::INFINITY), (0.0f64, 0.0f64));
            for p in m.polyhedra.iter().flat_map(|p| &p.vertices) {
                let shadow = v(p.x - l.x * p.z / l.z, p.y - l.y * p.z / l.z, 0.0);
                for q in [*p, shadow] {
                    let q = view.project(q).expect("in front of the eye");
                    lo = (lo.0.min(q.u), lo.1.min(q.v));
                    hi = (hi.0.max(q.u), hi.1.max(q.v));
                }
            }
            let (w, h, m_) = (frame.width, frame.height, fit::MARGIN);
            let tol = 1e-7;
            assert!(
                lo.0 >= m_ * w - tol * w
                    && hi.0 <= (1.0 - m_) * w + tol * w
                    && lo.1 >= m_ * h - tol * h
                    && hi.1 <= (1.0 - m_) * h + tol * h,
                "round {round}, {frame:?}: {lo:?} {hi:?}\n{text}"
            );
            let full = |a: f64, b: f64, size: f64| {
                (a - m_ * size).abs() < 1e-6 * size && ((1.0 - m_) * size - b).abs() < 1e-6 * size
            };
            assert!(
                full(lo.0, hi.0, w) || full(lo.1, hi.1, h),
                "round {round}, {frame:?}: no axis full: {lo:?} {hi:?}\n{text}"
            );
        }
    }
}

/// Issue 15: a fit that cannot be made is a `BadCamera` error at the
/// camera statement, never a panic.
#[test]
fn issue15_fit_failures_are_located_at_the_camera() {
    for (text, says) in [
        (
            "box \"west\" { size 2  at -4 0 0 }\nbox { size 2  at 4 0 0 }\ncamera { eye 0 0.3 1.2  fit }\n",
            "behind the eye",
        ),
        (
            // The eye in the box's long shadow.
            "box \"b\" { size 1 }\nlight { direction 1 0 0.01 }\ncamera { eye -10 0 0.5  fit }\n",
            "`fit` cannot frame the subject from this eye",
        ),
        (
            "box { size 10 }\nground off\ncamera { eye 5.001 0 1  fit }\n",
            "field of view of",
        ),
        ("ground off\n\ncamera { eye 1 1 1  fit }\n", "nothing to fit"),
        (
            "box { size 1 }\n\ncamera { eye 0 0 9  up 0 0 1  fit }\n",
            "up vector is parallel",
        ),
    ] {
        let (kind, line, column, shown) = located(text);
        assert_eq!((kind, line, column), (ErrorKind::BadCamera, 3, 1), "{shown}");
        assert!(shown.contains(says), "{shown}");
    }
}

/// Issue 15: `fit_camera` (`--fit`) keeps a camera's eye and up and drops
/// its look-at point and field of view; without a camera it puts the
/// default camera's eye there.
#[test]
fn issue15_fit_camera_keeps_the_eye() {
    let mut s = parse("box { size 1 }\ncamera { eye 5 -6 4  look_at 9 9 9  up 0 1 1  fov 12 }\n");
    fit_camera(&mut s).unwrap();
    let c = s.camera.clone().unwrap();
    assert_eq!(
        (c.eye, c.look_at, c.up, c.fit),
        (v(5.0, -6.0, 4.0), None, v(0.0, 1.0, 1.0), true)
    );
    let m = run(&s).unwrap();
    assert!(
        m.camera.fov_deg < 20.0 && m.camera.fov_deg > 5.0,
        "{:?}",
        m.camera
    );
    // (Without the ground: the default camera frames the objects, not
    // their shadows.)
    let mut s = parse("box { size 2  at 1 1 0 }\nground off\n");
    let plain = run(&s).unwrap().camera;
    fit_camera(&mut s).unwrap();
    let fitted = run(&s).unwrap().camera;
    assert_eq!(fitted.eye, plain.eye);
    assert!(fitted.fov_deg < plain.fov_deg);
}

/// The leaves of `scene`.
fn leaves_of(scene: &crate::scene::Scene) -> Vec<super::expand::Leaf<'_>> {
    super::expand::Expander::new(scene)
        .unwrap()
        .leaves()
        .unwrap()
}

/// `n` leaves' facets, 8 around and 4 bands each.
fn fixed_facets(n: usize) -> Vec<Facets> {
    vec![
        Facets {
            around: 8,
            bands: 4
        };
        n
    ]
}

/// The polyhedra built on several threads (each a run of the leaves) are
/// those one thread builds, in the same order, and the error is the one
/// the serial loop meets first, wherever it lies among the runs; from
/// `PARALLEL_BUILD_MIN_LEAVES` leaves `resolve` builds so.
#[test]
fn polyhedra_built_on_threads_are_the_serial_ones() {
    let n = 3 * super::PARALLEL_BUILD_MIN_LEAVES / 2;
    let build = |text: &str, threads: usize| {
        let scene = parse(text);
        let leaves = leaves_of(&scene);
        let facets = fixed_facets(leaves.len());
        let checks = super::Checks {
            ground: true,
            eye: Vec3::new(0.0, 0.0, -10.0),
        };
        super::build_polyhedra(&leaves, &facets, threads, checks).map(|(p, found)| {
            assert_eq!(found, super::Found::default(), "{threads} threads");
            p
        })
    };
    let text = format!("grid {{ count {n} 1  step 1.5 0 0  step 0 1.5 0  box {{ size 1 1 1 }} }}");
    let serial = build(&text, 1).unwrap();
    assert_eq!(serial.len(), n);
    for threads in [2, 3, 7] {
        assert!(
            build(&text, threads).unwrap() == serial,
            "{threads} threads"
        );
    }
    assert!(run(&parse(&text)).unwrap().polyhedra == serial, "resolve");
    // The first polyhedron below the ground and the first that holds the
    // eye, as the build notes them on any threads: in the last chunk, in
    // the second, or in the first.
    for first in [n - 5, n / 4, 100] {
        let text = format!(
            "grid {{ count {first} 1  step 1.5 0 0  step 0 1.5 0  box {{ size 1 1 1 }} }}\n\
             grid {{ count {} 1  step 1.5 0 0  step 0 1.5 0  box {{ size 1 1 1  at 0 3 -0.5 }} }}\n",
            n - first
        );
        let scene = parse(&text);
        let leaves = leaves_of(&scene);
        let facets = fixed_facets(leaves.len());
        let plain = super::build_polyhedra(
            &leaves,
            &facets,
            1,
            super::Checks {
                ground: false,
                eye: Vec3::new(0.0, 0.0, -10.0),
            },
        )
        .unwrap()
        .0;
        // The eye at the centre of the last box below the ground but one,
        // and again at the centre of box `first + 1`.
        let inside = |i: usize| (plain[i].min + plain[i].max) / 2.0;
        for (eye, held) in [(inside(n - 2), n - 2), (inside(first + 1), first + 1)] {
            let want = super::Found {
                below_ground: Some(first),
                eye_inside: Some(held),
            };
            for threads in [1, 2, 3, 7] {
                let checks = super::Checks { ground: true, eye };
                let (p, found) = super::build_polyhedra(&leaves, &facets, threads, checks).unwrap();
                assert!(p == plain, "{threads} threads");
                assert_eq!(found, want, "{threads} threads, first {first}");
            }
        }
    }
    // Copies past the coordinate limit from index `first` on: in the
    // last chunk, in the second, or in the first (and so in every later
    // one too).
    for first in [n - 5, n / 4, 100] {
        let step = super::MAX_COORDINATE / first as f64;
        let text =
            format!("grid {{ count {n} 1  step {step} 0 0  step 0 1.5 0  box {{ size 1 1 1 }} }}");
        let want = build(&text, 1).unwrap_err();
        assert_eq!(want.kind, ErrorKind::BadNumber, "{want}");
        assert!(
            want.object
                .as_deref()
                .unwrap_or_default()
                .ends_with(&format!("[{first},0]")),
            "{want}"
        );
        for threads in [2, 3] {
            let got = build(&text, threads).unwrap_err();
            assert_eq!(got.to_string(), want.to_string(), "{threads} threads");
        }
        let e = run(&parse(&text)).unwrap_err();
        assert_eq!(
            (e.object, e.message),
            (want.object, want.message),
            "resolve"
        );
    }
}

/// A grid copy's indices are written as `format!` writes them.
#[test]
fn grid_indices_are_written_in_decimal() {
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut values = vec![0, 1, 9, 10, 11, 99, 100, 101, 999_999, 1_000_000, u64::MAX];
    for _ in 0..1000 {
        let x = crate::xorshift(&mut x);
        values.push(x >> (x % 64));
    }
    for v in values {
        let mut s = String::from("box[");
        super::expand::push_decimal(&mut s, v);
        assert_eq!(s, format!("box[{v}"));
    }
}

/// A leaf's placement gives back the map the expansion made, bit for bit:
/// a translation kept as its vector (the leaf then 88 bytes or less on a
/// 64-bit machine), any other map whole, a linear part with a -0 entry
/// too (not exactly the identity's bits).
#[test]
fn placements_keep_the_map() {
    use super::expand::Placement;
    let mut x: u64 = 0x51_ace_0ff;
    let mut rnd = || (crate::xorshift(&mut x) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
    let bits = |t: &Affine| t.m.map(|row| row.map(f64::to_bits));
    for case in 0..300 {
        let v = Vec3::new(rnd() * 1e3, rnd(), -rnd() * 1e-3);
        let mut t = Affine::translate(v);
        match case % 3 {
            0 => {}
            1 => {
                for row in &mut t.m {
                    for e in row.iter_mut().take(3) {
                        *e = rnd();
                    }
                }
            }
            _ => t.m[1][2] = -0.0,
        }
        let p = Placement::of(t);
        assert_eq!(
            matches!(p, Placement::Move(_)),
            case % 3 == 0,
            "case {case}"
        );
        let back = match &p {
            Placement::Move(v) => Affine::translate(*v),
            Placement::Map(m) => **m,
        };
        assert_eq!(bits(&back), bits(&t), "case {case}");
    }
    // And through a scene: a grid's copies are moved only.
    let scene = parse("grid { count 3 2  step 1.5 0 0  step 0 1.5 0  box { size 1 1 1 } }\nbox { size 1 1 1  rotate 30 about z  at 9 9 0 }\n");
    let leaves = leaves_of(&scene);
    assert_eq!(leaves.len(), 7);
    assert!(leaves[..6]
        .iter()
        .all(|l| matches!(l.placement, Placement::Move(_))));
    assert!(matches!(leaves[6].placement, Placement::Map(_)));
    #[cfg(target_pointer_width = "64")]
    assert!(std::mem::size_of::<super::expand::Leaf>() <= 88);
}
