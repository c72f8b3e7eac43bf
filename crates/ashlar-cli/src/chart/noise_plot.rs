//! The `noise` family's chart: two log-log panels. Left, each point's largest error against
//! its time per sample: colour by path and dimension (CPU/GPU × 2D/3D), marker by
//! interpolation, a line through the octaves of each (path, dimension, interpolation), the
//! octave counts at the linear lines' points. Right, the large-coordinate error against t₀
//! from `measurements.large_coordinates`: colour by path, solid 2D, dashed 3D, and the issue's
//! 1e-5 bound dotted. Errors below [`FLOOR`] (an exact zero included) are drawn at it.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::noise::{BOUND, INTERPS};
use super::{Family, Point};
use crate::Result;

const SIZE: (u32, u32) = (1280, 640);
/// Where an error too small to draw (or zero) is drawn.
const FLOOR: f64 = 1e-9;

fn colour(method: &str) -> RGBColor {
    match method {
        "CPU 2D" | "CPU" => RGBColor(31, 119, 180),
        "CPU 3D" => RGBColor(23, 190, 207),
        "GPU 2D" | "GPU" => RGBColor(214, 39, 40),
        "GPU 3D" => RGBColor(255, 127, 14),
        _ => RGBColor(110, 110, 110),
    }
}

/// A tick value with three significant digits, or as a power of ten below 1e-3 or above 1e4.
fn tick(v: &f64) -> String {
    let l = v.abs().log10();
    if *v != 0.0 && !(-3.0..=4.0).contains(&l) {
        return format!("{v:.0e}");
    }
    super::plot::sig3(*v, 8)
}

/// A log range around the positive values, widened by a margin; `floor` is its lowest start.
fn range(values: impl Iterator<Item = f64>, floor: f64) -> std::ops::Range<f64> {
    let (lo, hi) = values.filter(|v| v.is_finite()).map(|v| v.max(floor)).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        return floor..1.0;
    }
    lo / 2.0..hi * 2.0
}

fn per_sample(p: &Point) -> f64 {
    p.extra.get("ns_per_sample").and_then(|v| v.as_f64()).unwrap_or(0.0)
}

/// Interpolation `k`'s marker as a polygon around (0, 0), `r` pixels across half: linear an
/// octagon, cosine a triangle, smoothstep a square, quintic a diamond.
fn shape(k: usize, r: i32) -> Vec<(i32, i32)> {
    let h = r * 7 / 10;
    match k % 4 {
        0 => vec![(r, 0), (h, h), (0, r), (-h, h), (-r, 0), (-h, -h), (0, -r), (h, -h)],
        1 => vec![(0, -r - 1), (r + 1, r), (-r - 1, r)],
        2 => vec![(-h, -h), (h, -h), (h, h), (-h, h)],
        _ => vec![(0, -r - 1), (r, 0), (0, r + 1), (-r, 0)],
    }
}

fn speed<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, f: &Family) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let xr = range(f.points.iter().map(per_sample), 1e-3);
    // Whole decades, so that both clusters (CPU near 3e-8, GPU near 2e-7) have labelled ticks.
    let yr = range(f.points.iter().map(|p| p.flip), FLOOR);
    let yr = 10f64.powf(yr.start.log10().floor())..10f64.powf(yr.end.log10().ceil());
    let mut chart = ChartBuilder::on(area)
        .caption("speed against accuracy", ("sans-serif", 16))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.log_scale(), yr.log_scale())
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("median time per sample, ns (log)")
        .y_desc("max |value - f64 reference|")
        .label_style(("sans-serif", 13))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .light_line_style(WHITE)
        .draw()
        .map_err(e)?;
    for method in super::plot::methods(f) {
        let c = colour(method);
        for (k, (_, interp)) in INTERPS.iter().enumerate() {
            let pts: Vec<&Point> = f.points.iter().filter(|p| &p.method == method && p.params["interp"] == *interp).collect();
            let xy: Vec<(f64, f64)> = pts.iter().map(|p| (per_sample(p), p.flip.max(FLOOR))).collect();
            let line = chart.draw_series(LineSeries::new(xy.clone(), c.stroke_width(1))).map_err(e)?;
            if k == 0 {
                line.label(method).legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c.stroke_width(3)));
            }
            chart.draw_series(xy.iter().map(|&(x, y)| EmptyElement::at((x, y)) + Polygon::new(shape(k, 5), c.filled()))).map_err(e)?;
            for (p, &(x, y)) in pts.iter().zip(&xy) {
                super::overlay::tip(p, chart.backend_coord(&(x, y)), "max |value - f64 reference|");
            }
            if k == 0 {
                for (p, &(x, y)) in pts.iter().zip(&xy) {
                    let style = ("sans-serif", 10).into_font().color(&RGBColor(70, 70, 70));
                    let label = format!("{}", p.params["octaves"]);
                    chart.draw_series(std::iter::once(EmptyElement::at((x, y)) + Text::new(label, (5, -13), style))).map_err(e)?;
                }
            }
        }
    }
    // Legend entries for the markers alone.
    let grey = RGBColor(90, 90, 90);
    for (k, (_, interp)) in INTERPS.iter().enumerate() {
        chart.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>()).map_err(e)?.label(interp.to_string()).legend(move |(x, y)| {
            Polygon::new(shape(k, 5).into_iter().map(|(dx, dy)| (x + 9 + dx, y + dy)).collect::<Vec<_>>(), grey.filled())
        });
    }
    super::plot::legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

fn far<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, f: &Family) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let lc = &f.measurements["large_coordinates"];
    let magnitudes: Vec<f64> = lc["magnitudes"].as_array().map(|a| a.iter().filter_map(|v| v.as_f64()).collect()).unwrap_or_default();
    let series: Vec<(String, u64, Vec<f64>)> = lc["series"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|s| {
                    let errs = s["max_error"].as_array().map(|v| v.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()).unwrap_or_default();
                    (s["method"].as_str().unwrap_or("").to_string(), s["dims"].as_u64().unwrap_or(0), errs)
                })
                .collect()
        })
        .unwrap_or_default();
    let xr = range(magnitudes.iter().copied(), 1e-3);
    let yr = range(series.iter().flat_map(|s| s.2.iter().copied()).chain([BOUND, 1.0]), FLOOR);
    let mut chart = ChartBuilder::on(area)
        .caption("far coordinates: t0 + x against (t0 mod n) + x", ("sans-serif", 16))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.clone().log_scale(), yr.log_scale())
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("magnitude t0 of every coordinate")
        .y_desc("max |value - f64 reference|")
        .label_style(("sans-serif", 13))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .light_line_style(WHITE)
        .draw()
        .map_err(e)?;
    let bound = RGBColor(60, 60, 60);
    chart
        .draw_series(DashedLineSeries::new([(xr.start, BOUND), (xr.end, BOUND)], 2, 4, bound.stroke_width(1)))
        .map_err(e)?
        .label("1e-5 bound (issue 12)")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], bound.stroke_width(1)));
    for (method, dims, errs) in &series {
        let c = colour(method);
        let xy: Vec<(f64, f64)> = magnitudes.iter().zip(errs).map(|(&x, &y)| (x, if y.is_finite() { y.max(FLOOR) } else { FLOOR })).collect();
        let label = format!("{method}, {dims}D");
        if *dims == 3 {
            chart
                .draw_series(DashedLineSeries::new(xy.clone(), 6, 4, c.stroke_width(2)))
                .map_err(e)?
                .label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 8, y)], c.stroke_width(2)));
            chart.draw_series(xy.iter().map(|&(x, y)| TriangleMarker::new((x, y), 5, c.filled()))).map_err(e)?;
        } else {
            chart.draw_series(LineSeries::new(xy.clone(), c.stroke_width(2))).map_err(e)?.label(label).legend(move |(x, y)| {
                PathElement::new([(x, y), (x + 18, y)], c.stroke_width(2))
            });
            chart.draw_series(xy.iter().map(|&(x, y)| Circle::new((x, y), 4, c.filled()))).map_err(e)?;
        }
    }
    super::plot::legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Family) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    super::plot::two_panels(root, f, |left, right| {
        speed(left, f)?;
        far(right, f)
    })
}

/// The chart as SVG text.
pub fn svg(f: &Family) -> Result<String> {
    super::plot::svg_of(f, SIZE, |root| draw(root, f))
}

/// The chart as PNG bytes.
pub fn png(f: &Family) -> Result<Vec<u8>> {
    super::plot::png_of(f, SIZE, |root| draw(root, f))
}
