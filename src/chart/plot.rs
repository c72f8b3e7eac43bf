//! Drawing a family's chart with plotters: time ratio on x, FLIP mean on y, a marker per
//! point with its label, one colour per series, and the Pareto front as a line; optionally a
//! second panel of the same points against a second reference ([`Second`]).

use plotters::prelude::*;

use super::{pareto, Family};
use crate::{Error, Result};

const SIZE: (u32, u32) = (960, 640);

/// Fonts plotters' `ab_glyph` backend can use: DejaVu Sans (Debian's `fonts-dejavu-core`).
const FONT_PATHS: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

/// Registers the label font once; an error says which package provides it.
pub fn load_font() -> Result<()> {
    static LOADED: std::sync::OnceLock<std::result::Result<(), String>> = std::sync::OnceLock::new();
    LOADED
        .get_or_init(|| {
            let bytes = FONT_PATHS.iter().find_map(|p| std::fs::read(p).ok()).ok_or_else(|| {
                format!("no label font: `ashlar chart` needs DejaVu Sans ({}); on Debian `apt-get install fonts-dejavu-core`", FONT_PATHS[0])
            })?;
            // plotters keeps registered fonts for the process's life.
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).map_err(|_| "DejaVu Sans could not be parsed".to_string())
        })
        .clone()
        .map_err(Error::Usage)
}

/// The family's methods in the order their first points appear: one series (and colour) each.
pub(crate) fn methods(f: &Family) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    for p in &f.points {
        if !out.contains(&p.method.as_str()) {
            out.push(&p.method);
        }
    }
    out
}

/// A tick value with three significant digits (at most `max_decimals` after the point),
/// trailing zeros dropped: not f64's full expansion (0.30000000000000004).
pub(crate) fn sig3(v: f64, max_decimals: i32) -> String {
    let digits = (2 - v.abs().log10().floor() as i32).clamp(0, max_decimals) as usize;
    let s = format!("{v:.digits$}");
    match s.contains('.') {
        true => s.trim_end_matches('0').trim_end_matches('.').to_string(),
        false => s,
    }
}

/// The range of the positive, finite values, widened by `margin` on each side in log terms;
/// `empty` when there are none.
pub(crate) fn log_range(values: impl Iterator<Item = f64>, margin: f64, empty: std::ops::Range<f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.filter(|v| *v > 0.0 && v.is_finite()).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi { empty } else { lo / margin..hi * margin }
}

pub(crate) fn palette(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

/// A second panel beside the usual one: the same points with `extra[key]` as y, the error
/// against a second reference (`bump`: a CPU ray-cast as well as the renderer's finest).
#[derive(Clone, Copy, Debug)]
pub struct Second {
    /// The `extra` field plotted.
    pub key: &'static str,
    /// Its axis label.
    pub y_desc: &'static str,
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, plotters::coord::Shift>, f: &Family, second: Option<Second>) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let Some(second) = second else {
        panel(&root, f, Some(&f.title), "FLIP mean vs reference")?;
        return root.present().map_err(e);
    };
    let titled = root.titled(&f.title, ("sans-serif", 22)).map_err(e)?;
    let halves = titled.split_evenly((1, 2));
    panel(&halves[0], f, None, "FLIP mean vs reference")?;
    // The right panel's family: each point's FLIP replaced by the second error, so its axis
    // range and Pareto front are that error's own.
    let mut right = f.clone();
    for p in &mut right.points {
        p.flip = p.extra.get(second.key).and_then(|v| v.as_f64()).unwrap_or(0.0);
    }
    panel(&halves[1], &right, None, second.y_desc)?;
    root.present().map_err(e)
}

fn panel<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, f: &Family, caption: Option<&str>, y_desc: &str) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let (x_max, y_max) = f.points.iter().fold((0.0f64, 0.0f64), |(x, y), p| (x.max(p.ratio), y.max(p.flip)));
    let (x_max, y_max) = ((x_max * 1.15).max(1.2), (y_max * 1.15).max(1e-3));
    let mut builder = ChartBuilder::on(area);
    builder.margin(16).x_label_area_size(44).y_label_area_size(64);
    if let Some(c) = caption {
        builder.caption(c, ("sans-serif", 22));
    }
    let mut chart = builder.build_cartesian_2d(0.0..x_max, 0.0..y_max).map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(format!("time / baseline ({})", f.baseline))
        .y_desc(y_desc)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    let series = methods(f);
    let front = pareto(&f.points);
    chart
        .draw_series(LineSeries::new(front.iter().map(|&i| (f.points[i].ratio, f.points[i].flip)), BLACK.stroke_width(1)))
        .map_err(e)?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK));
    for (si, name) in series.iter().enumerate() {
        let colour = palette(si);
        let pts: Vec<(f64, f64)> = f.points.iter().filter(|p| p.method == *name).map(|p| (p.ratio, p.flip)).collect();
        chart
            .draw_series(pts.iter().map(|&(x, y)| Circle::new((x, y), 5, colour.filled())))
            .map_err(e)?
            .label(*name)
            .legend(move |(x, y)| Circle::new((x + 8, y), 5, colour.filled()));
    }
    for &i in &front {
        let p = &f.points[i];
        chart.draw_series(std::iter::once(Circle::new((p.ratio, p.flip), 8, BLACK.stroke_width(2)))).map_err(e)?;
    }
    // Labels of points that land on one another are stacked, not overprinted.
    let (aw, ah) = area.dim_in_pixel();
    let (w, h) = (aw as f64 - 100.0, ah as f64 - 110.0);
    let px = |p: &super::Point| (p.ratio / x_max * w, p.flip / y_max * h);
    let mut placed: Vec<(f64, f64)> = Vec::new();
    for p in &f.points {
        let (x, y) = px(p);
        let k = placed.iter().filter(|(a, b)| (a - x).abs() < 60.0 && (b - y).abs() < 6.0).count() as i32;
        placed.push((x, y));
        let style = ("sans-serif", 11).into_font().color(&RGBColor(60, 60, 60));
        let label = EmptyElement::at((p.ratio, p.flip)) + Text::new(label_of(p), (7, -4 + 11 * k), style);
        chart.draw_series(std::iter::once(label)).map_err(e)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(e)?;
    Ok(())
}

/// A WebGL min-filter name shortened for labels (the legend has the full names).
fn short(method: &str) -> String {
    match method {
        "NEAREST" => "N".into(),
        "LINEAR" => "L".into(),
        m if m.contains("_MIPMAP_") => m.split("_MIPMAP_").map(|w| &w[..1]).collect::<Vec<_>>().join("M"),
        m => m.into(),
    }
}

/// A point's label: its method and the parameters that tell it from its series' others.
pub(crate) fn label_of(p: &super::Point) -> String {
    if let Some(a) = p.params.get("anisotropy").and_then(|a| a.as_f64()) {
        return format!("{} x{a}", short(&p.method));
    }
    let extra: Vec<String> = p
        .params
        .as_object()
        .map(|m| m.iter().filter(|(k, _)| k.as_str() != "label").map(|(k, v)| format!("{k}={}", v.to_string().trim_matches('"'))).collect())
        .unwrap_or_default();
    match p.params.get("label").and_then(|l| l.as_str()) {
        Some(l) => l.to_string(),
        None if extra.is_empty() => p.method.clone(),
        None => format!("{} {}", p.method, extra.join(" ")),
    }
}

/// A chart of two side-by-side panels under `f`'s title, each drawn by `panels`.
pub(crate) fn two_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    f: &Family,
    panels: impl FnOnce(&DrawingArea<DB, plotters::coord::Shift>, &DrawingArea<DB, plotters::coord::Shift>) -> std::result::Result<(), String>,
) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|x| x.to_string())?;
    let root = root.titled(&f.title, ("sans-serif", 22)).map_err(|x| x.to_string())?;
    let halves = root.split_evenly((1, 2));
    panels(&halves[0], &halves[1])?;
    root.present().map_err(|x| x.to_string())
}

/// Draws the series labels of `chart` at `position`, in the house style.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .position(position)
        .draw()
        .map_err(|x| x.to_string())
}

/// The chart as SVG text.
pub fn svg(f: &Family) -> Result<String> {
    svg_with(f, None)
}

/// The chart as PNG bytes.
pub fn png(f: &Family) -> Result<Vec<u8>> {
    png_with(f, None)
}

/// The image size: twice as wide with a second panel.
fn size_of(second: Option<Second>) -> (u32, u32) {
    if second.is_some() { (SIZE.0 * 5 / 3, SIZE.1) } else { SIZE }
}

/// As [`svg`], with a second panel when one is given.
pub fn svg_with(f: &Family, second: Option<Second>) -> Result<String> {
    svg_of(f, size_of(second), |root| draw(root, f, second))
}

/// As [`png`], with a second panel when one is given.
pub fn png_with(f: &Family, second: Option<Second>) -> Result<Vec<u8>> {
    png_of(f, size_of(second), |root| draw(root, f, second))
}

/// `f`'s chart as SVG text, `size` pixels, drawn by `draw` (each chart module's own layout).
pub(crate) fn svg_of(f: &Family, size: (u32, u32), draw: impl FnOnce(DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> std::result::Result<(), String>) -> Result<String> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        draw(root).map_err(|e| Error::Usage(format!("drawing {}.svg: {e}", f.name)))?;
    }
    Ok(out)
}

/// `f`'s chart as PNG bytes, `size` pixels, drawn by `draw`.
pub(crate) fn png_of(f: &Family, size: (u32, u32), draw: impl FnOnce(DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> std::result::Result<(), String>) -> Result<Vec<u8>> {
    let mut rgb = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw(root).map_err(|e| Error::Usage(format!("drawing {}.png: {e}", f.name)))?;
    }
    let img = image::RgbImage::from_raw(size.0, size.1, rgb).ok_or_else(|| Error::Usage("chart buffer size".into()))?;
    crate::diff::png_bytes(&img).map_err(|source| Error::Io { path: format!("{}.png", f.name).into(), source })
}
