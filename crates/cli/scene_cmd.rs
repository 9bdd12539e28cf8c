//! `umbra check` and `umbra scene`: the resolved scene as a summary for
//! people, or as the JSON whose contract is `docs/json.md`.

use crate::common::{load_model, FitArgs};
use crate::output::write_output;
use anyhow::Result;
use clap::{Args, ValueEnum};
use halftone::{Frame, ResolveOptions, View};
use serde_json::json;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// The scene file (`-`: standard input; default: the embedded default scene).
    pub scene: Option<PathBuf>,
    #[command(flatten)]
    pub fit: FitArgs,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Device {
    Printer,
    Plotter,
}

#[derive(Args, Debug)]
pub struct SceneArgs {
    /// The scene file (`-`: standard input; default: the embedded default scene).
    pub scene: Option<PathBuf>,
    #[command(flatten)]
    pub fit: FitArgs,
    /// Print JSON for programs (its fields are documented in docs/json.md)
    /// instead of the summary for people.
    #[arg(long)]
    pub json: bool,
    /// Which device's frame the projection is for.
    #[arg(long, value_enum, default_value = "printer")]
    pub device: Device,
    /// Tone steps (default: 20 for the printer, 10 for the plotter).
    #[arg(long)]
    pub tones: Option<u32>,
    /// Write to this file instead of standard output.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

pub fn check(args: CheckArgs) -> Result<()> {
    let model = load_model(args.scene.as_deref(), &ResolveOptions::default(), args.fit)?;
    let s = model.stats();
    println!(
        "polyhedra {}\nvertices {}\nplanes {}",
        s.polyhedra, s.vertices, s.planes
    );
    if s.lines > 0 {
        println!(
            "lines-in-space {} (counted among the polyhedra, 2 vertices each, as Table 1 counts)",
            s.lines
        );
    }
    crate::common::leak_at_exit(model);
    Ok(())
}

pub fn scene(args: SceneArgs) -> Result<()> {
    let (frame, default_tones) = match args.device {
        Device::Printer => (Frame::PRINTER, 20),
        Device::Plotter => (Frame::PLOTTER, 10),
    };
    let tones = args.tones.unwrap_or(default_tones);
    anyhow::ensure!(
        (2..=256).contains(&tones),
        "--tones must be between 2 and 256, not {tones}"
    );
    let model = load_model(
        args.scene.as_deref(),
        &ResolveOptions { frame, tones },
        args.fit,
    )?;
    let text = if args.json {
        json(&model, frame, tones)?
    } else {
        summary(&model, frame, tones)
    };
    crate::common::leak_at_exit(model);
    write_output(
        args.output.as_deref().unwrap_or(std::path::Path::new("-")),
        text.as_bytes(),
    )
}

/// The JSON of `umbra scene --json` (docs/json.md).
fn json(model: &halftone::Model, frame: Frame, tones: u32) -> Result<String> {
    let view = View::new(&model.camera, frame);
    let v3 = |v: halftone::Vec3| json!([v.x, v.y, v.z]);
    let polyhedra: Vec<_> = model
        .polyhedra
        .iter()
        .map(|p| {
            json!({
                "name": &*p.name,
                "k": p.k,
                "vertices": p.vertices.iter().map(|&v| v3(v)).collect::<Vec<_>>(),
                "faces": p.faces.iter().map(|f| f.vertices.to_vec()).collect::<Vec<_>>(),
            })
        })
        .collect();
    let s = model.stats();
    let doc = json!({
        "polyhedra": polyhedra,
        "ground": model.ground.map(|g| json!({"k": g.k})),
        "light": v3(model.light),
        "camera": {
            "eye": v3(model.camera.eye),
            "target": v3(model.camera.target),
            "up": v3(model.camera.up),
            "fov_deg": model.camera.fov_deg,
            "projection": view.projection,
        },
        "frame": {"width": frame.width, "height": frame.height, "unit": frame.unit.as_str()},
        "tones": tones,
        "stats": {"polyhedra": s.polyhedra, "vertices": s.vertices, "planes": s.planes, "lines_in_space": s.lines},
        "lines": model.lines.iter().map(|l| json!([v3(l[0]), v3(l[1])])).collect::<Vec<_>>(),
        "figures": model.figures.iter().map(|f| json!({
            "polyhedron": f.polyhedron,
            "face": f.face,
            "points": f.points.iter().map(|&p| v3(p)).collect::<Vec<_>>(),
            "closed": f.closed,
        })).collect::<Vec<_>>(),
    });
    let mut text = serde_json::to_string_pretty(&doc)?;
    text.push('\n');
    Ok(text)
}

/// The summary for people: camera, light, ground, frame, the Table 1
/// counts, then one line per polyhedron.
fn summary(model: &halftone::Model, frame: Frame, tones: u32) -> String {
    use halftone::error::Num;
    use std::fmt::Write;
    let v = |p: halftone::Vec3| format!("({}, {}, {})", Num(p.x), Num(p.y), Num(p.z));
    let c = &model.camera;
    let s = model.stats();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "camera    eye {}  looking at {}  up {}  fov {} degrees",
        v(c.eye),
        v(c.target),
        v(c.up),
        Num(c.fov_deg)
    );
    let _ = writeln!(out, "light     towards {}", v(model.light));
    let _ = match model.ground {
        Some(g) => writeln!(out, "ground    z = 0, k {}", Num(g.k)),
        None => writeln!(out, "ground    off"),
    };
    let _ = writeln!(
        out,
        "frame     {} x {} {}s, {tones} tones",
        Num(frame.width),
        Num(frame.height),
        frame.unit.as_str()
    );
    let _ = writeln!(
        out,
        "counts    {} polyhedra, {} vertices, {} planes (as Table 1 counts){}",
        s.polyhedra,
        s.vertices,
        s.planes,
        if s.lines > 0 {
            format!(", {} of them lines in space", s.lines)
        } else {
            String::new()
        }
    );
    for p in &model.polyhedra {
        let _ = writeln!(
            out,
            "  {}  k {}  {} vertices  {} faces  from {} to {}",
            p.name,
            Num(p.k),
            p.vertices.len(),
            p.faces.len(),
            v(p.min),
            v(p.max)
        );
    }
    for l in &model.lines {
        let _ = writeln!(out, "  line from {} to {}", v(l[0]), v(l[1]));
    }
    out
}
