//! A drawing-backend wrapper that typesets subscripts: in any text plotters
//! draws through it (titles, tick and axis labels, legends), `δ_{drv}` is
//! drawn as δ with "drv" as a subscript (70 % size, lowered). Text without
//! `_{` passes through unchanged. Works on every backend (PNG, SVG, PDF),
//! horizontal or rotated.

use plotters::style::{FontDesc, TextStyle};
use plotters_backend::text_anchor::{HPos, Pos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// Size of a subscript relative to its base text.
const SUB_SIZE: f64 = 0.7;
/// How far a subscript sits below the base line, relative to the base size.
const SUB_DROP: f64 = 0.28;

/// Splits `text` into (segment, is_subscript) runs: `a_{b}c` → a, b (sub), c.
/// An unclosed `_{` is taken literally.
pub fn segments(text: &str) -> Vec<(&str, bool)> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("_{") {
        let Some(j) = rest[i + 2..].find('}') else {
            break;
        };
        if i > 0 {
            out.push((&rest[..i], false));
        }
        out.push((&rest[i + 2..i + 2 + j], true));
        rest = &rest[i + 2 + j + 1..];
    }
    if !rest.is_empty() {
        out.push((rest, false));
    }
    out
}

/// Wraps a backend and typesets `_{…}` subscripts in text.
pub struct Rich<B>(pub B);

fn style_of<'a, S: BackendTextStyle>(s: &'a S, scale: f64, h: HPos) -> TextStyle<'a> {
    let font = FontDesc::new(s.family(), s.size() * scale, s.style()).transform(s.transform());
    TextStyle {
        font,
        color: s.color(),
        pos: Pos::new(h, s.anchor().v_pos),
    }
}

impl<B: DrawingBackend> DrawingBackend for Rich<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.blit_bitmap(pos, size, src)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        if !text.contains("_{") {
            return self.0.draw_text(text, style, pos);
        }
        let segs = segments(text);
        let mut placed = Vec::with_capacity(segs.len());
        for (s, sub) in &segs {
            let st = style_of(style, if *sub { SUB_SIZE } else { 1.0 }, HPos::Left);
            placed.push(self.measure(s, &st)?);
        }
        let total: f64 = placed.iter().map(|m| m.advance).sum();
        let mut along = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Center => -total / 2.0,
            HPos::Right => -total,
        };
        let trans = style.transform();
        for ((s, sub), m) in segs.iter().zip(placed) {
            let drop = if *sub { SUB_DROP * style.size() } else { 0.0 };
            let st = style_of(style, if *sub { SUB_SIZE } else { 1.0 }, HPos::Left);
            let x = (along + m.lead).round() as i32;
            let (dx, dy) = trans.transform(x, drop.round() as i32);
            self.0.draw_text(s.trim(), &st, (pos.0 + dx, pos.1 + dy))?;
            along += m.advance;
        }
        Ok(())
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<B::ErrorType>> {
        if !text.contains("_{") {
            return self.0.estimate_text_size(text, style);
        }
        let (mut w, mut h) = (0.0f64, 0u32);
        for (s, sub) in segments(text) {
            let st = style_of(style, if sub { SUB_SIZE } else { 1.0 }, HPos::Left);
            w += self.measure(s, &st)?.advance;
            let sh = self.0.estimate_text_size(s.trim(), &st)?.1;
            let drop = if sub { SUB_DROP * style.size() } else { 0.0 };
            h = h.max(sh + drop.round() as u32);
        }
        Ok((w.ceil() as u32, h))
    }
}

/// Where a segment's glyphs start (after its leading blanks) and how far
/// it advances, in backend units.
struct Measure {
    lead: f64,
    advance: f64,
}

impl<B: DrawingBackend> Rich<B> {
    /// Measures `s`: the text box of its glyphs plus its blanks at either
    /// end (a text box need not count those, and SVG renderers drop them).
    fn measure(
        &self,
        s: &str,
        st: &TextStyle<'_>,
    ) -> Result<Measure, DrawingErrorKind<B::ErrorType>> {
        let glyphs = s.trim();
        let (before, after) = (s.len() - s.trim_start().len(), s.len() - s.trim_end().len());
        let width = |t: &str| self.0.estimate_text_size(t, st).map(|(w, _)| w as f64);
        let space = if before + after > 0 {
            width("x x")? - width("xx")?
        } else {
            0.0
        };
        let core = if glyphs.is_empty() {
            0.0
        } else {
            width(glyphs)?
        };
        Ok(Measure {
            lead: before as f64 * space,
            advance: core + (before + after).min(s.len()) as f64 * space,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subscripts_split_and_unclosed_markup_is_literal() {
        assert_eq!(
            segments("δ_{drv}, run 1"),
            vec![("δ", false), ("drv", true), (", run 1", false)]
        );
        assert_eq!(segments("a_{b"), vec![("a_{b", false)]);
        assert_eq!(segments("x"), vec![("x", false)]);
    }
}
