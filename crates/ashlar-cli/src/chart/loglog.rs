//! The chart of a sweep family (`tangents`, `bake`): two log-log panels side by side, each a
//! figure of every point (for `tangents`, one from `extra` on the left and FLIP on the right),
//! both against its absolute time. Each series (method × params.shape) is a line through its points in sweep order,
//! coloured by method and marked by shape; the first and last points carry their triangle
//! counts. The time/accuracy scatter of `plot.rs` fits families whose times are comparable;
//! a sweep over three decades of mesh size needs logarithmic axes.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Family, Point};
use crate::Result;

const SIZE: (u32, u32) = (1280, 620);
/// The figure the left panel shows, from `extra`, and its axis label.
const LEFT: (&str, &str) = ("angle_mean_deg", "mean angle to the exact normal (degrees)");

/// The tangents chart's four colours (its methods, in order), then the shared palette.
fn colour(i: usize) -> RGBColor {
    match i {
        0..4 => [RGBColor(214, 39, 40), RGBColor(255, 127, 14), RGBColor(31, 119, 180), RGBColor(44, 160, 44)][i],
        _ => super::plot::palette(i),
    }
}

fn shape_of(p: &Point) -> String {
    p.params.get("shape").and_then(|s| s.as_str()).unwrap_or("").to_string()
}

/// The (x, y) range of positive values, widened by a margin in log terms.
fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    super::plot::log_range(values, 1.6, 1e-3..1.0)
}

/// A tick value with three significant digits, not f64's full expansion (0.30000000000000004).
fn tick(v: &f64) -> String {
    super::plot::sig3(*v, 8)
}

/// What the two panels show: the x axis's label, and each panel's label and figure.
pub(crate) struct Axes<'a> {
    /// The x axis's label (x is each point's absolute time, ms).
    pub x_desc: String,
    /// The left panel's y label and figure.
    pub left: (&'a str, &'a dyn Fn(&Point) -> f64),
    /// The right panel's.
    pub right: (&'a str, &'a dyn Fn(&Point) -> f64),
}

fn panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, f: &Family, x_desc: &str, y_desc: &str, y: &dyn Fn(&Point) -> f64, legend: bool) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let xr = range(f.points.iter().map(|p| p.time_ms));
    let yr = range(f.points.iter().map(y));
    let floor = yr.start;
    let mut chart = ChartBuilder::on(area)
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.clone().log_scale(), yr.log_scale())
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 13))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        // plotters' log axes crowd their minor lines near some decades: only the labelled ones.
        .light_line_style(WHITE)
        .draw()
        .map_err(e)?;
    let methods = super::plot::methods(f);
    let mut series: Vec<(String, String)> = Vec::new();
    for p in &f.points {
        let key = (p.method.clone(), shape_of(p));
        if !series.contains(&key) {
            series.push(key);
        }
    }
    let shapes: Vec<String> = series.iter().map(|s| s.1.clone()).fold(Vec::new(), |mut v, s| {
        if !v.contains(&s) {
            v.push(s);
        }
        v
    });
    for (method, shape) in &series {
        let c = colour(methods.iter().position(|m| m == method).unwrap_or(0));
        let pts: Vec<&Point> = f.points.iter().filter(|p| &p.method == method && &shape_of(p) == shape).collect();
        let xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.time_ms.max(xr.start), y(p).max(floor))).collect();
        let dashed = shapes.iter().position(|s| s == shape).unwrap_or(0) % 2 == 1;
        let style = c.stroke_width(if dashed { 1 } else { 2 });
        chart.draw_series(LineSeries::new(xy.clone(), style)).map_err(e)?.label(if shape.is_empty() { method.clone() } else { format!("{method}, {shape}") }).legend(move |(x, y)| {
            PathElement::new([(x, y), (x + 18, y)], c.stroke_width(if dashed { 1 } else { 2 }))
        });
        if dashed {
            chart.draw_series(xy.iter().map(|&(x, y)| TriangleMarker::new((x, y), 6, c.filled()))).map_err(e)?;
        } else {
            chart.draw_series(xy.iter().map(|&(x, y)| Circle::new((x, y), 4, c.filled()))).map_err(e)?;
        }
        for (p, &(x, y)) in pts.iter().zip(&xy) {
            // Whiskers: the time's min to max over the sweeps.
            let (lo, hi) = p.spread.ms_range(p.time_ms);
            chart.draw_series(std::iter::once(PathElement::new([(lo.max(xr.start), y), (hi.max(xr.start), y)], c.stroke_width(1)))).map_err(e)?;
            super::overlay::tip(p, chart.backend_coord(&(x, y)), y_desc);
        }
        for (p, &(x, y)) in pts.iter().zip(&xy).filter(|(p, _)| std::ptr::eq(**p, pts[0]) || std::ptr::eq(**p, pts[pts.len() - 1])) {
            if let Some(t) = p.params.get("triangles") {
                let style = ("sans-serif", 10).into_font().color(&RGBColor(70, 70, 70));
                chart.draw_series(std::iter::once(EmptyElement::at((x, y)) + Text::new(format!("{t}"), (6, -12), style))).map_err(e)?;
            }
        }
    }
    if !legend {
        return Ok(());
    }
    super::plot::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Family, axes: &Axes) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    super::plot::two_panels(root, f, |left, right| {
        panel(left, f, &axes.x_desc, axes.left.0, axes.left.1, true)?;
        // The same series as on the left, so one legend serves both.
        panel(right, f, &axes.x_desc, axes.right.0, axes.right.1, false)
    })
}

fn tangent_axes(f: &Family, draw: impl FnOnce(&Axes) -> Result<Vec<u8>>) -> Result<Vec<u8>> {
    let x = |p: &Point| p.extra.get(LEFT.0).and_then(|v| v.as_f64()).unwrap_or(0.0);
    let flip = |p: &Point| p.flip;
    draw(&Axes {
        x_desc: format!("time to build the frame, ms (CPU; baseline {})", f.baseline),
        left: (LEFT.1, &x),
        right: ("FLIP mean vs analytic render (interior)", &flip),
    })
}

/// The `tangents` chart as SVG text.
pub fn svg(f: &Family) -> Result<String> {
    let bytes = tangent_axes(f, |axes| svg_with(f, axes).map(String::into_bytes))?;
    Ok(String::from_utf8(bytes).expect("SVG is text"))
}

/// The `tangents` chart as PNG bytes.
pub fn png(f: &Family) -> Result<Vec<u8>> {
    tangent_axes(f, |axes| png_with(f, axes))
}

/// Any family's two log-log panels as SVG text.
pub(crate) fn svg_with(f: &Family, axes: &Axes) -> Result<String> {
    super::plot::svg_of(f, SIZE, |root| draw(root, f, axes))
}

/// Any family's two log-log panels as PNG bytes.
pub(crate) fn png_with(f: &Family, axes: &Axes) -> Result<Vec<u8>> {
    super::plot::png_of(f, SIZE, |root| draw(root, f, axes))
}
