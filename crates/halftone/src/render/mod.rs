//! The algorithm: light pass, view pass, scanning. See `docs/algorithm.md`.
//! SCAFFOLD: being written now; the signature below is the contract.

use crate::model::Model;
use crate::spans::{Light, ScanPlan, Span, Spans, Surface};
use crate::view::View;

/// Renders `model` seen through `view` along the scanlines of `plan`.
pub fn render(_model: &Model, view: &View, plan: &ScanPlan) -> Spans {
    let mut spans = Spans { width: view.frame.width, height: view.frame.height, ..Default::default() };
    spans.starts.push(0);
    for &v in &plan.lines {
        spans.lines.push(v);
        spans.spans.push(Span { x0: 0.0, x1: view.frame.width, surface: Surface::Background, light: Light::None, darkness: 0.0, left_edge: None });
        spans.starts.push(spans.spans.len());
    }
    spans
}
