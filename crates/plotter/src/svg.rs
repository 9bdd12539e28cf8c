//! The SVG writer: `width`/`height` in mm and `viewBox="0 0 W H"` equal to
//! the frame, so frame coordinates are user units; one Inkscape layer
//! (`<g inkscape:groupmode="layer">`) per tone, strokes only, each polyline
//! a `<path d="M u v L u v ...">` with coordinates to 0.001 mm.

use crate::Drawing;
use std::io::{self, Write};

/// Writes `drawing` as an SVG 1.1 document.
pub fn write<W: Write>(mut w: W, drawing: &Drawing) -> io::Result<()> {
    let (wd, ht) = (num(drawing.width), num(drawing.height));
    writeln!(
        w,
        r#"<?xml version="1.0" encoding="UTF-8" standalone="no"?>"#
    )?;
    writeln!(
        w,
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" version="1.1" width="{wd}mm" height="{ht}mm" viewBox="0 0 {wd} {ht}">"#
    )?;
    writeln!(
        w,
        "<title>umbra plot: boundaries of equal illuminance, {} tones</title>",
        drawing.tones
    )?;
    let mut tones: Vec<u32> = drawing.strokes.iter().map(|s| s.tone).collect();
    tones.sort_unstable();
    tones.dedup();
    let sw = num(drawing.pen_width);
    for t in tones {
        writeln!(
            w,
            r#"<g inkscape:groupmode="layer" id="tone{t}" inkscape:label="tone {t}" fill="none" stroke="black" stroke-width="{sw}" stroke-linecap="round" stroke-linejoin="round">"#
        )?;
        for s in drawing.strokes.iter().filter(|s| s.tone == t) {
            w.write_all(b"<path d=\"")?;
            for (i, p) in s.points.iter().enumerate() {
                write!(
                    w,
                    "{}{} {}",
                    if i == 0 { "M" } else { " L" },
                    num(p.u),
                    num(p.v)
                )?;
            }
            w.write_all(b"\"/>\n")?;
        }
        writeln!(w, "</g>")?;
    }
    writeln!(w, "</svg>")
}

/// The SVG of `drawing` as bytes.
pub fn to_bytes(drawing: &Drawing) -> Vec<u8> {
    let mut out = Vec::new();
    let _ = write(&mut out, drawing);
    out
}

/// A number with at most 3 decimals and no trailing zeros.
fn num(x: f64) -> String {
    let s = format!("{:.3}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(num(250.0), "250");
        assert_eq!(num(1.23456), "1.235");
        assert_eq!(num(-0.0001), "0");
        assert_eq!(num(0.5), "0.5");
    }
}
