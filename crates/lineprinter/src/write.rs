//! Writers of a tone mesh: ASA carriage control, CR overstrike, ASCII, PGM.
//! All generic over `io::Write`.

use crate::mesh::ToneMesh;
use crate::ramp::Ramp;
use std::io::{self, Write};

/// The print positions of one line of a 1403-style printer plus its
/// carriage-control column: ASA lines of the default mesh are at most this
/// long.
pub const MAX_ASA_LINE: usize = 136;

/// How to write ASA text.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct AsaOptions {
    /// Split the picture into pages of this many lines, each starting with
    /// the new-page control `1`. Default: `None`, one page, no `1`.
    pub page_lines: Option<u32>,
}

impl AsaOptions {
    /// With pages of `n` lines (`None` or 0: no page breaks).
    pub fn with_page_lines(mut self, n: Option<u32>) -> AsaOptions {
        self.page_lines = n.filter(|&n| n > 0);
        self
    }
}

/// The strike lines of row `r`: strike `k` holds the `k`-th character of
/// every cell's strikes (blank where a cell has fewer), trailing blanks
/// trimmed. At least one (possibly empty) line.
fn strike_lines(mesh: &ToneMesh, ramp: &Ramp, r: u32, out: &mut Vec<Vec<u8>>) {
    let row = mesh.row(r);
    let depth = row
        .iter()
        .map(|&t| ramp.step(t as u32).strikes.len())
        .max()
        .unwrap_or(0)
        .max(1);
    out.clear();
    for k in 0..depth {
        let mut line: Vec<u8> = row
            .iter()
            .map(|&t| {
                ramp.step(t as u32)
                    .strikes
                    .as_bytes()
                    .get(k)
                    .copied()
                    .unwrap_or(b' ')
            })
            .collect();
        while line.last() == Some(&b' ') {
            line.pop();
        }
        out.push(line);
    }
}

/// ASA carriage-control text: each picture line is a line with control
/// ' ' (or '1' at the top of a page when pages are enabled) holding the
/// first strike of every cell, followed by one '+' line per further strike
/// (overprint, no advance). Exactly `mesh.lines()` non-'+' lines.
pub fn write_asa<W: Write>(
    w: &mut W,
    mesh: &ToneMesh,
    ramp: &Ramp,
    options: &AsaOptions,
) -> io::Result<()> {
    let mut lines = Vec::new();
    for r in 0..mesh.lines() {
        strike_lines(mesh, ramp, r, &mut lines);
        for (k, text) in lines.iter().enumerate() {
            let control = match (k, options.page_lines) {
                (0, Some(n)) if n > 0 && r % n == 0 => b'1',
                (0, _) => b' ',
                _ => b'+',
            };
            w.write_all(&[control])?;
            w.write_all(text)?;
            w.write_all(b"\n")?;
        }
    }
    Ok(())
}

/// Plain text with overstrikes as carriage returns: each picture line is
/// its first strike, then `CR` and the next strike, ..., then `LF` — what a
/// teletype (or `less`) shows as overstruck characters.
pub fn write_overstrike<W: Write>(w: &mut W, mesh: &ToneMesh, ramp: &Ramp) -> io::Result<()> {
    let mut lines = Vec::new();
    for r in 0..mesh.lines() {
        strike_lines(mesh, ramp, r, &mut lines);
        for (k, text) in lines.iter().enumerate() {
            if k > 0 {
                w.write_all(b"\r")?;
            }
            w.write_all(text)?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// One character per cell from a single-character ramp (see
/// [`Ramp::ascii`]), trailing blanks trimmed, for terminals.
pub fn write_ascii<W: Write>(w: &mut W, mesh: &ToneMesh, ramp: &Ramp) -> io::Result<()> {
    for r in 0..mesh.lines() {
        let mut line: Vec<u8> = mesh
            .row(r)
            .iter()
            .map(|&t| {
                ramp.step(t as u32)
                    .strikes
                    .as_bytes()
                    .first()
                    .copied()
                    .unwrap_or(b' ')
            })
            .collect();
        while line.last() == Some(&b' ') {
            line.pop();
        }
        line.push(b'\n');
        w.write_all(&line)?;
    }
    Ok(())
}

/// The mesh as a plain (P2, ASCII) netpbm PGM: width = columns, height =
/// lines, maxval = T - 1, pixel = (T - 1) - tone (paper white is white).
/// Lines are at most 70 characters, as netpbm asks.
pub fn write_pgm<W: Write>(w: &mut W, mesh: &ToneMesh) -> io::Result<()> {
    let max = mesh.tones.saturating_sub(1);
    writeln!(w, "P2")?;
    writeln!(
        w,
        "# umbra tone mesh: {} tones, pixel = {} - tone",
        mesh.tones, max
    )?;
    writeln!(w, "{} {}", mesh.columns(), mesh.lines())?;
    writeln!(w, "{max}")?;
    let mut line = String::new();
    for r in 0..mesh.lines() {
        for &t in mesh.row(r) {
            let v = max.saturating_sub(t as u32).to_string();
            if !line.is_empty() && line.len() + 1 + v.len() > 70 {
                writeln!(w, "{line}")?;
                line.clear();
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(&v);
        }
        // Each mesh row starts a new text line, for readable diffs.
        writeln!(w, "{line}")?;
        line.clear();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Mesh, ToneMesh};

    fn mesh(columns: u32, lines: u32, f: impl Fn(u32, u32) -> u8) -> ToneMesh {
        let mut cells = Vec::new();
        for r in 0..lines {
            for c in 0..columns {
                cells.push(f(c, r));
            }
        }
        ToneMesh {
            mesh: Mesh {
                columns,
                lines,
                cells,
            },
            tones: 20,
        }
    }

    fn text(f: impl FnOnce(&mut Vec<u8>) -> io::Result<()>) -> String {
        let mut v = Vec::new();
        f(&mut v).unwrap();
        String::from_utf8(v).unwrap()
    }

    #[test]
    fn asa_lines_hold_the_strikes_of_each_tone() {
        let ramp = Ramp::overstrike(20);
        let m = mesh(135, 180, |c, r| ((c + r) % 20) as u8);
        let out = text(|w| write_asa(w, &m, &ramp, &AsaOptions::default()));
        let mut picture = 0;
        let mut rows: Vec<Vec<&str>> = Vec::new();
        for line in out.lines() {
            assert!(line.len() <= MAX_ASA_LINE, "{line:?}");
            assert!(!line.ends_with(' ') || line == " ");
            match line.as_bytes()[0] {
                b' ' => {
                    picture += 1;
                    rows.push(vec![&line[1..]]);
                }
                b'+' => rows.last_mut().unwrap().push(&line[1..]),
                c => panic!("control {c}"),
            }
        }
        assert_eq!(picture, 180);
        // Reassemble each cell's strikes and compare with the ramp.
        for (r, strikes) in rows.iter().enumerate() {
            for c in 0..135u32 {
                let mut got: Vec<u8> = strikes
                    .iter()
                    .filter_map(|s| s.as_bytes().get(c as usize).copied())
                    .filter(|&b| b != b' ')
                    .collect();
                got.sort_unstable();
                let t = m.get(c, r as u32) as u32;
                assert_eq!(got, ramp.step(t).strikes.as_bytes(), "cell {c},{r}");
            }
        }
    }

    #[test]
    fn pages_start_with_a_form_feed_control() {
        let ramp = Ramp::overstrike(20);
        let m = mesh(3, 5, |_, _| 0);
        let out = text(|w| {
            write_asa(
                w,
                &m,
                &ramp,
                &AsaOptions::default().with_page_lines(Some(2)),
            )
        });
        assert_eq!(out, "1\n \n1\n \n1\n");
        let out = text(|w| write_asa(w, &m, &ramp, &AsaOptions::default()));
        assert_eq!(out, " \n \n \n \n \n");
    }

    #[test]
    fn overstrike_text_uses_carriage_returns() {
        let ramp = Ramp::overstrike(20);
        let m = mesh(2, 1, |c, _| if c == 0 { 19 } else { 1 });
        let s = ramp.step(19).strikes.as_bytes();
        let d = ramp.step(1).strikes.as_bytes()[0] as char;
        let out = text(|w| write_overstrike(w, &m, &ramp));
        let mut expect = format!("{}{d}", s[0] as char);
        for &b in &s[1..] {
            expect.push('\r');
            expect.push(b as char);
        }
        expect.push('\n');
        assert_eq!(out, expect);
    }

    #[test]
    fn ascii_and_pgm_follow_the_mesh() {
        let ramp = Ramp::ascii(20);
        let m = mesh(4, 2, |c, r| (c * 6 + r) as u8 % 20);
        let out = text(|w| write_ascii(w, &m, &ramp));
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].as_bytes()[0], b' ');
        let pgm = text(|w| write_pgm(w, &m));
        let mut it = pgm.lines().filter(|l| !l.starts_with('#'));
        assert_eq!(it.next(), Some("P2"));
        assert_eq!(it.next(), Some("4 2"));
        assert_eq!(it.next(), Some("19"));
        let px: Vec<u32> = it
            .flat_map(|l| l.split_whitespace().map(|x| x.parse().unwrap()))
            .collect();
        let expect: Vec<u32> = m.mesh.cells.iter().map(|&t| 19 - t as u32).collect();
        assert_eq!(px, expect);
        let wide = mesh(135, 1, |_, _| 0);
        assert!(text(|w| write_pgm(w, &wide)).lines().all(|l| l.len() <= 70));
    }
}
