//! Speed against error, one chart per scene and resolution: x = median frame time (log),
//! y = RMSE against the analytic reference (log), one series per frequency, points labelled
//! by tessellation, the Pareto front dashed. Drawn with plotters to SVG and PNG.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::{pareto, Cell};
use crate::error::{Error, Result};

const COLOURS: [RGBColor; 4] = [
    RGBColor(120, 120, 120),
    RGBColor(40, 110, 200),
    RGBColor(200, 60, 40),
    RGBColor(30, 150, 70),
];
const FREQS: [&str; 4] = ["flat", "gouraud", "phong", "auto"];
/// Errors below this are drawn on the axis floor (the log scale cannot show zero).
const FLOOR: f64 = 1e-5;

fn err(message: impl ToString, path: &Path) -> Error {
    Error::Encode {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

fn plot<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    cells: &[&Cell],
    title: &str,
) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let t = |c: &Cell| c.median_ms.max(1e-3);
    let e = |c: &Cell| c.error.rmse.max(FLOOR);
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, 0.0f64, f64::MAX, 0.0f64);
    for c in cells {
        x0 = x0.min(t(c));
        x1 = x1.max(t(c));
        y0 = y0.min(e(c));
        y1 = y1.max(e(c));
    }
    let (x0, x1, y0, y1) = (x0 / 1.5, x1 * 1.5, y0 / 2.0, y1 * 2.0);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("median frame time (ms, log)")
        .y_desc("RMSE vs analytic reference (linear, log)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, f) in FREQS.iter().enumerate() {
        let mut pts: Vec<&Cell> = cells
            .iter()
            .copied()
            .filter(|c| c.frequency == *f)
            .collect();
        if pts.is_empty() {
            continue;
        }
        pts.sort_by_key(|c| c.level);
        let col = COLOURS[k];
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|c| (t(c), e(c))),
                col.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(*f)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
        chart
            .draw_series(
                pts.iter()
                    .map(|c| Circle::new((t(c), e(c)), 3, col.filled())),
            )
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(pts.iter().map(|c| {
                // Offset so the label sits beside its point, not on it.
                EmptyElement::at((t(c), e(c)))
                    + Text::new(
                        c.tessellation.clone(),
                        (6, -4),
                        ("sans-serif", 10).into_font().color(&col),
                    )
            }))
            .map_err(|e| e.to_string())?;
    }
    let front = pareto(cells);
    let dashed = front.windows(2).flat_map(|w| {
        // A dashed segment: ten pieces, every other one drawn.
        let (a, b) = ((t(w[0]).ln(), e(w[0]).ln()), (t(w[1]).ln(), e(w[1]).ln()));
        (0..10).step_by(2).map(move |i| {
            let p = |s: f64| ((a.0 + (b.0 - a.0) * s).exp(), (a.1 + (b.1 - a.1) * s).exp());
            PathElement::new(
                vec![p(i as f64 / 10.0), p((i + 1) as f64 / 10.0)],
                BLACK.stroke_width(1),
            )
        })
    });
    chart
        .draw_series(dashed)
        .map_err(|e| e.to_string())?
        .label("Pareto front")
        .legend(|(x, y)| {
            PathElement::new(
                vec![(x, y), (x + 6, y), (x + 12, y), (x + 18, y)],
                BLACK.stroke_width(1),
            )
        });
    chart
        .draw_series(
            front
                .iter()
                .map(|c| Circle::new((t(c), e(c)), 6, BLACK.stroke_width(1))),
        )
        .map_err(|e| e.to_string())?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Registers the embedded DejaVu Sans as plotters' "sans-serif" (its text needs a
/// registered font; there is no system font lookup). Idempotent.
pub fn register_font() {
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            crate::figures::text::FONT_BYTES,
        );
    });
}

/// Draws `sweep-<scene>-<res>.svg` and `.png` into `out`.
pub fn draw(cells: &[&Cell], scene: &str, res: u32, out: &Path) -> Result<Vec<PathBuf>> {
    register_font();
    let title = format!("{scene}: speed vs accuracy at {res}×{res}");
    let (w, h) = (900u32, 600u32);
    let svg = out.join(format!("sweep-{scene}-{res}.svg"));
    let mut svg_text = String::new();
    plot(
        SVGBackend::with_string(&mut svg_text, (w, h)).into_drawing_area(),
        cells,
        &title,
    )
    .map_err(|e| err(e, &svg))?;
    crate::output::write_atomic(&svg, svg_text.as_bytes())?;
    let png = out.join(format!("sweep-{scene}-{res}.png"));
    let mut buf = vec![0u8; (w * h * 3) as usize];
    plot(
        BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area(),
        cells,
        &title,
    )
    .map_err(|e| err(e, &png))?;
    let bytes = crate::output::encode_png(w, h, &buf, &png)?;
    crate::output::write_atomic(&png, &bytes)?;
    Ok(vec![svg, png])
}
