//! Line charts for crashkit results, rendered with `plotters` to PNG or SVG.
//!
//! A [`Chart`] is plain data: line series, optional shaded bands (corridors, credible
//! intervals) and axis labels. [`render`] writes it to a file whose extension (`.png` or
//! `.svg`) picks the backend; [`render_grid`] puts several charts on one canvas;
//! [`svg_string`] returns the SVG text for embedding in an HTML report.
//!
//! [`fmt`] formats numbers for tables by quantity and significant digits, and [`meta`]
//! writes the metadata block every report carries; both are shared by the report writers.
//!
//! Text is drawn with the bundled DejaVu Sans font (see `assets/DejaVu-LICENSE.txt`), so
//! plotting needs no system font library.

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Once;

pub mod fmt;
pub mod meta;
mod outline;
pub use fmt::{sig, Quantity};
pub use meta::RunInfo;
pub use outline::{render_panels, Outline, Panel};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Style {
    /// Solid line.
    #[default]
    Line,
    /// Thin solid line (for families of many curves).
    Thin,
    /// Markers only.
    Points,
}

/// One x-y series. A non-finite point breaks a line into pieces (pen up).
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct Series {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    #[serde(default)]
    pub style: Style,
}

impl Series {
    /// A solid line series.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series { label: label.into(), x, y, style: Style::Line }
    }
    /// Sets the drawing style.
    pub fn with_style(mut self, style: Style) -> Self {
        self.style = style;
        self
    }
}

/// A shaded region between `lo` and `hi` (a corridor or an interval).
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct Band {
    pub label: String,
    pub x: Vec<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

/// A line chart.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    #[serde(default)]
    pub bands: Vec<Band>,
    /// Where the legend goes (default: middle right).
    #[serde(default)]
    pub legend: LegendAt,
}

/// Position of a chart's legend inside the plotting area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum LegendAt {
    #[default]
    MiddleRight,
    UpperLeft,
    LowerLeft,
}

/// Errors from rendering.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("plot output '{0}': extension must be .png or .svg")]
    Extension(String),
    #[error("plot '{title}': nothing finite to draw")]
    Empty { title: String },
    #[error("plot '{title}', series '{series}': x has {nx} values, y has {ny}")]
    Length { title: String, series: String, nx: usize, ny: usize },
    #[error("drawing '{path}': {msg}")]
    Draw { path: String, msg: String },
}

/// Picture size in pixels of a single chart.
pub const SIZE: (u32, u32) = (900, 560);

fn register_font() {
    REGISTER.call_once(|| {
        // The bundled font is a valid TTF; a failure here would be a build defect.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

impl Chart {
    /// A chart with a title and axis labels and no data yet.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Chart { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), ..Default::default() }
    }

    fn validate(&self) -> Result<(), PlotError> {
        for s in &self.series {
            if s.x.len() != s.y.len() {
                return Err(PlotError::Length {
                    title: self.title.clone(),
                    series: s.label.clone(),
                    nx: s.x.len(),
                    ny: s.y.len(),
                });
            }
        }
        for b in &self.bands {
            if b.x.len() != b.lo.len() || b.x.len() != b.hi.len() {
                return Err(PlotError::Length {
                    title: self.title.clone(),
                    series: b.label.clone(),
                    nx: b.x.len(),
                    ny: b.lo.len().min(b.hi.len()),
                });
            }
        }
        Ok(())
    }

    /// Data range (x0, x1, y0, y1) over all finite points, padded by 5 % in y.
    fn range(&self) -> Result<(f64, f64, f64, f64), PlotError> {
        let (mut x0, mut x1, mut y0, mut y1) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        let mut take = |x: f64, y: f64| {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        };
        for s in &self.series {
            s.x.iter().zip(&s.y).for_each(|(&x, &y)| take(x, y));
        }
        for b in &self.bands {
            for i in 0..b.x.len() {
                take(b.x[i], b.lo[i]);
                take(b.x[i], b.hi[i]);
            }
        }
        if !x0.is_finite() {
            return Err(PlotError::Empty { title: self.title.clone() });
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        if y1 <= y0 {
            let d = if y0 == 0.0 { 1.0 } else { y0.abs() * 0.1 };
            y0 -= d;
            y1 += d;
        }
        let pad = 0.05 * (y1 - y0);
        Ok((x0, x1, y0 - pad, y1 + pad))
    }

    fn draw_on<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (x0, x1, y0, y1) = self.range().map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(area)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, b) in self.bands.iter().enumerate() {
            let color = Palette99::pick(i + 6).mix(0.25);
            let mut poly: Vec<(f64, f64)> = b.x.iter().zip(&b.hi).map(|(&x, &y)| (x, y)).collect();
            poly.extend(b.x.iter().zip(&b.lo).rev().map(|(&x, &y)| (x, y)));
            poly.retain(|p| p.0.is_finite() && p.1.is_finite());
            chart
                .draw_series(std::iter::once(Polygon::new(poly, color.filled())))
                .map_err(|e| e.to_string())?
                .label(b.label.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], color.filled()));
        }
        for (i, s) in self.series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            // a non-finite point lifts the pen: the line is drawn in pieces
            let mut pieces: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for (&x, &y) in s.x.iter().zip(&s.y) {
                if x.is_finite() && y.is_finite() {
                    if let Some(p) = pieces.last_mut() {
                        p.push((x, y));
                    }
                } else if pieces.last().is_some_and(|p| !p.is_empty()) {
                    pieces.push(Vec::new());
                }
            }
            let pts = || pieces.iter().flatten().copied();
            let anno = match s.style {
                Style::Line => chart
                    .draw_series(pieces.iter().map(|p| PathElement::new(p.clone(), color.stroke_width(2)))),
                Style::Thin => chart.draw_series(
                    pieces.iter().map(|p| PathElement::new(p.clone(), color.mix(0.6).stroke_width(1))),
                ),
                Style::Points => chart.draw_series(pts().map(|p| Circle::new(p, 3, color.filled()))),
            }
            .map_err(|e| e.to_string())?;
            if !s.label.is_empty() {
                anno.label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2)));
            }
        }
        let labelled = self.series.iter().filter(|s| !s.label.is_empty()).count() + self.bands.len();
        if labelled > 0 && labelled <= 12 {
            chart
                .configure_series_labels()
                .position(match self.legend {
                    LegendAt::MiddleRight => SeriesLabelPosition::MiddleRight,
                    LegendAt::UpperLeft => SeriesLabelPosition::UpperLeft,
                    LegendAt::LowerLeft => SeriesLabelPosition::LowerLeft,
                })
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

enum Format {
    Png,
    Svg,
}

fn format_of(path: &Path) -> Result<Format, PlotError> {
    match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
        Some("png") => Ok(Format::Png),
        Some("svg") => Ok(Format::Svg),
        _ => Err(PlotError::Extension(path.display().to_string())),
    }
}

fn draw_grid<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    charts: &[Chart],
    cols: usize,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let cols = cols.max(1).min(charts.len().max(1));
    let rows = charts.len().div_ceil(cols);
    let areas = root.split_evenly((rows.max(1), cols));
    for (chart, area) in charts.iter().zip(areas.iter()) {
        chart.draw_on(area)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Renders one chart to `path` (`.png` or `.svg`).
pub fn render(chart: &Chart, path: &Path) -> Result<(), PlotError> {
    render_grid(std::slice::from_ref(chart), 1, path)
}

/// Renders several charts on one canvas, `cols` per row, to `path` (`.png` or `.svg`).
pub fn render_grid(charts: &[Chart], cols: usize, path: &Path) -> Result<(), PlotError> {
    register_font();
    for c in charts {
        c.validate()?;
        c.range()?;
    }
    let cols = cols.max(1).min(charts.len().max(1));
    let rows = charts.len().div_ceil(cols).max(1) as u32;
    let size = (SIZE.0 * cols as u32, SIZE.1 * rows);
    let err = |msg: String| PlotError::Draw { path: path.display().to_string(), msg };
    match format_of(path)? {
        Format::Png => {
            draw_grid(BitMapBackend::new(path, size).into_drawing_area(), charts, cols).map_err(err)
        }
        Format::Svg => draw_grid(SVGBackend::new(path, size).into_drawing_area(), charts, cols).map_err(err),
    }
}

/// The SVG text of one chart (for embedding in HTML reports).
pub fn svg_string(chart: &Chart) -> Result<String, PlotError> {
    register_font();
    chart.validate()?;
    chart.range()?;
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, SIZE).into_drawing_area();
        draw_grid(root, std::slice::from_ref(chart), 1)
            .map_err(|msg| PlotError::Draw { path: "<svg string>".into(), msg })?;
    }
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine_chart() -> Chart {
        let x: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|t| (6.0 * t).sin()).collect();
        let mut c = Chart::new("sine", "time [s]", "value [-]");
        c.bands.push(Band {
            label: "corridor".into(),
            x: x.clone(),
            lo: y.iter().map(|v| v - 0.2).collect(),
            hi: y.iter().map(|v| v + 0.2).collect(),
        });
        c.series.push(Series::line("sin", x, y));
        c
    }

    #[test]
    fn renders_png_and_svg() {
        let dir = tempfile::tempdir().unwrap();
        let png = dir.path().join("a.png");
        let svg = dir.path().join("a.svg");
        render(&sine_chart(), &png).unwrap();
        render_grid(&[sine_chart(), sine_chart()], 2, &svg).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("<svg") && text.contains("corridor"));
        assert!(svg_string(&sine_chart()).unwrap().contains("time [s]"));
    }

    #[test]
    fn rejects_bad_extension_and_mismatched_lengths() {
        let dir = tempfile::tempdir().unwrap();
        assert!(matches!(render(&sine_chart(), &dir.path().join("a.jpg")), Err(PlotError::Extension(_))));
        let mut c = sine_chart();
        c.series[0].y.pop();
        assert!(matches!(render(&c, &dir.path().join("a.png")), Err(PlotError::Length { .. })));
        let empty = Chart::new("e", "x", "y");
        assert!(matches!(render(&empty, &dir.path().join("e.png")), Err(PlotError::Empty { .. })));
    }
}
