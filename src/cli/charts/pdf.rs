//! A minimal vector PDF backend for plotters: one page, lines, polygons,
//! rectangles, circles and text in the standard Helvetica and Symbol fonts
//! (no font files embedded; Greek letters and math signs in Symbol), with
//! transparency through ExtGState. Enough for line plots, in pure Rust and
//! without dependencies.
//!
//! Coordinates are the backend's units (plotters' pixels, y down); the page
//! is `size / scale` points, so a figure laid out at `scale` units per point
//! prints at its intended size with fonts at their point sizes.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontTransform,
};

/// Why the PDF could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}", path.display())]
pub struct PdfError {
    path: PathBuf,
    #[source]
    source: std::io::Error,
}

/// A one-page PDF written to `path` on [`DrawingBackend::present`].
pub struct PdfBackend {
    path: PathBuf,
    size: (u32, u32),
    scale: f64,
    content: String,
    /// Alpha value (in 1/1000) → ExtGState name index.
    alphas: BTreeMap<u32, usize>,
    saved: bool,
}

impl PdfBackend {
    /// A page of `size` units at `scale` units per point.
    pub fn new(path: &Path, size: (u32, u32), scale: f64) -> Self {
        let mut content = String::new();
        // Units → points, y up → y down.
        let _ = writeln!(
            content,
            "{} 0 0 {} 0 {} cm 1 J 1 j",
            num(1.0 / scale),
            num(-1.0 / scale),
            num(size.1 as f64 / scale)
        );
        Self {
            path: path.to_owned(),
            size,
            scale,
            content,
            alphas: BTreeMap::new(),
            saved: false,
        }
    }

    fn set_alpha(&mut self, alpha: f64) {
        let key = (alpha.clamp(0.0, 1.0) * 1000.0).round() as u32;
        let n = self.alphas.len();
        let i = *self.alphas.entry(key).or_insert(n);
        let _ = writeln!(self.content, "/GS{i} gs");
    }

    fn stroke_color(&mut self, c: BackendColor, width: u32) {
        self.set_alpha(c.alpha);
        let (r, g, b) = rgb(c);
        let _ = writeln!(
            self.content,
            "{r} {g} {b} RG {} w",
            num(width.max(1) as f64)
        );
    }

    fn fill_color(&mut self, c: BackendColor) {
        self.set_alpha(c.alpha);
        let (r, g, b) = rgb(c);
        let _ = writeln!(self.content, "{r} {g} {b} rg");
    }

    fn path_ops(&mut self, pts: &[BackendCoord]) {
        for (i, p) in pts.iter().enumerate() {
            let op = if i == 0 { "m" } else { "l" };
            let _ = writeln!(self.content, "{} {} {op}", p.0, p.1);
        }
    }

    /// The whole file.
    pub fn to_bytes(&self) -> Vec<u8> {
        let (w, h) = (
            self.size.0 as f64 / self.scale,
            self.size.1 as f64 / self.scale,
        );
        let gs: String = self
            .alphas
            .iter()
            .map(|(a, i)| {
                let a = num(*a as f64 / 1000.0);
                format!("/GS{i} << /Type /ExtGState /CA {a} /ca {a} >> ")
            })
            .collect();
        let objects = [
            "<< /Type /Catalog /Pages 2 0 R >>".to_string(),
            "<< /Type /Pages /Kids [3 0 R] /Count 1 >>".to_string(),
            format!(
                "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 {} {}] /Resources << /Font << /F1 4 0 R /F2 5 0 R >> /ExtGState << {gs}>> >> /Contents 6 0 R >>",
                num(w),
                num(h)
            ),
            "<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica /Encoding /WinAnsiEncoding >>"
                .to_string(),
            "<< /Type /Font /Subtype /Type1 /BaseFont /Symbol >>".to_string(),
            format!(
                "<< /Length {} >>\nstream\n{}endstream",
                self.content.len(),
                self.content
            ),
            "<< /Producer (rollsim plot) >>".to_string(),
        ];
        let mut out: Vec<u8> = b"%PDF-1.4\n%\xe2\xe3\xcf\xd3\n".to_vec();
        let mut offsets = Vec::new();
        for (i, o) in objects.iter().enumerate() {
            offsets.push(out.len());
            out.extend_from_slice(format!("{} 0 obj\n{o}\nendobj\n", i + 1).as_bytes());
        }
        let xref = out.len();
        let mut tail = format!("xref\n0 {}\n0000000000 65535 f \n", objects.len() + 1);
        for o in offsets {
            let _ = writeln!(tail, "{o:010} 00000 n ");
        }
        let _ = write!(
            tail,
            "trailer\n<< /Size {} /Root 1 0 R /Info 7 0 R >>\nstartxref\n{xref}\n%%EOF\n",
            objects.len() + 1
        );
        out.extend_from_slice(tail.as_bytes());
        out
    }
}

fn rgb(c: BackendColor) -> (String, String, String) {
    let f = |v: u8| num(v as f64 / 255.0);
    (f(c.rgb.0), f(c.rgb.1), f(c.rgb.2))
}

/// A number in short PDF form (up to 4 decimals, no `-0`).
fn num(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".into()
    } else {
        s.to_string()
    }
}

/// The first character of `text` the PDF's standard fonts (Helvetica and
/// Symbol) cannot draw (it would come out as `?`), if any.
pub fn undrawable(text: &str) -> Option<char> {
    text.chars()
        .find(|&c| c != '?' && glyph(c) == (Font::Helvetica, b'?'))
}

/// Which standard font draws a character and its code there.
fn glyph(c: char) -> (Font, u8) {
    let symbol = |b: u8| (Font::Symbol, b);
    match c {
        ' '..='~' => (Font::Helvetica, c as u8),
        '\u{a0}'..='\u{ff}' if !matches!(c, '±' | '×' | '÷' | '¬') => {
            (Font::Helvetica, c as u32 as u8)
        }
        '–' => (Font::Helvetica, 0x96),
        '—' => (Font::Helvetica, 0x97),
        '•' => (Font::Helvetica, 0x95),
        '’' => (Font::Helvetica, 0x92),
        '−' => symbol(0x2d),
        '±' => symbol(0xb1),
        '×' => symbol(0xb4),
        '÷' => symbol(0xb8),
        '¬' => symbol(0xd8),
        '≤' => symbol(0xa3),
        '≥' => symbol(0xb3),
        '≈' => symbol(0xbb),
        '≠' => symbol(0xb9),
        '∞' => symbol(0xa5),
        '→' => symbol(0xae),
        'Α'..='Ω' | 'α'..='ω' => {
            const UPPER: &[u8; 25] = b"ABGDEZHQIKLMNXOPR?STUFCYW";
            const LOWER: &[u8; 25] = b"abgdezhqiklmnxoprVstufcyw";
            let (table, base) = if c >= 'α' {
                (LOWER, 'α' as u32)
            } else {
                (UPPER, 'Α' as u32)
            };
            symbol(table[(c as u32 - base) as usize])
        }
        'ϕ' => symbol(b'j'),
        _ => (Font::Helvetica, b'?'),
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Font {
    Helvetica,
    Symbol,
}

/// Advance width in 1/1000 em (Adobe's AFM metrics of the standard fonts).
fn width(font: Font, code: u8) -> f64 {
    match font {
        Font::Helvetica => {
            const ASCII: [u16; 95] = [
                278, 278, 355, 556, 556, 889, 667, 191, 333, 333, 389, 584, 278, 333, 278, 278,
                556, 556, 556, 556, 556, 556, 556, 556, 556, 556, 278, 278, 584, 584, 584, 556,
                1015, 667, 667, 722, 722, 667, 611, 778, 722, 278, 500, 667, 556, 833, 722, 778,
                667, 778, 722, 667, 611, 722, 667, 944, 667, 667, 611, 278, 278, 278, 469, 556,
                333, 556, 556, 500, 556, 556, 278, 556, 556, 222, 222, 500, 222, 833, 556, 556,
                556, 556, 333, 500, 278, 556, 500, 722, 500, 500, 500, 334, 260, 334, 584,
            ];
            match code {
                32..=126 => ASCII[(code - 32) as usize] as f64,
                0x96 | 0xb2 | 0xb3 | 0xb9 => 556.0,
                0x97 => 1000.0,
                0xb0 => 400.0,
                0xb7 | 0x95 => 278.0,
                _ => 556.0,
            }
        }
        Font::Symbol => match code {
            b'a' => 631.0,
            b'b' | b'c' | b'k' | b'l' | b'p' | b'r' => 549.0,
            b'g' => 411.0,
            b'd' | b'z' => 494.0,
            b'e' | b't' => 439.0,
            b'h' | b's' => 603.0,
            b'q' | b'n' | b'f' => 521.0,
            b'i' => 329.0,
            b'm' | b'u' => 576.0,
            b'x' => 493.0,
            b'y' | b'w' => 686.0,
            b'o' => 549.0,
            b'j' => 603.0,
            b'A'..=b'Z' => 722.0,
            _ => 549.0,
        },
    }
}

/// Runs of (font, codes) and the total width at `size`.
fn layout(text: &str, size: f64) -> (Vec<(Font, Vec<u8>)>, f64) {
    let mut runs: Vec<(Font, Vec<u8>)> = Vec::new();
    let mut w = 0.0;
    for c in text
        .chars()
        .filter(|c| !('\u{300}'..='\u{36f}').contains(c))
    {
        let (f, b) = glyph(c);
        w += width(f, b) * size / 1000.0;
        match runs.last_mut() {
            Some((lf, codes)) if *lf == f => codes.push(b),
            _ => runs.push((f, vec![b])),
        }
    }
    (runs, w)
}

fn pdf_string(codes: &[u8]) -> String {
    let mut s = String::from("(");
    for &b in codes {
        match b {
            b'(' | b')' | b'\\' => {
                s.push('\\');
                s.push(b as char);
            }
            32..=126 => s.push(b as char),
            _ => {
                let _ = write!(s, "\\{b:03o}");
            }
        }
    }
    s.push(')');
    s
}

impl DrawingBackend for PdfBackend {
    type ErrorType = PdfError;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<PdfError>> {
        Ok(())
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<PdfError>> {
        std::fs::write(&self.path, self.to_bytes()).map_err(|source| {
            DrawingErrorKind::DrawingError(PdfError {
                path: self.path.clone(),
                source,
            })
        })?;
        self.saved = true;
        Ok(())
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<PdfError>> {
        if color.alpha > 0.0 {
            self.fill_color(color);
            let _ = writeln!(self.content, "{} {} 1 1 re f", point.0, point.1);
        }
        Ok(())
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<PdfError>> {
        self.draw_path([from, to], style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<PdfError>> {
        let c = style.color();
        if c.alpha == 0.0 {
            return Ok(());
        }
        let (x, y) = upper_left;
        let (w, h) = (bottom_right.0 - x, bottom_right.1 - y);
        if fill {
            self.fill_color(c);
            let _ = writeln!(self.content, "{x} {y} {w} {h} re f");
        } else {
            self.stroke_color(c, style.stroke_width());
            let _ = writeln!(self.content, "{x} {y} {w} {h} re S");
        }
        Ok(())
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<PdfError>> {
        let c = style.color();
        if c.alpha == 0.0 {
            return Ok(());
        }
        let pts: Vec<BackendCoord> = path.into_iter().collect();
        if pts.len() < 2 {
            return Ok(());
        }
        self.stroke_color(c, style.stroke_width());
        self.path_ops(&pts);
        self.content.push_str("S\n");
        Ok(())
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<PdfError>> {
        let c = style.color();
        if c.alpha == 0.0 {
            return Ok(());
        }
        let (x, y, r) = (center.0 as f64, center.1 as f64, radius as f64);
        let k = 0.5523 * r;
        if fill {
            self.fill_color(c);
        } else {
            self.stroke_color(c, style.stroke_width());
        }
        let _ = writeln!(
            self.content,
            "{} {} m {} {} {} {} {} {} c {} {} {} {} {} {} c {} {} {} {} {} {} c {} {} {} {} {} {} c {}",
            num(x + r), num(y),
            num(x + r), num(y + k), num(x + k), num(y + r), num(x), num(y + r),
            num(x - k), num(y + r), num(x - r), num(y + k), num(x - r), num(y),
            num(x - r), num(y - k), num(x - k), num(y - r), num(x), num(y - r),
            num(x + k), num(y - r), num(x + r), num(y - k), num(x + r), num(y),
            if fill { "f" } else { "S" }
        );
        Ok(())
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<PdfError>> {
        let c = style.color();
        if c.alpha == 0.0 {
            return Ok(());
        }
        let pts: Vec<BackendCoord> = vert.into_iter().collect();
        if pts.len() < 3 {
            return Ok(());
        }
        self.fill_color(c);
        self.path_ops(&pts);
        self.content.push_str("h f\n");
        Ok(())
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<PdfError>> {
        let c = style.color();
        if c.alpha == 0.0 || text.is_empty() {
            return Ok(());
        }
        let size = style.size();
        let (runs, w) = layout(text, size);
        // Offsets in the text's own frame (x along, y down).
        let dx = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Center => -w / 2.0,
            HPos::Right => -w,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0.76 * size,
            VPos::Center => 0.36 * size,
            VPos::Bottom => -0.2 * size,
        };
        // Text matrix: the page is flipped (y down), so glyphs need a flip too.
        let (a, b, cc, d) = match style.transform() {
            FontTransform::None => (1.0, 0.0, 0.0, -1.0),
            FontTransform::Rotate90 => (0.0, 1.0, 1.0, 0.0),
            FontTransform::Rotate180 => (-1.0, 0.0, 0.0, 1.0),
            FontTransform::Rotate270 => (0.0, -1.0, -1.0, 0.0),
        };
        // Origin: pos + R·(dx, dy) with R the rotation of the frame (x along, y down).
        let (ox, oy) = match style.transform() {
            FontTransform::None => (dx, dy),
            FontTransform::Rotate90 => (-dy, dx),
            FontTransform::Rotate180 => (-dx, -dy),
            FontTransform::Rotate270 => (dy, -dx),
        };
        self.fill_color(c);
        let _ = write!(
            self.content,
            "BT {} {} {} {} {} {} Tm",
            num(a),
            num(b),
            num(cc),
            num(d),
            num(pos.0 as f64 + ox),
            num(pos.1 as f64 + oy)
        );
        for (font, codes) in runs {
            let f = if font == Font::Helvetica { "F1" } else { "F2" };
            let _ = write!(
                self.content,
                " /{f} {} Tf {} Tj",
                num(size),
                pdf_string(&codes)
            );
        }
        self.content.push_str(" ET\n");
        Ok(())
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<PdfError>> {
        let (_, w) = layout(text, style.size());
        Ok((w.ceil() as u32, style.size().ceil() as u32))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn greek_and_math_go_to_symbol_the_rest_to_helvetica() {
        assert_eq!(glyph('δ'), (Font::Symbol, b'd'));
        assert_eq!(glyph('ε'), (Font::Symbol, b'e'));
        assert_eq!(glyph('φ'), (Font::Symbol, b'f'));
        assert_eq!(glyph('ψ'), (Font::Symbol, b'y'));
        assert_eq!(glyph('Δ'), (Font::Symbol, b'D'));
        assert_eq!(glyph('−'), (Font::Symbol, 0x2d));
        assert_eq!(glyph('°'), (Font::Helvetica, 0xb0));
        assert_eq!(glyph('a'), (Font::Helvetica, b'a'));
        let (runs, w) = layout("δ = 1", 10.0);
        assert_eq!(runs.len(), 2);
        assert!((w - (494.0 + 278.0 + 584.0 + 278.0 + 556.0) / 100.0).abs() < 1e-9);
        assert_eq!(pdf_string(b"(a)\\\xb0"), "(\\(a\\)\\\\\\260)");
        assert_eq!(num(-0.00001), "0");
        assert_eq!(num(2.5), "2.5");
    }
}
