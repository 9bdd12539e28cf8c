//! The HPGL writer (the contract of DESIGN.md): `IN;` first, `PA;`, for each
//! stroke `PU x,y;` and `PD x,y,...;` (the `PU` left out when the stroke
//! starts where the last one ended), `PU;` before every `SP n;`, `SP0;`
//! last. Absolute integer plotter units: `x = x0 + 40 u`,
//! `y = y0 + 40 (H - v)`, rounded to the nearest unit.
//!
//! A `PD` command holds at most [`MAX_PAIRS`] coordinate pairs and at most
//! [`MAX_BYTES`] bytes: the HP 7475A's input buffer is 1024 bytes and older or
//! smaller plotters (and many serial spoolers) take far less, and a plotter
//! that runs out of buffer in the middle of a command loses it; a stroke
//! that needs more continues in another `PD` command at the same point, so
//! no line is drawn twice and no gap opens.

use crate::device::Placement;
use crate::{Drawing, Stroke};
use std::io::{self, Write};

/// The most coordinate pairs in one `PD` command.
pub const MAX_PAIRS: usize = 32;
/// The most bytes in one `PD` command, `;` included.
pub const MAX_BYTES: usize = 250;

/// Writes `drawing` as HPGL, placed on the paper by `placement` (in
/// pieces of about 64 KiB: a big plot is not held whole).
pub fn write<W: Write>(mut w: W, drawing: &Drawing, placement: &Placement) -> io::Result<()> {
    emit(drawing, placement, &mut |b| w.write_all(b))
}

/// How many bytes [`write`] gathers before handing them on.
pub const CHUNK: usize = 1 << 16;

/// Appends `x,y` to `out`.
fn push_pair(out: &mut Vec<u8>, (x, y): (i64, i64)) {
    let mut b = itoa::Buffer::new();
    out.extend_from_slice(b.format(x).as_bytes());
    out.push(b',');
    out.extend_from_slice(b.format(y).as_bytes());
}

/// The HPGL of `drawing` as bytes.
pub fn to_bytes(drawing: &Drawing, placement: &Placement) -> Vec<u8> {
    let mut all = Vec::new();
    // Appending to a Vec cannot fail.
    let _ = emit(drawing, placement, &mut |b| {
        all.extend_from_slice(b);
        Ok(())
    });
    all
}

/// The HPGL of `drawing`, handed to `sink` in pieces of about [`CHUNK`]
/// bytes (each ends at a command's end).
fn emit(
    drawing: &Drawing,
    placement: &Placement,
    sink: &mut dyn FnMut(&[u8]) -> io::Result<()>,
) -> io::Result<()> {
    let mut out: Vec<u8> = Vec::with_capacity(CHUNK + 2 * MAX_BYTES);
    out.extend_from_slice(b"IN;\nPA;\n");
    let mut pen = 0;
    // Where the pen is, when it is down at the end of the last stroke.
    let mut down_at: Option<(i64, i64)> = None;
    let mut pts: Vec<(i64, i64)> = Vec::new();
    let mut pair: Vec<u8> = Vec::with_capacity(48);
    for s in &drawing.strokes {
        if out.len() >= CHUNK {
            sink(&out)?;
            out.clear();
        }
        device_points_into(s, placement, &mut pts);
        if pts.len() < 2 {
            continue;
        }
        if s.pen != pen {
            pen = s.pen;
            down_at = None;
            out.extend_from_slice(b"PU;\nSP");
            out.extend_from_slice(itoa::Buffer::new().format(pen).as_bytes());
            out.extend_from_slice(b";\n");
        }
        // A stroke that starts where the pen is goes on without lifting it.
        if down_at != Some(pts[0]) {
            out.extend_from_slice(b"PU");
            push_pair(&mut out, pts[0]);
            out.extend_from_slice(b";\n");
        }
        down_at = pts.last().copied();
        // The current PD command's length ("PD" and its pairs, commas).
        let mut len = 0;
        let mut pairs = 0;
        for &q in &pts[1..] {
            pair.clear();
            push_pair(&mut pair, q);
            // "PD" + pairs + commas + ";" within MAX_BYTES.
            if pairs == MAX_PAIRS || (pairs > 0 && len + 1 + pair.len() + 1 > MAX_BYTES) {
                out.extend_from_slice(b";\n");
                pairs = 0;
            }
            if pairs == 0 {
                out.extend_from_slice(b"PD");
                len = 2;
            } else {
                out.push(b',');
                len += 1;
            }
            out.extend_from_slice(&pair);
            len += pair.len();
            pairs += 1;
        }
        if pairs > 0 {
            out.extend_from_slice(b";\n");
        }
    }
    out.extend_from_slice(b"PU;\nSP0;\n");
    sink(&out)
}

/// The plotter units `s` is sent as: its points mapped by `placement`,
/// repeats dropped. A stroke of fewer than two is not sent.
pub(crate) fn device_points(s: &Stroke, placement: &Placement) -> Vec<(i64, i64)> {
    let mut pts: Vec<(i64, i64)> = Vec::with_capacity(s.points.len());
    device_points_into(s, placement, &mut pts);
    pts
}

/// [`device_points`] into `pts` (cleared first).
fn device_points_into(s: &Stroke, placement: &Placement, pts: &mut Vec<(i64, i64)>) {
    pts.clear();
    for p in &s.points {
        let q = placement.map(p.u, p.v);
        if pts.last() != Some(&q) {
            pts.push(q);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::Device;
    use crate::hpgl::parse;
    use crate::path::{LineKind, Stroke};
    use halftone::Point2;

    use crate::test_drawing as drawing;

    /// A boundary stroke of `n` points in the default frame, drawn from the
    /// generator state `x` (a 64-bit LCG), with pen `pen` and tone `tone`.
    fn random_stroke(x: &mut u64, n: usize, pen: u32, tone: u32) -> Stroke {
        let points = (0..n)
            .map(|_| {
                *x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                Point2::new((*x >> 40) as f64 % 250.0, (*x >> 20) as f64 % 180.0)
            })
            .collect();
        Stroke {
            pen,
            tone,
            kind: LineKind::Boundary,
            points,
        }
    }

    /// `write` hands the bytes on in pieces, the same bytes as `to_bytes`,
    /// on a plot several pieces long.
    #[test]
    fn written_in_pieces_is_the_same_as_the_bytes() {
        let mut x: u64 = 3;
        let strokes: Vec<Stroke> = (0..6000u32)
            .map(|i| random_stroke(&mut x, 3 + i as usize % 7, 1 + i / 2000, i % 10))
            .collect();
        let d = drawing(strokes);
        let place = Device::DEFAULT.place(250.0, 180.0);
        let bytes = to_bytes(&d, &place);
        assert!(bytes.len() > 3 * CHUNK, "{}", bytes.len());
        let mut writes = 0;
        let mut out = Vec::new();
        struct Counting<'a>(&'a mut Vec<u8>, &'a mut usize);
        impl Write for Counting<'_> {
            fn write(&mut self, b: &[u8]) -> io::Result<usize> {
                *self.1 += 1;
                self.0.extend_from_slice(b);
                Ok(b.len())
            }
            fn flush(&mut self) -> io::Result<()> {
                Ok(())
            }
        }
        write(Counting(&mut out, &mut writes), &d, &place).unwrap();
        assert_eq!(out, bytes);
        assert!(writes > 3, "{writes}");
    }

    #[test]
    fn written_then_read_gives_the_same_polylines() {
        let mut x: u64 = 7;
        let strokes: Vec<Stroke> = (0..40u32)
            .map(|i| random_stroke(&mut x, 2 + (i as usize * 7) % 90, 1 + i / 10, i % 10))
            .collect();
        let d = drawing(strokes);
        let place = Device::DEFAULT.place(250.0, 180.0);
        let bytes = to_bytes(&d, &place);
        let text = String::from_utf8(bytes.clone()).unwrap();
        assert!(text.starts_with("IN;"));
        assert!(text.ends_with("PU;\nSP0;\n"));
        for (i, cmd) in text.split(';').enumerate() {
            let cmd = cmd.trim();
            if cmd.starts_with("SP") && i > 0 {
                // The command before every SP is PU.
                let prev = text.split(';').nth(i - 1).unwrap().trim();
                assert_eq!(prev, "PU", "before {cmd}");
            }
            if let Some(list) = cmd.strip_prefix("PD") {
                assert!(list.split(',').count() <= 2 * MAX_PAIRS, "{cmd}");
                assert!(cmd.len() < MAX_BYTES, "{cmd}");
            }
        }
        let (plot, warnings) = parse(&bytes).unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
        let expected: Vec<(u32, Vec<(f64, f64)>)> = d
            .strokes
            .iter()
            .map(|s| {
                let mut pts: Vec<(f64, f64)> = Vec::new();
                for p in &s.points {
                    let (x, y) = place.map(p.u, p.v);
                    if pts.last() != Some(&(x as f64, y as f64)) {
                        pts.push((x as f64, y as f64));
                    }
                }
                (s.pen, pts)
            })
            .collect();
        let got: Vec<(u32, Vec<(f64, f64)>)> = plot
            .strokes
            .into_iter()
            .map(|s| (s.pen, s.points))
            .collect();
        assert_eq!(got, expected);
    }

    #[test]
    fn strokes_that_round_to_a_point_are_dropped() {
        let d = drawing(vec![Stroke {
            pen: 1,
            tone: 1,
            kind: LineKind::Boundary,
            points: vec![Point2::new(1.0, 1.0), Point2::new(1.001, 1.0)],
        }]);
        let text = String::from_utf8(to_bytes(&d, &Device::DEFAULT.place(250.0, 180.0))).unwrap();
        assert_eq!(text, "IN;\nPA;\nPU;\nSP0;\n");
    }
}
