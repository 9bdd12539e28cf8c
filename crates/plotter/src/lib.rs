//! # plotter
//!
//! The XY pen plotter of umbra: the exact picture
//! ([`halftone::TrapezoidMap`]) to
//! iso-illuminance boundary polylines (the paper's "boundary lines of planes
//! which have same illuminance"), plot paths ordered for little pen-up
//! travel, HPGL and SVG writers, an HPGL reader and a plot emulator.
//!
//! ```text
//! Model --halftone::render_trapezoids--> TrapezoidMap
//!       --boundary::trace (+ hatch::hatch, + space::visible_lines,
//!         + figures::figure_lines)--> polylines
//!       --path::clip_to_frame, tagged with their LineKind--> lines
//!       --path::order--> Drawing --hpgl::write / svg::write--> bytes
//! Drawing + Device --timing::timeline--> timed steps, plotting time
//! HPGL bytes --hpgl::parse--> hpgl::Plot --emulate::render--> Pixmap
//! ```
//!
//! # Example
//!
//! ```
//! use halftone::{parse_str, resolve, Frame, ResolveOptions, View};
//! use plotter::{hpgl, plot, Device, PlotOptions};
//!
//! let scene = parse_str("box { size 2 2 1 }", std::path::Path::new("<example>"))?;
//! let model = resolve(&scene, &ResolveOptions { frame: Frame::PLOTTER, tones: 10 })?;
//! let view = View::new(&model.camera, Frame::PLOTTER);
//! let drawing = plot(&model, &view, &PlotOptions::DEFAULT);
//! let placement = Device::DEFAULT.place(Frame::PLOTTER.width, Frame::PLOTTER.height);
//! let mut out = Vec::new();
//! hpgl::write(&mut out, &drawing, &placement).unwrap();
//! let text = String::from_utf8(out).unwrap();
//! assert!(text.starts_with("IN;") && text.trim_end().ends_with("SP0;"));
//! # Ok::<(), halftone::Error>(())
//! ```
//!
//! # Accuracy
//!
//! Exact: the bands are the picture as trapezoids whose sides lie on the
//! edges' frame lines, so every boundary point is on a true tone boundary
//! (corners where several sides meet are merged within the band
//! tolerance, [`halftone::render::BAND_TOLERANCE`], 1e-9 of the frame).
//! Curved solids are drawn as the facets `detail` gives them. Collinear
//! points are dropped within 1e-7 mm. See `docs/plotter.md`.
//!
//! # Dependencies
//!
//! - `nom`: the HPGL reader (the workspace's parser library).
//! - `tiny-skia`: the plot emulator's rasterizer; `image`: PNG encoding
//!   of its pixmaps (tiny-skia is built without its PNG feature).
//! - `itoa`: the HPGL writer's integers (already in the build, through
//!   serde_json; `format!` per coordinate pair was 4 % of a small plot).

#![forbid(unsafe_code)]

pub mod boundary;
pub mod device;
pub mod emulate;
pub mod figures;
pub mod hatch;
pub mod hpgl;
pub mod paint;
pub mod path;
pub mod pdf;
pub mod serial;
pub mod space;
pub mod svg;
pub mod timing;
pub mod twoopt;

pub use boundary::{Polyline, TraceOptions};
pub use device::{Device, Placement};
pub use path::{LineKind, PathStats, Stroke};

use halftone::{Bands, Model, Point2, TrapezoidMap, View};

/// What to plot and how.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct PlotOptions {
    /// Tones and outline (default: 10 tones, no outline).
    pub trace: TraceOptions,
    /// Fill each tone with hatch lines (default false).
    pub hatch: bool,
    /// One pen per tone, the tones spread evenly over the [`pens`]
    /// ([`PlotOptions::pen`]); default false: pen 1 for every tone.
    ///
    /// [`pens`]: PlotOptions::pens
    pub pen_per_tone: bool,
    /// The pens the plotter holds, at least 1 (default 6, the HP 7475A's;
    /// [`Device::pens`]): no stroke gets a pen number above it.
    pub pens: u32,
    /// The pen for lines in space (default `None`: the darkest tone's pen);
    /// a pen above [`PlotOptions::pens`] is taken as the last pen.
    pub space_pen: Option<u32>,
    /// Draw the figures on faces (default true).
    pub figures: bool,
    /// The pen for figures (default `None`: the darkest tone's pen); a pen
    /// above [`PlotOptions::pens`] is taken as the last pen.
    pub figure_pen: Option<u32>,
    /// Pen width, mm (default 0.3): SVG stroke width and hatch spacing.
    pub pen_width: f64,
    /// Improve the greedy stroke order by 2-opt and Or-opt (default true;
    /// [`path::order_with`]). Off: the same strokes in greedy order, with
    /// more pen-up travel, for pictures that are only looked at.
    pub improve_order: bool,
}

impl PlotOptions {
    /// The defaults.
    pub const DEFAULT: PlotOptions = PlotOptions {
        trace: TraceOptions::DEFAULT,
        hatch: false,
        pen_per_tone: false,
        pens: Device::DEFAULT.pens,
        space_pen: None,
        figures: true,
        figure_pen: None,
        pen_width: 0.3,
        improve_order: true,
    };
    pub fn with_tones(mut self, tones: u32) -> Self {
        self.trace = self.trace.with_tones(tones);
        self
    }
    pub fn with_outline(mut self, outline: bool) -> Self {
        self.trace = self.trace.with_outline(outline);
        self
    }
    pub fn with_hatch(mut self, hatch: bool) -> Self {
        self.hatch = hatch;
        self
    }
    pub fn with_pen_per_tone(mut self, on: bool) -> Self {
        self.pen_per_tone = on;
        self
    }
    pub fn with_pen_width(mut self, mm: f64) -> Self {
        self.pen_width = mm;
        self
    }
    /// Sets the pen count (at least 1).
    pub fn with_pens(mut self, pens: u32) -> Self {
        self.pens = pens.max(1);
        self
    }
    /// Sets the pen count to `device`'s.
    pub fn with_device(self, device: &Device) -> Self {
        self.with_pens(device.pens)
    }
    /// Sets the pen for lines in space (`None`: the darkest tone's).
    pub fn with_space_pen(mut self, pen: Option<u32>) -> Self {
        self.space_pen = pen;
        self
    }
    /// Draws the figures on faces, or not.
    pub fn with_figures(mut self, on: bool) -> Self {
        self.figures = on;
        self
    }
    /// Improves the stroke order (2-opt, Or-opt), or keeps the greedy one.
    pub fn with_improve_order(mut self, on: bool) -> Self {
        self.improve_order = on;
        self
    }
    /// Sets the pen for figures (`None`: the darkest tone's).
    pub fn with_figure_pen(mut self, pen: Option<u32>) -> Self {
        self.figure_pen = pen;
        self
    }

    /// The pen for tone `t` (of T = `trace.tones`, with P = `pens`): pen 1
    /// for every tone without [`PlotOptions::pen_per_tone`]; with it, the
    /// tones spread evenly over the pens in order, the darkest on pen P:
    /// `1 + floor(t P / T)` when T >= P (each pen takes floor(T / P) or
    /// ceil(T / P) neighbouring tones, every pen is used), and
    /// `1 + floor(t (P - 1) / (T - 1))` when T < P (one pen per tone,
    /// from pen 1 to pen P). Always in `1..=P`.
    pub fn pen(&self, t: u32) -> u32 {
        if !self.pen_per_tone {
            return 1;
        }
        let tones = u64::from(self.trace.tones.max(2));
        let pens = u64::from(self.pens.max(1));
        let t = u64::from(t).min(tones - 1);
        let pen = if tones >= pens {
            1 + t * pens / tones
        } else {
            1 + t * (pens - 1) / (tones - 1)
        };
        pen as u32
    }

    /// The pen for a line of kind `kind` and tone `t`: the tone's pen
    /// ([`PlotOptions::pen`]) for boundaries and hatch; for lines in space
    /// [`PlotOptions::space_pen`] and for figures
    /// [`PlotOptions::figure_pen`], by default the darkest tone's pen.
    /// Always in `1..=pens`.
    pub fn pen_for(&self, kind: LineKind, t: u32) -> u32 {
        let own = |pen: Option<u32>| match pen {
            Some(p) => p.clamp(1, self.pens.max(1)),
            None => self.pen(self.trace.tones.saturating_sub(1)),
        };
        match kind {
            LineKind::Boundary | LineKind::Hatch => self.pen(t),
            LineKind::Space => own(self.space_pen),
            LineKind::Figure => own(self.figure_pen),
        }
    }
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions::DEFAULT
    }
}

/// A finished plot in frame coordinates (mm, v down), ready to write.
///
/// # Guarantees
///
/// As made by [`plot`] and [`plot_bands`]: every stroke point is inside the
/// frame, `0 <= u <= width` and `0 <= v <= height` (lines are clipped to it,
/// [`path::clip_to_frame`]), and every pen is in `1..=PlotOptions::pens`; so
/// a [`Placement`] of the frame on a device keeps the whole plot inside the
/// device's hard-clip limits.
pub struct Drawing {
    /// Frame size, mm.
    pub width: f64,
    pub height: f64,
    /// Tone steps.
    pub tones: u32,
    /// Pen width, mm.
    pub pen_width: f64,
    /// Strokes in plotting order.
    pub strokes: Vec<Stroke>,
    /// Pen-down and pen-up distances, mm.
    pub stats: PathStats,
}

/// A 250 x 180 mm, 10-tone drawing of `strokes`, for unit tests.
#[cfg(test)]
pub(crate) fn test_drawing(strokes: Vec<Stroke>) -> Drawing {
    Drawing {
        width: 250.0,
        height: 180.0,
        tones: 10,
        pen_width: 0.3,
        strokes,
        stats: PathStats::default(),
    }
}

/// The drawing of already rendered `bands` (see [`plot_trapezoids`]).
pub fn plot_bands(bands: &Bands, options: &PlotOptions, extra: Vec<Polyline>) -> Drawing {
    plot_trapezoids(&TrapezoidMap::from(bands), options, extra)
}

/// The drawing of an already rendered picture (boundaries, and hatch if
/// asked), plus `extra` polylines (lines in space, [`LineKind::Space`]);
/// everything is clipped to the frame.
pub fn plot_trapezoids(map: &TrapezoidMap, options: &PlotOptions, extra: Vec<Polyline>) -> Drawing {
    plot_lines(
        map,
        options,
        extra.into_iter().map(|p| (LineKind::Space, p)).collect(),
    )
}

/// The drawing of an already rendered picture (boundaries, and hatch if
/// asked), plus `extra` polylines of their kinds (lines in space,
/// figures); everything is clipped to the frame, and all of it ordered
/// together ([`path::order`]).
pub fn plot_lines(
    map: &TrapezoidMap,
    options: &PlotOptions,
    extra: Vec<(LineKind, Polyline)>,
) -> Drawing {
    let mut lines: Vec<(LineKind, Polyline)> = Vec::new();
    let (w, h) = (map.width, map.height);
    let mut add = |kind: LineKind, polys: Vec<Polyline>| {
        for p in polys {
            lines.extend(path::clip_to_frame(p, w, h).into_iter().map(|p| (kind, p)));
        }
    };
    add(LineKind::Boundary, boundary::trace(map, &options.trace));
    if options.hatch {
        add(
            LineKind::Hatch,
            hatch::hatch(map, &options.trace, options.pen_width),
        );
    }
    for (kind, p) in extra {
        add(kind, vec![p]);
    }
    let (strokes, stats) = path::order_with(
        lines,
        |kind, t| options.pen_for(kind, t),
        Point2::new(0.0, map.height),
        options.improve_order,
    );
    Drawing {
        width: map.width,
        height: map.height,
        tones: options.trace.tones,
        pen_width: options.pen_width,
        strokes,
        stats,
    }
}

/// Renders `model` through `view` (the picture's maximal trapezoids) and
/// plots it, with the model's lines in space (hidden parts removed,
/// [`LineKind::Space`]) and, unless [`PlotOptions::figures`] is off, its
/// figures on faces where their faces are seen ([`LineKind::Figure`]),
/// both in the darkest tone.
pub fn plot(model: &Model, view: &View, options: &PlotOptions) -> Drawing {
    plot_map(
        model,
        view,
        &halftone::render_trapezoids(model, view),
        options,
    )
}

/// [`plot`] of an already rendered picture: `map` is
/// `halftone::render_trapezoids(model, view)` (so a caller can time the
/// render and the drawing apart).
pub fn plot_map(model: &Model, view: &View, map: &TrapezoidMap, options: &PlotOptions) -> Drawing {
    let tone = options.trace.tones.saturating_sub(1);
    let mut extra: Vec<(LineKind, Polyline)> = space::visible_lines(model, view, tone)
        .into_iter()
        .map(|p| (LineKind::Space, p))
        .collect();
    if options.figures {
        extra.extend(
            figures::figure_lines(model, view, map, tone)
                .into_iter()
                .map(|p| (LineKind::Figure, p)),
        );
    }
    plot_lines(map, options, extra)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paint::{self, Polygon};
    use halftone::Surface;

    fn pens(options: &PlotOptions) -> Vec<u32> {
        (0..options.trace.tones).map(|t| options.pen(t)).collect()
    }

    /// Issue 12, item 14: the 7475A holds 6 pens, and `--pen-per-tone`
    /// asked for pens 7 and 8.
    #[test]
    fn issue12_14_tones_map_onto_the_pens_the_device_has() {
        let o = PlotOptions::DEFAULT.with_pen_per_tone(true);
        assert_eq!(o.pens, 6);
        assert_eq!(pens(&o), vec![1, 1, 2, 2, 3, 4, 4, 5, 5, 6]);
        let o8 = o.with_device(&Device::by_name("7550a-a4").unwrap());
        assert_eq!(pens(&o8), vec![1, 1, 2, 3, 4, 5, 5, 6, 7, 8]);
        assert_eq!(pens(&o.with_tones(3)), vec![1, 3, 6]);
        assert_eq!(pens(&PlotOptions::DEFAULT), vec![1; 10]);
        for p in 1..=8 {
            for t in 2..=256 {
                let o = PlotOptions::DEFAULT
                    .with_pen_per_tone(true)
                    .with_pens(p)
                    .with_tones(t);
                let got = pens(&o);
                assert!(got.iter().all(|&q| (1..=p).contains(&q)), "{p} {t}");
                assert!(got.windows(2).all(|w| w[0] <= w[1]), "{p} {t}");
                assert_eq!(*got.last().unwrap(), p, "darkest on the last pen");
                if t >= p {
                    let mut used = got.clone();
                    used.dedup();
                    assert_eq!(used, (1..=p).collect::<Vec<_>>(), "every pen used");
                }
            }
        }
    }

    #[test]
    fn lines_in_space_get_the_darkest_tones_pen_or_their_own() {
        let o = PlotOptions::DEFAULT;
        assert_eq!(o.pen_for(LineKind::Space, 9), 1);
        let o = o.with_pen_per_tone(true);
        assert_eq!(o.pen_for(LineKind::Space, 9), 6);
        assert_eq!(o.pen_for(LineKind::Space, 0), 6);
        assert_eq!(o.pen_for(LineKind::Hatch, 0), 1);
        let o = o.with_space_pen(Some(2));
        assert_eq!(o.pen_for(LineKind::Space, 9), 2);
        assert_eq!(o.pen_for(LineKind::Boundary, 9), 6);
        assert_eq!(o.with_space_pen(Some(7)).pen_for(LineKind::Space, 9), 6);
    }

    /// Issue 12, item 6: whatever the lines, the drawing stays in its frame,
    /// cut at the frame's sides (not clamped: the inside keeps its shape).
    #[test]
    fn issue12_6_lines_leaving_the_frame_are_clipped_to_it() {
        let sq = Polygon {
            points: vec![
                Point2::new(10.0, 10.0),
                Point2::new(30.0, 10.0),
                Point2::new(30.0, 30.0),
                Point2::new(10.0, 30.0),
            ],
            darkness: 0.55,
            surface: Surface::Ground,
        };
        let bands = paint::bands(60.0, 40.0, &[sq]);
        let extra = vec![
            Polyline {
                tone: 9,
                points: vec![Point2::new(-10.0, -10.0), Point2::new(70.0, 50.0)],
            },
            Polyline {
                tone: 9,
                points: vec![Point2::new(-5.0, 20.0), Point2::new(-1.0, 25.0)],
            },
        ];
        let options = PlotOptions::DEFAULT.with_hatch(true).with_outline(true);
        let d = plot_bands(&bands, &options, extra);
        for s in &d.strokes {
            for p in &s.points {
                assert!(
                    (0.0..=60.0).contains(&p.u) && (0.0..=40.0).contains(&p.v),
                    "{s:?}"
                );
            }
        }
        let space: Vec<&Stroke> = d
            .strokes
            .iter()
            .filter(|s| s.kind == LineKind::Space)
            .collect();
        assert_eq!(space.len(), 1, "{space:?}");
        let mut ends = [space[0].points[0], *space[0].points.last().unwrap()];
        ends.sort_by(|a, b| a.v.total_cmp(&b.v));
        let want = [Point2::new(10.0 / 3.0, 0.0), Point2::new(170.0 / 3.0, 40.0)];
        for (g, w) in ends.iter().zip(want) {
            assert!((g.u - w.u).abs() < 1e-9 && g.v == w.v, "{ends:?}");
        }
        assert!(d.strokes.iter().any(|s| s.kind == LineKind::Hatch));
        assert!(d.strokes.iter().any(|s| s.kind == LineKind::Boundary));
    }
}
