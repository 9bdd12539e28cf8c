//! The glyph and ink model: how much of a character cell one strike, or a
//! pile of overstrikes, inks.
//!
//! Type faces come from the public-domain `font8x8` bitmap font (basic
//! Latin). The 8 x 8 grid is scaled into the cell: a font pixel is
//! `pitch / 9` wide (the glyph box is 8/9 of the cell width, leaving half a
//! font pixel of white on each side, as type slugs leave between
//! characters) and 1.25 times as tall (1403 type is taller than wide), at
//! most `line height / 9`. The box is centred in the cell.
//!
//! Ink: every run of set font pixels in a row is inked as a rectangle
//! dilated by [`INK_SPREAD`] font-pixel widths on every side, with rounded
//! corners of that radius (ribbon ink spreads around the type face), and
//! rasterised anti-aliased with tiny-skia. The ink of several strikes in one
//! cell is the union of their masks (per-pixel maximum): ink on ink is no
//! darker. Darkness of a cell = inked fraction of the cell area.
//!
//! The same model measures the tone ramp ([`crate::ramp`]) and draws the
//! emulated printout ([`crate::emulate`]), so an emulated page's mean ink
//! per cell follows the intended tone.

use tiny_skia::{FillRule, Mask, Path, PathBuilder, Transform};

/// Font pixels per character pitch: the font pixel is `pitch / 9` wide.
pub const FONT_PIXELS_PER_PITCH: f64 = 9.0;
/// Height of a font pixel over its width.
pub const FONT_PIXEL_ASPECT: f64 = 1.25;
/// Ink spread around the type face, in font-pixel widths.
pub const INK_SPREAD: f64 = 0.25;

/// The 8 x 8 bitmap struck for byte `b`: lower-case letters print as
/// upper-case (a 1403 chain has no lower case), the blank, control bytes
/// and non-ASCII bytes print nothing.
pub fn bitmap(b: u8) -> [u8; 8] {
    let b = b.to_ascii_uppercase();
    if b.is_ascii_graphic() {
        font8x8::legacy::BASIC_LEGACY[b as usize]
    } else {
        [0; 8]
    }
}

/// An ink mask: alpha 0..=255 per device pixel, row-major, covering one
/// character cell from its top-left corner.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InkMask {
    /// Width in device pixels.
    pub width: u32,
    /// Height in device pixels.
    pub height: u32,
    /// `width * height` alpha values.
    pub data: Vec<u8>,
}

impl InkMask {
    /// An empty (blank) mask.
    pub fn blank(width: u32, height: u32) -> InkMask {
        InkMask {
            width,
            height,
            data: vec![0; width as usize * height as usize],
        }
    }

    /// The union with `other` (same size): per-pixel maximum.
    pub fn union_with(&mut self, other: &InkMask) {
        debug_assert_eq!(self.data.len(), other.data.len());
        for (a, b) in self.data.iter_mut().zip(&other.data) {
            *a = (*a).max(*b);
        }
    }

    /// The total ink, in pixel units (sum of alpha / 255).
    pub fn ink(&self) -> f64 {
        self.data.iter().map(|&a| a as u64).sum::<u64>() as f64 / 255.0
    }
}

/// The glyph model at one device resolution and cell size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlyphModel {
    /// Cell width in device pixels.
    pub cell_width: f64,
    /// Cell height in device pixels.
    pub cell_height: f64,
    /// Font pixel width in device pixels.
    pub font_pixel_width: f64,
    /// Font pixel height in device pixels.
    pub font_pixel_height: f64,
}

impl GlyphModel {
    /// The model at `dpi` device pixels per inch for a printer of `cpi`
    /// characters per inch and `lpi` lines per inch. All three must be
    /// finite and positive (the callers validate them).
    pub fn new(dpi: f64, cpi: f64, lpi: f64) -> GlyphModel {
        let cell_width = dpi / cpi;
        let cell_height = dpi / lpi;
        let font_pixel_width = cell_width / FONT_PIXELS_PER_PITCH;
        let font_pixel_height =
            (font_pixel_width * FONT_PIXEL_ASPECT).min(cell_height / FONT_PIXELS_PER_PITCH);
        GlyphModel {
            cell_width,
            cell_height,
            font_pixel_width,
            font_pixel_height,
        }
    }

    /// The size of a glyph mask: the cell rounded up to whole pixels.
    pub fn mask_size(&self) -> (u32, u32) {
        (
            self.cell_width.ceil().max(1.0) as u32,
            self.cell_height.ceil().max(1.0) as u32,
        )
    }

    /// The cell area in device pixels.
    pub fn cell_area(&self) -> f64 {
        self.cell_width * self.cell_height
    }

    /// The ink outline of one strike of byte `b`, in cell pixel coordinates,
    /// or `None` for a character that prints nothing.
    pub fn outline(&self, b: u8) -> Option<Path> {
        let rows = bitmap(b);
        let (fx, fy) = (self.font_pixel_width, self.font_pixel_height);
        let ox = (self.cell_width - 8.0 * fx) / 2.0;
        let oy = (self.cell_height - 8.0 * fy) / 2.0;
        let s = INK_SPREAD * fx;
        let mut pb = PathBuilder::new();
        for (r, &bits) in rows.iter().enumerate() {
            let mut c = 0;
            while c < 8 {
                if bits >> c & 1 == 0 {
                    c += 1;
                    continue;
                }
                let start = c;
                while c < 8 && bits >> c & 1 == 1 {
                    c += 1;
                }
                let x0 = ox + start as f64 * fx - s;
                let x1 = ox + c as f64 * fx + s;
                let y0 = oy + r as f64 * fy - s;
                let y1 = oy + (r + 1) as f64 * fy + s;
                push_round_rect(
                    &mut pb, x0 as f32, y0 as f32, x1 as f32, y1 as f32, s as f32,
                );
            }
        }
        pb.finish()
    }

    /// The ink mask of one strike of byte `b`.
    pub fn render(&self, b: u8) -> InkMask {
        let (w, h) = self.mask_size();
        let Some(path) = self.outline(b) else {
            return InkMask::blank(w, h);
        };
        let Some(mut mask) = Mask::new(w, h) else {
            return InkMask::blank(w, h);
        };
        mask.fill_path(&path, FillRule::Winding, true, Transform::identity());
        InkMask {
            width: w,
            height: h,
            data: mask.take(),
        }
    }
}

/// A clockwise (in y-down coordinates) rectangle with rounded corners of
/// radius `r`, so that every contour winds the same way and a non-zero fill
/// is their union.
fn push_round_rect(pb: &mut PathBuilder, x0: f32, y0: f32, x1: f32, y1: f32, r: f32) {
    pb.move_to(x0 + r, y0);
    pb.line_to(x1 - r, y0);
    pb.quad_to(x1, y0, x1, y0 + r);
    pb.line_to(x1, y1 - r);
    pb.quad_to(x1, y1, x1 - r, y1);
    pb.line_to(x0 + r, y1);
    pb.quad_to(x0, y1, x0, y1 - r);
    pb.line_to(x0, y0 + r);
    pb.quad_to(x0, y0, x0 + r, y0);
    pb.close();
}

/// Glyph masks of every byte at one [`GlyphModel`], rendered on first use.
#[derive(Clone, Debug)]
pub struct GlyphCache {
    model: GlyphModel,
    masks: Vec<Option<InkMask>>,
}

impl GlyphCache {
    /// An empty cache for `model`.
    pub fn new(model: GlyphModel) -> GlyphCache {
        GlyphCache {
            model,
            masks: vec![None; 256],
        }
    }

    /// The model.
    pub fn model(&self) -> &GlyphModel {
        &self.model
    }

    /// The mask of byte `b` (lower case shares the upper-case mask).
    pub fn get(&mut self, b: u8) -> &InkMask {
        let key = b.to_ascii_uppercase() as usize;
        let model = self.model;
        self.masks[key].get_or_insert_with(|| model.render(key as u8))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blank_prints_nothing_and_letters_ink_part_of_the_cell() {
        let m = GlyphModel::new(300.0, 10.0, 6.0);
        assert_eq!(m.mask_size(), (30, 50));
        assert_eq!(m.render(b' ').ink(), 0.0);
        assert_eq!(m.render(0x07).ink(), 0.0);
        assert_eq!(m.render(0xe9).ink(), 0.0);
        let dot = m.render(b'.').ink() / m.cell_area();
        let em = m.render(b'M').ink() / m.cell_area();
        assert!(dot > 0.005 && dot < em, "dot {dot} M {em}");
        assert!(em < 0.6, "M {em}");
        assert_eq!(m.render(b'm'), m.render(b'M'));
    }

    #[test]
    fn ink_stays_inside_the_cell_margins() {
        // The spread ink ends a quarter font pixel inside the cell: the
        // outermost pixel columns hold at most a sliver, the top and bottom
        // rows nothing.
        let m = GlyphModel::new(300.0, 10.0, 6.0);
        for b in 0x21u8..=0x7e {
            let g = m.render(b);
            let w = g.width as usize;
            for y in 0..g.height as usize {
                let row = &g.data[y * w..(y + 1) * w];
                assert!(row[0] <= 64 && row[w - 1] <= 64, "{}: {row:?}", b as char);
            }
            let last = g.data.len() - w;
            assert!(
                g.data[..w].iter().chain(&g.data[last..]).all(|&a| a == 0),
                "{}",
                b as char
            );
        }
    }

    #[test]
    fn union_is_idempotent_and_covers_both() {
        let m = GlyphModel::new(300.0, 10.0, 6.0);
        let (a, b) = (m.render(b'O'), m.render(b'X'));
        let mut u = a.clone();
        u.union_with(&b);
        assert!(u.ink() >= a.ink().max(b.ink()));
        assert!(u.ink() <= a.ink() + b.ink());
        let mut uu = u.clone();
        uu.union_with(&b);
        assert_eq!(uu, u);
    }

    #[test]
    fn ink_area_scales_with_resolution() {
        let lo = GlyphModel::new(150.0, 10.0, 6.0);
        let hi = GlyphModel::new(600.0, 10.0, 6.0);
        for b in [b'.', b'A', b'M', b'#', b'@'] {
            let (cl, ch) = (
                lo.render(b).ink() / lo.cell_area(),
                hi.render(b).ink() / hi.cell_area(),
            );
            assert!((cl - ch).abs() < 0.01, "{}: {cl} vs {ch}", b as char);
        }
    }
}
