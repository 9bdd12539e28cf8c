//! The HPGL writer (the contract of DESIGN.md): `IN;` first, `PA;`, for each
//! stroke `PU x,y;` and `PD x,y,...;`, `PU;` before every `SP n;`, `SP0;`
//! last. Absolute integer plotter units: `x = x0 + 40 u`,
//! `y = y0 + 40 (H - v)`, rounded to the nearest unit.
//!
//! A `PD` list holds at most [`MAX_PAIRS`] coordinate pairs (at most about
//! 250 bytes): the HP 7475A's input buffer is 1024 bytes and older or
//! smaller plotters (and many serial spoolers) take far less, and a plotter
//! that runs out of buffer in the middle of a command loses it; a stroke
//! that needs more continues in another `PD` command at the same point, so
//! no line is drawn twice and no gap opens.

use crate::device::Placement;
use crate::Drawing;
use std::io::{self, Write};

/// The most coordinate pairs in one `PD` command.
pub const MAX_PAIRS: usize = 32;

/// Writes `drawing` as HPGL, placed on the paper by `placement`.
pub fn write<W: Write>(mut w: W, drawing: &Drawing, placement: &Placement) -> io::Result<()> {
    w.write_all(b"IN;\nPA;\n")?;
    let mut pen = 0;
    for s in &drawing.strokes {
        let mut pts: Vec<(i64, i64)> = Vec::with_capacity(s.points.len());
        for p in &s.points {
            let q = placement.map(p.u, p.v);
            if pts.last() != Some(&q) {
                pts.push(q);
            }
        }
        if pts.len() < 2 {
            continue;
        }
        if s.pen != pen {
            pen = s.pen;
            writeln!(w, "PU;\nSP{pen};")?;
        }
        writeln!(w, "PU{},{};", pts[0].0, pts[0].1)?;
        for chunk in pts[1..].chunks(MAX_PAIRS) {
            w.write_all(b"PD")?;
            for (i, (x, y)) in chunk.iter().enumerate() {
                if i > 0 {
                    w.write_all(b",")?;
                }
                write!(w, "{x},{y}")?;
            }
            w.write_all(b";\n")?;
        }
    }
    w.write_all(b"PU;\nSP0;\n")?;
    Ok(())
}

/// The HPGL of `drawing` as bytes.
pub fn to_bytes(drawing: &Drawing, placement: &Placement) -> Vec<u8> {
    let mut out = Vec::new();
    // Writing to a Vec cannot fail.
    let _ = write(&mut out, drawing, placement);
    out
}
