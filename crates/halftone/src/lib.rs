//! # halftone
//!
//! The algorithm of Nishita & Nakamae, "An Algorithm for Half Toned
//! Representation of Three Dimensional Objects" (1974), for scenes of convex
//! polyhedra under a parallel light: the scene language, resolution to
//! validated convex polyhedra, cast shadows, hidden surfaces, Lambert tones,
//! and a scanline pass that emits exact [`Spans`], extended to the exact
//! picture as [`Bands`] of trapezoids. No device knowledge: the
//! `lineprinter` and `plotter` crates turn bands (and spans) into pictures.
//!
//! ```text
//! scene text --parse--> Scene --resolve--> Model --render(view, plan)--> Spans
//!                                                 --render_bands(view)---> Bands
//! ```
//!
//! # Example
//!
//! A box on the ground, seen by the paper's line-printer frame (135 x 180
//! cells), one scanline through each row of cells:
//!
//! ```
//! use halftone::{parse_str, render, resolve, Frame, Light, ResolveOptions, ScanPlan, View};
//! use std::path::Path;
//!
//! let text = "camera { eye 6 -8 5  look_at 0 0 0.5 }\n\
//!             light { direction -1 -2 3 }\n\
//!             box \"crate\" { size 2 2 1 }\n";
//! let scene = parse_str(text, Path::new("<example>"))?;
//! let model = resolve(&scene, &ResolveOptions::default())?;
//! assert_eq!(model.stats().planes, 6);
//!
//! let view = View::new(&model.camera, Frame::PRINTER);
//! let spans = render(&model, &view, &ScanPlan::cell_centres(180));
//! assert_eq!(spans.len(), 180);
//! // The middle scanline crosses the box: some span shows one of its faces,
//! // and the box casts a shadow on the ground somewhere in the picture.
//! let (_, middle) = spans.line(90);
//! assert!(middle.iter().any(|s| matches!(s.surface, halftone::Surface::Face { .. })));
//! assert!(spans.spans.iter().any(|s| s.light == Light::GROUND_SHADOW));
//!
//! // The exact picture: bands of trapezoids that cover the frame.
//! let bands = halftone::render_bands(&model, &view, &[]);
//! assert!((bands.area() - 135.0 * 180.0).abs() < 1e-6);
//! # Ok::<(), halftone::Error>(())
//! ```
//!
//! # Tolerances
//!
//! All tolerances of the crate are stated here once.
//!
//! - **Shape tolerance** ([`model::SHAPE_TOLERANCE`], 1e-9 relative to the
//!   polyhedron's largest extent): a face vertex this close to the face's
//!   plane counts as on it (planarity); a vertex this close outside a face
//!   plane does not break convexity; two vertices this close are the same
//!   (and rejected as repeated).
//! - **Contact tolerance** ([`resolve::validate::CONTACT_TOLERANCE`], 1e-9
//!   relative to the larger of a polyhedron's extent and its largest
//!   absolute coordinate): two polyhedra interpenetrate only when a common
//!   point lies deeper than this inside both (touching is allowed); a
//!   vertex may be this far below the ground; the eye must be farther than
//!   this outside every polyhedron.
//! - **Grazing light** (light pass, 1e-10): a caster's face with
//!   `|N.L| <= 1e-10` counts as parallel to the light when its shadow volume
//!   is built (it bounds the volume by its own plane; no silhouette edge
//!   runs between two such faces, since the plane through an edge along the
//!   light is undefined). Whether a face is lit or in shade is still the
//!   exact sign of `N.L`.
//! - **Near plane** (rendering; [`render::NEAR_RELATIVE`], 1e-6): faces and
//!   shadow polygons are clipped to depth `w >= w_near` before the
//!   perspective division, with `w_near` = 1e-6 x the smaller of the scene
//!   scale (bounding box of polyhedra and eye) and a lower bound of the eye's
//!   distance to every polyhedron (and to the ground when it is seen), but at
//!   least 1e-12 x the scene scale. What is cut away lies outside the frame.
//! - **Far bound** ([`render::FAR_RELATIVE`], 1e9 x the scene scale): a
//!   ground shadow reaching farther from the eye (light grazing the ground)
//!   is cut there; beyond it the ground is within 1e-9 radian of the
//!   horizon.
//! - **Depth order fallback** ([`render::DEPTH_TOLERANCE`], 1e-9 relative):
//!   only for two polyhedra that no bounding-box plane or face plane
//!   separates exactly, their entry distances along a shared ray are
//!   compared; a relative gap under this tries another ray.
//! - **Band tolerance** ([`render::BAND_TOLERANCE`], 1e-9 of the frame's
//!   larger side): in [`Bands`], event lines closer than this are one, a
//!   crossing of two boundaries that never separates them by more than this
//!   is not an event, and a region at most this wide at both its top and
//!   its bottom is contact, not picture (given to its neighbour).
//! - **Frame coordinates** are clamped to +-1e200 (points just in front of
//!   the near plane, far outside the frame).
//! - Everything else in rendering is exact predicates (`side_of_plane`,
//!   `orient2d`) or plain float sign tests that the oracle
//!   ([`raycast`]) makes the same way: `N.L <= 0` is shade (also exactly
//!   0), `L.z <= 0` shades the ground, a ray meets the ground when its
//!   z component is negative. The agreement tests skip sample points within
//!   1e-7 x the frame size of a span boundary.
//!
//! # Input limits
//!
//! Nothing read can grow without bound: a scene is at most
//! [`lang::MAX_SCENE_BYTES`] (64 MiB) of text and [`lang::MAX_STATEMENTS`]
//! (2,000,000) statements with its includes spliced in, counted before
//! anything is spliced; includes must be regular files (never a device or a
//! FIFO, which is not even opened blocking); resolution expands to at most
//! [`resolve::expand::MAX_POLYHEDRA`] polyhedra and lines in space and
//! [`resolve::expand::MAX_VERTICES`] vertices. The language's other limits
//! and how they are counted are in [`lang`] and `docs/scene-language.md`.
//!
//! # Dependencies
//!
//! - `nom`: the scene language parser (the design card's choice).
//! - `robust`: Shewchuk's adaptive exact predicates (orient2d, orient3d), so
//!   that every combinatorial decision is exact on its inputs.
//! - `smallvec`: a face's vertex and edge indices kept in place up to four
//!   ([`model::FaceIndices`]), so that a box is not twelve small heap
//!   blocks (100 000 boxes: 431 -> 384 MB peak with the boxed
//!   [`model::Curved`]; issue 13, "a compact model"); since then the faces
//!   and edges of a shape's copies are one shared list
//!   ([`Polyhedron::faces`] is an `Arc`), the planes a polyhedron's own.
//! - `libc` (Unix only): the `O_NONBLOCK` flag, so that an included file is
//!   opened without waiting on a FIFO put in its place.

#![forbid(unsafe_code)]

pub mod bands;
pub mod error;
pub mod exact;
pub mod figures;
pub mod geom;
pub mod lang;
pub mod model;
pub mod raycast;
pub mod reference;
pub mod render;
pub mod resolve;
pub mod scene;
pub mod shadowmap;
pub mod spans;
pub mod view;

/// The unit tests' seeded numbers: one xorshift step of `x` (13, 7, 17),
/// the new state returned.
#[cfg(test)]
pub(crate) fn xorshift(x: &mut u64) -> u64 {
    *x ^= *x << 13;
    *x ^= *x >> 7;
    *x ^= *x << 17;
    *x
}

pub use bands::{Band, Bands, Region, Trapezoid, TrapezoidMap};
pub use error::{Error, ErrorKind, Result, Warning};
pub use figures::{visible_figures, FigurePiece};
pub use geom::{Line2, Plane, Point2, Vec3};
pub use lang::{parse_file, parse_str};
pub use model::{Camera, Curved, CurvedKind, Edge, Face, Figure, Ground, Model, Polyhedron, Stats};
pub use render::{render, render_bands, render_threads, render_trapezoids};
pub use resolve::{resolve, resolve_with_warnings, ResolveOptions};
pub use scene::{Location, Scene};
pub use spans::{Light, ScanPlan, Span, Spans, Surface};
pub use view::{Frame, FrameUnit, View};
