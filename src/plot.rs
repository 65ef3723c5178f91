//! PNG line charts of time series, for the command line and the examples.

use crate::error::{Error, ErrorKind, Result};
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // DejaVu Sans (Bitstream Vera licence), shipped in `assets/`.
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// One curve of a panel.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// x values.
    pub x: &'a [f64],
    /// y values.
    pub y: &'a [f64],
}

/// One panel of a figure.
pub struct Panel<'a> {
    /// Title.
    pub title: &'a str,
    /// y-axis label.
    pub y_label: &'a str,
    /// x-axis label.
    pub x_label: &'a str,
    /// Curves.
    pub series: Vec<Series<'a>>,
}

fn err(e: impl std::fmt::Display) -> Error {
    Error::new(
        ErrorKind::InvalidInput,
        format!("cannot draw the plot: {e}"),
    )
}

/// Draw panels stacked in `rows` x `cols` into a PNG of `width` x `height` pixels.
pub fn draw(path: &Path, width: u32, height: u32, cols: usize, panels: &[Panel]) -> Result<()> {
    register_font();
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let rows = panels.len().div_ceil(cols.max(1));
    let areas = root.split_evenly((rows, cols.max(1)));
    let colours = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(23, 190, 207),
    ];
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for s in &panel.series {
            for (&x, &y) in s.x.iter().zip(s.y) {
                if x.is_finite() && y.is_finite() {
                    x0 = x0.min(x);
                    x1 = x1.max(x);
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
            }
        }
        if !x0.is_finite() {
            continue;
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        let pad = if y1 > y0 {
            0.05 * (y1 - y0)
        } else {
            1e-3 * (1.0 + y0.abs())
        };
        let (y0, y1) = (y0 - pad, y1 + pad);
        let mut chart = ChartBuilder::on(area)
            .caption(panel.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        let (xs, ys) = (x1 - x0, y1 - y0);
        let x_tick = move |v: &f64| tick_label(*v, xs);
        let y_tick = move |v: &f64| tick_label(*v, ys);
        chart
            .configure_mesh()
            .x_desc(panel.x_label)
            .y_desc(panel.y_label)
            .x_label_formatter(&x_tick)
            .y_label_formatter(&y_tick)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(err)?;
        for (k, s) in panel.series.iter().enumerate() {
            let c = colours[k % colours.len()];
            chart
                .draw_series(LineSeries::new(
                    s.x.iter().zip(s.y).map(|(&x, &y)| (x, y)),
                    c.stroke_width(2),
                ))
                .map_err(err)?
                .label(s.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
        }
        if panel.series.len() > 1 || !panel.series.is_empty() {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(err)?;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// A tick value on an axis spanning `range`, with the decimals a tenth of the range needs; a
/// value that is zero to round-off is written 0 (not -0.0).
fn tick_label(v: f64, range: f64) -> String {
    let step = range / 10.0;
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 12.0) as usize
    } else {
        3
    };
    let v = if v.abs() < 1e-9 * range { 0.0 } else { v };
    let s = format!("{v:.decimals$}");
    // A negative value that rounds to zero.
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::tick_label;

    #[test]
    fn tick_labels_carry_the_decimals_of_the_range_and_no_negative_zero() {
        assert_eq!(tick_label(0.08, 0.22), "0.08");
        assert_eq!(tick_label(-0.1, 0.22), "-0.10");
        assert_eq!(tick_label(-1.4e-17, 0.25), "0.00");
        assert_eq!(tick_label(-0.001, 0.25), "0.00");
        assert_eq!(tick_label(30.0, 70.0), "30");
        assert_eq!(tick_label(25.0, 27.5), "25");
        assert_eq!(tick_label(2.5, 5.0), "2.5");
    }
}
