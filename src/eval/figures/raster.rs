//! The PNG side's text: a wrapper around a bitmap backend that sets text with ab_glyph in the
//! bundled DejaVu Sans, each glyph at its true position. (Plotters' own ab_glyph text drops
//! every glyph's side bearing, which spaces letters unevenly: "m ean", "1 0".) Everything
//! else is passed through to the wrapped backend unchanged.

use ab_glyph::{Font, FontRef, Glyph, PxScale, ScaleFont, point};
use anyhow::{Result, anyhow};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// A backend whose text is typeset by [`Typeset::draw_text`].
pub struct Typeset<B> {
    inner: B,
    font: FontRef<'static>,
}

impl<B: DrawingBackend> Typeset<B> {
    /// Wraps `inner`.
    pub fn new(inner: B) -> Result<Typeset<B>> {
        let font = FontRef::try_from_slice(dejavu::sans::regular())
            .map_err(|e| anyhow!("the bundled DejaVu Sans font cannot be read: {e}"))?;
        Ok(Typeset { inner, font })
    }

    /// The glyphs of `text` on a baseline at y = `baseline`, starting at x = `left`, and the
    /// advance width of the whole line, kerned.
    fn line(&self, text: &str, scale: PxScale, left: f32, baseline: f32) -> (Vec<Glyph>, f32) {
        let font = self.font.as_scaled(scale);
        let mut caret = left;
        let mut previous = None;
        let mut glyphs = Vec::with_capacity(text.len());
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(previous) = previous {
                caret += font.kern(previous, id);
            }
            glyphs.push(id.with_scale_and_position(scale, point(caret, baseline)));
            caret += font.h_advance(id);
            previous = Some(id);
        }
        (glyphs, caret - left)
    }
}

/// Plotters' text size, used as ab_glyph's pixel scale as plotters' ab_glyph text does.
fn scale_of(size: f64) -> PxScale {
    PxScale::from(size as f32)
}

impl<B: DrawingBackend> DrawingBackend for Typeset<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<B::ErrorType>> {
        let scale = scale_of(style.size());
        let font = self.font.as_scaled(scale);
        let (_, width) = self.line(text, scale, 0.0, 0.0);
        Ok((
            width.ceil() as u32,
            (font.ascent() - font.descent()).ceil() as u32,
        ))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let scale = scale_of(style.size());
        let font = self.font.as_scaled(scale);
        let (_, width) = self.line(text, scale, 0.0, 0.0);
        // Glyph positions relative to the anchor point, y down, before any rotation.
        let anchor = style.anchor();
        let left = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -width / 2.0,
            HPos::Right => -width,
        };
        let baseline = match anchor.v_pos {
            VPos::Top => font.ascent(),
            VPos::Center => (font.ascent() + font.descent()) / 2.0,
            VPos::Bottom => font.descent(),
        };
        let (glyphs, _) = self.line(text, scale, left, baseline);
        let transform = style.transform();
        let (w, h) = self.inner.get_size();
        for glyph in glyphs {
            let Some(outline) = self.font.outline_glyph(glyph) else {
                continue; // a space
            };
            let bounds = outline.px_bounds();
            let mut coverage = Vec::new();
            outline.draw(|x, y, c| coverage.push((x, y, c)));
            for (x, y, c) in coverage {
                let (dx, dy) = transform.transform(
                    bounds.min.x as i32 + x as i32,
                    bounds.min.y as i32 + y as i32,
                );
                let (px, py) = (pos.0 + dx, pos.1 + dy);
                if c > 0.0 && px >= 0 && py >= 0 && px < w as i32 && py < h as i32 {
                    let ink = BackendColor {
                        alpha: color.alpha * f64::from(c.min(1.0)),
                        rgb: color.rgb,
                    };
                    self.inner.draw_pixel((px, py), ink)?;
                }
            }
        }
        Ok(())
    }
}
