//! The bands: the picture as an exact trapezoid map ([`Bands`]).
//!
//! The event sweep (`sweep.rs`) finds the picture's regions: scanlines at
//! every vertex of a frame polygon that can show and at every crossing of
//! two lines that can change the picture, so that between two successive
//! event lines every region is a trapezoid between two edges that span the
//! band (`docs/algorithm.md`, "Bands", says why those events suffice), each
//! kept from where it begins to where it ends. This file evaluates their
//! sides into a [`TrapezoidMap`], and its [`Bands`] view.
//!
//! **Band tolerance** ([`BAND_TOLERANCE`], 1e-9 of the frame's larger
//! side): two event lines closer than this are one; a crossing closer than
//! this to a band's border, or whose two boundaries are never farther than
//! this apart on the wrong side, is not an event; and a region narrower
//! than this at both its top and its bottom is contact, not picture (a
//! block's shadow on the block it stands on, the rounding gap between two
//! bricks of a grid): it is given to its neighbour.

use super::project::edge_u;
use super::scan::{EdgeRef, HORIZON, NO_EDGE};
use super::sweep::{Sweep, RIGHT};
use super::Renderer;
use crate::bands::{Bands, Region, TrapezoidMap};
use crate::geom::Line2;
use crate::spans::{Light, Surface};

pub use crate::bands::BAND_TOLERANCE;

impl Renderer<'_> {
    /// The picture as its maximal trapezoids ([`TrapezoidMap`]).
    pub fn trapezoids(&self) -> TrapezoidMap {
        let (w, h) = (self.view.frame.width, self.view.frame.height);
        let pieces = Sweep::new(self).run();
        let regions: Vec<Region> = pieces
            .iter()
            .map(|p| {
                let at = |e: EdgeRef, v: f64| {
                    let u = self.u_of(e, v);
                    if u.is_nan() {
                        0.0
                    } else {
                        u.clamp(0.0, w)
                    }
                };
                let left = [at(p.left, p.top), at(p.left, p.bottom)];
                let right = [
                    at(p.right, p.top).max(left[0]),
                    at(p.right, p.bottom).max(left[1]),
                ];
                Region {
                    top: p.top,
                    bottom: p.bottom,
                    left,
                    right,
                    left_side: p.left,
                    right_side: p.right,
                    left_line: self.side_line(p.left),
                    right_line: self.side_line(p.right),
                    surface: p.surface,
                    // The sweep's ground shadow regions are named by their
                    // left edge (`union_runs`): the ground names no caster.
                    light: match (p.surface, p.light) {
                        (Surface::Ground, Light::Shadow { .. }) => Light::GROUND_SHADOW,
                        (_, light) => light,
                    },
                    darkness: p.darkness.clamp(0.0, 1.0),
                }
            })
            .collect();
        // In order of top, then left, ties in the sweep's order (sorted as
        // small keys: a region is six times the size).
        let mut order: Vec<(f64, f64, u32)> = regions
            .iter()
            .enumerate()
            .map(|(i, r)| (r.top, r.left[0], i as u32))
            .collect();
        order.sort_unstable_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then(a.1.total_cmp(&b.1))
                .then(a.2.cmp(&b.2))
        });
        let regions: Vec<Region> = order.iter().map(|o| regions[o.2 as usize]).collect();
        TrapezoidMap {
            width: w,
            height: h,
            regions,
        }
    }

    /// The picture as bands of trapezoids ([`Bands`]), with band borders
    /// also at every `device_lines` value inside the frame (the printer's
    /// cell-row borders; values outside `(0, height)` are ignored).
    pub fn bands(&self, device_lines: &[f64]) -> Bands {
        self.trapezoids().bands(device_lines)
    }

    /// `u` of the edge `e` at `v` (the frame's sides for [`NO_EDGE`] and
    /// the right side).
    fn u_of(&self, e: EdgeRef, v: f64) -> f64 {
        match e {
            NO_EDGE => 0.0,
            RIGHT => self.view.frame.width,
            HORIZON => match self.ground {
                // As the scan takes the ground's extent on a line.
                Some(g) => -(g.horizon.b * v + g.horizon.c) / g.horizon.a,
                None => 0.0,
            },
            _ => edge_u(&self.edges[e as usize], v),
        }
    }

    /// The line of a side's edge.
    fn side_line(&self, e: EdgeRef) -> Option<Line2> {
        match e {
            NO_EDGE | RIGHT => None,
            HORIZON => self.ground.and_then(|g| g.edge),
            _ => Some(self.edges[e as usize].line),
        }
    }
}
