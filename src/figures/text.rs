//! Text for figure labels: glyphs rasterized by `ab_glyph` from DejaVu Sans (shipped beside
//! this file with its licence, `fonts/LICENSE-DejaVu.txt`), blended onto a tiny-skia pixmap.

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use tiny_skia::Pixmap;

pub(crate) static FONT_BYTES: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");

/// The label font.
pub fn font() -> FontRef<'static> {
    // The font is compiled in and known to parse; a failure would be a build defect.
    FontRef::try_from_slice(FONT_BYTES).expect("embedded DejaVu Sans parses")
}

/// Width in pixels of `text` at `size` px.
pub fn width(text: &str, size: f32) -> f32 {
    let f = font();
    let s = f.as_scaled(PxScale::from(size));
    let mut w = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = s.glyph_id(c);
        if let Some(p) = prev {
            w += s.kern(p, id);
        }
        w += s.h_advance(id);
        prev = Some(id);
    }
    w
}

/// Draws `text` with its baseline at `(x, y)` in sRGB-ish 8-bit `color` (opaque target).
pub fn draw(pm: &mut Pixmap, text: &str, x: f32, y: f32, size: f32, color: [u8; 3]) {
    let f = font();
    let s = f.as_scaled(PxScale::from(size));
    let (w, h) = (pm.width() as i32, pm.height() as i32);
    let data = pm.data_mut();
    let mut caret = x;
    let mut prev = None;
    for c in text.chars() {
        let id = s.glyph_id(c);
        if let Some(p) = prev {
            caret += s.kern(p, id);
        }
        let glyph = id.with_scale_and_position(PxScale::from(size), point(caret, y));
        caret += s.h_advance(id);
        prev = Some(id);
        let Some(outline) = f.outline_glyph(glyph) else {
            continue;
        };
        let b = outline.px_bounds();
        outline.draw(|gx, gy, cov| {
            let (px, py) = (b.min.x as i32 + gx as i32, b.min.y as i32 + gy as i32);
            if px < 0 || py < 0 || px >= w || py >= h {
                return;
            }
            let i = 4 * (py * w + px) as usize;
            let a = cov.clamp(0.0, 1.0);
            for k in 0..3 {
                let d = data[i + k] as f32;
                data[i + k] = (d + (color[k] as f32 - d) * a).round() as u8;
            }
        });
    }
}

/// Draws `text` centred horizontally on `cx`.
pub fn draw_centred(pm: &mut Pixmap, text: &str, cx: f32, y: f32, size: f32, color: [u8; 3]) {
    let x = cx - width(text, size) / 2.0;
    draw(pm, text, x, y, size, color);
}
