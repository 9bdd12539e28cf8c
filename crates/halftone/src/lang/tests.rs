//! Tests of the scene language: every construct (the parsed AST compared
//! field by field), every error (kind, line, column, message), includes in
//! temporary folders, and property tests (no panics; print and parse back).

use super::*;
use crate::geom::Point2;
use crate::geom::Vec3;
use crate::scene::{
    CameraSpec, Defaults, Definition, Detail, FaceName, FaceRef, FigureElement, FigureSpec,
    GroundSpec, LightSpec, Object, Shape, SpaceLine, Transform, DEFAULT_FOV_DEG, DEFAULT_GROUND_K,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

const FILE: &str = "t.scene";

fn parse(text: &str) -> Scene {
    parse_str(text, Path::new(FILE)).unwrap_or_else(|e| panic!("{e}"))
}

fn err(text: &str) -> Error {
    match parse_str(text, Path::new(FILE)) {
        Ok(s) => panic!("parsed, expected an error: {s:?}"),
        Err(e) => e,
    }
}

/// Checks an error's kind, line, column, message fragment and snippet.
#[track_caller]
fn check(text: &str, kind: ErrorKind, line: u32, column: u32, fragment: &str) -> Error {
    let e = err(text);
    assert_eq!(e.kind, kind, "{e}");
    let l = e
        .location
        .clone()
        .unwrap_or_else(|| panic!("no location: {e}"));
    assert_eq!((l.line, l.column), (line, column), "{e}");
    assert_eq!(l.file.as_path(), Path::new(FILE));
    assert!(
        e.message.contains(fragment),
        "message {:?} lacks {fragment:?}",
        e.message
    );
    let expected_line = text.split('\n').nth(line as usize - 1).unwrap_or("");
    assert_eq!(
        e.snippet.as_deref(),
        Some(expected_line.trim_end_matches('\r'))
    );
    e
}

/// `bad!(Kind line:column, "message fragment", "text")`: [`check`] in one
/// line per case.
macro_rules! bad {
    ($kind:ident $line:literal : $column:literal, $fragment:expr, $text:expr) => {
        check($text, ErrorKind::$kind, $line, $column, $fragment)
    };
}

fn loc(line: u32, column: u32) -> Location {
    Location {
        file: Arc::new(PathBuf::from(FILE)),
        line,
        column,
    }
}

fn v(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x, y, z)
}

fn one(text: &str) -> Object {
    let mut s = parse(text);
    assert_eq!(s.objects.len(), 1, "{s:?}");
    s.objects.remove(0)
}

fn shape(text: &str) -> Shape {
    one(text).shape
}

fn plain(shape: Shape, at: Location) -> Object {
    Object {
        name: None,
        shape,
        k: None,
        detail: None,
        transforms: vec![],
        figures: vec![],
        at,
    }
}

// ---- settings statements ----

#[test]
fn empty_and_comment_only_files_are_empty_scenes() {
    assert_eq!(parse(""), Scene::default());
    assert_eq!(parse("  \n# nothing here\n\t\r\n"), Scene::default());
    assert_eq!(parse("\u{feff}# with a byte order mark"), Scene::default());
}

#[test]
fn camera_with_all_fields() {
    let s = parse("# c\n  camera { eye 1 2 3  look_at 0 0 1  up 0 1 0  fov 30 }");
    assert_eq!(
        s.camera,
        Some(CameraSpec {
            eye: v(1.0, 2.0, 3.0),
            look_at: Some(v(0.0, 0.0, 1.0)),
            up: v(0.0, 1.0, 0.0),
            fov_deg: 30.0,
            fit: false,
            at: loc(2, 3),
        })
    );
}

#[test]
fn camera_defaults_and_any_order() {
    let c = parse("camera{look_at 0 0 0 eye 5 5 5}").camera.unwrap();
    assert_eq!(c.eye, v(5.0, 5.0, 5.0));
    assert_eq!(c.look_at, Some(Vec3::ZERO));
    assert_eq!(c.up, Vec3::Z);
    assert_eq!(c.fov_deg, DEFAULT_FOV_DEG);
    assert!(!c.fit);
}

#[test]
fn camera_fit() {
    let c = parse("camera { eye 5 -5 5  fit }").camera.unwrap();
    assert_eq!((c.eye, c.look_at, c.fit), (v(5.0, -5.0, 5.0), None, true));
    let c = parse("camera { fit eye 5 -5 5 look_at 0 0 1 up 0 1 0 }")
        .camera
        .unwrap();
    assert_eq!(
        (c.look_at, c.up, c.fit),
        (Some(v(0.0, 0.0, 1.0)), v(0.0, 1.0, 0.0), true)
    );
    for text in [
        "camera { eye 5 -5 5  fit }",
        "camera { eye 5 -5 5  look_at 0 0 1  fit }",
    ] {
        let s = parse(text);
        assert_eq!(parse(&to_text(&s)).camera, s.camera, "{}", to_text(&s));
        assert!(to_text(&s).contains(" fit }"), "{}", to_text(&s));
    }
    bad!(MissingField 1:1, "`camera` needs `eye`", "camera { fit }");
    bad!(Syntax 1:20, "`fov` cannot be set with `fit`", "camera { eye 1 1 1 fov 30 fit }");
    bad!(Syntax 1:24, "`fit` is already set at 1:20", "camera { eye 1 1 1 fit fit }");
}

#[test]
fn camera_errors() {
    bad!(MissingField 1:1, "`camera` needs `eye`", "camera { look_at 0 0 0 }");
    bad!(MissingField 2:2, "needs `look_at`", "\n camera { eye 1 1 1 }");
    bad!(BadNumber 1:38, "`fov`", "camera { eye 1 1 1 look_at 0 0 0 fov 180 }");
    bad!(BadNumber 1:38, "between 0 and 180", "camera { eye 1 1 1 look_at 0 0 0 fov 0 }");
    bad!(BadNumber 1:38, "found -3", "camera { eye 1 1 1 look_at 0 0 0 fov -3 }");
    bad!(Syntax 1:20, "`eye` is already set at 1:10", "camera { eye 1 1 1 eye 2 2 2 }");
    bad!(Syntax 1:20, "unknown camera field `lookat` (expected one of: eye, look_at, up, fov, fit); did you mean `look_at`?", "camera { eye 1 1 1 lookat 0 0 0 }");
    bad!(Syntax 1:18, "expected 3 numbers after `eye`, found `}`", "camera { eye 1 2 }");
    bad!(BadNumber 1:23, "`up`", "camera { eye 1 1 1 up 0 0 0 look_at 0 0 1 }");
    bad!(Syntax 1:8, "expected `{` after `camera`, found `eye`", "camera eye 1 1 1");
    bad!(Syntax 1:20, "expected a camera field or `}`, found `,`", "camera { eye 1 1 1 , }");
    bad!(Syntax 2:11, "missing `}` to close `camera` opened at 1:1", "camera {\n eye 1 1 1\n");
}

#[test]
fn light_block_and_shorthand() {
    let s = parse("light { direction -1 -2 3 }");
    assert_eq!(
        s.light,
        Some(LightSpec {
            direction: v(-1.0, -2.0, 3.0),
            at: loc(1, 1)
        })
    );
    let s = parse("  light 1 0 2");
    assert_eq!(s.light.unwrap().direction, v(1.0, 0.0, 2.0));
}

#[test]
fn light_errors() {
    bad!(BadLight 1:7, "cannot be zero", "light 0 0 0");
    bad!(BadLight 1:19, "cannot be zero", "light { direction 0 0 -0 }");
    bad!(MissingField 1:1, "`light` needs `direction`", "light { }");
    bad!(BadLight 1:7, "normalise", "light 1e-300 0 0");
    bad!(Syntax 1:9, "unknown light field `dir`", "light { dir 1 1 1 }");
    bad!(Syntax 1:7, "expected 3 numbers after `light`, found `up`", "light up");
}

#[test]
fn ground_forms() {
    let g = |text: &str| parse(text).ground.unwrap();
    let at = loc(1, 1);
    assert_eq!(
        g("ground on"),
        GroundSpec {
            on: true,
            k: DEFAULT_GROUND_K,
            at: at.clone()
        }
    );
    assert_eq!(
        g("ground off"),
        GroundSpec {
            on: false,
            k: DEFAULT_GROUND_K,
            at: at.clone()
        }
    );
    assert_eq!(
        g("ground { k 0.3 }"),
        GroundSpec {
            on: true,
            k: 0.3,
            at: at.clone()
        }
    );
    assert_eq!(
        g("ground { off }"),
        GroundSpec {
            on: false,
            k: DEFAULT_GROUND_K,
            at: at.clone()
        }
    );
    assert_eq!(
        g("ground { k 1 off }"),
        GroundSpec {
            on: false,
            k: 1.0,
            at: at.clone()
        }
    );
    assert_eq!(
        g("ground { }"),
        GroundSpec {
            on: true,
            k: DEFAULT_GROUND_K,
            at
        }
    );
    assert_eq!(parse("box { size 1 }").ground, None);
}

#[test]
fn ground_errors() {
    bad!(Syntax 1:8, "expected `on`, `off` or `{` after `ground`, found `maybe`", "ground maybe");
    bad!(BadNumber 1:12, "`k` must be in [0, 1], found 1.5", "ground { k 1.5 }");
    bad!(Syntax 1:13, "`on`/`off` is already set at 1:10", "ground { on off }");
    bad!(Syntax 1:16, "`k` is already set", "ground { k 0.1 k 0.2 }");
}

#[test]
fn defaults_are_read_and_merged() {
    let s = parse("default { k 0.5 detail 12 6 }");
    assert_eq!(
        s.defaults,
        Defaults {
            k: Some(0.5),
            detail: Some(Detail::Fixed {
                around: 12,
                bands: Some(6)
            })
        }
    );
    let s = parse("default { detail auto }\ndefault { k 0.25 }");
    assert_eq!(
        s.defaults,
        Defaults {
            k: Some(0.25),
            detail: Some(Detail::Auto)
        }
    );
    bad!(Syntax 2:11, "the default `k` is already set at t.scene:1:11", "default { k 0.5 }\ndefault { k 0.6 }");
    bad!(Syntax 1:11, "unknown default field `size`", "default { size 1 }");
}

#[test]
fn duplicate_settings_say_where_the_first_was() {
    let e = bad!(Syntax 3:1, "duplicate `camera`", "camera { eye 1 1 1 look_at 0 0 0 }\n\ncamera { eye 2 2 2 look_at 0 0 0 }");
    assert!(e.message.contains("first is at t.scene:1:1"), "{e}");
    bad!(Syntax 2:2, "duplicate `light`", "light 1 1 1\n light 1 1 2");
    bad!(Syntax 1:11, "duplicate `ground`", "ground on ground off");
}

#[test]
fn lines_in_space() {
    let s = parse("line 0 0 1  2 3 4\nline -1 -1 0 1 1 0");
    assert_eq!(
        s.lines,
        vec![
            SpaceLine {
                from: v(0.0, 0.0, 1.0),
                to: v(2.0, 3.0, 4.0),
                at: loc(1, 1)
            },
            SpaceLine {
                from: v(-1.0, -1.0, 0.0),
                to: v(1.0, 1.0, 0.0),
                at: loc(2, 1)
            },
        ]
    );
    bad!(Syntax 1:15, "expected 3 numbers after `line`, found end of file", "line 0 0 1 2 3");
}

// ---- figures on faces ----

fn pt(u: f64, w: f64) -> Point2 {
    Point2::new(u, w)
}

#[test]
fn figures_name_their_faces_and_draw_paths() {
    let text = "box { size 3 2 1.6\n  figure -y {\n    polyline { 0 0, 1 1 2 0 }\n    polygon { 0 0 1 0 1 1 }\n    rect 0.5 0.25 1 0.5\n  }\n  figure top { repeat { count 3 step 1 0  rect 0.1 0.1 0.5 0.5 } }\n}";
    let o = one(text);
    assert_eq!(o.figures.len(), 2);
    assert_eq!(
        o.figures[0],
        FigureSpec {
            face: FaceRef::Named(FaceName::MinusY),
            face_at: loc(2, 10),
            elements: vec![
                FigureElement::Path {
                    points: vec![pt(0.0, 0.0), pt(1.0, 1.0), pt(2.0, 0.0)],
                    closed: false,
                    at: loc(3, 5),
                },
                FigureElement::Path {
                    points: vec![pt(0.0, 0.0), pt(1.0, 0.0), pt(1.0, 1.0)],
                    closed: true,
                    at: loc(4, 5),
                },
                FigureElement::Path {
                    points: vec![pt(0.5, 0.25), pt(1.5, 0.25), pt(1.5, 0.75), pt(0.5, 0.75)],
                    closed: true,
                    at: loc(5, 5),
                },
            ],
            at: loc(2, 3),
        }
    );
    assert_eq!(
        o.figures[1].elements,
        vec![FigureElement::Repeat {
            counts: vec![3],
            steps: vec![pt(1.0, 0.0)],
            body: vec![FigureElement::Path {
                points: vec![pt(0.1, 0.1), pt(0.6, 0.1), pt(0.6, 0.6), pt(0.1, 0.6)],
                closed: true,
                at: loc(7, 43),
            }],
            at: loc(7, 16),
        }]
    );
    // Every way of naming a face.
    let faces = |text: &str| -> Vec<FaceRef> { one(text).figures.iter().map(|f| f.face).collect() };
    assert_eq!(
        faces("box { size 1 figure +x {} figure -x {} figure +y {} figure +z {} figure -z {} figure bottom {} figure facing 1 2 3 {} }"),
        vec![
            FaceRef::Named(FaceName::PlusX),
            FaceRef::Named(FaceName::MinusX),
            FaceRef::Named(FaceName::PlusY),
            FaceRef::Named(FaceName::Top),
            FaceRef::Named(FaceName::Bottom),
            FaceRef::Named(FaceName::Bottom),
            FaceRef::Facing(v(1.0, 2.0, 3.0)),
        ]
    );
    assert_eq!(
        faces("prism { sides 6 radius 1 height 2 figure side 5 {} figure top {} }"),
        vec![FaceRef::Side(5), FaceRef::Named(FaceName::Top)]
    );
    assert_eq!(
        faces("wedge { size 1 figure slope {} figure top {} }"),
        vec![
            FaceRef::Named(FaceName::Slope),
            FaceRef::Named(FaceName::Top)
        ]
    );
    assert_eq!(
        faces("polyhedron { vertices { 0 0 0, 1 0 0, 0 1 0, 0 0 1 } faces { 0 1 2; 0 1 3; 0 2 3; 1 2 3 } figure face 3 {} }"),
        vec![FaceRef::Index(3)]
    );
    assert_eq!(
        faces("cylinder { radius 1 height 1 figure top {} figure bottom {} }").len(),
        2
    );
    // A grid of two axes.
    let o = one("box { size 4 figure +x { grid { count 2 3 step 1 0 step 0 1 rect 0 0 .5 .5 } } }");
    let FigureElement::Repeat { counts, steps, .. } = &o.figures[0].elements[0] else {
        panic!("{o:?}")
    };
    assert_eq!(
        (counts.clone(), steps.clone()),
        (vec![2, 3], vec![pt(1.0, 0.0), pt(0.0, 1.0)])
    );
}

#[test]
fn figure_errors_are_located() {
    // Faces that the shape does not have.
    let e = bad!(BadFace 1:22, "a box has no face `slope`", "box { size 1  figure slope { } }");
    assert!(e.message.contains("+x, -x, +y, -y, top, bottom"), "{e}");
    bad!(BadFace 1:43, "sides 0 to 5, not 6", "prism { sides 6 radius 1 height 1  figure side 6 {} }");
    bad!(BadFace 1:30, "sides 0 to 5, not 6", "prism { figure top {} figure side 6 {} sides 6 radius 1 height 1 }");
    bad!(BadFace 1:45, "no `top` face", "pyramid { sides 4 radius 1 height 1  figure top {} }");
    bad!(BadFace 1:16, "no face `+x`", "wedge { figure +x {} size 1 }");
    bad!(BadFace 1:21, "faces 0 to 3, not 4", "polyhedron { figure face 4 {} vertices { 0 0 0, 1 0 0, 0 1 0, 0 0 1 } faces { 0 1 2; 0 1 3; 0 2 3; 1 2 3 } }");
    bad!(BadFace 1:21, "`face N` names a face of a `polyhedron`", "box { size 1 figure face 0 {} }");
    bad!(BadFace 1:34, "no `top` face", "cone { radius 1 height 1  figure top {} }");
    // Curved primitives: only the caps are the same face at every detail.
    let e = bad!(BadFace 1:38, "not the same face at every detail", "cylinder { radius 1 height 2  figure side 3 {} }");
    assert!(e.message.contains("`top` and `bottom`"), "{e}");
    bad!(BadFace 1:42, "depend on `detail`", "cone { radius 1 height 2 top 0.5  figure facing 1 0 0 {} }");
    bad!(BadFace 1:27, "all its facets depend on `detail`", "sphere { radius 1  figure top { rect 0 0 1 1 } }");
    // Not a face at all, or not an object with faces.
    let e = bad!(Syntax 1:21, "unknown face `front`", "box { size 1 figure front { } }");
    assert!(e.message.contains("`facing X Y Z`"), "{e}");
    bad!(Syntax 1:21, "did you mean `slope`", "box { size 1 figure slop { } }");
    bad!(Syntax 1:21, "expected a face after `figure`", "box { size 1 figure { } }");
    bad!(Syntax 1:9, "`figure` does not apply to group", "group { figure top {} box { size 1 } }");
    bad!(Syntax 1:29, "`figure` does not apply to repeat", "repeat { count 2 step 1 0 0 figure top {} box { size 1 } }");
    bad!(BadNumber 1:28, "the direction after `facing` is zero", "box { size 1 figure facing 0 0 0 {} }");
    // Elements.
    bad!(Syntax 1:27, "unknown figure element `line`", "box { size 1 figure top { line { 0 0 1 1 } } }");
    bad!(Syntax 1:27, "at least 2 points, found 1", "box { size 1 figure top { polyline { 0 0 } } }");
    bad!(Syntax 1:27, "at least 3 points, found 2", "box { size 1 figure top { polygon { 0 0 1 1 } } }");
    bad!(BadNumber 1:36, "width of a `rect` must be > 0", "box { size 1 figure top { rect 0 0 0 1 } }");
    bad!(Syntax 1:44, "expected 2 numbers (U V) for each point of `polyline`", "box { size 1 figure top { polyline { 0 0 1 } } }");
    bad!(MissingField 1:27, "needs `step`", "box { size 1 figure top { repeat { count 2 rect 0 0 1 1 } } }");
    bad!(MissingField 1:27, "needs `count`", "box { size 1 figure top { repeat { step 1 0 rect 0 0 1 1 } } }");
    bad!(MissingField 1:27, "at least one element", "box { size 1 figure top { repeat { count 2 step 1 0 } } }");
    bad!(Syntax 1:44, "has at most 1 number", "box { size 1 figure top { repeat { count 2 3 step 1 0 rect 0 0 1 1 } } }");
    bad!(Syntax 1:27, "one `step` per count", "box { size 1 figure top { grid { count 2 3 step 1 0 rect 0 0 1 1 } } }");
    bad!(TooLarge 1:42, "`count` 2000000 is too large", "box { size 1 figure top { repeat { count 2000000 step 1 0 rect 0 0 1 1 } } }");
    bad!(Syntax 1:39, "missing `}` to close `figure` opened at 1:14", "box { size 1 figure top { rect 0 0 1 1");
    let deep = format!(
        "box {{ size 1 figure top {{ {}rect 0 0 1 1 }} }}",
        "repeat { count 1 step 0 0 ".repeat(70)
    );
    assert_eq!(err(&deep).kind, ErrorKind::TooLarge);
    // A figure inside a named object names it.
    let e = bad!(BadFace 1:29, "no face", "box \"house\" { size 1 figure slope {} }");
    assert_eq!(e.object.as_deref(), Some("house"));
}

#[test]
fn figures_print_back() {
    let text = "box \"b\" { size 2  figure -y { rect 0.5 0 1 1.25  polyline { 0 0, 2 2 } } figure facing 0 -1 0.5 { grid { count 2 2 step 1 0 step 0 1  polygon { 0 0, .5 0, 0 .5 } } } }";
    let s = parse(text);
    let printed = to_text(&s);
    assert!(printed.contains("figure -y {"), "{printed}");
    assert!(printed.contains("figure facing 0 -1 0.5 {"), "{printed}");
    assert!(
        printed.contains("grid { count 2 2  step 1 0  step 0 1"),
        "{printed}"
    );
    assert_eq!(strip(parse(&printed)), strip(s));
}

// ---- primitives ----

#[test]
fn box_and_wedge() {
    let o = one("box \"crate\" { size 1 2 3 }");
    assert_eq!(
        o,
        Object {
            name: Some("crate".into()),
            shape: Shape::Box {
                size: v(1.0, 2.0, 3.0)
            },
            k: None,
            detail: None,
            transforms: vec![],
            figures: vec![],
            at: loc(1, 1),
        }
    );
    assert_eq!(
        shape("box{size 2}"),
        Shape::Box {
            size: v(2.0, 2.0, 2.0)
        }
    );
    assert_eq!(
        shape("wedge { size 3 1 .5 }"),
        Shape::Wedge {
            size: v(3.0, 1.0, 0.5)
        }
    );
}

#[test]
fn tetrahedron_and_octahedron() {
    assert_eq!(
        shape("tetrahedron { radius 1 }"),
        Shape::Tetrahedron {
            radius: 1.0,
            height: None
        }
    );
    assert_eq!(
        shape("tetrahedron { height 2 radius 1 }"),
        Shape::Tetrahedron {
            radius: 1.0,
            height: Some(2.0)
        }
    );
    assert_eq!(
        shape("octahedron { radius 2.5 }"),
        Shape::Octahedron { radius: 2.5 }
    );
}

#[test]
fn prism_pyramid_frustum() {
    assert_eq!(
        shape("prism { sides 6 radius 1 height 2 }"),
        Shape::Prism {
            sides: 6,
            radius: 1.0,
            height: 2.0
        }
    );
    assert_eq!(
        shape("pyramid { sides 4 radius 1.5 height 1 }"),
        Shape::Pyramid {
            sides: 4,
            radius: 1.5,
            height: 1.0
        }
    );
    assert_eq!(
        shape("frustum { sides 5 bottom 2 top 1 height 1 }"),
        Shape::Frustum {
            sides: 5,
            bottom: 2.0,
            top: 1.0,
            height: 1.0
        }
    );
    assert_eq!(
        shape("frustum { sides 3 bottom 2 top 0 height 1 }"),
        Shape::Frustum {
            sides: 3,
            bottom: 2.0,
            top: 0.0,
            height: 1.0
        }
    );
}

#[test]
fn curved_primitives() {
    let o = one("cylinder { radius 1 height 2 detail 16 }");
    assert_eq!(
        o.shape,
        Shape::Cylinder {
            radius: 1.0,
            height: 2.0
        }
    );
    assert_eq!(
        o.detail,
        Some(Detail::Fixed {
            around: 16,
            bands: None
        })
    );
    let o = one("cone { radius 1 height 2 detail auto }");
    assert_eq!(
        o.shape,
        Shape::Cone {
            radius: 1.0,
            height: 2.0,
            top: 0.0
        }
    );
    assert_eq!(o.detail, Some(Detail::Auto));
    assert_eq!(
        shape("cone { radius 2 height 1 top 1.5 }"),
        Shape::Cone {
            radius: 2.0,
            height: 1.0,
            top: 1.5
        }
    );
    let o = one("sphere { radius 3 detail 20 10 }");
    assert_eq!(o.shape, Shape::Sphere { radius: 3.0 });
    assert_eq!(
        o.detail,
        Some(Detail::Fixed {
            around: 20,
            bands: Some(10)
        })
    );
}

#[test]
fn polyhedron_and_hull() {
    let s = shape(
        "polyhedron {\n vertices { 0 0 0, 1 0 0, 0 1 0  0 0 1 }\n faces { 0 1 2; 0 1 3, 0 2 3 ; 1 2 3 }\n}",
    );
    assert_eq!(
        s,
        Shape::Polyhedron {
            vertices: vec![
                v(0.0, 0.0, 0.0),
                v(1.0, 0.0, 0.0),
                v(0.0, 1.0, 0.0),
                v(0.0, 0.0, 1.0)
            ],
            faces: vec![vec![0, 1, 2], vec![0, 1, 3], vec![0, 2, 3], vec![1, 2, 3]],
        }
    );
    // Faces before vertices, trailing separators.
    let s = shape("polyhedron { faces { 0 1 2 3, } vertices { 0 0 0, 1 0 0, 1 1 0, 0 1 0, } }");
    assert!(matches!(s, Shape::Polyhedron { ref faces, .. } if faces == &vec![vec![0, 1, 2, 3]]));
    assert_eq!(
        shape("hull { points { 0 0 0 1 0 0, 0 1 0, 0 0 1 } }"),
        Shape::Hull {
            points: vec![
                v(0.0, 0.0, 0.0),
                v(1.0, 0.0, 0.0),
                v(0.0, 1.0, 0.0),
                v(0.0, 0.0, 1.0)
            ]
        }
    );
    assert_eq!(shape("hull { points { } }"), Shape::Hull { points: vec![] });
}

#[test]
fn polyhedron_errors() {
    bad!(BadPolyhedron 1:55, "at least 3 vertex indices, found 2", "polyhedron { vertices { 0 0 0, 1 0 0, 0 1 0 } faces { 0 1; 0 1 2 } }");
    bad!(BadPolyhedron 1:62, "face 1 refers to vertex 3, but there are 3 vertices", "polyhedron { vertices { 0 0 0, 1 0 0, 0 1 0 } faces { 0 1 2, 0 1 3 } }");
    bad!(BadNumber 1:43, "`face index` needs an integer, found `1.5`", "polyhedron { vertices { 0 0 0 } faces { 0 1.5 2 } }");
    bad!(BadNumber 1:43, "found -1", "polyhedron { vertices { 0 0 0 } faces { 0 -1 2 } }");
    bad!(BadNumber 1:43, "at most 4294967295", "polyhedron { vertices { 0 0 0 } faces { 0 4294967296 2 } }");
    bad!(Syntax 1:43, "expected a vertex index, `,`, `;` or `}` in `faces`, found `x`", "polyhedron { vertices { 0 0 0 } faces { 0 x 2 } }");
    bad!(MissingField 1:1, "`polyhedron` needs `faces`", "polyhedron { vertices { 0 0 0 } }");
    bad!(MissingField 1:1, "`polyhedron` needs `vertices`", "polyhedron { faces { 0 1 2 } }");
    bad!(Syntax 1:35, "expected 3 numbers after `vertices`, found `}`", "polyhedron { vertices { 0 0 0 1 1 } }");
    bad!(Syntax 1:30, "missing `}` to close `vertices` opened at 1:23", "polyhedron { vertices { 0 0 0 ");
    bad!(Syntax 1:39, "missing `}` to close `faces` opened at 1:32", "polyhedron { vertices {} faces { 0 1 2");
    bad!(Syntax 1:24, "expected 3 numbers after `points`, found `,`", "hull { points { 0 0 0 ,, 1 1 1 } }");
    bad!(MissingField 1:1, "`hull` needs `points`", "hull { }");
}

// ---- common properties ----

#[test]
fn transforms_in_the_order_written() {
    let o = one(
        "box { size 1 translate 1 2 3 rotate 90 about z at 0 0 1 rotate -30 about x through 1 1 1 \
         rotate 45 about 1 1 0 rotate 10 about y scale 2 scale 1 2 3 k 0.25 }",
    );
    assert_eq!(o.k, Some(0.25));
    assert_eq!(
        o.transforms,
        vec![
            Transform::Translate(v(1.0, 2.0, 3.0)),
            Transform::Rotate {
                degrees: 90.0,
                axis: Vec3::Z,
                through: Vec3::ZERO
            },
            Transform::Translate(v(0.0, 0.0, 1.0)),
            Transform::Rotate {
                degrees: -30.0,
                axis: Vec3::X,
                through: v(1.0, 1.0, 1.0)
            },
            Transform::Rotate {
                degrees: 45.0,
                axis: v(1.0, 1.0, 0.0),
                through: Vec3::ZERO
            },
            Transform::Rotate {
                degrees: 10.0,
                axis: Vec3::Y,
                through: Vec3::ZERO
            },
            Transform::Scale(v(2.0, 2.0, 2.0)),
            Transform::Scale(v(1.0, 2.0, 3.0)),
        ]
    );
}

#[test]
fn property_errors() {
    bad!(Syntax 1:14, "`radius` does not apply to box", "box { size 1 radius 2 }");
    bad!(Syntax 1:14, "`detail` does not apply to box", "box { size 1 detail 8 }");
    bad!(Syntax 1:19, "`sides` does not apply to sphere", "sphere { radius 1 sides 8 }");
    bad!(Syntax 1:14, "`size` is already set at 1:7", "box { size 1 size 2 }");
    bad!(MissingField 1:1, "`box` needs `size`", "box { }");
    bad!(MissingField 3:3, "`wedge` needs `size`", "\n\n  wedge { at 1 1 1 }");
    bad!(BadNumber 1:14, "`size` must be > 0, found 0", "box { size 1 0 1 }");
    bad!(BadNumber 1:12, "`size` must be > 0", "box { size -1 }");
    bad!(BadNumber 1:16, "`k` must be in [0, 1], found 1.01", "box { size 1 k 1.01 }");
    bad!(BadNumber 1:16, "`k` must be in [0, 1]", "box { size 1 k -0.1 }");
    bad!(BadNumber 1:20, "`scale` must be > 0", "box { size 1 scale 0 }");
    bad!(BadNumber 1:24, "`scale` must be > 0", "box { size 1 scale 1 1 -1 }");
    bad!(BadNumber 1:30, "rotation axis is zero", "box { size 1 rotate 30 about 0 0 0 }");
    bad!(Syntax 1:24, "expected `about` after `rotate 30`, found `around`", "box { size 1 rotate 30 around z }");
    bad!(Syntax 1:30, "expected an axis (`x`, `y`, `z` or 3 numbers) after `about`, found `w`", "box { size 1 rotate 30 about w }");
    bad!(Syntax 1:21, "expected an angle in degrees after `rotate`, found `about`", "box { size 1 rotate about z }");
    bad!(Syntax 1:21, "expected 3 numbers after `at`, found `}`", "box { size 1 at 1 2 }");
    bad!(Syntax 1:17, "expected a number after `radius`, found `}`", "sphere { radius }");
    bad!(BadNumber 1:17, "`radius` must be > 0, found 0", "sphere { radius 0 }");
    bad!(MissingField 1:1, "`cylinder` needs `height`", "cylinder { radius 1 }");
    bad!(BadNumber 1:30, "less than its radius 1, found 1", "cone { radius 1 height 1 top 1 }");
    bad!(BadNumber 1:30, "`top` must be >= 0", "cone { radius 1 height 1 top -1 }");
    bad!(BadNumber 1:26, "`bottom` must be > 0", "frustum { sides 4 bottom 0 top 1 height 1 }");
    bad!(MissingField 1:1, "`frustum` needs `top`", "frustum { sides 4 bottom 1 height 1 }");
    bad!(MissingField 1:1, "`prism` needs `sides`", "prism { radius 1 height 1 }");
    bad!(Syntax 1:7, "unknown property `siz` in box (expected one of: size, k, translate, at, rotate, scale, figure); did you mean `size`?", "box { siz 1 }");
    bad!(Syntax 1:13, "expected a property of `box`, another number after `size` or `}`, found `,`", "box { size 1, }");
    bad!(Syntax 1:14, "`sphere` cannot be nested inside box", "box { size 1 sphere { radius 1 } }");
    bad!(Syntax 1:5, "expected `{` after `box`, found `size`", "box size 1");
    bad!(Syntax 1:5, "name cannot be empty", "box \"\" { size 1 }");
    bad!(Syntax 1:5, "unterminated string", "box \"a\nb\" { size 1 }");
    bad!(Syntax 1:7, "unknown escape `\\t`", "box \"a\\tb\" { size 1 }");
}

#[test]
fn a_short_vector_hints_at_the_missing_numbers() {
    bad!(Syntax 1:14, "unknown property `x` in box (expected one of: size, k, translate, at, rotate, scale, figure, or another number after `size`)", "box { size 1 x 1 }");
    bad!(Syntax 1:27, "or another number after `scale`)", "box { size 1 2 3  scale 2 y 1 }");
    bad!(Syntax 1:28, "or another number after `detail`)", "sphere { radius 1 detail 8 m }");
    bad!(Syntax 1:18, "or another number after `count`)", "grid { count 2 2 setp 1 0 0 }");
    let e = bad!(Syntax 1:19, "unknown property `x` in box (expected one of: size, k, translate, at, rotate, scale, figure)", "box { size 1 2 3  x 1 }");
    assert!(!e.message.contains("number"), "{e}");
    let e = bad!(Syntax 1:18, "unknown property `y` in repeat", "repeat { count 2 y 1 }");
    assert!(!e.message.contains("number"), "{e}");
}

#[test]
fn errors_inside_named_objects_name_them() {
    let e = bad!(TooLarge 1:23, "`count` 1000000000 is too large", "repeat \"many\" { count 1000000000 step 1 0 0 box { size 0.5 } }");
    assert_eq!(e.object.as_deref(), Some("many"));
    assert!(
        e.to_string()
            .starts_with("t.scene:1:23: error[TooLarge]: object 'many': `count`"),
        "{e}"
    );
    let e = bad!(BadNumber 1:28, "`size` must be > 0", "group \"g\" { box \"b\" { size 0 } }");
    assert_eq!(e.object.as_deref(), Some("b"));
    let e = bad!(BadNumber 1:24, "`size` must be > 0", "group \"g\" { box { size 0 } }");
    assert_eq!(e.object.as_deref(), Some("g"));
    let e = bad!(MissingField 1:1, "`box` needs `size`", "box \"b\" { k 0.5 }");
    assert_eq!(e.object.as_deref(), Some("b"));
    let e = bad!(BadNumber 1:12, "`size` must be > 0", "box { size 0 }");
    assert_eq!(e.object, None);
}

#[test]
fn missing_brace_points_at_the_end_and_names_the_opening() {
    let text = "# scene\n\nbox {\n  size 1\n\n";
    let e = bad!(Syntax 4:9, "missing `}` to close `box` opened at 3:1", text);
    assert_eq!(
        e.to_string(),
        "t.scene:4:9: error[Syntax]: missing `}` to close `box` opened at 3:1\n    |   size 1\n    |         ^"
    );
}

#[test]
fn integers_where_integers_are_required() {
    bad!(BadNumber 1:15, "`sides` needs an integer, found `3.5`", "prism { sides 3.5 radius 1 height 1 }");
    bad!(BadNumber 1:15, "needs an integer", "prism { sides 6e0 radius 1 height 1 }");
    bad!(BadNumber 1:15, "`sides` must be at least 3, found 2", "prism { sides 2 radius 1 height 1 }");
    bad!(BadNumber 1:15, "at least 3, found -4", "prism { sides -4 radius 1 height 1 }");
    bad!(TooLarge 1:15, "`sides` 100001 is too large (at most 100000)", "prism { sides 100001 radius 1 height 1 }");
    bad!(TooLarge 1:15, "at most 100000", "prism { sides 99999999999999999999999 radius 1 height 1 }");
    assert_eq!(
        shape("prism { sides +100000 radius 1 height 1 }"),
        Shape::Prism {
            sides: 100_000,
            radius: 1.0,
            height: 1.0
        }
    );
    bad!(BadNumber 1:26, "`detail` must be at least 3", "sphere { radius 1 detail 2 }");
    bad!(BadNumber 1:28, "`detail` must be at least 2", "sphere { radius 1 detail 8 1 }");
    bad!(BadNumber 1:26, "needs an integer", "sphere { radius 1 detail 8.5 }");
    bad!(TooLarge 1:26, "at most 100000", "sphere { radius 1 detail 200000 }");
    bad!(TooLarge 1:28, "at most 100000", "sphere { radius 1 detail 8 200000 }");
    bad!(Syntax 1:26, "expected `auto` or a number of facets after `detail`, found `high`", "sphere { radius 1 detail high }");
}

#[test]
fn bad_numbers() {
    bad!(BadNumber 1:17, "bad number `1e999`: not finite", "sphere { radius 1e999 }");
    bad!(BadNumber 1:17, "bad number `nan`: not finite", "sphere { radius nan }");
    bad!(BadNumber 1:17, "bad number `inf`: not finite", "sphere { radius inf }");
    bad!(BadNumber 1:17, "bad number `-Infinity`: not finite", "sphere { radius -Infinity }");
    bad!(BadNumber 1:17, "bad number `1.2.3`", "sphere { radius 1.2.3 }");
    bad!(BadNumber 1:17, "bad number `2x`", "sphere { radius 2x }");
    bad!(BadNumber 1:17, "bad number `1e`", "sphere { radius 1e }");
    bad!(BadNumber 1:21, "not finite", "box { size 1 at 0 0 NaN }");
    bad!(BadNumber 1:15, "needs an integer", "prism { sides 1e999 radius 1 height 1 }");
    assert_eq!(
        shape("sphere { radius 3e-2 }"),
        Shape::Sphere { radius: 0.03 }
    );
    assert_eq!(shape("sphere { radius .5 }"), Shape::Sphere { radius: 0.5 });
    assert_eq!(
        shape("sphere { radius 1e308 }"),
        Shape::Sphere { radius: 1e308 }
    );
}

// ---- statements and keywords ----

#[test]
fn unknown_keywords_list_what_was_expected() {
    let e = bad!(Syntax 2:3, "unknown keyword `boks` (expected one of: include, camera, light, ground, default, define, line, box, wedge, ", "\n  boks { size 1 }");
    assert!(e.message.ends_with("did you mean `box`?"), "{e}");
    let e = bad!(Syntax 1:1, "unknown keyword `xyzzy`", "xyzzy");
    assert!(!e.message.contains("did you mean"), "{e}");
    bad!(Syntax 1:1, "expected a statement (a keyword such as `box` or `camera`), found `}`", "}");
    bad!(Syntax 1:16, "found `}`", "box { size 1 } }");
    bad!(Syntax 1:1, "found character \\u{7}", "\u{7}");
    bad!(Syntax 1:1, "found `3`", "3 box");
}

#[test]
fn columns_count_characters() {
    bad!(Syntax 2:18, "`radius` does not apply", "# é ü\nbox \"é\" { size 1 radius 1 }");
    bad!(BadNumber 2:12, "must be > 0", "box { size 1 }\r\nbox { size 0 }\r\n");
}

// ---- generators ----

#[test]
fn group_with_children_and_properties() {
    let o = one("group \"g\" {\n  box { size 1 }\n  at 1 0 0\n  sphere \"s\" { radius 1 }\n  detail 8 k 0.5\n}");
    assert_eq!(o.name.as_deref(), Some("g"));
    assert_eq!(o.k, Some(0.5));
    assert_eq!(
        o.detail,
        Some(Detail::Fixed {
            around: 8,
            bands: None
        })
    );
    assert_eq!(o.transforms, vec![Transform::Translate(v(1.0, 0.0, 0.0))]);
    let Shape::Group { children } = o.shape else {
        panic!("not a group")
    };
    assert_eq!(
        children,
        vec![
            plain(
                Shape::Box {
                    size: v(1.0, 1.0, 1.0)
                },
                loc(2, 3)
            ),
            Object {
                name: Some("s".into()),
                ..plain(Shape::Sphere { radius: 1.0 }, loc(4, 3))
            },
        ]
    );
    bad!(MissingField 1:1, "`group` needs at least one object inside", "group { at 1 1 1 }");
    bad!(Syntax 1:23, "missing `}` to close `group` opened at 1:1", "group { box { size 1 }");
}

#[test]
fn repeat_with_one_body_and_with_several() {
    let o = one("repeat \"row\" { count 5 step 3 0 0 box { size 1 } at 0 1 0 }");
    assert_eq!(o.transforms, vec![Transform::Translate(v(0.0, 1.0, 0.0))]);
    assert_eq!(
        o.shape,
        Shape::Repeat {
            count: 5,
            step: v(3.0, 0.0, 0.0),
            body: Box::new(plain(
                Shape::Box {
                    size: v(1.0, 1.0, 1.0)
                },
                loc(1, 35)
            )),
        }
    );
    let o = one("repeat { count 2 step 0 0 2\n box { size 1 }\n sphere { radius 0.5 at 0 0 1 } }");
    let Shape::Repeat { body, .. } = o.shape else {
        panic!("not a repeat")
    };
    assert_eq!(body.name, None);
    assert_eq!(body.at, loc(1, 1));
    let Shape::Group { children } = body.shape else {
        panic!("body is not a group")
    };
    assert_eq!(children.len(), 2);
    assert_eq!(children[1].at, loc(3, 2));
}

#[test]
fn repeat_errors() {
    bad!(MissingField 1:1, "`repeat` needs `count`", "repeat { step 1 0 0 box { size 1 } }");
    bad!(MissingField 1:1, "`repeat` needs `step`", "repeat { count 2 box { size 1 } }");
    bad!(MissingField 1:1, "needs at least one object", "repeat { count 2 step 1 0 0 }");
    bad!(BadNumber 1:16, "`count` must be at least 1", "repeat { count 0 step 1 0 0 box { size 1 } }");
    bad!(TooLarge 1:16, "`count` 1000001 is too large (at most 1000000)", "repeat { count 1000001 step 1 0 0 box { size 1 } }");
    bad!(BadNumber 1:16, "needs an integer", "repeat { count 2.5 step 1 0 0 box { size 1 } }");
    bad!(Syntax 1:18, "found `3`", "repeat { count 2 3 step 1 0 0 box { size 1 } }");
    bad!(Syntax 1:29, "`step` is already set", "repeat { count 2 step 1 0 0 step 1 0 0 box { size 1 } }");
    assert!(matches!(
        shape("repeat { count 1000000 step 1 0 0 box { size 1 } }"),
        Shape::Repeat {
            count: 1_000_000,
            ..
        }
    ));
}

#[test]
fn grid_counts_and_steps() {
    let o = one("grid { count 3 4 step 2 0 0 step 0 3 0 box { size 1 } }");
    assert_eq!(
        o.shape,
        Shape::Grid {
            counts: vec![3, 4],
            steps: vec![v(2.0, 0.0, 0.0), v(0.0, 3.0, 0.0)],
            body: Box::new(plain(
                Shape::Box {
                    size: v(1.0, 1.0, 1.0)
                },
                loc(1, 40)
            )),
        }
    );
    let o = one(
        "grid { count 2 2 2 step 1 0 0 step 0 1 0 step 0 0 1 detail auto sphere { radius 0.2 } }",
    );
    assert!(matches!(o.shape, Shape::Grid { ref counts, .. } if counts == &vec![2, 2, 2]));
    assert_eq!(o.detail, Some(Detail::Auto));
    assert!(matches!(
        shape("grid { count 4 step 1 0 0 box { size 0.5 } }"),
        Shape::Grid { .. }
    ));
}

#[test]
fn grid_errors() {
    bad!(Syntax 1:1, "one `step` per count: it has 2 counts but 1 step", "grid { count 3 4 step 2 0 0 box { size 1 } }");
    bad!(Syntax 1:1, "it has 1 count but 2 steps", "grid { count 3 step 2 0 0 step 0 1 0 box { size 1 } }");
    bad!(Syntax 1:20, "at most 3 numbers", "grid { count 1 2 3 4 step 1 0 0 }");
    bad!(TooLarge 1:16, "at most 1000000", "grid { count 2 2000000 step 1 0 0 step 0 1 0 box { size 1 } }");
    bad!(Syntax 1:54, "at most 3 `step`s", "grid { count 2 step 1 0 0 step 1 0 0 step 1 0 0 step 1 0 0 }");
    bad!(MissingField 1:1, "`grid` needs `count`", "grid { step 1 0 0 box { size 1 } }");
    bad!(MissingField 1:1, "needs at least one object", "grid { count 2 2 step 1 0 0 step 0 1 0 }");
}

#[test]
fn define_and_use() {
    let s = parse("define post cylinder { radius 0.1 height 1 detail 8 }\nuse post \"p1\" { at 1 0 0 k 0.3 detail 6 }\nuse post\n");
    assert_eq!(
        s.definitions,
        vec![Definition {
            name: "post".into(),
            body: Object {
                detail: Some(Detail::Fixed {
                    around: 8,
                    bands: None
                }),
                ..plain(
                    Shape::Cylinder {
                        radius: 0.1,
                        height: 1.0
                    },
                    loc(1, 13)
                )
            },
            at: loc(1, 1),
        }]
    );
    assert_eq!(
        s.objects,
        vec![
            Object {
                name: Some("p1".into()),
                shape: Shape::Use {
                    name: "post".into()
                },
                k: Some(0.3),
                detail: Some(Detail::Fixed {
                    around: 6,
                    bands: None
                }),
                transforms: vec![Transform::Translate(v(1.0, 0.0, 0.0))],
                figures: vec![],
                at: loc(2, 1),
            },
            plain(
                Shape::Use {
                    name: "post".into()
                },
                loc(3, 1)
            ),
        ]
    );
    // use inside a group, with and without a body.
    let o = one("group { use a use b { at 0 0 1 } }");
    let Shape::Group { children } = o.shape else {
        panic!()
    };
    assert_eq!(children[0].shape, Shape::Use { name: "a".into() });
    assert_eq!(
        children[1].transforms,
        vec![Transform::Translate(v(0.0, 0.0, 1.0))]
    );
}

#[test]
fn define_and_use_errors() {
    bad!(Syntax 2:2, "`a` is already defined at t.scene:1:1", "define a box { size 1 }\n define a sphere { radius 1 }");
    bad!(Syntax 1:8, "expected a name after `define`, found string \"a\"", "define \"a\" box { size 1 }");
    bad!(Syntax 1:10, "expected an object after `define a`, found `camera`", "define a camera { }");
    bad!(Syntax 1:5, "expected the name of a definition after `use`, found `{`", "use { at 1 1 1 }");
    bad!(Syntax 1:9, "`radius` does not apply to use", "use a { radius 1 }");
}

#[test]
fn nesting_is_limited() {
    let deep = |n: usize| "group { ".repeat(n) + "box { size 1 }" + &" }".repeat(n);
    // MAX_NESTING levels of objects in all: 63 groups and a box.
    assert_eq!(parse(&deep(MAX_NESTING - 1)).objects.len(), 1);
    let e = err(&deep(MAX_NESTING));
    assert_eq!(e.kind, ErrorKind::TooLarge, "{e}");
    assert_eq!(e.location.unwrap().column as usize, MAX_NESTING * 8 + 1);
    // Far deeper than the limit still returns an error (no stack overflow).
    assert_eq!(err(&deep(100_000)).kind, ErrorKind::TooLarge);
    let braces = "{".repeat(100_000);
    assert_eq!(err(&format!("box {braces}")).kind, ErrorKind::Syntax);
}

#[test]
fn list_sizes_are_bounded() {
    let mut text = String::from("hull { points {");
    for _ in 0..=MAX_LIST {
        text.push_str(" 0 0 0");
    }
    text.push_str(" } }");
    let e = err(&text);
    assert_eq!(e.kind, ErrorKind::TooLarge, "{}", e.message);
    assert!(e.message.contains("more than 1000000 entries in `points`"));
}

// ---- includes ----

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    if let Some(parent) = p.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn includes_are_spliced_in_place_relative_to_the_including_file() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "parts/legs.inc",
        "box \"leg\" { size 1 }\ninclude \"more/feet.inc\"\n",
    );
    write(
        dir.path(),
        "parts/more/feet.inc",
        "\n  sphere \"foot\" { radius 1 }",
    );
    let main = write(
        dir.path(),
        "main.scene",
        "box \"first\" { size 1 }\ninclude \"parts/legs.inc\"\nbox \"last\" { size 1 }\n",
    );
    let s = parse_file(&main).unwrap();
    let names: Vec<_> = s.objects.iter().map(|o| o.name.clone().unwrap()).collect();
    assert_eq!(names, ["first", "leg", "foot", "last"]);
    let foot = &s.objects[2].at;
    assert_eq!(
        foot.file.as_path(),
        dir.path().join("parts").join("more/feet.inc")
    );
    assert_eq!((foot.line, foot.column), (2, 3));
    assert_eq!(s.objects[0].at.file.as_path(), main);
}

#[test]
fn the_same_file_may_be_included_twice_when_not_in_a_cycle() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "a.inc", "box { size 1 }");
    let main = write(dir.path(), "m.scene", "include \"a.inc\" include \"a.inc\"");
    assert_eq!(parse_file(&main).unwrap().objects.len(), 2);
}

#[test]
fn kept_and_parsed_again_statements_make_the_same_scene() {
    // The first pass keeps a small file's statements for the second; a
    // text over the limit is parsed again. The same statements either
    // way: a small include and a large one of the same objects (padded
    // with a comment), each included twice.
    let dir = tempfile::tempdir().unwrap();
    let body: String = (0..40)
        .map(|i| format!("box \"b{i}\" {{ size 1 {} 2  at {i} 0 0 }}\n", 1 + i % 3))
        .collect();
    let pad = format!("# {}\n", "x".repeat(super::KEEP_STATEMENTS));
    write(dir.path(), "small.inc", &body);
    write(dir.path(), "large.inc", &format!("{pad}{body}"));
    let scene = |inc: &str| {
        let main = write(
            dir.path(),
            &format!("{inc}.scene"),
            &format!(
                "camera {{ eye 5 -9 4  fit }}\ninclude \"{inc}.inc\"\ninclude \"{inc}.inc\"\n"
            ),
        );
        parse_file(&main).unwrap()
    };
    let (small, large) = (scene("small"), scene("large"));
    assert_eq!(small.objects.len(), 80);
    // Files that fit alone but not all together: the first ones kept,
    // the rest parsed again; the objects in the order of the includes.
    let quarter = format!("# {}\n", "x".repeat(super::KEEP_STATEMENTS / 3));
    for part in 0..4 {
        let text: String = (0..5)
            .map(|i| format!("box \"p{part}-{i}\" {{ size 1 }}\n"))
            .collect();
        write(
            dir.path(),
            &format!("part{part}.inc"),
            &format!("{quarter}{text}"),
        );
    }
    let main = write(
        dir.path(),
        "parts.scene",
        "camera { eye 5 -9 4  fit }\ninclude \"part0.inc\" include \"part1.inc\"\ninclude \"part2.inc\" include \"part3.inc\" include \"part1.inc\"\n",
    );
    let names: Vec<String> = parse_file(&main)
        .unwrap()
        .objects
        .iter()
        .map(|o| o.name.clone().unwrap())
        .collect();
    let want: Vec<String> = [0, 1, 2, 3, 1]
        .iter()
        .flat_map(|part| (0..5).map(move |i| format!("p{part}-{i}")))
        .collect();
    assert_eq!(names, want);
    assert_eq!(small.camera.map(|c| c.eye), large.camera.map(|c| c.eye));
    for (a, b) in small.objects.iter().zip(&large.objects) {
        assert_eq!((&a.name, &a.shape), (&b.name, &b.shape));
        // The large file's objects are one line further down.
        assert_eq!((a.at.line + 1, a.at.column), (b.at.line, b.at.column));
    }
}

#[test]
fn include_cycles_name_the_chain() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "a.scene", "box { size 1 }\ninclude \"b.scene\"");
    write(dir.path(), "b.scene", "\n\n   include \"a.scene\"");
    let e = parse_file(&dir.path().join("a.scene")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::IncludeCycle, "{e}");
    let l = e.location.clone().unwrap();
    assert_eq!((l.line, l.column), (3, 4));
    assert_eq!(l.file.as_path(), dir.path().join("b.scene"));
    assert_eq!(e.snippet.as_deref(), Some("   include \"a.scene\""));
    let a = dir.path().join("a.scene").display().to_string();
    let b = dir.path().join("b.scene").display().to_string();
    assert_eq!(e.message, format!("include cycle: {a} -> {b} -> {a}"));

    write(dir.path(), "self.scene", "include \"./self.scene\"");
    let e = parse_file(&dir.path().join("self.scene")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::IncludeCycle, "{e}");
}

#[test]
fn missing_includes_are_io_errors_at_the_include() {
    let dir = tempfile::tempdir().unwrap();
    let main = write(
        dir.path(),
        "m.scene",
        "box { size 1 }\n  include \"nope.inc\"\n",
    );
    let e = parse_file(&main).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io, "{e}");
    let l = e.location.clone().unwrap();
    assert_eq!((l.line, l.column, l.file.as_path()), (2, 3, main.as_path()));
    assert!(e.message.contains("nope.inc"), "{e}");
    bad!(Syntax 1:9, "file name of an `include` is empty", "include \"\"");
    bad!(Syntax 1:9, "expected a file name in quotes after `include`, found `nope`", "include nope");
}

#[test]
fn include_depth_is_limited() {
    let dir = tempfile::tempdir().unwrap();
    for n in 0..=MAX_INCLUDE_DEPTH + 1 {
        write(
            dir.path(),
            &format!("f{n}.scene"),
            &format!("include \"f{}.scene\"", n + 1),
        );
    }
    // f(MAX+1) is the deepest allowed when it includes nothing.
    write(
        dir.path(),
        &format!("f{}.scene", MAX_INCLUDE_DEPTH),
        "box { size 1 }",
    );
    assert_eq!(
        parse_file(&dir.path().join("f0.scene"))
            .unwrap()
            .objects
            .len(),
        1
    );
    write(
        dir.path(),
        &format!("f{}.scene", MAX_INCLUDE_DEPTH),
        "include \"last.scene\"",
    );
    write(dir.path(), "last.scene", "box { size 1 }");
    let e = parse_file(&dir.path().join("f0.scene")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge, "{e}");
    assert!(e.message.contains("more than 32 deep"), "{e}");
}

#[test]
fn duplicates_across_includes_name_the_other_file() {
    let dir = tempfile::tempdir().unwrap();
    let inc = write(dir.path(), "light.inc", "light 1 1 1");
    let main = write(
        dir.path(),
        "m.scene",
        "include \"light.inc\"\nlight 0 0 1\n",
    );
    let e = parse_file(&main).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Syntax);
    assert_eq!(e.location.as_ref().unwrap().line, 2);
    assert!(
        e.message
            .contains(&format!("first is at {}:1:1", inc.display())),
        "{e}"
    );
}

#[test]
fn errors_inside_includes_point_into_the_included_file() {
    let dir = tempfile::tempdir().unwrap();
    let inc = write(dir.path(), "bad.inc", "box { size 1 }\nbox { size 0 }\n");
    let main = write(dir.path(), "m.scene", "include \"bad.inc\"");
    let e = parse_file(&main).unwrap_err();
    let l = e.location.clone().unwrap();
    assert_eq!((l.file.as_path(), l.line, l.column), (inc.as_path(), 2, 12));
    assert_eq!(e.snippet.as_deref(), Some("box { size 0 }"));
}

#[test]
fn files_that_are_not_utf8_or_missing() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("latin1.scene");
    std::fs::write(&p, b"box { size 1 }\nbox \"caf\xe9\" { size 1 }").unwrap();
    let e = parse_file(&p).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Syntax);
    let l = e.location.clone().unwrap();
    assert_eq!((l.line, l.column), (2, 9));
    assert!(e.message.contains("not valid UTF-8 (byte 0xe9"), "{e}");
    let e = parse_file(&dir.path().join("absent.scene")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io);
    std::fs::write(dir.path().join("empty.scene"), b"").unwrap();
    assert_eq!(
        parse_file(&dir.path().join("empty.scene")).unwrap(),
        Scene::default()
    );
}

#[test]
fn includes_of_pseudo_files_resolve_against_the_current_folder() {
    assert_eq!(include_base(Path::new("<default>")), PathBuf::new());
    assert_eq!(include_base(Path::new("<string>")), PathBuf::new());
    assert_eq!(include_base(Path::new("a.scene")), PathBuf::new());
    assert_eq!(include_base(Path::new("dir/a.scene")), PathBuf::from("dir"));
    let e = parse_str(
        "include \"/nonexistent-umbra-dir/x.inc\"",
        Path::new("<string>"),
    )
    .unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io);
    assert_eq!(e.location.unwrap().file.as_path(), Path::new("<string>"));
}

// ---- the fixtures and the printer ----

#[test]
fn the_fixtures_parse() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let mut n = 0;
    for sub in ["", "lang", "paper", "scale"] {
        let Ok(entries) = std::fs::read_dir(root.join(sub)) else {
            continue;
        };
        for e in entries {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "scene") {
                let s = parse_file(&p).unwrap_or_else(|e| panic!("{e}"));
                let again = parse_str(&to_text(&s), Path::new("<string>")).unwrap();
                assert_eq!(strip(again), strip(s), "{}", p.display());
                n += 1;
            }
        }
    }
    assert!(n >= 1);
}

/// The language fixtures are physically sensible scenes: they resolve
/// (objects on or above the ground, disjoint, camera outside).
#[test]
fn the_language_fixtures_resolve() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/lang");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "scene") {
            let scene = parse_file(&p).unwrap_or_else(|e| panic!("{e}"));
            if let Err(e) = crate::resolve(&scene, &crate::ResolveOptions::default()) {
                panic!("{}: {e}", p.display());
            }
            n += 1;
        }
    }
    assert!(n >= 5, "{n} fixtures");
}

#[test]
fn to_text_is_readable_and_display_matches() {
    let s = parse("camera { eye 1 2 3 look_at 0 0 0 }\nbox \"b\" { size 1 2 3 at 0 0 1 }\ngroup { sphere { radius 1 detail 8 4 } }");
    let text = to_text(&s);
    assert_eq!(
        text,
        "camera { eye 1 2 3  look_at 0 0 0  up 0 0 1  fov 40 }\n\
         box \"b\" {\n  size 1 2 3\n  translate 0 0 1\n}\n\
         group {\n  sphere {\n    radius 1\n    detail 8 4\n  }\n}\n"
    );
    assert_eq!(s.to_string(), text);
}

// ---- bounded input (issue 12) -----------------------------------------------

/// Issue 12, item 2: nine files of ten `include`s each expand to 10^9
/// statements from 2 KB; they are refused from the counts, at the include
/// that crosses the limit, without splicing anything.
#[test]
fn issue_12_include_bombs_are_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "f9.inc", &"box { size 1 }\n".repeat(10));
    for n in 1..9 {
        let line = format!("include \"f{}.inc\"\n", n + 1);
        write(dir.path(), &format!("f{n}.inc"), &line.repeat(10));
    }
    let main = write(dir.path(), "bomb.scene", "include \"f1.inc\"\n");
    let t = std::time::Instant::now();
    let e = parse_file(&main).unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge, "{e}");
    assert!(e.message.contains("more than 2000000 statements"), "{e}");
    let l = e.location.clone().unwrap();
    assert!(l.file.to_string_lossy().ends_with(".inc"), "{e}");
    assert!(e.snippet.as_deref().unwrap().contains("include"), "{e}");
    // A regression guard, not a speed claim: the old splicing took minutes.
    assert!(t.elapsed().as_secs() < 10);
}

/// Issue 12, item 2: statements and lines in space count against the
/// limit whether they are written out or come from includes.
#[test]
fn issue_12_statements_are_counted_against_the_limit() {
    let small = Limits {
        bytes: MAX_SCENE_BYTES,
        statements: 10,
    };
    let lines = "line 0 0 0 1 1 1\n".repeat(10);
    assert_eq!(
        parse_str_limited(&lines, Path::new(FILE), small)
            .unwrap()
            .lines
            .len(),
        10
    );
    let e =
        parse_str_limited(&format!("{lines}box {{ size 1 }}"), Path::new(FILE), small).unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge, "{e}");
    let l = e.location.clone().unwrap();
    assert_eq!((l.line, l.column), (11, 1), "{e}");
    assert!(e.message.contains("more than 10 statements"), "{e}");

    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "four.inc", &"line 0 0 0 1 1 1\n".repeat(4));
    // 2 includes + 8 lines = 10: fine; a third include makes 15.
    let ok = write(
        dir.path(),
        "ok.scene",
        "include \"four.inc\"\ninclude \"four.inc\"\n",
    );
    let (scene, _) = parse_file_limited(&ok, small);
    assert_eq!(scene.unwrap().lines.len(), 8);
    let bad = write(
        dir.path(),
        "bad.scene",
        "include \"four.inc\"\ninclude \"four.inc\"\n  include \"four.inc\"\n",
    );
    let e = parse_file_limited(&bad, small).0.unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge, "{e}");
    let l = e.location.clone().unwrap();
    assert_eq!((l.file.as_path(), l.line, l.column), (bad.as_path(), 3, 3));
    assert!(e.message.contains("with this include"), "{e}");
}

/// Issue 12, item 1: the text of a scene with its includes spliced in is
/// bounded too; an include counts every time it is included.
#[test]
fn issue_12_scene_text_is_bounded_with_its_includes() {
    let dir = tempfile::tempdir().unwrap();
    let part = "box { size 1 }\n".repeat(7); // 105 bytes
    write(dir.path(), "part.inc", &part);
    let main_text = "include \"part.inc\"\n".repeat(3); // 57 bytes
    let main = write(dir.path(), "m.scene", &main_text);
    let fits = Limits {
        bytes: 57 + 3 * 105,
        statements: MAX_STATEMENTS,
    };
    let (scene, _) = parse_file_limited(&main, fits);
    assert_eq!(scene.unwrap().objects.len(), 21);
    let short = Limits {
        bytes: 57 + 3 * 105 - 1,
        ..fits
    };
    let e = parse_file_limited(&main, short).0.unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge, "{e}");
    assert_eq!(e.location.clone().unwrap().line, 3, "{e}");
    // A file over the limit by itself is refused from its size.
    let tiny = Limits { bytes: 100, ..fits };
    let e = parse_file_limited(&main, tiny).0.unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge, "{e}");
    assert!(e.message.contains("part.inc"), "{e}");
    let e = parse_file_limited(&dir.path().join("part.inc"), tiny)
        .0
        .unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge, "{e}");
    assert!(e.message.contains("larger than 100 bytes"), "{e}");
    let e = parse_str_limited(&part, Path::new("<string>"), tiny).unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge, "{e}");
}

/// Issue 12, items 1 and 3: devices and FIFOs are refused as includes
/// without being opened blocking (a FIFO with no writer would wait
/// forever), with an error at the include.
#[cfg(unix)]
#[test]
fn issue_12_devices_and_fifos_are_refused_as_includes() {
    let dir = tempfile::tempdir().unwrap();
    for dev in ["/dev/zero", "/dev/urandom"] {
        if !Path::new(dev).exists() {
            continue;
        }
        let main = write(
            dir.path(),
            "dev.scene",
            &format!("box {{ size 1 }}\ninclude \"{dev}\"\n"),
        );
        let e = parse_file(&main).unwrap_err();
        assert_eq!(e.kind, ErrorKind::Io, "{e}");
        assert!(
            e.message.contains(dev) && e.message.contains("character device"),
            "{e}"
        );
        assert_eq!(e.location.clone().unwrap().line, 2);
    }
    let fifo = dir.path().join("pipe.inc");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipping the FIFO case: no mkfifo");
        return;
    }
    let main = write(dir.path(), "fifo.scene", "include \"pipe.inc\"\n");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(parse_file_with_sources(&main));
    });
    let (scene, sources) = rx
        .recv_timeout(std::time::Duration::from_secs(20))
        .expect("an included FIFO blocked the parse");
    let e = scene.unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io, "{e}");
    assert!(e.message.contains("FIFO"), "{e}");
    assert_eq!(sources.last(), Some(&fifo), "the FIFO is watched");
}

/// Issue 12, item 1: `-` reads standard input (here: none, an empty scene),
/// named `<stdin>` in errors.
#[test]
fn issue_12_dash_names_standard_input() {
    // The test harness's standard input is empty or not readable; either
    // way the parse answers rather than failing to find a file "-".
    match parse_file(Path::new(STDIN)) {
        Ok(s) => assert_eq!(s, Scene::default()),
        Err(e) => assert!(!e.message.contains("No such file"), "{e}"),
    }
}

/// Issue 12, item 5: a syntax error at the end of a 5 MB line shows about
/// 120 columns of it, with the caret under the offending token.
#[test]
fn issue_12_long_lines_are_cut_in_messages() {
    let text = format!(
        "line 0 0 0 1 1 1 box {{ size 1 }} {} @",
        " ".repeat(5_000_000)
    );
    let e = err(&text);
    let shown = e.to_string();
    assert!(shown.len() < 600, "{} bytes", shown.len());
    let lines: Vec<&str> = shown.lines().collect();
    assert_eq!(lines.len(), 3, "{shown}");
    assert!(lines[1].ends_with('@'), "{shown}");
    assert_eq!(lines[2].len(), lines[1].len(), "caret under the `@`");
    // Long words are cut in the message too.
    let e = err(&format!("{} {{ }}", "boks".repeat(1_000_000)));
    assert!(e.to_string().len() < 1000, "{}", e.to_string().len());
    let e = err(&format!("box {{ size {} }}", "9".repeat(1_000_000)));
    assert!(e.to_string().len() < 1000);
    let e = err(&format!(
        "box \"{}\" {{ size 1 }}",
        "n".repeat(MAX_NAME + 1)
    ));
    assert_eq!(e.kind, ErrorKind::TooLarge);
    assert!(e.message.contains("at most 256 characters"), "{e}");
    assert!(e.to_string().len() < 1000);
    parse(&format!("box \"{}\" {{ size 1 }}", "n".repeat(MAX_NAME)));
}

/// The scene with every location reset, to compare ASTs from different
/// texts.
fn strip(mut s: Scene) -> Scene {
    fn elements(es: &mut [FigureElement]) {
        for e in es {
            match e {
                FigureElement::Path { at, .. } => *at = Location::default(),
                FigureElement::Repeat { at, body, .. } => {
                    *at = Location::default();
                    elements(body);
                }
            }
        }
    }
    fn obj(o: &mut Object) {
        o.at = Location::default();
        for f in &mut o.figures {
            f.at = Location::default();
            f.face_at = Location::default();
            elements(&mut f.elements);
        }
        match &mut o.shape {
            Shape::Group { children } => children.iter_mut().for_each(obj),
            Shape::Repeat { body, .. } | Shape::Grid { body, .. } => obj(body),
            _ => {}
        }
    }
    if let Some(c) = &mut s.camera {
        c.at = Location::default();
    }
    if let Some(l) = &mut s.light {
        l.at = Location::default();
    }
    if let Some(g) = &mut s.ground {
        g.at = Location::default();
    }
    for d in &mut s.definitions {
        d.at = Location::default();
        obj(&mut d.body);
    }
    s.objects.iter_mut().for_each(obj);
    for l in &mut s.lines {
        l.at = Location::default();
    }
    s
}

// ---- property tests ----

fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => (-100i32..100).prop_map(f64::from),
        4 => -1000.0..1000.0f64,
        1 => prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO,
    ]
}

fn positive() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => (1i32..100).prop_map(f64::from),
        4 => 1e-3..1e3f64,
        1 => prop::num::f64::POSITIVE | prop::num::f64::NORMAL,
    ]
}

fn unit() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(1.0), 0.0..=1.0f64]
}

fn vec3() -> impl Strategy<Value = Vec3> {
    (finite(), finite(), finite()).prop_map(|(x, y, z)| v(x, y, z))
}

fn pos3() -> impl Strategy<Value = Vec3> {
    (positive(), positive(), positive()).prop_map(|(x, y, z)| v(x, y, z))
}

fn nonzero3() -> impl Strategy<Value = Vec3> {
    (-50i32..50, -50i32..50, 1i32..50, -1e3..1e3f64)
        .prop_map(|(x, y, z, w)| v(f64::from(x), f64::from(y) + w.fract(), f64::from(z)))
}

fn detail() -> impl Strategy<Value = Detail> {
    prop_oneof![
        Just(Detail::Auto),
        (3u32..=100_000, prop::option::of(2u32..=100_000))
            .prop_map(|(around, bands)| Detail::Fixed { around, bands }),
    ]
}

fn transform() -> impl Strategy<Value = Transform> {
    prop_oneof![
        vec3().prop_map(Transform::Translate),
        (
            finite(),
            prop_oneof![Just(Vec3::X), Just(Vec3::Y), Just(Vec3::Z), nonzero3()],
            vec3()
        )
            .prop_map(|(degrees, axis, through)| Transform::Rotate {
                degrees,
                axis,
                through
            }),
        pos3().prop_map(Transform::Scale),
        positive().prop_map(|s| Transform::Scale(v(s, s, s))),
    ]
}

fn name() -> impl Strategy<Value = Option<String>> {
    prop::option::of("[a-zA-Z0-9 _\"\\\\é#{}-]{1,10}")
}

fn ident() -> impl Strategy<Value = String> {
    "[a-zA-Z_][a-zA-Z0-9_-]{0,8}"
}

fn leaf() -> impl Strategy<Value = Shape> {
    let sides = 3u32..=100_000;
    prop_oneof![
        pos3().prop_map(|size| Shape::Box { size }),
        pos3().prop_map(|size| Shape::Wedge { size }),
        (positive(), prop::option::of(positive()))
            .prop_map(|(radius, height)| Shape::Tetrahedron { radius, height }),
        positive().prop_map(|radius| Shape::Octahedron { radius }),
        (sides.clone(), positive(), positive()).prop_map(|(sides, radius, height)| Shape::Prism {
            sides,
            radius,
            height
        }),
        (sides.clone(), positive(), positive()).prop_map(|(sides, radius, height)| {
            Shape::Pyramid {
                sides,
                radius,
                height,
            }
        }),
        (
            sides,
            positive(),
            prop_oneof![Just(0.0), positive()],
            positive()
        )
            .prop_map(|(sides, bottom, top, height)| Shape::Frustum {
                sides,
                bottom,
                top,
                height
            }),
        (positive(), positive()).prop_map(|(radius, height)| Shape::Cylinder { radius, height }),
        (positive(), positive(), prop_oneof![Just(0.0), 0.0..1.0f64]).prop_map(
            |(radius, height, t)| Shape::Cone {
                radius,
                height,
                top: radius * t
            }
        ),
        positive().prop_map(|radius| Shape::Sphere { radius }),
        (
            prop::collection::vec(vec3(), 3..8),
            prop::collection::vec(prop::collection::vec(0u32..3, 3..6), 0..5)
        )
            .prop_map(|(vertices, faces)| Shape::Polyhedron { vertices, faces }),
        prop::collection::vec(vec3(), 0..8).prop_map(|points| Shape::Hull { points }),
        ident().prop_map(|name| Shape::Use { name }),
    ]
}

fn object_with(shape: impl Strategy<Value = Shape>) -> impl Strategy<Value = Object> {
    (
        shape,
        name(),
        prop::option::of(unit()),
        prop::option::of(detail()),
        prop::collection::vec(transform(), 0..3),
        prop::collection::vec(figure(), 0..3),
    )
        .prop_map(|(shape, name, k, detail, transforms, mut figures)| {
            let takes_detail = matches!(
                shape,
                Shape::Cylinder { .. }
                    | Shape::Cone { .. }
                    | Shape::Sphere { .. }
                    | Shape::Group { .. }
                    | Shape::Repeat { .. }
                    | Shape::Grid { .. }
                    | Shape::Use { .. }
            );
            figures.retain(|f| crate::resolve::figures::check_face(&shape, &f.face).is_ok());
            Object {
                name,
                shape,
                k,
                detail: detail.filter(|_| takes_detail),
                transforms,
                figures,
                at: Location::default(),
            }
        })
}

fn point2() -> impl Strategy<Value = Point2> {
    (finite(), finite()).prop_map(|(u, w)| Point2::new(u, w))
}

fn path() -> impl Strategy<Value = FigureElement> {
    (prop::collection::vec(point2(), 3..6), any::<bool>()).prop_map(|(points, closed)| {
        FigureElement::Path {
            points,
            closed,
            at: Location::default(),
        }
    })
}

fn figure() -> impl Strategy<Value = FigureSpec> {
    let face = prop_oneof![
        prop::sample::select(vec![
            FaceName::PlusX,
            FaceName::MinusX,
            FaceName::PlusY,
            FaceName::MinusY,
            FaceName::Top,
            FaceName::Bottom,
            FaceName::Slope,
        ])
        .prop_map(FaceRef::Named),
        (0u32..8).prop_map(FaceRef::Side),
        (0u32..8).prop_map(FaceRef::Index),
        nonzero3().prop_map(FaceRef::Facing),
    ];
    let element = prop_oneof![
        3 => path(),
        1 => (
            prop::collection::vec((1u64..=1000, point2()), 1..=2),
            prop::collection::vec(path(), 1..3)
        )
            .prop_map(|(axes, body)| FigureElement::Repeat {
                counts: axes.iter().map(|a| a.0).collect(),
                steps: axes.iter().map(|a| a.1).collect(),
                body,
                at: Location::default(),
            }),
    ];
    (face, prop::collection::vec(element, 0..3)).prop_map(|(face, elements)| FigureSpec {
        face,
        face_at: Location::default(),
        elements,
        at: Location::default(),
    })
}

fn object() -> impl Strategy<Value = Object> {
    object_with(leaf()).prop_recursive(3, 24, 4, |inner| {
        object_with(prop_oneof![
            prop::collection::vec(inner.clone(), 1..4)
                .prop_map(|children| Shape::Group { children }),
            (1u64..=1_000_000, vec3(), inner.clone()).prop_map(|(count, step, b)| Shape::Repeat {
                count,
                step,
                body: Box::new(b)
            }),
            (
                prop::collection::vec((1u64..=1_000_000, vec3()), 1..=3),
                inner
            )
                .prop_map(|(axes, b)| Shape::Grid {
                    counts: axes.iter().map(|a| a.0).collect(),
                    steps: axes.iter().map(|a| a.1).collect(),
                    body: Box::new(b),
                }),
        ])
    })
}

fn scene() -> impl Strategy<Value = Scene> {
    // With `fit`, the look-at point is optional and the field of view is
    // not written (it reads back as the default).
    let camera = (vec3(), vec3(), nonzero3(), 0.001..179.999f64, 0..3u8).prop_map(
        |(eye, look_at, up, fov_deg, fit)| CameraSpec {
            eye,
            look_at: (fit != 2).then_some(look_at),
            up,
            fov_deg: if fit == 0 { fov_deg } else { DEFAULT_FOV_DEG },
            fit: fit != 0,
            at: Location::default(),
        },
    );
    let light = nonzero3().prop_map(|direction| LightSpec {
        direction,
        at: Location::default(),
    });
    let ground = (any::<bool>(), unit()).prop_map(|(on, k)| GroundSpec {
        on,
        k,
        at: Location::default(),
    });
    let defaults = (prop::option::of(unit()), prop::option::of(detail()))
        .prop_map(|(k, detail)| Defaults { k, detail });
    let definitions = prop::collection::btree_map(ident(), object(), 0..3).prop_map(|m| {
        m.into_iter()
            .map(|(name, body)| Definition {
                name,
                body,
                at: Location::default(),
            })
            .collect::<Vec<_>>()
    });
    let lines = prop::collection::vec((vec3(), vec3()), 0..3).prop_map(|ls| {
        ls.into_iter()
            .map(|(from, to)| SpaceLine {
                from,
                to,
                at: Location::default(),
            })
            .collect::<Vec<_>>()
    });
    (
        prop::option::of(camera),
        prop::option::of(light),
        prop::option::of(ground),
        defaults,
        definitions,
        prop::collection::vec(object(), 0..4),
        lines,
    )
        .prop_map(
            |(camera, light, ground, defaults, definitions, objects, lines)| Scene {
                camera,
                light,
                ground,
                defaults,
                definitions,
                objects,
                lines,
                sources: Default::default(),
            },
        )
}

/// Words and symbols of the language, to build near-miss texts that get
/// deep into the grammar.
fn token() -> impl Strategy<Value = String> {
    static WORDS: &[&str] = &[
        "include",
        "camera",
        "light",
        "ground",
        "default",
        "define",
        "line",
        "box",
        "wedge",
        "tetrahedron",
        "octahedron",
        "prism",
        "pyramid",
        "frustum",
        "cylinder",
        "cone",
        "sphere",
        "polyhedron",
        "hull",
        "group",
        "repeat",
        "grid",
        "use",
        "eye",
        "look_at",
        "up",
        "fov",
        "direction",
        "on",
        "off",
        "k",
        "detail",
        "auto",
        "translate",
        "at",
        "rotate",
        "about",
        "through",
        "x",
        "y",
        "z",
        "scale",
        "size",
        "radius",
        "height",
        "sides",
        "bottom",
        "top",
        "vertices",
        "faces",
        "points",
        "count",
        "step",
        "figure",
        "+x",
        "-y",
        "slope",
        "side",
        "face",
        "facing",
        "polyline",
        "polygon",
        "rect",
        "{",
        "}",
        "{",
        "}",
        ",",
        ";",
        "\"n\"",
        "\"",
        "#",
        "\n",
        "nan",
        "-inf",
        "1e999",
        "3.5",
        "0",
        "-1",
        "1",
        "2",
        "3",
        "1000001",
        "\"missing.inc\"",
        "é",
        "\\",
    ];
    prop_oneof![
        8 => prop::sample::select(WORDS).prop_map(str::to_string),
        2 => finite().prop_map(|f| f.to_string()),
        1 => "[ -~]{1,3}",
    ]
}

proptest! {
    #![proptest_config(config(2000, 0x5ce9e))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        if let Ok(text) = text_of(bytes.clone(), Path::new("<bytes>")) {
            let _ = Loader::new(LIMITS).root(Path::new("<bytes>"), text);
        }
        let text = String::from_utf8_lossy(&bytes);
        let _ = parse_str(&text, Path::new("<string>"));
    }

    #[test]
    fn random_ascii_never_panics(text in "[ -~\n\t]{0,200}") {
        let _ = parse_str(&text, Path::new("<string>"));
    }

    #[test]
    fn token_soup_never_panics_and_errors_are_located(tokens in prop::collection::vec(token(), 0..60)) {
        let text = tokens.join(" ");
        if let Err(e) = parse_str(&text, Path::new("<string>")) {
            let l = e.location.clone().expect("parse errors are located");
            prop_assert!(l.line >= 1 && l.column >= 1);
            prop_assert!(l.line as usize <= text.split('\n').count());
            prop_assert!(!e.message.is_empty());
            // The caret display never panics.
            let _ = e.to_string();
        }
    }
}

proptest! {
    #![proptest_config(config(400, 0x1e7e4))]

    #[test]
    fn printed_scenes_parse_back_to_the_same_ast(s in scene()) {
        let text = to_text(&s);
        let back = parse_str(&text, Path::new("<string>"))
            .map_err(|e| TestCaseError::fail(format!("{e}\n--- text ---\n{text}")))?;
        prop_assert_eq!(strip(back), s, "text:\n{}", text);
    }
}
