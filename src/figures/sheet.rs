//! Sheet layout with tiny-skia: a title, rows of labelled panels, caption lines.

use tiny_skia::{Color, Pixmap, PixmapPaint, Transform};

use super::text;
use crate::output::{linear_to_srgb8, to_u8, Image};

/// One picture on a sheet with the label printed under it.
pub struct Panel {
    /// The picture.
    pub pixmap: Pixmap,
    /// Its parameters, e.g. "kd = 0.40".
    pub label: String,
}

/// A row of panels, optionally headed.
pub struct Row {
    /// Printed at the left above the row.
    pub heading: Option<String>,
    /// Panels from left to right.
    pub panels: Vec<Panel>,
}

/// A whole figure sheet.
pub struct Sheet {
    /// "Fig. 16.3 — ...".
    pub title: String,
    /// The rows.
    pub rows: Vec<Row>,
    /// Lines printed under the rows (equation, parameters, notes).
    pub caption: Vec<String>,
}

const MARGIN: u32 = 14;
const GAP: u32 = 10;
const TITLE: f32 = 17.0;
const LABEL: f32 = 12.0;
const BG: [u8; 3] = [250, 250, 248];
const INK: [u8; 3] = [20, 20, 24];

/// Converts a rendered linear image to an opaque pixmap: values written unencoded when
/// `linear` (as a 1980s frame buffer drove its CRT, which is what the book photographed),
/// else sRGB-encoded.
pub fn to_pixmap(img: &Image, linear: bool) -> Pixmap {
    let mut data = Vec::with_capacity(img.pixels.len() * 4);
    for p in &img.pixels {
        for c in p.to_array() {
            data.push(if linear { to_u8(c) } else { linear_to_srgb8(c) });
        }
        data.push(255);
    }
    let size = tiny_skia::IntSize::from_wh(img.width, img.height).expect("non-empty image");
    Pixmap::from_vec(data, size).expect("buffer matches size")
}

/// Horizontal room a panel takes: its picture or its label, whichever is wider.
fn slot(p: &Panel) -> u32 {
    p.pixmap
        .width()
        .max(text::width(&p.label, LABEL).ceil() as u32 + 4)
}

impl Sheet {
    /// Lays the sheet out and draws it.
    pub fn compose(&self) -> Pixmap {
        let label_h = (LABEL * 1.6) as u32;
        let head_h = (LABEL * 1.7) as u32;
        let row_w = |r: &Row| {
            r.panels.iter().map(slot).sum::<u32>() + GAP * r.panels.len().saturating_sub(1) as u32
        };
        let caption_w = self
            .caption
            .iter()
            .map(|c| text::width(c, LABEL) as u32)
            .chain(std::iter::once(text::width(&self.title, TITLE) as u32))
            .max()
            .unwrap_or(0);
        let width = self
            .rows
            .iter()
            .map(row_w)
            .max()
            .unwrap_or(0)
            .max(caption_w)
            + 2 * MARGIN;
        let mut height = MARGIN + (TITLE * 1.8) as u32;
        for r in &self.rows {
            if r.heading.is_some() {
                height += head_h;
            }
            height += r
                .panels
                .iter()
                .map(|p| p.pixmap.height())
                .max()
                .unwrap_or(0)
                + label_h
                + GAP;
        }
        height += self.caption.len() as u32 * (LABEL * 1.5) as u32 + MARGIN;

        let mut pm = Pixmap::new(width, height).expect("sheet size");
        pm.fill(Color::from_rgba8(BG[0], BG[1], BG[2], 255));
        let mut y = MARGIN as f32 + TITLE;
        text::draw(&mut pm, &self.title, MARGIN as f32, y, TITLE, INK);
        y += TITLE * 0.8;
        for r in &self.rows {
            if let Some(h) = &r.heading {
                y += LABEL * 1.3;
                text::draw(&mut pm, h, MARGIN as f32, y, LABEL, INK);
                y += LABEL * 0.4;
            }
            let mut x = MARGIN + (width - 2 * MARGIN - row_w(r)) / 2;
            let row_h = r
                .panels
                .iter()
                .map(|p| p.pixmap.height())
                .max()
                .unwrap_or(0);
            for p in &r.panels {
                let s = slot(p);
                let px = x + (s - p.pixmap.width()) / 2;
                pm.draw_pixmap(
                    px as i32,
                    y as i32,
                    p.pixmap.as_ref(),
                    &PixmapPaint::default(),
                    Transform::identity(),
                    None,
                );
                let cx = x as f32 + s as f32 / 2.0;
                text::draw_centred(
                    &mut pm,
                    &p.label,
                    cx,
                    y + row_h as f32 + LABEL * 1.25,
                    LABEL,
                    INK,
                );
                x += s + GAP;
            }
            y += (row_h + label_h + GAP) as f32;
        }
        for c in &self.caption {
            y += LABEL * 1.5;
            text::draw(&mut pm, c, MARGIN as f32, y - LABEL * 0.4, LABEL, INK);
        }
        pm
    }
}
