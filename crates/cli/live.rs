//! The live picture of `umbra preview --serve` (issue 15): `GET /render`
//! draws the served scene again with the light, camera, reflectances and
//! tone count of its query, and `POST /save` writes the scene with the new
//! camera and light to a new file. The query syntax, defaults, ranges and
//! errors are in `docs/preview.md` ("The render endpoint"); the server
//! (`serve.rs`) only routes to [`render`] and [`save`].
//!
//! Nothing here parses the scene text: the server keeps the last parsed
//! [`Scene`](halftone::Scene) and its resolution for both frames ([`Resolved`]). Without a
//! camera, light or tone change the cached model is drawn as it is (with
//! its `k` changed, if asked); otherwise the overrides are applied to the
//! parsed scene, which is resolved again, so every check of resolution
//! still applies (a resolution error is answered 422, never a panic).
//!
//! The served plot is the drawing of `umbra plot` in another stroke order:
//! the greedy order without the 2-opt and Or-opt improvement, which cost
//! most of the plot's time and only shorten the pen-up travel a screen
//! does not have. The printout is the emulated page of `umbra print
//! --format png`, encoded faster ([`crate::png`]).

use crate::preview::{self, Resolved, PLOT_TONES, PRINT_TONES};
use halftone::scene::{CameraSpec, LightSpec};
use halftone::{Location, Model, Vec3};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The `dpi` of the live printout when the query does not say: the page
/// at 100 dpi (1450 x 3100 pixels) is 17 times the pixels of this and
/// takes most of a request's time; at 40 dpi a cell is 4 x 6.67 pixels,
/// still at the true cell proportion.
pub const DEFAULT_DPI: f64 = 40.0;
/// The range of `dpi`.
pub const DPI_RANGE: (f64, f64) = (10.0, 300.0);
/// The largest `distance`.
pub const MAX_DISTANCE: f64 = 1e6;

/// Which picture `/render` draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Device {
    /// The pen plotter: SVG.
    #[default]
    Plot,
    /// The line printer: the emulated page, PNG.
    Print,
}

/// Whose reflection coefficient a `k` entry sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// A polyhedron, by its index in the resolved scene (as `umbra scene
    /// --json` lists them, and the page).
    Object(usize),
    /// The ground.
    Ground,
}

/// A parsed `/render` or `/save` query. `None`: the scene's own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params {
    pub device: Device,
    /// Azimuth and elevation towards the light, degrees.
    pub light: Option<(f64, f64)>,
    /// Azimuth and elevation of the eye about the look-at point, degrees.
    pub orbit: Option<(f64, f64)>,
    /// Eye to look-at point, scene units.
    pub distance: Option<f64>,
    /// Horizontal field of view, degrees.
    pub fov: Option<f64>,
    pub tones: Option<u32>,
    pub k: Vec<(Target, f64)>,
    /// Printout resolution (device=print only).
    pub dpi: Option<f64>,
}

impl Params {
    /// Whether the scene must be resolved again (the camera, light or
    /// tone count change; `k` and `dpi` do not need it).
    fn resolves(&self) -> bool {
        self.light.is_some()
            || self.orbit.is_some()
            || self.distance.is_some()
            || self.fov.is_some()
            || self.tones.is_some()
    }

    fn camera_changes(&self) -> bool {
        self.orbit.is_some() || self.distance.is_some() || self.fov.is_some()
    }
}

/// A refused request: the status (400 bad parameter, 422 the scene does
/// not resolve with it, 409/500 for saving) and a plain-text message.
#[derive(Clone, Debug, PartialEq)]
pub struct Refusal {
    pub status: u16,
    pub message: String,
}

fn bad(message: String) -> Refusal {
    Refusal {
        status: 400,
        message,
    }
}

/// Decodes `%XX` escapes (as `URLSearchParams` writes `,` and `:`);
/// anything that does not decode to printable ASCII is refused.
fn decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = String::with_capacity(s.len());
    let mut i = 0;
    while i < bytes.len() {
        let b = if bytes[i] == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("a bad percent escape in {s:?}"))?;
            i += 3;
            hex
        } else {
            i += 1;
            bytes[i - 1]
        };
        if !(b.is_ascii_graphic()) {
            return Err(format!("{s:?} is not printable ASCII"));
        }
        out.push(b as char);
    }
    Ok(out)
}

/// A finite number in `lo..=hi` (or `lo < x < hi` when `open`).
fn number(name: &str, what: &str, text: &str, lo: f64, hi: f64, open: bool) -> Result<f64, String> {
    let x: f64 = text
        .parse()
        .ok()
        .filter(|x: &f64| x.is_finite())
        .ok_or_else(|| format!("{name}: {what} {text:?} is not a number"))?;
    let inside = if open {
        lo < x && x < hi
    } else {
        (lo..=hi).contains(&x)
    };
    if !inside {
        let range = if open {
            format!("between {lo} and {hi} (exclusive)")
        } else {
            format!("in {lo}..={hi}")
        };
        return Err(format!("{name}: {what} {x} is not {range}"));
    }
    Ok(x)
}

/// `AZ,EL` in degrees: azimuth in -360..=360, elevation in -90..=90.
fn angles(name: &str, text: &str) -> Result<(f64, f64), String> {
    let Some((az, el)) = text.split_once(',') else {
        return Err(format!(
            "{name}: {text:?} is not AZIMUTH,ELEVATION (degrees)"
        ));
    };
    Ok((
        number(name, "azimuth", az, -360.0, 360.0, false)?,
        number(name, "elevation", el, -90.0, 90.0, false)?,
    ))
}

/// `I:K,I:K,...`: polyhedron index (or `ground`) and k in 0..=1.
fn reflectances(text: &str) -> Result<Vec<(Target, f64)>, String> {
    let mut out: Vec<(Target, f64)> = Vec::new();
    for entry in text.split(',') {
        let Some((who, k)) = entry.split_once(':') else {
            return Err(format!("k: {entry:?} is not INDEX:K (or ground:K)"));
        };
        let target = if who == "ground" {
            Target::Ground
        } else if !who.is_empty() && who.bytes().all(|b| b.is_ascii_digit()) {
            Target::Object(
                who.parse()
                    .map_err(|_| format!("k: object index {who} is too large"))?,
            )
        } else {
            return Err(format!(
                "k: {who:?} is not an object index (0, 1, ...) or ground"
            ));
        };
        if out.iter().any(|(t, _)| *t == target) {
            return Err(format!("k: {who} is given twice"));
        }
        out.push((target, number("k", "reflectance", k, 0.0, 1.0, false)?));
    }
    Ok(out)
}

/// Parses a query string (what follows `?`, possibly empty) strictly:
/// every name known and given at most once, every value in range. The
/// error names the parameter.
pub fn parse_query(query: &str) -> Result<Params, String> {
    let mut p = Params::default();
    let mut seen: Vec<String> = Vec::new();
    let mut tones = None;
    if query.is_empty() {
        return Ok(p);
    }
    for pair in query.split('&') {
        let (name, value) = pair
            .split_once('=')
            .ok_or_else(|| format!("{pair:?} is not NAME=VALUE"))?;
        let name = decode(name)?;
        let value = decode(value).map_err(|e| format!("{name}: {e}"))?;
        if seen.contains(&name) {
            return Err(format!("{name}: given twice"));
        }
        seen.push(name.clone());
        match name.as_str() {
            "device" => {
                p.device = match value.as_str() {
                    "plot" => Device::Plot,
                    "print" => Device::Print,
                    _ => return Err(format!("device: {value:?} is not plot or print")),
                }
            }
            "light" => p.light = Some(angles("light", &value)?),
            "orbit" => p.orbit = Some(angles("orbit", &value)?),
            "distance" => {
                let d = number("distance", "distance", &value, 0.0, MAX_DISTANCE, false)?;
                if d == 0.0 {
                    return Err(format!("distance: distance {d} is not above 0"));
                }
                p.distance = Some(d)
            }
            "fov" => p.fov = Some(number("fov", "field of view", &value, 0.0, 180.0, true)?),
            "tones" => tones = Some(value),
            "k" => p.k = reflectances(&value)?,
            "dpi" => {
                p.dpi = Some(number(
                    "dpi",
                    "resolution",
                    &value,
                    DPI_RANGE.0,
                    DPI_RANGE.1,
                    false,
                )?)
            }
            _ => {
                return Err(format!(
                "{name}: no such parameter (device, light, orbit, distance, fov, tones, k, dpi)"
            ))
            }
        }
    }
    // Ranges that depend on the device.
    if let Some(t) = tones {
        let max = match p.device {
            Device::Plot => 256,
            Device::Print => 64,
        };
        p.tones = Some(
            t.parse()
                .ok()
                .filter(|n| (2..=max).contains(n))
                .ok_or_else(|| format!("tones: {t:?} is not a whole number in 2..={max}"))?,
        );
    }
    if p.dpi.is_some() && p.device != Device::Print {
        return Err("dpi: only for device=print".to_string());
    }
    Ok(p)
}

/// The unit vector at azimuth `az` (from +x towards +y) and elevation
/// `el` (above the ground plane), degrees.
pub fn direction(az: f64, el: f64) -> Vec3 {
    let (az, el) = (az.to_radians(), el.to_radians());
    Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin())
}

/// Azimuth and elevation of `v` (not zero), degrees: the inverse of
/// [`direction`].
pub fn azimuth_elevation(v: Vec3) -> (f64, f64) {
    let horizontal = (v.x * v.x + v.y * v.y).sqrt();
    (
        v.y.atan2(v.x).to_degrees(),
        v.z.atan2(horizontal).to_degrees(),
    )
}

/// Where a statement the query made (the scene had none) was written:
/// resolution errors about it say `<render query>:1:1`.
fn query_location() -> Location {
    Location {
        file: std::sync::Arc::new(PathBuf::from("<render query>")),
        line: 1,
        column: 1,
    }
}

/// `scene` with the camera and light of `p` (those it sets), the camera
/// moved about its look-at point from `base` (the camera as resolved).
/// With `pin`, a query that moves no camera control keeps `base` as it is:
/// a fitted camera (`fit`, whose subject includes the ground shadows) is
/// not fitted again to the new light or tones, so dragging the light does
/// not zoom the picture.
fn overridden(
    resolved: &Resolved,
    p: &Params,
    base: &halftone::Camera,
    pin: bool,
) -> halftone::Scene {
    let mut scene = resolved.scene.clone();
    if let Some((az, el)) = p.light {
        let at = scene
            .light
            .as_ref()
            .map_or_else(query_location, |l| l.at.clone());
        scene.light = Some(LightSpec {
            direction: direction(az, el),
            at,
        });
    }
    if pin && !p.camera_changes() {
        let at = scene
            .camera
            .as_ref()
            .map_or_else(query_location, |c| c.at.clone());
        scene.camera = Some(CameraSpec::fixed(
            base.eye,
            base.target,
            base.up,
            base.fov_deg,
            at,
        ));
    }
    if p.camera_changes() {
        let offset = base.eye - base.target;
        let (az0, el0) = azimuth_elevation(offset);
        let (az, el) = p.orbit.unwrap_or((az0, el0));
        let distance = p.distance.unwrap_or(offset.length());
        let at = scene
            .camera
            .as_ref()
            .map_or_else(query_location, |c| c.at.clone());
        // Only the field of view changes: the eye stays exactly where it
        // was (no rounding through the angles).
        let eye = if p.orbit.is_none() && p.distance.is_none() {
            base.eye
        } else {
            base.target + direction(az, el) * distance
        };
        scene.camera = Some(CameraSpec::fixed(
            eye,
            base.target,
            base.up,
            p.fov.unwrap_or(base.fov_deg),
            at,
        ));
    }
    scene
}

/// The model to draw for `p` on its device: the cached one, or the
/// scene resolved again with the overrides; then the `k` overrides.
fn model_for(resolved: &Resolved, p: &Params) -> Result<Model, Refusal> {
    let (base, frame, tones) = match p.device {
        Device::Plot => (&resolved.plot, preview::plot_frame(), PLOT_TONES),
        Device::Print => (&resolved.print, preview::print_frame(), PRINT_TONES),
    };
    let mut model = if p.resolves() {
        let scene = overridden(resolved, p, &base.camera, true);
        preview::resolve_for(&scene, &resolved.name, frame, p.tones.unwrap_or(tones)).map_err(
            |e| Refusal {
                status: 422,
                message: format!("{e:#}"),
            },
        )?
    } else {
        base.clone()
    };
    for &(target, k) in &p.k {
        match target {
            Target::Object(i) => {
                let n = model.polyhedra.len();
                let Some(poly) = model.polyhedra.get_mut(i) else {
                    return Err(bad(format!(
                        "k: object {i}: the scene has {n} objects (0..={})",
                        n.saturating_sub(1)
                    )));
                };
                poly.k = k;
            }
            Target::Ground => match model.ground.as_mut() {
                Some(g) => g.k = k,
                None => return Err(bad("k: the scene has no ground".to_string())),
            },
        }
    }
    Ok(model)
}

/// A drawn live picture.
pub struct Picture {
    pub content_type: &'static str,
    pub body: Vec<u8>,
    /// Stage times, for a `Server-Timing` header.
    pub timing: Vec<(&'static str, Duration)>,
}

impl Picture {
    /// The `Server-Timing` header value (milliseconds).
    pub fn server_timing(&self) -> String {
        let mut s = String::new();
        for (i, (name, d)) in self.timing.iter().enumerate() {
            let sep = if i == 0 { "" } else { ", " };
            let _ = write!(s, "{sep}{name};dur={:.3}", d.as_secs_f64() * 1000.0);
        }
        s
    }
}

/// `GET /render?QUERY` on the served scene.
pub fn render(resolved: &Resolved, query: &str) -> Result<Picture, Refusal> {
    let p = parse_query(query).map_err(bad)?;
    let t = Instant::now();
    let model = model_for(resolved, &p)?;
    let mut timing = vec![("resolve", t.elapsed())];
    match p.device {
        Device::Plot => {
            let tones = p.tones.unwrap_or(PLOT_TONES);
            let (drawing, render, draw) = preview::plot_drawing(&model, tones, false);
            let t = Instant::now();
            let body = plotter::svg::to_bytes(&drawing);
            timing.extend([("render", render), ("draw", draw), ("svg", t.elapsed())]);
            Ok(Picture {
                content_type: "image/svg+xml",
                body,
                timing,
            })
        }
        Device::Print => {
            let tones = p.tones.unwrap_or(PRINT_TONES);
            let dpi = p.dpi.unwrap_or(DEFAULT_DPI);
            let failed = |e: String| Refusal {
                status: 500,
                message: e,
            };
            let (doc, render, print) =
                preview::print_doc_cached(&model, tones, Some(&resolved.figure_cells))
                    .map_err(|e| failed(format!("{e:#}")))?;
            let t = Instant::now();
            let ink = lineprinter::render_ink(&doc, &preview::emulator(dpi))
                .map_err(|e| failed(e.to_string()))?;
            let emulate = t.elapsed();
            let t = Instant::now();
            let body = crate::png::encode_ink(ink).map_err(|e| failed(e.to_string()))?;
            timing.extend([
                ("render", render),
                ("print", print),
                ("emulate", emulate),
                ("png", t.elapsed()),
            ]);
            Ok(Picture {
                content_type: "image/png",
                body,
                timing,
            })
        }
    }
}

/// `GET /timeline?QUERY`: the plot of `/render?device=plot&QUERY` in its
/// plotting order (pen order improved, as `umbra plot` draws it), as the
/// playback's JSON ([`crate::playback::timeline_json`]).
pub fn timeline(resolved: &Resolved, query: &str) -> Result<String, Refusal> {
    let p = parse_query(query).map_err(bad)?;
    if p.device != Device::Plot {
        return Err(bad(
            "device: the timeline is the plot's (device=plot)".to_string()
        ));
    }
    let model = model_for(resolved, &p)?;
    let (drawing, _, _) = preview::plot_drawing(&model, p.tones.unwrap_or(PLOT_TONES), true);
    Ok(crate::playback::timeline_json(&drawing))
}

/// Where `/save` writes for the scene at `scene` (`None`: the default
/// scene, saved in the current directory): `STEM.N.scene` beside it,
/// `N` = 1, 2, ...
fn save_candidate(scene: Option<&Path>, n: u32) -> PathBuf {
    match scene {
        Some(p) => {
            let stem = p
                .file_stem()
                .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned());
            p.with_file_name(format!("{stem}.{n}.scene"))
        }
        None => PathBuf::from(format!("default.{n}.scene")),
    }
}

/// The text `/save` writes: the scene with the camera and light of `p`
/// (the camera moved from the plotter's resolved camera), through
/// `halftone::lang::to_text`; checked to resolve first.
pub fn saved_text(resolved: &Resolved, p: &Params) -> Result<String, Refusal> {
    let scene = overridden(resolved, p, &resolved.plot.camera, false);
    for (frame, tones) in [
        (preview::plot_frame(), PLOT_TONES),
        (preview::print_frame(), PRINT_TONES),
    ] {
        preview::resolve_for(&scene, &resolved.name, frame, tones).map_err(|e| Refusal {
            status: 422,
            message: format!("{e:#}"),
        })?;
    }
    Ok(halftone::lang::to_text(&scene))
}

/// `POST /save?QUERY`: writes the scene with the query's camera and light
/// to the first free `STEM.N.scene` beside the scene (created new: an
/// existing file is never replaced). Returns the path written.
pub fn save(resolved: &Resolved, scene: Option<&Path>, query: &str) -> Result<PathBuf, Refusal> {
    let p = parse_query(query).map_err(bad)?;
    let text = saved_text(resolved, &p)?;
    for n in 1..=9999 {
        let path = save_candidate(scene, n);
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path);
        match file {
            Ok(mut f) => {
                use std::io::Write;
                return match f.write_all(text.as_bytes()).and_then(|_| f.sync_all()) {
                    Ok(()) => Ok(path),
                    Err(e) => {
                        let _ = std::fs::remove_file(&path);
                        Err(Refusal {
                            status: 500,
                            message: format!("cannot write {}: {e}", path.display()),
                        })
                    }
                };
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => {
                return Err(Refusal {
                    status: 500,
                    message: format!("cannot create {}: {e}", path.display()),
                })
            }
        }
    }
    Err(Refusal {
        status: 409,
        message: "no free STEM.N.scene name (1..=9999)".to_string(),
    })
}

/// `GET /ramp?tones=T`: the printer's overstrike ramp of T (2..=64)
/// tones as JSON ([`crate::live_page::ramp_json`]).
pub fn ramp_query(query: &str) -> Result<String, String> {
    let t = query
        .strip_prefix("tones=")
        .ok_or_else(|| "tones: the query must be tones=T".to_string())?;
    let tones: u32 = t
        .parse()
        .ok()
        .filter(|n| (2..=64).contains(n))
        .ok_or_else(|| format!("tones: {t:?} is not a whole number in 2..=64"))?;
    Ok(crate::live_page::ramp_json(crate::live_page::ramp(tones)).to_string())
}

/// The scene's own settings, as the page's controls start: light, the
/// plotter camera's orbit, distance and field of view, and each
/// polyhedron's name and k.
pub fn controls_json(resolved: &Resolved) -> serde_json::Value {
    let m = &resolved.plot;
    let (laz, lel) = azimuth_elevation(m.light);
    let offset = m.camera.eye - m.camera.target;
    let (oaz, oel) = azimuth_elevation(offset);
    let round = |x: f64| (x * 1000.0).round() / 1000.0;
    serde_json::json!({
        "light": [round(laz), round(lel)],
        "orbit": [round(oaz), round(oel)],
        "distance": round(offset.length()),
        "fov": round(m.camera.fov_deg),
        "tones": { "plot": PLOT_TONES, "print": PRINT_TONES },
        "dpi": DEFAULT_DPI,
        "ground": m.ground.map(|g| g.k),
        "objects": m.polyhedra.iter().map(|p| serde_json::json!({"name": &*p.name, "k": p.k})).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The printout's figure cells come from the cache when only the light,
    /// the `k`s or nothing changed, and the picture is the one drawn
    /// without the cache; a camera change draws them afresh.
    #[test]
    fn cached_figure_cells_give_the_same_printout() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/paper/fig7e.scene");
        let (r, _) = preview::load_and_render(Some(&path));
        let resolved = r.unwrap().resolved;
        assert!(!resolved.print.figures.is_empty());
        let fresh = |query: &str| {
            let p = parse_query(query).unwrap();
            let model = model_for(&resolved, &p).unwrap();
            let tones = p.tones.unwrap_or(PRINT_TONES);
            let (doc, _, _) = preview::print_doc(&model, tones).unwrap();
            let dpi = p.dpi.unwrap_or(DEFAULT_DPI);
            let ink = lineprinter::render_ink(&doc, &preview::emulator(dpi)).unwrap();
            crate::png::encode_ink(ink).unwrap()
        };
        for query in [
            "device=print",
            "device=print&light=30,40",
            "device=print&light=-120,10&k=0:0.2",
            "device=print&orbit=-40,30",
            "device=print&orbit=-40,30&light=10,60",
            "device=print&tones=7",
        ] {
            let got = render(&resolved, query).unwrap().body;
            assert_eq!(got, fresh(query), "{query}");
        }
        let cached = resolved.figure_cells.lock().unwrap();
        assert!(cached
            .as_ref()
            .is_some_and(|(_, t, cells)| *t == 7 && !cells.is_empty()));
    }

    #[test]
    fn queries_parse_strictly() {
        assert_eq!(parse_query(""), Ok(Params::default()));
        assert_eq!(parse_query("distance=1e6").unwrap().distance, Some(1e6));
        let p = parse_query("device=print&light=10,45&orbit=-30,20&distance=12.5&fov=40&tones=8&k=3:0.5,ground:0.2&dpi=50").unwrap();
        assert_eq!(p.device, Device::Print);
        assert_eq!(p.light, Some((10.0, 45.0)));
        assert_eq!(p.orbit, Some((-30.0, 20.0)));
        assert_eq!(p.distance, Some(12.5));
        assert_eq!(p.fov, Some(40.0));
        assert_eq!(p.tones, Some(8));
        assert_eq!(p.k, vec![(Target::Object(3), 0.5), (Target::Ground, 0.2)]);
        assert_eq!(p.dpi, Some(50.0));
        assert_eq!(
            parse_query("light=10%2C45").unwrap().light,
            Some((10.0, 45.0))
        );
        for (q, name) in [
            ("x=1", "x:"),
            ("light=10", "light:"),
            ("light=10,95", "light:"),
            ("light=nan,4", "light:"),
            ("orbit=400,0", "orbit:"),
            ("distance=0", "distance:"),
            ("distance=-1", "distance:"),
            ("distance=inf", "distance:"),
            ("distance=1000001", "distance:"),
            ("fov=180", "fov:"),
            ("tones=1", "tones:"),
            ("tones=300", "tones:"),
            ("device=print&tones=65", "tones:"),
            ("tones=2.5", "tones:"),
            ("k=3", "k:"),
            ("k=3:2", "k:"),
            ("k=a:0.5", "k:"),
            ("k=1:0.5,1:0.2", "k:"),
            ("device=pen", "device:"),
            ("dpi=50", "dpi:"),
            ("device=print&dpi=5", "dpi:"),
            ("fov=40&fov=41", "fov:"),
            ("fov", "\"fov\""),
            ("fov=4%", "fov:"),
        ] {
            let e = parse_query(q).expect_err(q);
            assert!(e.starts_with(name), "{q}: {e}");
        }
    }

    #[test]
    fn directions_round_trip() {
        for (az, el) in [(0.0, 0.0), (30.0, 45.0), (-120.0, -10.0), (179.0, 89.0)] {
            let (a, e) = azimuth_elevation(direction(az, el) * 3.0);
            assert!(
                (a - az).abs() < 1e-9 && (e - el).abs() < 1e-9,
                "{az},{el}: {a},{e}"
            );
        }
    }

    fn resolved() -> std::sync::Arc<Resolved> {
        let (r, _) = preview::load_and_render(None);
        r.unwrap().resolved
    }

    #[test]
    fn defaults_draw_the_served_picture_and_errors_are_refusals() {
        let r = resolved();
        let plot = render(&r, "").unwrap();
        assert_eq!(plot.content_type, "image/svg+xml");
        assert!(plot.server_timing().starts_with("resolve;dur="));
        let print = render(&r, "device=print").unwrap();
        assert!(print.body.starts_with(b"\x89PNG"));
        assert_eq!(render(&r, "k=999:0.5").err().map(|e| e.status), Some(400));
        // The eye on the look-at point's vertical: up is parallel to the
        // view, resolution refuses it.
        let e = render(&r, "orbit=0,90").err().unwrap();
        assert_eq!(e.status, 422, "{}", e.message);
    }
}
