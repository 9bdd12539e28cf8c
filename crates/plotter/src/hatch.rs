//! Hatch fill: a plot as a half-tone picture. Each tone t >= 1 is filled
//! with horizontal lines `spacing(t)` apart, darker tones denser; the lines
//! are the tone's own spans on the scanline nearest to each hatch position,
//! so they are clipped to the tone's region exactly along the scanline.

use crate::boundary::{class, Polyline, TraceOptions};
use halftone::{Point2, Spans};

/// Hatch spacing (mm) for tone `t` of `tones` with a pen `pen_width` mm
/// wide: the inked fraction `pen_width / spacing` is the tone's mean
/// darkness `(t + 0.5) / tones`. Tone 0 (paper) gets no hatch.
pub fn spacing(t: u32, tones: u32, pen_width: f64) -> Option<f64> {
    (t > 0).then(|| pen_width.max(0.01) * tones as f64 / (t as f64 + 0.5))
}

/// Hatch lines for every tone >= 1 of `spans`.
pub fn hatch(spans: &Spans, options: &TraceOptions, pen_width: f64) -> Vec<Polyline> {
    let mut out = Vec::new();
    let n = spans.len();
    if n == 0 {
        return out;
    }
    for t in 1..options.tones {
        let Some(s) = spacing(t, options.tones, pen_width) else {
            continue;
        };
        let mut v = s / 2.0;
        let mut last: Option<usize> = None;
        while v < spans.height {
            // Nearest scanline.
            let i = spans.lines.partition_point(|&l| l < v).min(n - 1);
            let i = if i > 0 && (spans.lines[i - 1] - v).abs() < (spans.lines[i] - v).abs() {
                i - 1
            } else {
                i
            };
            v += s;
            if last == Some(i) {
                continue;
            }
            last = Some(i);
            let (y, line) = spans.line(i);
            let mut run: Option<f64> = None;
            for (k, sp) in line.iter().enumerate() {
                let mine = class(sp, options).tone == t;
                if mine && run.is_none() {
                    run = Some(sp.x0);
                }
                let ends = run.is_some() && (!mine || k + 1 == line.len());
                if ends {
                    let x0 = run.take().unwrap_or(sp.x0);
                    let x1 = if mine { sp.x1 } else { sp.x0 };
                    if x1 > x0 {
                        out.push(Polyline {
                            tone: t,
                            points: vec![Point2::new(x0, y), Point2::new(x1, y)],
                        });
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paint::{self, Polygon};
    use halftone::{ScanPlan, Surface};

    #[test]
    fn darker_is_denser_and_clipped_to_the_region() {
        let sq = |u: f64, d: f64| Polygon {
            points: vec![
                Point2::new(u, 10.0),
                Point2::new(u + 20.0, 10.0),
                Point2::new(u + 20.0, 30.0),
                Point2::new(u, 30.0),
            ],
            darkness: d,
            surface: Surface::Ground,
        };
        let spans = paint::spans(
            60.0,
            40.0,
            &ScanPlan::uniform(40.0, 200),
            &[sq(5.0, 0.25), sq(35.0, 0.95)],
        );
        let h = hatch(&spans, &TraceOptions::DEFAULT, 0.3);
        let light: Vec<_> = h.iter().filter(|p| p.tone == 2).collect();
        let dark: Vec<_> = h.iter().filter(|p| p.tone == 9).collect();
        assert!(
            dark.len() > 3 * light.len(),
            "{} vs {}",
            dark.len(),
            light.len()
        );
        for p in &h {
            let (a, b) = (p.points[0], p.points[1]);
            assert!(a.v > 10.0 && a.v < 30.0);
            assert!(
                (a.u == 5.0 && b.u == 25.0) || (a.u == 35.0 && b.u == 55.0),
                "{p:?}"
            );
        }
    }
}
