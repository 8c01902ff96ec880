//! Fig. 16.14: the intensity distribution I(γ) = Ip·cos^p γ of Warn lights as a polar plot,
//! drawn as vector graphics with tiny-skia. The light sits at the top, its axis L′ pointing down.

use tiny_skia::{Color, LineCap, Paint, PathBuilder, Pixmap, Stroke, StrokeDash, Transform};

use super::text;

/// Curve colours for successive exponents.
const COLOURS: [[u8; 3]; 6] = [
    [30, 30, 30],
    [200, 60, 40],
    [40, 120, 200],
    [30, 150, 70],
    [150, 60, 170],
    [210, 140, 20],
];

/// A `size·1.6 × size` plot of cos^p γ for each exponent (p = 0 is the uniform source).
pub fn plot(exponents: &[f32], size: u32) -> Pixmap {
    let (w, h) = ((size as f32 * 1.6) as u32, size);
    let mut pm = Pixmap::new(w, h).expect("plot size");
    pm.fill(Color::WHITE);
    let cx = w as f32 / 2.0;
    let top = h as f32 * 0.08;
    let r = h as f32 * 0.8;
    let font = (size as f32 / 16.0).clamp(9.0, 14.0);

    let mut grey = Paint::default();
    grey.set_color_rgba8(170, 170, 170, 255);
    grey.anti_alias = true;
    let mut thin = Stroke {
        width: 1.0,
        ..Default::default()
    };
    // Rings at I = 0.25, 0.5, 0.75, 1 (dashed) and rays every 15°.
    for k in 1..=4 {
        let rr = r * k as f32 / 4.0;
        let mut pb = PathBuilder::new();
        for i in 0..=90 {
            let g = (-90.0 + 2.0 * i as f32).to_radians();
            let (x, y) = (cx + rr * g.sin(), top + rr * g.cos());
            if i == 0 {
                pb.move_to(x, y)
            } else {
                pb.line_to(x, y)
            }
        }
        thin.dash = StrokeDash::new(vec![3.0, 3.0], 0.0);
        if let Some(p) = pb.finish() {
            pm.stroke_path(&p, &grey, &thin, Transform::identity(), None);
        }
        let label = format!("{:.2}", k as f32 / 4.0);
        text::draw(
            &mut pm,
            &label,
            cx + 3.0,
            top + rr - 2.0,
            font * 0.85,
            [120, 120, 120],
        );
    }
    thin.dash = None;
    for deg in (-90i32..=90).step_by(15) {
        let g = (deg as f32).to_radians();
        let mut pb = PathBuilder::new();
        pb.move_to(cx, top);
        pb.line_to(cx + r * g.sin(), top + r * g.cos());
        if let Some(p) = pb.finish() {
            pm.stroke_path(&p, &grey, &thin, Transform::identity(), None);
        }
        if deg % 30 == 0 && deg != 0 {
            let (x, y) = (cx + (r + font) * g.sin(), top + (r + font) * g.cos());
            text::draw_centred(
                &mut pm,
                &format!("{}°", deg.abs()),
                x,
                y + font * 0.35,
                font * 0.85,
                [90, 90, 90],
            );
        }
    }
    text::draw_centred(
        &mut pm,
        "γ = 0 (L′)",
        cx,
        top + r + font * 1.6,
        font * 0.85,
        [90, 90, 90],
    );

    let stroke = Stroke {
        width: 2.0,
        line_cap: LineCap::Round,
        ..Default::default()
    };
    for (k, &p) in exponents.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        let mut paint = Paint::default();
        paint.set_color_rgba8(c[0], c[1], c[2], 255);
        paint.anti_alias = true;
        let mut pb = PathBuilder::new();
        let steps = 360;
        for i in 0..=steps {
            let g = (-90.0 + 180.0 * i as f32 / steps as f32).to_radians();
            // Warn: I(γ) = Ip·cos^p γ (Foley eq. 16.14's spot term), Ip = 1.
            let i_g = g.cos().max(0.0).powf(p);
            let (x, y) = (cx + r * i_g * g.sin(), top + r * i_g * g.cos());
            if i == 0 {
                pb.move_to(x, y)
            } else {
                pb.line_to(x, y)
            }
        }
        if let Some(path) = pb.finish() {
            pm.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
        }
        // Legend, top left.
        let ly = top + font * 1.4 * (k as f32 + 1.0);
        let mut pb = PathBuilder::new();
        pb.move_to(8.0, ly - font * 0.35);
        pb.line_to(26.0, ly - font * 0.35);
        if let Some(path) = pb.finish() {
            pm.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
        }
        let name = if p == 0.0 {
            "p = 0 (uniform)".to_string()
        } else {
            format!("p = {p}")
        };
        text::draw(&mut pm, &name, 32.0, ly, font, c);
    }
    // The light itself.
    let mut paint = Paint::default();
    paint.set_color_rgba8(230, 180, 0, 255);
    paint.anti_alias = true;
    if let Some(c) = PathBuilder::from_circle(cx, top, 4.0) {
        pm.fill_path(
            &c,
            &paint,
            tiny_skia::FillRule::Winding,
            Transform::identity(),
            None,
        );
    }
    pm
}
