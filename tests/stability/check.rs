//! Checks shared by the stability suite and the fuzz targets (the fuzz
//! crate includes this file with `#[path]`, and so do the renderer's tests
//! in `crates/halftone/tests/common`): the [`Spans`] guarantees, agreement
//! with the independent ray-casting oracle
//! ([`halftone::raycast::sample`]) away from span boundaries.
//!
//! # The boundary-distance rule
//!
//! A sample point `(u, v)` on a scanline is compared with the oracle unless
//! it lies within [`BOUNDARY`] frame units of a boundary of the span that
//! covers it: horizontally from either end of the span (the frame borders
//! excepted), or perpendicularly from the frame line of the edge that ends
//! the span on the left or on the right. Those points are counted as
//! `near_boundary`, not checked: there the span positions (computed from
//! edges) and the oracle (a ray per point) may round to different sides.
//! The perpendicular distance matters for edges nearly parallel to the
//! scanline, whose crossing moves far along the line for a tiny change.
//!
//! The spans of one scanline cannot show boundaries that run along it or
//! end just above or below it (an edge along the scanline, a vertex on it).
//! So a point where span and oracle disagree is also excused, and counted
//! as `near_oracle_boundary`, when the oracle's own answer changes within
//! [`BOUNDARY`] of it ([`near_oracle_boundary`]). Likewise a point where
//! both see the same surface but another light state, when the oracle's
//! light state changes as the light turns by [`LIGHT_TURN`]
//! ([`near_light_boundary`]): a boundary in light space, such as a face in
//! the plane of a shadow volume's face. Any other disagreement is an error.

use halftone::raycast;
use halftone::{Bands, Light, Model, Polyhedron, Span, Spans, Surface, Trapezoid, Vec3, View};

/// The boundary distance, in frame units (cells on the printer, mm on the
/// plotter), within which a sample point is not compared with the oracle.
pub const BOUNDARY: f64 = 1e-6;

/// SplitMix64: a tiny seeded generator, so every sample is reproducible.
#[derive(Clone, Debug)]
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn f(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.f()
    }

    /// Uniform in 0..n. (Used by the renderer's tests, which include this
    /// file; not every includer needs it.)
    #[allow(dead_code)]
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// A random unit vector (rejection sampling in the unit ball).
    #[allow(dead_code)]
    pub fn unit(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

/// `model` with every point (vertices, eye, target) mapped by `f` and every
/// direction (light, up) by `g` (the perturbation tests move and turn
/// whole scenes with it; the renderer's tests scale them).
pub fn mapped(model: &Model, f: impl Fn(Vec3) -> Vec3, g: impl Fn(Vec3) -> Vec3) -> Model {
    let mut out = model.clone();
    out.polyhedra = model
        .polyhedra
        .iter()
        .map(|p| {
            let faces = p.faces.iter().map(|f| f.vertices.to_vec()).collect();
            Polyhedron::new(
                &p.name,
                p.k,
                p.vertices.iter().map(|&v| f(v)).collect(),
                faces,
            )
            .unwrap_or_else(|e| panic!("{} after the mapping: {e}", p.name))
        })
        .collect();
    out.camera.eye = f(model.camera.eye);
    out.camera.target = f(model.camera.target);
    out.camera.up = g(model.camera.up);
    out.light = g(model.light);
    out.lines = model.lines.iter().map(|l| [f(l[0]), f(l[1])]).collect();
    for fig in &mut out.figures {
        for p in &mut fig.points {
            *p = f(*p);
        }
    }
    out
}

/// Checks the documented guarantees of [`Spans`] for a render of `plan`
/// lines: per scanline an ordered partition of [0, width] (first span at 0,
/// last ending at `width`, each starting where the previous ended), x0 < x1,
/// every number finite (no NaN), darkness in [0, 1] and consistent with the
/// light state (background 0, shade and shadow 1, lit with cos > 0), and
/// adjacent spans differing in surface or light (merged).
pub fn check_spans(spans: &Spans, plan: &[f64]) -> Result<(), String> {
    if spans.lines != plan {
        return Err(format!(
            "{} scanlines rendered for a plan of {}",
            spans.lines.len(),
            plan.len()
        ));
    }
    if spans.starts.len() != plan.len() + 1
        || spans.starts.first() != Some(&0)
        || spans.starts.last() != Some(&spans.spans.len())
        || spans.starts.windows(2).any(|w| w[0] > w[1])
    {
        return Err(format!(
            "bad scanline index: starts {:?}",
            &spans.starts[..spans.starts.len().min(8)]
        ));
    }
    if !(spans.width.is_finite() && spans.width > 0.0) {
        return Err(format!("bad frame width {}", spans.width));
    }
    for (i, (v, s)) in spans.iter().enumerate() {
        let at = |k: usize, what: &str| format!("line {i} (v = {v}) span {k}: {what}: {:?}", s[k]);
        if !v.is_finite() {
            return Err(format!("line {i}: v = {v}"));
        }
        if s.is_empty() {
            return Err(format!("line {i} (v = {v}) has no spans"));
        }
        if s[0].x0 != 0.0 {
            return Err(at(0, "does not start at 0"));
        }
        if s[s.len() - 1].x1 != spans.width {
            return Err(at(s.len() - 1, "does not end at the frame width"));
        }
        if s[0].left_edge.is_some() {
            return Err(at(0, "has a left edge at the frame border"));
        }
        for (k, sp) in s.iter().enumerate() {
            if !(sp.x0.is_finite() && sp.x1.is_finite() && sp.darkness.is_finite()) {
                return Err(at(k, "not finite"));
            }
            if sp.x0 >= sp.x1 {
                return Err(at(k, "x0 >= x1"));
            }
            if k > 0 && s[k - 1].x1 != sp.x0 {
                return Err(at(k, "does not start where the previous span ended"));
            }
            if k > 0 && s[k - 1].surface == sp.surface && s[k - 1].light == sp.light {
                return Err(at(
                    k,
                    "same surface and light as the previous span, unmerged",
                ));
            }
            if !(0.0..=1.0).contains(&sp.darkness) {
                return Err(at(k, "darkness outside [0, 1]"));
            }
            if let Some(l) = sp.left_edge {
                if !(l.a.is_finite() && l.b.is_finite() && l.c.is_finite()) {
                    return Err(at(k, "left edge not finite"));
                }
            }
            if !consistent(sp.surface, sp.light, sp.darkness) {
                return Err(at(k, "light state and darkness disagree"));
            }
        }
    }
    Ok(())
}

/// The distance from `(u, v)` to the nearest boundary of span `k` of the
/// scanline `s` (see the module docs).
pub fn boundary_distance(s: &[Span], k: usize, u: f64, v: f64, width: f64) -> f64 {
    let sp = &s[k];
    let mut d = f64::INFINITY;
    if sp.x0 > 0.0 {
        d = d.min(u - sp.x0);
    }
    if sp.x1 < width {
        d = d.min(sp.x1 - u);
    }
    let right = s.get(k + 1).and_then(|n| n.left_edge);
    for l in [sp.left_edge, right].into_iter().flatten() {
        let n = l.a.hypot(l.b);
        if n > 0.0 {
            d = d.min((l.a * u + l.b * v + l.c).abs() / n);
        }
    }
    d
}

/// Whether the oracle's answer changes within [`BOUNDARY`] of `(u, v)`: at
/// one of the four points [`BOUNDARY`] away along u and v, it sees another
/// surface, light state or darkness. This catches the boundaries that the
/// spans of one scanline cannot show: an edge along the scanline, a vertex
/// just above or below it.
pub fn near_oracle_boundary(model: &Model, view: &View, u: f64, v: f64) -> bool {
    let o = raycast::sample(model, view, u, v);
    [
        (BOUNDARY, 0.0),
        (-BOUNDARY, 0.0),
        (0.0, BOUNDARY),
        (0.0, -BOUNDARY),
    ]
    .into_iter()
    .any(|(du, dv)| {
        let p = raycast::sample(model, view, u + du, v + dv);
        p.surface != o.surface || p.light != o.light || (p.darkness - o.darkness).abs() > 1e-9
    })
}

/// The angle (radians) by which [`near_light_boundary`] turns the light.
pub const LIGHT_TURN: f64 = 1e-9;

/// Whether two light states are of the same kind: both lit (whatever the
/// cos), both shade, or both the shadow of the same caster.
fn same_kind(a: Light, b: Light) -> bool {
    match (a, b) {
        (Light::Lit { .. }, Light::Lit { .. }) => true,
        (a, b) => a == b,
    }
}

/// Whether the oracle's light state at `(u, v)` changes when the light
/// turns by [`LIGHT_TURN`] in one of four directions: the point is on a
/// boundary in light space, such as a face lying in the plane of a face of
/// a shadow volume (a light grazing the top of an equally tall box), or a
/// face exactly parallel to the light. No frame-space distance sees those.
pub fn near_light_boundary(model: &Model, view: &View, u: f64, v: f64) -> bool {
    let o = raycast::sample(model, view, u, v);
    let l = model.light;
    let other = if l.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let Some(e1) = l.cross(other).normalized() else {
        return false;
    };
    let e2 = l.cross(e1);
    let mut turned = model.clone();
    [e1, -e1, e2, -e2].into_iter().any(|d| {
        turned.light = (l + d * LIGHT_TURN).normalized().unwrap_or(l);
        !same_kind(raycast::sample(&turned, view, u, v).light, o.light)
    })
}

/// The span covering `u` on scanline `i`, with its index.
pub fn span_at(spans: &Spans, i: usize, u: f64) -> (usize, &Span) {
    let (_, s) = spans.line(i);
    let k = s.partition_point(|sp| sp.x1 <= u).min(s.len() - 1);
    (k, &s[k])
}

/// The tally of an agreement check.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Agreement {
    /// Points compared with the oracle (all agreed).
    pub checked: usize,
    /// Points within [`BOUNDARY`] of a span boundary, not compared.
    pub near_boundary: usize,
    /// Points where span and oracle disagree within [`BOUNDARY`] of a
    /// boundary the oracle sees ([`near_oracle_boundary`]), excused.
    pub near_oracle_boundary: usize,
    /// Points where span and oracle see the same surface but another light
    /// state, and the oracle's light state changes when the light turns by
    /// [`LIGHT_TURN`] ([`near_light_boundary`]): excused.
    pub near_light_boundary: usize,
}

impl Agreement {
    /// Adds another tally to this one.
    pub fn add(&mut self, other: Agreement) {
        self.checked += other.checked;
        self.near_boundary += other.near_boundary;
        self.near_oracle_boundary += other.near_oracle_boundary;
        self.near_light_boundary += other.near_light_boundary;
    }

    /// All points not compared.
    pub fn skipped(&self) -> usize {
        self.near_boundary + self.near_oracle_boundary + self.near_light_boundary
    }
}

/// Compares the spans with the oracle at the points `us` of scanline `i`;
/// the first disagreement is an error that shows the scanline.
pub fn agree_line(
    model: &Model,
    view: &View,
    spans: &Spans,
    i: usize,
    us: impl IntoIterator<Item = f64>,
    tally: &mut Agreement,
) -> Result<(), String> {
    let (v, s) = spans.line(i);
    for u in us {
        let (k, sp) = span_at(spans, i, u);
        if boundary_distance(s, k, u, v, spans.width) < BOUNDARY {
            tally.near_boundary += 1;
            continue;
        }
        let o = raycast::sample(model, view, u, v);
        let same_light = match (o.light, sp.light) {
            (Light::Lit { cos: a }, Light::Lit { cos: b }) => (a - b).abs() <= 1e-9,
            (a, b) => a == b,
        };
        if o.surface != sp.surface || !same_light || (o.darkness - sp.darkness).abs() > 1e-9 {
            if near_oracle_boundary(model, view, u, v) {
                tally.near_oracle_boundary += 1;
                continue;
            }
            if o.surface == sp.surface && near_light_boundary(model, view, u, v) {
                tally.near_light_boundary += 1;
                continue;
            }
            return Err(format!(
                "disagreement at line {i} (v = {v}), u = {u}:\n  oracle {o:?}\n  span   {sp:?}\n  line:\n{}",
                compact(s)
            ));
        }
        tally.checked += 1;
    }
    Ok(())
}

/// Compares the spans with the oracle at `columns` evenly spaced points of
/// every scanline (the cell centres when `columns` is the frame width in
/// cells) plus `extra` seeded random points per scanline.
pub fn agree(
    model: &Model,
    view: &View,
    spans: &Spans,
    columns: usize,
    extra: usize,
    rng: &mut Rng,
) -> Result<Agreement, String> {
    let mut tally = Agreement::default();
    let w = spans.width;
    for i in 0..spans.len() {
        let us: Vec<f64> = (0..columns)
            .map(|c| (c as f64 + 0.5) * w / columns as f64)
            .chain((0..extra).map(|_| rng.f() * w))
            .collect();
        agree_line(model, view, spans, i, us, &mut tally)?;
    }
    Ok(tally)
}

/// One line per span, for failure messages.
pub fn compact(s: &[Span]) -> String {
    s.iter()
        .map(|sp| {
            format!(
                "    {:>14.8} .. {:>14.8}  {:?}  {:?}",
                sp.x0, sp.x1, sp.surface, sp.light
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Whether a light state and a darkness agree with each other and with the
/// surface (background: no light, darkness 0; shade and shadow: 1; lit:
/// `0 < cos <= 1`).
fn consistent(surface: Surface, light: Light, darkness: f64) -> bool {
    match (surface, light) {
        (Surface::Background, Light::None) => darkness == 0.0,
        (Surface::Background, _) | (_, Light::None) => false,
        (_, Light::Shade | Light::Shadow { .. }) => darkness == 1.0,
        (_, Light::Lit { cos }) => cos.is_finite() && cos > 0.0 && cos <= 1.0 + 1e-12,
    }
}

/// Checks the guarantees of [`Bands`]: borders from 0 to the height,
/// strictly increasing; in every band trapezoids in order that share
/// their sides bit for bit, from the frame's left side to its right, sides
/// in order at top and bottom, no sliver (no trapezoid at most `tol` wide
/// at both ends), neighbours of different surface or light, finite,
/// darkness in [0, 1] and consistent with the light; areas summing to the
/// frame's area within 1e-9 relative.
pub fn check_bands(b: &Bands, tol: f64) -> Result<(), String> {
    let n = b.len();
    if n == 0 {
        return Err("no bands".into());
    }
    if b.starts.len() != b.borders.len() || b.starts[0] != 0 || b.starts[n] != b.trapezoids.len() {
        return Err("band starts do not index the trapezoids".into());
    }
    if b.borders[0] != 0.0 || b.borders[n] != b.height {
        return Err(format!(
            "borders run from {} to {}, not 0 to {}",
            b.borders[0], b.borders[n], b.height
        ));
    }
    let w = b.width;
    for i in 0..n {
        let band = b.band(i);
        let at = |k: usize, what: &str| {
            format!(
                "band {i} ({} .. {}), trapezoid {k}: {what}\n{}",
                band.top,
                band.bottom,
                compact_band(band.trapezoids)
            )
        };
        if !(band.top < band.bottom && band.bottom.is_finite()) {
            return Err(at(0, "borders not increasing"));
        }
        let t = band.trapezoids;
        if t.is_empty() {
            return Err(at(0, "empty band"));
        }
        if t[0].left != [0.0, 0.0] || t[0].left_line.is_some() {
            return Err(at(0, "does not start at the frame's left side"));
        }
        if t[t.len() - 1].right != [w, w] {
            return Err(at(t.len() - 1, "does not end at the frame's right side"));
        }
        for (k, z) in t.iter().enumerate() {
            let nums = [z.left[0], z.left[1], z.right[0], z.right[1], z.darkness];
            if nums.iter().any(|x| !x.is_finite()) {
                return Err(at(k, "not finite"));
            }
            if k > 0 && t[k - 1].right != z.left {
                return Err(at(k, "does not start where the previous one ended"));
            }
            if z.left[0] > z.right[0] || z.left[1] > z.right[1] {
                return Err(at(k, "sides out of order"));
            }
            if z.right[0] - z.left[0] <= tol && z.right[1] - z.left[1] <= tol {
                return Err(at(k, "a sliver"));
            }
            if k > 0 && t[k - 1].surface == z.surface && t[k - 1].light == z.light {
                return Err(at(k, "same surface and light as its left neighbour"));
            }
            if !(0.0..=1.0).contains(&z.darkness) || !consistent(z.surface, z.light, z.darkness) {
                return Err(at(k, "light state and darkness disagree"));
            }
        }
    }
    let area = b.area();
    let frame = w * b.height;
    if (area - frame).abs() > 1e-9 * frame {
        return Err(format!("areas sum to {area}, the frame's is {frame}"));
    }
    Ok(())
}

/// One line per trapezoid, for failure messages.
pub fn compact_band(t: &[Trapezoid]) -> String {
    t.iter()
        .map(|z| {
            format!(
                "    [{:>12.7} {:>12.7}] .. [{:>12.7} {:>12.7}]  {:?}  {:?}",
                z.left[0], z.left[1], z.right[0], z.right[1], z.surface, z.light
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The distance from `(u, v)` to the sides and the top and bottom of
/// trapezoid `k` of band `i`.
pub fn trapezoid_distance(b: &Bands, i: usize, k: usize, u: f64, v: f64) -> f64 {
    let band = b.band(i);
    let z = &band.trapezoids[k];
    let mut d = (v - band.top).min(band.bottom - v);
    for (s, border) in [(z.left, 0.0), (z.right, b.width)] {
        if s == [border, border] {
            continue;
        }
        // The side's line through (s[0], top) and (s[1], bottom).
        let (du, dv) = (s[1] - s[0], band.bottom - band.top);
        let n = du.hypot(dv);
        if n > 0.0 {
            d = d.min(((u - s[0]) * dv - (v - band.top) * du).abs() / n);
        }
    }
    d
}

/// Compares the bands with the oracle at `points` seeded random points (as
/// [`agree_line`] does for spans): every other point uniform over the
/// frame, the others uniform in a trapezoid drawn at random (so that small
/// regions are sampled as often as large ones). Points within [`BOUNDARY`]
/// of their trapezoid's sides or band borders are not compared, and a
/// disagreement is excused only next to a boundary the oracle sees.
pub fn agree_bands(
    model: &Model,
    view: &View,
    b: &Bands,
    points: usize,
    rng: &mut Rng,
) -> Result<Agreement, String> {
    let mut tally = Agreement::default();
    for p in 0..points {
        let (u, v) = if p % 2 == 0 || b.trapezoids.is_empty() {
            (rng.f() * b.width, rng.f() * b.height)
        } else {
            let j = rng.below(b.trapezoids.len());
            let i = b.starts.partition_point(|&s| s <= j) - 1;
            let band = b.band(i);
            let t = rng.f();
            let (u0, u1) = b.trapezoids[j].at(t);
            (u0 + (u1 - u0) * rng.f(), band.top + t * band.height())
        };
        let (i, k) = b.locate(u, v);
        if trapezoid_distance(b, i, k, u, v) < BOUNDARY {
            tally.near_boundary += 1;
            continue;
        }
        let z = &b.band(i).trapezoids[k];
        let o = raycast::sample(model, view, u, v);
        let same_light = match (o.light, z.light) {
            (Light::Lit { cos: a }, Light::Lit { cos: c }) => (a - c).abs() <= 1e-9,
            (a, c) => a == c,
        };
        if o.surface != z.surface || !same_light || (o.darkness - z.darkness).abs() > 1e-9 {
            if near_oracle_boundary(model, view, u, v) {
                tally.near_oracle_boundary += 1;
                continue;
            }
            if o.surface == z.surface && near_light_boundary(model, view, u, v) {
                tally.near_light_boundary += 1;
                continue;
            }
            let band = b.band(i);
            return Err(format!(
                "disagreement at ({u}, {v}), band {i} ({} .. {}), trapezoid {k}:\n  oracle {o:?}\n  band   {z:?}\n  band:\n{}",
                band.top,
                band.bottom,
                compact_band(band.trapezoids)
            ));
        }
        tally.checked += 1;
    }
    Ok(tally)
}
