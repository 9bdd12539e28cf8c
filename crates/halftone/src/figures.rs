//! The visible parts of the figures on faces ([`Model::figures`]), removed
//! exactly from the picture: a figure is seen exactly where its face is.
//!
//! A figure lies on the plane of its face, and a straight segment on a
//! plane projects to a straight segment on the frame. So the visible part
//! of a segment is its projection's intersection with the regions of the
//! picture ([`TrapezoidMap`]) whose surface is the figure's face, whatever
//! their light (in shade and in shadow too): each region is a convex
//! trapezoid, four half-planes, and clips the segment's parameter to an
//! interval; the intervals of all the face's regions are merged where they
//! touch (gaps under 1e-9 of the frame, rounding between neighbouring
//! regions, are closed). Nothing is sampled. The pieces of successive
//! segments that meet at a figure's vertex are one polyline again.
//!
//! Before projection a segment is cut in front of the eye (depth at least
//! 1e-6 of its farther end's distance), as lines in space are; the part cut
//! away is outside the frame or inside the renderer's near plane, where no
//! face is drawn either.

use crate::bands::{Region, TrapezoidMap};
use crate::geom::{Point2, Vec3};
use crate::model::Model;
use crate::spans::Surface;
use crate::view::View;
use std::collections::HashMap;

/// A visible piece of a figure on the frame.
///
/// # Guarantees
///
/// At least two points, consecutive points distinct, every point finite
/// and inside the frame (up to the rounding of the regions' corners).
#[derive(Clone, Debug, PartialEq)]
pub struct FigurePiece {
    /// The figure it is part of: an index into [`Model::figures`].
    pub figure: usize,
    /// Frame coordinates, in the figure's order.
    pub points: Vec<Point2>,
}

/// The visible pieces of `model`'s figures in the picture `map` (rendered
/// from `model` through `view`), in figure order.
pub fn visible_figures(model: &Model, view: &View, map: &TrapezoidMap) -> Vec<FigurePiece> {
    let mut out = Vec::new();
    if model.figures.is_empty() {
        return out;
    }
    // The regions of every face that has figures, in the map's order (by top).
    let mut faces: HashMap<(u32, u32), Vec<&Region>> = model
        .figures
        .iter()
        .map(|f| ((f.polyhedron, f.face), Vec::new()))
        .collect();
    for r in &map.regions {
        if let Surface::Face { polyhedron, face } = r.surface {
            if let Some(list) = faces.get_mut(&(polyhedron, face)) {
                list.push(r);
            }
        }
    }
    let gap = 1e-9 * map.width.abs().max(map.height.abs()).max(f64::MIN_POSITIVE);
    let (mut found, mut intervals) = (Vec::new(), Vec::new());
    for (index, figure) in model.figures.iter().enumerate() {
        let Some(regions) = faces.get(&(figure.polyhedron, figure.face)) else {
            continue;
        };
        if regions.is_empty() {
            continue;
        }
        // Pieces of this figure, and whether the last one runs on to the
        // end of its segment (so that the next segment's piece from its
        // start continues it).
        let mut pieces: Vec<Vec<Point2>> = Vec::new();
        let mut running = false;
        let mut first_from_start = false;
        let mut segments = 0;
        for (i, [a, b]) in figure.segments().enumerate() {
            segments += 1;
            let Some((p, q, from_start, to_end)) = project(view, a, b) else {
                running = false;
                continue;
            };
            visible_part_into(regions, p, q, gap, &mut found, &mut intervals);
            for (k, &(t0, t1)) in intervals.iter().enumerate() {
                let (s, e) = (lerp(p, q, t0), lerp(p, q, t1));
                let starts = k == 0 && t0 == 0.0 && from_start;
                match pieces.last_mut() {
                    Some(last) if running && starts => push(last, e),
                    _ => {
                        if i == 0 && starts {
                            first_from_start = true;
                        }
                        let mut v = vec![s];
                        push(&mut v, e);
                        pieces.push(v);
                    }
                }
                running = t1 == 1.0 && to_end;
            }
            if intervals.is_empty() {
                running = false;
            }
        }
        // A closed figure seen all the way round its first vertex: the last
        // piece runs on into the first.
        let wraps = figure.closed && segments > 2 && running && first_from_start;
        if wraps && pieces.len() > 1 {
            let first = pieces.remove(0);
            if let Some(last) = pieces.last_mut() {
                for p in first.into_iter().skip(1) {
                    push(last, p);
                }
            }
        } else if wraps && pieces.len() == 1 {
            // Seen whole: closed on the frame too.
            let p = &mut pieces[0];
            if p.len() > 2 && p.first() != p.last() {
                let first = p[0];
                p.push(first);
            }
        }
        for points in pieces {
            if points.len() >= 2 {
                out.push(FigurePiece {
                    figure: index,
                    points,
                });
            }
        }
    }
    out
}

fn lerp(a: Point2, b: Point2, t: f64) -> Point2 {
    Point2::new(a.u + (b.u - a.u) * t, a.v + (b.v - a.v) * t)
}

fn push(v: &mut Vec<Point2>, p: Point2) {
    if v.last() != Some(&p) {
        v.push(p);
    }
}

/// The segment `a b` cut in front of the eye and projected: its ends on the
/// frame, and whether each is the segment's own end (not a cut).
fn project(view: &View, a: Vec3, b: Vec3) -> Option<(Point2, Point2, bool, bool)> {
    if !(a.is_finite() && b.is_finite()) {
        return None;
    }
    let eye = view.camera.eye;
    let near = 1e-6
        * (a - eye)
            .length()
            .max((b - eye).length())
            .max(f64::MIN_POSITIVE);
    let (da, db) = (view.depth(a), view.depth(b));
    if da < near && db < near {
        return None;
    }
    let (mut a2, mut b2) = (a, b);
    if da < near {
        a2 = a.lerp(b, (near - da) / (db - da));
    } else if db < near {
        b2 = b.lerp(a, (near - db) / (da - db));
    }
    let (p, q) = (view.project(a2)?, view.project(b2)?);
    let ok = |p: Point2| p.u.is_finite() && p.v.is_finite();
    (ok(p) && ok(q) && p != q).then_some((p, q, da >= near, db >= near))
}

/// The intervals of `t` in [0, 1] where `p + t (q - p)` is inside one of
/// `regions`, merged where they touch or are closer than `gap` on the
/// frame; in order.
#[cfg(test)]
fn visible_part(regions: &[&Region], p: Point2, q: Point2, gap: f64) -> Vec<(f64, f64)> {
    let (mut found, mut merged) = (Vec::new(), Vec::new());
    visible_part_into(regions, p, q, gap, &mut found, &mut merged);
    merged
}

/// [`visible_part`] into `merged` (cleared first), with `found` for
/// scratch: one pair of buffers for all of a scene's segments.
fn visible_part_into(
    regions: &[&Region],
    p: Point2,
    q: Point2,
    gap: f64,
    found: &mut Vec<(f64, f64)>,
    merged: &mut Vec<(f64, f64)>,
) {
    found.clear();
    merged.clear();
    let (vmin, vmax) = (p.v.min(q.v), p.v.max(q.v));
    let (umin, umax) = (p.u.min(q.u), p.u.max(q.u));
    // Regions are in order of their tops: none from the first below the
    // segment on.
    let end = regions.partition_point(|r| r.top <= vmax);
    for r in &regions[..end] {
        if r.bottom < vmin || r.left[0].min(r.left[1]) > umax || r.right[0].max(r.right[1]) < umin {
            continue;
        }
        if let Some(iv) = clip_to_region(r, p, q, gap) {
            found.push(iv);
        }
    }
    found.sort_by(|x, y| x.0.total_cmp(&y.0));
    let length = (q.u - p.u).hypot(q.v - p.v);
    let eps = if length > 0.0 { gap / length } else { 0.0 };
    for &(t0, t1) in found.iter() {
        match merged.last_mut() {
            Some(last) if t0 <= last.1 + eps => last.1 = last.1.max(t1),
            _ => merged.push((t0, t1)),
        }
    }
    // Snap the ends within the gap to the segment's ends.
    if let Some(first) = merged.first_mut() {
        if first.0 <= eps {
            first.0 = 0.0;
        }
    }
    if let Some(last) = merged.last_mut() {
        if last.1 >= 1.0 - eps {
            last.1 = 1.0;
        }
    }
    merged.retain(|&(t0, t1)| (t1 - t0) * length > gap);
}

/// The interval of `t` where `p + t (q - p)` is in the trapezoid `r`
/// (closed), if it is more than a point. An end at most `eps` outside a
/// side counts as on it (a figure along a face's edge lies on the side of
/// the face's regions, up to rounding); a cut is made on the side itself.
fn clip_to_region(r: &Region, p: Point2, q: Point2, eps: f64) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    // Keeps the t where f0 + t (f1 - f0) >= 0, for f a distance.
    let mut keep = |f0: f64, f1: f64| -> bool {
        if f0 < -eps && f1 < -eps {
            return false;
        }
        if f0 < -eps {
            t0 = t0.max(f0 / (f0 - f1));
        } else if f1 < -eps {
            t1 = t1.min(f0 / (f0 - f1));
        }
        true
    };
    // Right of the left side, left of the right side (v grows downwards):
    // the distance to the side's line, positive on the right of it.
    // (Each side's length taken once for both ends.)
    let side = |x0: f64, x1: f64| {
        let (du, dv) = (x1 - x0, r.bottom - r.top);
        let len = du.hypot(dv);
        move |s: Point2| (du * (s.v - r.top) - dv * (s.u - x0)) / len
    };
    let ok = keep(p.v - r.top, q.v - r.top)
        && keep(r.bottom - p.v, r.bottom - q.v)
        && {
            let left = side(r.left[0], r.left[1]);
            keep(-left(p), -left(q))
        }
        && {
            let right = side(r.right[0], r.right[1]);
            keep(right(p), right(q))
        };
    (ok && t0 < t1).then_some((t0, t1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spans::Light;

    fn region(top: f64, bottom: f64, left: [f64; 2], right: [f64; 2], face: u32) -> Region {
        Region {
            top,
            bottom,
            left,
            right,
            left_side: 0,
            right_side: 1,
            left_line: None,
            right_line: None,
            surface: Surface::Face {
                polyhedron: 0,
                face,
            },
            light: Light::Shade,
            darkness: 1.0,
        }
    }

    #[test]
    fn a_segment_is_clipped_to_its_faces_regions_and_merged() {
        // Two regions of face 0 side by side (a slanted side between), one
        // of face 1 to the right.
        let a = region(0.0, 10.0, [0.0, 0.0], [4.0, 6.0], 0);
        let b = region(0.0, 10.0, [4.0, 6.0], [8.0, 8.0], 0);
        let c = region(0.0, 10.0, [8.0, 8.0], [12.0, 12.0], 1);
        let list = [&a, &b];
        let got = visible_part(&list, Point2::new(-2.0, 5.0), Point2::new(10.0, 5.0), 1e-9);
        assert_eq!(got.len(), 1);
        let (t0, t1) = got[0];
        assert!((t0 - 2.0 / 12.0).abs() < 1e-12 && (t1 - 10.0 / 12.0).abs() < 1e-12);
        // A slanted segment through a trapezoid's slanted side.
        let got = visible_part(&[&a], Point2::new(0.0, 0.0), Point2::new(8.0, 10.0), 1e-9);
        // u = 0.8 v meets the side u = 4 + 0.2 v at v = 20/3.
        assert_eq!(got.len(), 1);
        assert!((got[0].1 - 2.0 / 3.0).abs() < 1e-12, "{got:?}");
        // Not the other face's region.
        assert!(clip_to_region(&c, Point2::new(0.0, 5.0), Point2::new(7.9, 5.0), 1e-9).is_none());
        // Along a slanted side, a rounding outside: kept.
        let along = visible_part(
            &[&a],
            Point2::new(4.0 - 1e-12, 0.0),
            Point2::new(6.0 - 1e-12, 10.0),
            1e-9,
        );
        assert_eq!(along, vec![(0.0, 1.0)]);
        // Above and below: nothing.
        assert!(
            visible_part(&list, Point2::new(1.0, -3.0), Point2::new(5.0, -1.0), 1e-9).is_empty()
        );
    }

    #[test]
    fn gaps_of_rounding_close_and_real_gaps_stay() {
        let a = region(0.0, 1.0, [0.0, 0.0], [1.0, 1.0], 0);
        let b = region(0.0, 1.0, [1.0 + 1e-13, 1.0 + 1e-13], [2.0, 2.0], 0);
        let c = region(0.0, 1.0, [2.5, 2.5], [3.0, 3.0], 0);
        let got = visible_part(
            &[&a, &b, &c],
            Point2::new(0.0, 0.5),
            Point2::new(3.0, 0.5),
            1e-9,
        );
        assert_eq!(got.len(), 2, "{got:?}");
        assert_eq!(got[0].0, 0.0);
        assert_eq!(got[1].1, 1.0);
    }
}
