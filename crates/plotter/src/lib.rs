//! # plotter
//!
//! The XY pen plotter of umbra: scanline [`halftone::Spans`] to
//! iso-illuminance boundary polylines (the paper's "boundary lines of planes
//! which have same illuminance"), plot paths ordered for little pen-up
//! travel, HPGL and SVG writers, an HPGL reader and a plot emulator.
//!
//! ```text
//! Model --halftone::render(uniform plan)--> Spans
//!       --boundary::trace (+ hatch::hatch, + space::visible_lines)--> polylines
//!       --path::order--> Drawing --hpgl::write / svg::write--> bytes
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
//! Boundary points on edges that scanlines cross are exact (span ends are
//! exact, corners between scanlines are intersections of the two edges'
//! lines); an edge that no scanline crosses (a horizontal edge, or the tip
//! of a region shorter than the scanline spacing) is placed in the middle
//! of its band, at most half the spacing from where it is. At the default
//! density of [`DEFAULT_DENSITY`] scanlines per mm that is 0.1 mm. All
//! collinearity decisions use 1e-7 mm. See `docs/plotter.md`.
//!
//! # Dependencies
//!
//! - `nom`: the HPGL reader (the workspace's parser library).
//! - `tiny-skia`: the plot emulator's rasterizer; `image`: PNG encoding
//!   of its pixmaps (tiny-skia is built without its PNG feature).

#![forbid(unsafe_code)]

pub mod boundary;
pub mod device;
pub mod emulate;
pub mod hatch;
pub mod hpgl;
pub mod paint;
pub mod path;
pub mod space;
pub mod svg;

pub use boundary::{Polyline, TraceOptions};
pub use device::{Device, Placement};
pub use path::{PathStats, Stroke};

use halftone::{Model, Point2, ScanPlan, Spans, View};

/// Default scanline density, lines per mm (spacing 0.2 mm, so a boundary
/// no scanline crosses is at most 0.1 mm off). See `docs/plotter.md`.
pub const DEFAULT_DENSITY: f64 = 5.0;

/// Most scanlines a plot may use (a guard against absurd densities).
pub const MAX_SCANLINES: u32 = 200_000;

/// What to plot and how.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct PlotOptions {
    /// Tones and outline (default: 10 tones, no outline).
    pub trace: TraceOptions,
    /// Scanlines per mm of frame height (default [`DEFAULT_DENSITY`]).
    pub density: f64,
    /// Fill each tone with hatch lines (default false).
    pub hatch: bool,
    /// Pens 1..8 cycling by tone, `1 + tone % 8` (default false: pen 1).
    pub pen_per_tone: bool,
    /// Pen width, mm (default 0.3): SVG stroke width and hatch spacing.
    pub pen_width: f64,
}

impl PlotOptions {
    /// The defaults.
    pub const DEFAULT: PlotOptions = PlotOptions {
        trace: TraceOptions::DEFAULT,
        density: DEFAULT_DENSITY,
        hatch: false,
        pen_per_tone: false,
        pen_width: 0.3,
    };
    pub fn with_tones(mut self, tones: u32) -> Self {
        self.trace = self.trace.with_tones(tones);
        self
    }
    pub fn with_outline(mut self, outline: bool) -> Self {
        self.trace = self.trace.with_outline(outline);
        self
    }
    pub fn with_density(mut self, density: f64) -> Self {
        self.density = density;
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
    /// The pen for tone `t`.
    pub fn pen(&self, t: u32) -> u32 {
        if self.pen_per_tone {
            1 + t % 8
        } else {
            1
        }
    }
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions::DEFAULT
    }
}

/// A finished plot in frame coordinates (mm, v down), ready to write.
#[derive(Clone, Debug, PartialEq)]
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

/// The scan plan of a plot: `ceil(height * density)` uniform scanlines
/// (at least 2, at most [`MAX_SCANLINES`]).
pub fn scan_plan(height: f64, density: f64) -> ScanPlan {
    let n = (height * density).ceil();
    let n = if n.is_finite() {
        n.clamp(2.0, MAX_SCANLINES as f64) as u32
    } else {
        2
    };
    ScanPlan::uniform(height, n)
}

/// The drawing of already rendered `spans` (boundaries, and hatch if
/// asked), plus `extra` polylines (lines in space).
pub fn plot_spans(spans: &Spans, options: &PlotOptions, extra: Vec<Polyline>) -> Drawing {
    let mut polys = boundary::trace(spans, &options.trace);
    if options.hatch {
        polys.extend(hatch::hatch(spans, &options.trace, options.pen_width));
    }
    polys.extend(extra);
    let (strokes, stats) = path::order(polys, |t| options.pen(t), Point2::new(0.0, spans.height));
    Drawing {
        width: spans.width,
        height: spans.height,
        tones: options.trace.tones,
        pen_width: options.pen_width,
        strokes,
        stats,
    }
}

/// Renders `model` through `view` at the options' density and plots it,
/// with the model's lines in space (hidden parts removed) in the darkest
/// tone.
pub fn plot(model: &Model, view: &View, options: &PlotOptions) -> Drawing {
    let plan = scan_plan(view.frame.height, options.density);
    let spans = halftone::render(model, view, &plan);
    let lines = space::visible_lines(model, view, options.trace.tones - 1);
    plot_spans(&spans, options, lines)
}
