//! Plot paths: polylines ordered for little pen-up travel.
//!
//! Greedy nearest neighbour with reversal: from the pen's position, the
//! next polyline is the one with the nearest end (either end; a polyline
//! entered at its last point is drawn reversed). Ends are found through a
//! uniform grid, so ordering n polylines costs about n log n. A polyline
//! that starts where the previous one ended is appended to it (one stroke).

use crate::boundary::{dist, Polyline};
use halftone::Point2;

/// A polyline drawn with one pen.
#[derive(Clone, Debug, PartialEq)]
pub struct Stroke {
    /// Pen number, 1 to 8.
    pub pen: u32,
    /// The tone the stroke belongs to (its SVG layer).
    pub tone: u32,
    /// At least two points, consecutive points distinct.
    pub points: Vec<Point2>,
}

/// Pen-down and pen-up distances of a plot, in frame units (mm).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathStats {
    /// Total length drawn.
    pub pen_down: f64,
    /// Total travel with the pen up, from `start` to the first stroke and
    /// between strokes (pen changes included).
    pub pen_up: f64,
    /// Number of strokes (pen-down runs).
    pub strokes: usize,
}

/// Orders `polylines` for pen `pen_of(tone)`: strokes grouped by pen
/// (ascending), each group ordered greedily from `start`, where the pen
/// starts.
pub fn order(
    polylines: Vec<Polyline>,
    pen_of: impl Fn(u32) -> u32,
    start: Point2,
) -> (Vec<Stroke>, PathStats) {
    let mut by_pen: std::collections::BTreeMap<u32, Vec<Polyline>> = Default::default();
    for p in polylines {
        if p.points.len() >= 2 {
            by_pen.entry(pen_of(p.tone)).or_default().push(p);
        }
    }
    let mut out: Vec<Stroke> = Vec::new();
    let mut stats = PathStats::default();
    let mut at = start;
    for (pen, group) in by_pen {
        for (p, reversed) in greedy(&group, at) {
            let mut pts = group[p].points.clone();
            if reversed {
                pts.reverse();
            }
            stats.pen_up += dist(at, pts[0]);
            stats.pen_down += group[p].length();
            at = *pts.last().unwrap_or(&at);
            match out.last_mut() {
                Some(s)
                    if s.pen == pen
                        && s.tone == group[p].tone
                        && s.points.last() == pts.first() =>
                {
                    s.points.extend_from_slice(&pts[1..]);
                }
                _ => out.push(Stroke {
                    pen,
                    tone: group[p].tone,
                    points: pts,
                }),
            }
        }
    }
    stats.strokes = out.len();
    (out, stats)
}

/// The visiting order (index, reversed) of `polys` from `start`.
fn greedy(polys: &[Polyline], start: Point2) -> Vec<(usize, bool)> {
    let n = polys.len();
    if n == 0 {
        return Vec::new();
    }
    let ends: Vec<[Point2; 2]> = polys
        .iter()
        .map(|p| [p.points[0], *p.points.last().unwrap_or(&p.points[0])])
        .collect();
    let (mut lo, mut hi) = (start, start);
    for e in ends.iter().flatten() {
        lo = Point2::new(lo.u.min(e.u), lo.v.min(e.v));
        hi = Point2::new(hi.u.max(e.u), hi.v.max(e.v));
    }
    let side = ((hi.u - lo.u).max(hi.v - lo.v) / (n as f64).sqrt()).max(1e-6);
    let cols = (((hi.u - lo.u) / side) as usize + 1).min(4096);
    let rows = (((hi.v - lo.v) / side) as usize + 1).min(4096);
    let side_u = ((hi.u - lo.u) / cols as f64).max(1e-9);
    let side_v = ((hi.v - lo.v) / rows as f64).max(1e-9);
    let cell = |p: Point2| -> (usize, usize) {
        let c = (((p.u - lo.u) / side_u) as usize).min(cols - 1);
        let r = (((p.v - lo.v) / side_v) as usize).min(rows - 1);
        (c, r)
    };
    let mut grid: Vec<Vec<(usize, u8)>> = vec![Vec::new(); cols * rows];
    for (i, e) in ends.iter().enumerate() {
        for (k, p) in e.iter().enumerate() {
            let (c, r) = cell(*p);
            grid[r * cols + c].push((i, k as u8));
        }
    }
    let mut used = vec![false; n];
    let mut order = Vec::with_capacity(n);
    let mut at = start;
    let ring_size = side_u.min(side_v);
    for _ in 0..n {
        let (c0, r0) = cell(at);
        let mut best: Option<(f64, usize, u8)> = None;
        let max_ring = cols.max(rows);
        for ring in 0..=max_ring {
            if let Some((d, _, _)) = best {
                if d < (ring as f64 - 1.0).max(0.0) * ring_size {
                    break;
                }
            }
            let (rl, rh) = (r0.saturating_sub(ring), (r0 + ring).min(rows - 1));
            let (cl, ch) = (c0.saturating_sub(ring), (c0 + ring).min(cols - 1));
            for r in rl..=rh {
                for c in cl..=ch {
                    let edge = r + ring == r0 || r == r0 + ring || c + ring == c0 || c == c0 + ring;
                    if !edge {
                        continue;
                    }
                    let bucket = &mut grid[r * cols + c];
                    bucket.retain(|(i, _)| !used[*i]);
                    for &(i, k) in bucket.iter() {
                        let d = dist(at, ends[i][k as usize]);
                        if best.is_none_or(|(b, bi, bk)| d < b || (d == b && (i, k) < (bi, bk))) {
                            best = Some((d, i, k));
                        }
                    }
                }
            }
        }
        let Some((_, i, k)) = best else { break };
        used[i] = true;
        order.push((i, k == 1));
        at = ends[i][1 - k as usize];
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pl(pts: &[(f64, f64)]) -> Polyline {
        Polyline {
            tone: 1,
            points: pts.iter().map(|&(u, v)| Point2::new(u, v)).collect(),
        }
    }

    #[test]
    fn greedy_reverses_and_chains() {
        let p = vec![
            pl(&[(10.0, 0.0), (20.0, 0.0)]),
            pl(&[(5.0, 0.0), (1.0, 0.0)]),
            pl(&[(5.0, 0.0), (10.0, 0.0)]),
        ];
        let (s, st) = order(p, |_| 1, Point2::new(0.0, 0.0));
        assert_eq!(s.len(), 1, "{s:?}");
        let u: Vec<f64> = s[0].points.iter().map(|p| p.u).collect();
        assert_eq!(u, vec![1.0, 5.0, 10.0, 20.0]);
        assert_eq!(st.pen_up, 1.0);
        assert_eq!(st.pen_down, 19.0);
    }

    #[test]
    fn greedy_visits_everything_once_and_beats_input_order() {
        // A scattered set in a fixed pseudo-random order.
        let mut x: u64 = 12345;
        let mut rnd = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 * 100.0
        };
        let polys: Vec<Polyline> = (0..500)
            .map(|_| {
                let (u, v) = (rnd(), rnd());
                pl(&[(u, v), (u + 1.0, v + 0.5)])
            })
            .collect();
        let mut naive = 0.0;
        let mut at = Point2::new(0.0, 0.0);
        for p in &polys {
            naive += dist(at, p.points[0]);
            at = p.points[1];
        }
        let down: f64 = polys.iter().map(|p| p.length()).sum();
        let (s, st) = order(polys, |_| 1, Point2::new(0.0, 0.0));
        assert_eq!(s.len(), 500);
        assert!((st.pen_down - down).abs() < 1e-9);
        assert!(st.pen_up < naive / 3.0, "{} vs {naive}", st.pen_up);
    }

    #[test]
    fn pens_are_grouped() {
        let mut a = pl(&[(0.0, 0.0), (1.0, 0.0)]);
        a.tone = 3;
        let b = pl(&[(2.0, 0.0), (3.0, 0.0)]);
        let (s, _) = order(vec![a, b], |t| t, Point2::new(0.0, 0.0));
        assert_eq!(s.iter().map(|s| s.pen).collect::<Vec<_>>(), vec![1, 3]);
    }
}
