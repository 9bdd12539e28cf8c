//! Resolution: a parsed [`Scene`] to a validated [`Model`].
//!
//! ```text
//! Scene --expand--> leaves (primitive, name, k, detail, transform)
//!       --camera, light, ground (defaults or checked)
//!       --facet (detail auto from the projected size)--> meshes
//!       --transform, Polyhedron::new--> convex polyhedra
//!       --check: ground, eye, interpenetration--> Model
//! ```
//!
//! - [`primitives`]: the standard primitives and their exact geometry.
//! - [`detail`]: facet counts, [`detail::auto_detail`].
//! - [`hull`]: convex hulls with exact predicates.
//! - [`transform`]: affine transforms and their composition order.
//! - [`expand`]: generators, definitions, names, inheritance, size limits.
//! - [`camera`]: default camera and light, their validation, the ground.
//! - [`fit`]: `camera { ... fit }`, the camera that fills the frame.
//! - [`validate`]: below-ground, eye-inside and interpenetration checks,
//!   and the contact tolerance.
//!
//! Every failure happens here (or in the parser): a [`Model`] that resolves
//! renders without error. Errors name the object concerned (see
//! [`expand`] for how objects are named) and carry its location.

pub mod camera;
pub mod detail;
pub mod expand;
pub mod figures;
pub mod fit;
pub mod hull;
mod lp;
pub mod primitives;
pub mod transform;
pub mod validate;

#[cfg(test)]
mod tests;

use crate::error::{Error, ErrorKind, Num, Result, Warning};
use crate::geom::Vec3;
use crate::model::{Camera, Curved, CurvedKind, Model, Polyhedron};
use crate::scene::{Detail, Scene, Shape};
use crate::view::{Frame, View};

use expand::{Expander, Leaf, Placement, MAX_POLYHEDRA, MAX_VERTICES};
use primitives::{Facets, MAX_COORDINATE};
use transform::Affine;

/// What resolution needs to know of the device: `detail auto` picks facet
/// counts from the primitive's projected size on this frame and the tone
/// count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResolveOptions {
    /// The device frame (default [`Frame::PRINTER`]).
    pub frame: Frame,
    /// The device's tone steps (default 20, the printer's).
    pub tones: u32,
}

impl Default for ResolveOptions {
    fn default() -> Self {
        ResolveOptions {
            frame: Frame::PRINTER,
            tones: 20,
        }
    }
}

/// Resolves a scene: primitives to convex polyhedra, transforms and
/// generators expanded, everything validated.
///
/// Every error about the scene carries the location of the statement
/// concerned (the object's, or for a placed copy the `use` that placed it;
/// for two objects that overlap, the first one's, the message naming where
/// the other is) and, when the scene was parsed from text, that source
/// line ([`Scene::sources`]).
pub fn resolve(scene: &Scene, options: &ResolveOptions) -> Result<Model> {
    resolve_with_warnings(scene, options).map(|(model, _)| model)
}

/// Resolves a scene as [`resolve`] does, and says what resolution changed
/// that the scene may not have meant: figures cut to their faces (one
/// warning per figure element, for all its copies, located at the element,
/// with its source line).
pub fn resolve_with_warnings(
    scene: &Scene,
    options: &ResolveOptions,
) -> Result<(Model, Vec<Warning>)> {
    let mut warnings = Vec::new();
    let model =
        resolve_scene(scene, options, &mut warnings).map_err(|e| scene.sources.annotate(e))?;
    Ok((model, merge_warnings(warnings, &scene.sources)))
}

/// One warning per location (the first; the others are copies of the same
/// element), in the order they were found, with their source lines.
fn merge_warnings(warnings: Vec<Warning>, sources: &crate::scene::Sources) -> Vec<Warning> {
    let mut seen: std::collections::HashMap<(String, u32, u32), usize> = Default::default();
    let mut out: Vec<(Warning, usize)> = Vec::new();
    for w in warnings {
        let key = w
            .location
            .as_ref()
            .map(|l| (l.file.display().to_string(), l.line, l.column));
        match key.as_ref().and_then(|k| seen.get(k)) {
            Some(&i) => out[i].1 += 1,
            None => {
                if let Some(k) = key {
                    seen.insert(k, out.len());
                }
                out.push((w, 0));
            }
        }
    }
    out.into_iter()
        .map(|(mut w, more)| {
            if more > 0 {
                w.message.push_str(&format!(
                    " (and the same on {more} more cop{})",
                    if more == 1 { "y" } else { "ies" }
                ));
            }
            sources.annotate_warning(w)
        })
        .collect()
}

fn resolve_scene(
    scene: &Scene,
    options: &ResolveOptions,
    warnings: &mut Vec<Warning>,
) -> Result<Model> {
    let frame = options.frame;
    let frame_ok = |x: f64| x.is_finite() && x > 0.0;
    if !(frame_ok(frame.width)
        && frame_ok(frame.height)
        && frame_ok(frame.unit_width_mm)
        && frame_ok(frame.unit_height_mm))
    {
        return Err(Error::new(
            ErrorKind::BadNumber,
            "the device frame must have a positive, finite size",
        ));
    }
    if options.tones == 0 {
        return Err(Error::new(
            ErrorKind::BadNumber,
            "the device needs at least one tone step",
        ));
    }
    let mut expander = Expander::new(scene)?;
    let (polyhedra_total, _) = expander.count_scene()?;
    // Lines in space count among the polyhedra (as Table 1 counts them).
    if let Some(l) = scene
        .lines
        .iter()
        .zip(polyhedra_total..)
        .find_map(|(l, n)| (n >= MAX_POLYHEDRA).then_some(l))
    {
        return Err(Error::new(
            ErrorKind::TooLarge,
            format!("the scene has more than {MAX_POLYHEDRA} polyhedra and lines in space together, the limit"),
        )
        .at(l.at.clone()));
    }
    let leaves = expander.leaves()?;
    figures::check_limit(&leaves)?;

    let light = camera::light(scene.light.as_ref())?;
    let ground = camera::ground(scene.ground.as_ref())?;
    let mut lines = Vec::with_capacity(scene.lines.len());
    for l in &scene.lines {
        if !(l.from.is_finite() && l.to.is_finite())
            || l.from.max_abs().max(l.to.max_abs()) > MAX_COORDINATE
        {
            return Err(Error::new(
                ErrorKind::BadNumber,
                format!(
                    "a line in space needs finite coordinates of at most {}",
                    Num(MAX_COORDINATE)
                ),
            )
            .at(l.at.clone()));
        }
        lines.push([l.from, l.to]);
    }
    let shadow_light = fit::shadow_light(ground.is_some(), light);
    // The objects' bounds only where a camera needs them: the default
    // camera, or a fitted one without a look-at point (a pass over every
    // leaf's corners: 6 % of loading 100 k boxes).
    let fit_spec = scene.camera.as_ref().filter(|s| s.fit);
    let auto = leaves.iter().any(|l| l.detail == Detail::Auto);
    // Lines in space are part of the subject where they are drawn: on the
    // plotter, not on the printer.
    let drawn_lines: &[[Vec3; 2]] = if frame.unit == crate::view::FrameUnit::Mm {
        &lines
    } else {
        &[]
    };
    let mut camera = match &scene.camera {
        Some(spec) => {
            let centre = match spec.look_at {
                Some(_) => Vec3::ZERO,
                None => bounds_of(&leaves, &lines).map_or(Vec3::ZERO, |(lo, hi)| (lo + hi) / 2.0),
            };
            let c = camera::camera_from_spec(spec, centre)?;
            // A first fit, on the bounding boxes, for `detail auto` (which
            // the camera decides); without it the camera is not used
            // before the fit on the polyhedra.
            match fit_spec {
                Some(spec) if auto => fit::fit(c.eye, spec.look_at, c.up, &frame, &|f| {
                    leaf_corners(&leaves, drawn_lines, shadow_light, f)
                })
                .unwrap_or(c),
                _ => c,
            }
        }
        None => camera::default_camera(bounds_of(&leaves, &lines), &frame),
    };
    // An eye the user set below the ground is refused here; the default
    // camera's eye is only below the ground when objects are, and those
    // are refused below, by name (checked again after them).
    // (A fit keeps the eye.)
    let eye = camera.eye;
    let eye_below = ground.is_some() && eye.z < 0.0;
    let eye_below_ground = || {
        Error::new(
            ErrorKind::BadCamera,
            format!("the camera's eye is below the ground (z = {})", Num(eye.z)),
        )
    };
    if let (true, Some(spec)) = (eye_below, &scene.camera) {
        return Err(camera::at_camera(eye_below_ground(), spec));
    }

    let build_all = |camera: &Camera| -> Result<(Vec<Facets>, Vec<Polyhedron>)> {
        let facets = all_facets(&leaves, camera, options, light)?;
        let threads = if leaves.len() >= PARALLEL_BUILD_MIN_LEAVES {
            worker_threads()
        } else {
            1
        };
        let checks = Checks {
            ground: ground.is_some(),
            eye: camera.eye,
        };
        let (polyhedra, found) = build_polyhedra(&leaves, &facets, threads, checks)?;
        if let Some(i) = found.below_ground {
            return Err(validate::below_ground_error(&polyhedra[i]).at(leaves[i].site.clone()));
        }
        if eye_below {
            return Err(eye_below_ground());
        }
        if let Some(i) = found.eye_inside {
            let e = validate::eye_inside_error(camera.eye, &polyhedra[i]);
            return Err(match &scene.camera {
                Some(s) => camera::at_camera(e, s),
                None => e,
            });
        }
        Ok((facets, polyhedra))
    };
    let (mut facets, mut polyhedra) = build_all(&camera)?;
    if let Some(spec) = fit_spec {
        for round in 1..=MAX_FIT_ROUNDS {
            let points = |f: &mut dyn FnMut(Vec3, fit::Part)| {
                fit::subject(&polyhedra, drawn_lines, shadow_light, f)
            };
            camera = fit::fit(camera.eye, spec.look_at, camera.up, &frame, &points)
                .map_err(|e| camera::at_camera(fit_error(e, &polyhedra), spec))?;
            if !auto
                || round == MAX_FIT_ROUNDS
                || all_facets(&leaves, &camera, options, light)? == facets
            {
                break;
            }
            (facets, polyhedra) = build_all(&camera)?;
        }
    }
    if let Some((i, j)) = validate::interpenetrating_pair(&polyhedra) {
        let (i, j) = (i.min(j), i.max(j));
        return Err(Error::new(
            ErrorKind::Interpenetrating,
            format!(
                "objects '{}' and '{}' interpenetrate (they share interior points; objects may touch but not overlap); '{}' is at {}",
                polyhedra[i].name, polyhedra[j].name, polyhedra[j].name, leaves[j].site
            ),
        )
        .object(&*polyhedra[i].name)
        .at(leaves[i].site.clone()));
    }
    let mut figure_list = Vec::new();
    for (i, ((leaf, &f), p)) in leaves.iter().zip(&facets).zip(&polyhedra).enumerate() {
        figures::leaf_figures(leaf, f, i, p, &mut figure_list, warnings)?;
    }
    Ok(Model {
        polyhedra,
        ground,
        light,
        camera,
        lines,
        figures: figure_list,
    })
}

/// Turns on `fit` for the scene's camera (as `--fit` does): a `camera`
/// statement keeps its eye and up vector and gets `fit` without `look_at`
/// (the fit chooses both the direction and the field of view); a scene
/// without one gets the default camera's eye (the direction
/// [`camera::DEFAULT_VIEW_DIRECTION`] from the centre of the objects'
/// bounding box, at the distance the default camera has on a tall frame)
/// and up vector, fitted.
pub fn fit_camera(scene: &mut Scene) -> Result<()> {
    if let Some(c) = &mut scene.camera {
        c.fit = true;
        c.look_at = None;
        c.fov_deg = crate::scene::DEFAULT_FOV_DEG;
        return Ok(());
    }
    let leaves = Expander::new(scene)?.leaves()?;
    let lines: Vec<[Vec3; 2]> = scene.lines.iter().map(|l| [l.from, l.to]).collect();
    let c = camera::default_camera(bounds_of(&leaves, &lines), &Frame::PRINTER);
    drop(leaves);
    scene.camera = Some(crate::scene::CameraSpec {
        eye: c.eye,
        look_at: None,
        up: c.up,
        fov_deg: crate::scene::DEFAULT_FOV_DEG,
        fit: true,
        at: Default::default(),
    });
    Ok(())
}

/// Calls `f` with the corners of the leaves' bounding boxes (and their
/// ground shadows under `shadows`, see [`fit::with_shadow`]) and the ends
/// of the lines.
fn leaf_corners(
    leaves: &[Leaf],
    lines: &[[Vec3; 2]],
    shadows: Option<Vec3>,
    f: &mut dyn FnMut(Vec3, fit::Part),
) {
    for (i, leaf) in leaves.iter().enumerate() {
        if let Some((lo, hi)) = primitives::local_bounds(&leaf.object.shape) {
            let transform = leaf.transform();
            for c in 0..8 {
                let c = Vec3::new(
                    if c & 1 == 0 { lo.x } else { hi.x },
                    if c & 2 == 0 { lo.y } else { hi.y },
                    if c & 4 == 0 { lo.z } else { hi.z },
                );
                fit::with_shadow(transform.apply(c), i, shadows, f);
            }
        }
    }
    for (i, l) in lines.iter().enumerate() {
        for &p in l {
            f(p, fit::Part::Line(i));
        }
    }
}

/// The bounding box of the leaves' bounding boxes and the lines, when not
/// empty and finite.
fn bounds_of(leaves: &[Leaf], lines: &[[Vec3; 2]]) -> Option<(Vec3, Vec3)> {
    let mut bounds: Option<(Vec3, Vec3)> = None;
    leaf_corners(leaves, lines, None, &mut |p, _| {
        bounds = Some(bounds.map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))));
    });
    bounds.filter(|(lo, hi)| lo.is_finite() && hi.is_finite())
}

/// The most times resolution builds the polyhedra for a fitted camera
/// (see [`fit`]): `detail auto` depends on the camera, the fit on the
/// polyhedra.
pub const MAX_FIT_ROUNDS: usize = 4;

/// A failed fit as an error (without location: the caller puts it at the
/// camera statement).
fn fit_error(e: fit::FitFailure, polyhedra: &[Polyhedron]) -> Error {
    let what = |part: fit::Part| match part {
        fit::Part::Object(i) => format!("object '{}'", polyhedra[i].name),
        fit::Part::Shadow(i) => {
            format!("the shadow of object '{}' on the ground", polyhedra[i].name)
        }
        fit::Part::Line(i) => format!("line in space {}", i + 1),
    };
    let m = match e {
        fit::FitFailure::Empty => {
            "`fit` has nothing to fit: the scene has no objects (nor lines in space, on a device that draws them)".to_string()
        }
        fit::FitFailure::UpParallel => {
            "the camera's up vector is parallel to the direction `fit` chose to look in".to_string()
        }
        fit::FitFailure::Behind(part) => format!(
            "`fit` cannot frame the subject from this eye: {} is behind the eye or level with it (move the eye out of and away from the subject)",
            what(part)
        ),
        fit::FitFailure::TooWide(deg) => format!(
            "`fit` would need a field of view of {} degrees, over the {} allowed: the eye is too close to the subject (move it away)",
            Num((deg * 10.0).round() / 10.0),
            Num(fit::MAX_FOV_DEG)
        ),
    };
    Error::new(ErrorKind::BadCamera, m)
}

/// The facets of every leaf for `camera` (see [`leaf_facets`]), refusing a
/// scene that expands to more than [`MAX_VERTICES`] vertices.
fn all_facets(
    leaves: &[Leaf],
    camera: &Camera,
    options: &ResolveOptions,
    light: Vec3,
) -> Result<Vec<Facets>> {
    let frame = options.frame;
    let view = View::new(camera, frame);
    let half = (camera.fov_deg.to_radians() / 2.0).tan();
    let focal_units = frame.width * frame.unit_width_mm
        / 2.0
        / half
        / frame.unit_width_mm.min(frame.unit_height_mm);
    let device = detail::Device::of(&frame);
    let mut facets = Vec::with_capacity(leaves.len());
    let mut total: u64 = 0;
    for leaf in leaves {
        let f = leaf_facets(leaf, &view, focal_units, options.tones, light, device);
        total += primitives::vertex_count(&leaf.object.shape, f).unwrap_or(0);
        if total > MAX_VERTICES {
            return Err(Error::new(
                ErrorKind::TooLarge,
                format!("the scene expands to more than {MAX_VERTICES} vertices at the chosen detail (reached at this object)"),
            )
            .object(&*leaf.name)
            .at(leaf.object.at.clone()));
        }
        facets.push(f);
    }
    Ok(facets)
}

/// The facets of a leaf: its fixed detail, or `detail auto` from its
/// projected radius (world radius x focal length in units of the finer
/// axis / depth of its centre), its shading slope under the light and the
/// device's resolution.
fn leaf_facets(
    leaf: &Leaf,
    view: &View,
    focal_units: f64,
    tones: u32,
    light: Vec3,
    device: detail::Device,
) -> Facets {
    match leaf.detail {
        Detail::Fixed { around, bands } => expand::fixed_facets(around, bands),
        Detail::Auto => {
            let Some((r, centre)) = primitives::curved_extent(&leaf.object.shape) else {
                return Facets {
                    around: detail::AUTO_AROUND_MIN,
                    bands: detail::AUTO_BANDS_MIN,
                };
            };
            let transform = leaf.transform();
            let radius = r * transform.stretch();
            let depth = view.depth(transform.apply(centre));
            let projected = if depth > 0.0 {
                radius * focal_units / depth
            } else {
                0.0
            };
            detail::auto_detail(&detail::AutoInput {
                projected_radius: projected,
                k: leaf.k,
                tones,
                slope: detail::Slope::of(&leaf.object.shape, &transform, light),
                device,
                sphere: matches!(leaf.object.shape, Shape::Sphere { .. }),
            })
        }
    }
}

/// From this many leaves the polyhedra are built on the machine's cores:
/// the same polyhedra, in the same order, and the same first error as on
/// one thread.
pub const PARALLEL_BUILD_MIN_LEAVES: usize = 20_000;

/// Leaves a thread takes at a time when the polyhedra are built on
/// several threads: small enough that the threads finish together, large
/// enough that taking a chunk costs nothing. With a static half each, the
/// spawned thread of 1 M boxes worked alone for the last 0.4 s: glibc
/// grows a thread's heap by one page a call past its first 12 MB (41 k
/// `mprotect` calls for a copy's small blocks), while the main thread's
/// heap grows by `brk` with its pad; and a core of a shared VM may be
/// slower than the other (docs/performance.md, "Seventeenth session").
/// 16 384 rather than 4096 since the back's chunks are lists of their own
/// (`build_polyhedra`): 2.6 MB each, a mapping the binary's allocator
/// advises for huge pages, not a fresh small-paged one of 640 kB a chunk.
const BUILD_CHUNK: usize = 16384;

/// The resolver's threads for a large scene (the build, the
/// interpenetration sweep): as many as the machine has cores, at most 8.
pub(crate) fn worker_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().min(8))
}

/// The leaves' polyhedra, in order; the first leaf's error in order if
/// any fails. On `threads` threads (the resolver gives as many as the
/// machine has cores, at most 8, from [`PARALLEL_BUILD_MIN_LEAVES`]
/// leaves), in chunks of [`BUILD_CHUNK`] leaves taken from both ends
/// ([`crate::render::BothEnds`]): this thread builds the front's into
/// the list itself, the others each with its own templates build the
/// back's, appended after in order. Every polyhedron is built from its
/// own leaf alone (a template is the primitive's canonical mesh,
/// whichever leaf builds it), so the list is the serial one. A chunk
/// stops at its first error. The front's chunks come in order, each
/// before every chunk of the back: an error there is the first, and
/// nothing more is built; of the back's, the lowest chunk's is the one
/// the serial loop meets first. (A list of empty slots filled in place
/// was zeroed by this thread alone first: 144 MB at 1 M boxes.)
fn build_polyhedra(
    leaves: &[Leaf],
    facets: &[Facets],
    threads: usize,
    checks: Checks,
) -> Result<(Vec<Polyhedron>, Found)> {
    let n = leaves.len();
    let threads = threads.clamp(1, n.div_ceil(BUILD_CHUNK).max(1));
    let mut out = Vec::with_capacity(n);
    let mut templates = Templates::default();
    let mut found = Found::default();
    let mut front_error = None;
    // The leaves `range` built onto `out` (whose length is then the
    // first's index), each checked while it is at hand.
    let build_range = |range: std::ops::Range<usize>,
                       templates: &mut Templates,
                       out: &mut Vec<Polyhedron>,
                       found: &mut Found|
     -> Result<()> {
        for (i, (leaf, &f)) in range
            .clone()
            .zip(leaves[range.clone()].iter().zip(&facets[range]))
        {
            let p = build(leaf, f, templates)?;
            found.note(i, &p, checks);
            out.push(p);
        }
        Ok(())
    };
    let back = crate::render::BothEnds::new(n, BUILD_CHUNK).run(
        threads,
        |range| match build_range(range, &mut templates, &mut out, &mut found) {
            Ok(()) => true,
            Err(e) => {
                front_error = Some(e);
                false
            }
        },
        Templates::default,
        |templates, range| {
            let mut chunk = Vec::with_capacity(range.len());
            let mut found = Found::default();
            build_range(range, templates, &mut chunk, &mut found).map(|()| (chunk, found))
        },
    );
    if let Some(e) = front_error {
        return Err(e);
    }
    for chunk in back {
        let (chunk, f) = chunk?;
        found.below_ground = found.below_ground.or(f.below_ground);
        found.eye_inside = found.eye_inside.or(f.eye_inside);
        out.extend(chunk);
    }
    Ok((out, found))
}

/// What [`build_polyhedra`] checks each polyhedron for as it builds it.
#[derive(Clone, Copy)]
struct Checks {
    /// Whether there is a ground, that no polyhedron may be below.
    ground: bool,
    /// The camera's eye, that no polyhedron may hold.
    eye: Vec3,
}

/// The first polyhedra (by index) that failed the [`Checks`].
#[derive(Debug, Default, PartialEq)]
struct Found {
    below_ground: Option<usize>,
    eye_inside: Option<usize>,
}

impl Found {
    /// Notes polyhedron `i`, `p`, if it is the first to fail a check
    /// (polyhedra come in increasing order).
    fn note(&mut self, i: usize, p: &Polyhedron, checks: Checks) {
        if checks.ground && self.below_ground.is_none() && validate::below_ground(p) {
            self.below_ground = Some(i);
        }
        if self.eye_inside.is_none() && validate::eye_inside(checks.eye, p) {
            self.eye_inside = Some(i);
        }
    }
}

/// The resolver's property tests' runner: `cases` cases from the fixed
/// seed `[seed; 32]` (ChaCha), no failure files, so that every run tries
/// the same cases.
#[cfg(test)]
pub(crate) fn seeded_runner(cases: u32, seed: u8) -> proptest::test_runner::TestRunner {
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    )
}

/// The primitives built so far, by object statement and facets: the mesh
/// in the primitive's own frame, and the polyhedron checked there (`None`
/// if it did not pass: each copy is then checked whole, for its error).
///
/// Copies of one primitive (`grid`, `repeat`, `use`) differ by their
/// transforms only, affine maps with a positive determinant (rotations,
/// translations, positive scales), which keep a convex polyhedron convex
/// and its faces' windings and edges: a copy is built with
/// [`Polyhedron::like`], which checks its vertices and faces but takes
/// convexity and edges from the template. A faceted sphere costs its
/// convexity test once, not once per copy (issue 13: that test was 90 % of
/// resolving a grid of spheres).
///
/// Keyed by the object's address and its facets: one lookup a leaf (a
/// million for a grid of a million boxes), so hashed as the renderer's
/// pair caches are, not with SipHash (600 instructions a box).
type Templates = std::collections::HashMap<
    (usize, Facets),
    (primitives::Mesh, Option<Polyhedron>),
    std::hash::BuildHasherDefault<crate::render::PairHasher>,
>;

/// Builds one leaf's polyhedron in world coordinates.
fn build(leaf: &Leaf, facets: Facets, templates: &mut Templates) -> Result<Polyhedron> {
    let obj = leaf.object;
    let fail =
        |kind: ErrorKind, m: String| Error::new(kind, m).object(&*leaf.name).at(obj.at.clone());
    let transform = leaf.transform();
    let place = |pts: &[Vec3]| -> Result<Vec<Vec3>> {
        let out: Vec<Vec3> = pts.iter().map(|&p| transform.apply(p)).collect();
        if let Some(i) = out
            .iter()
            .position(|p| !p.is_finite() || p.max_abs() > MAX_COORDINATE)
        {
            let p = out[i];
            return Err(fail(
                ErrorKind::BadNumber,
                format!(
                    "after its transforms, vertex {i} is at ({}, {}, {}), beyond the limit of {}",
                    Num(p.x),
                    Num(p.y),
                    Num(p.z),
                    Num(MAX_COORDINATE)
                ),
            ));
        }
        Ok(out)
    };
    let built = match &obj.shape {
        Shape::Polyhedron { vertices, faces } => {
            Polyhedron::new(&leaf.name, leaf.k, place(vertices)?, faces.clone())
        }
        Shape::Hull { points } => {
            let pts = place(points)?;
            let m = hull::convex_hull(&pts).map_err(|e| {
                let kind = match e {
                    hull::HullError::NotFinite(_) => ErrorKind::BadNumber,
                    _ => ErrorKind::BadPolyhedron,
                };
                fail(kind, e.to_string())
            })?;
            Polyhedron::new(&leaf.name, leaf.k, m.vertices, m.faces)
        }
        shape => {
            let key = (obj as *const _ as usize, facets);
            let (m, template) = match templates.entry(key) {
                std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::hash_map::Entry::Vacant(e) => {
                    let Some(m) = primitives::mesh(shape, facets) else {
                        return Err(fail(ErrorKind::BadPolyhedron, "is not a primitive".into()));
                    };
                    let t =
                        Polyhedron::new(&leaf.name, leaf.k, m.vertices.clone(), m.faces.clone());
                    e.insert((m, t.ok()))
                }
            };
            let vertices = place(&m.vertices)?;
            match template {
                Some(t) if matches!(leaf.placement, Placement::Move(_)) => {
                    Polyhedron::translated(t, &leaf.name, leaf.k, vertices, &m.faces)
                }
                Some(t) => Polyhedron::like(t, &leaf.name, leaf.k, vertices, &m.faces),
                None => Polyhedron::new(&leaf.name, leaf.k, vertices, m.faces.clone()),
            }
        }
    };
    let polyhedron = built.map_err(|e| {
        let e = if e.object.is_none() {
            e.object(&*leaf.name)
        } else {
            e
        };
        if e.location.is_none() {
            e.at(obj.at.clone())
        } else {
            e
        }
    })?;
    Ok(match curved(&obj.shape) {
        Some((kind, local)) => polyhedron.with_curved(Curved {
            kind,
            to_world: local.then(&transform).m,
        }),
        None => polyhedron,
    })
}

/// The true curved solid a curved primitive stands for, as its canonical
/// solid and the map from canonical to the primitive's own frame (see
/// [`CurvedKind`] and the placement table in `primitives.rs`).
fn curved(shape: &Shape) -> Option<(CurvedKind, Affine)> {
    match *shape {
        Shape::Sphere { radius } => Some((
            CurvedKind::Sphere,
            Affine::scale(Vec3::new(radius, radius, radius))
                .then(&Affine::translate(Vec3::new(0.0, 0.0, radius))),
        )),
        Shape::Cylinder { radius, height } => Some((
            CurvedKind::Cylinder,
            Affine::scale(Vec3::new(radius, radius, height)),
        )),
        Shape::Cone {
            radius,
            height,
            top,
        } if top < radius => Some((
            CurvedKind::Cone { top: top / radius },
            Affine::scale(Vec3::new(radius, radius, height)),
        )),
        _ => None,
    }
}
