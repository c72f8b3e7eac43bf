//! Drawing a family's chart with plotters: time ratio on x (median of the sweeps, whiskers from
//! min to max), FLIP mean on y (log axes where values span decades), a marker per point, one
//! colour per series, a panel per subject (`params.panel` groups several), the Pareto front of
//! each subject as a line, and text labels on front points only, placed without overlap
//! (`overlay.rs`, which also gives every point its tooltip); optionally a second panel of the
//! same points against a second reference ([`Second`]).

use plotters::prelude::*;

use super::overlay::{self, Rect};
use super::timing::subject_of;
use super::{pareto, Family, Point};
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

/// The panel a point is drawn in: `params.panel`, else its subject.
fn panel_of(p: &Point) -> String {
    p.params.get("panel").and_then(|s| s.as_str()).map(String::from).unwrap_or_else(|| subject_of(p))
}

/// One panel: its caption, its points, the figure on y and its name.
struct Panel<'a> {
    caption: String,
    points: Vec<&'a Point>,
    y: Box<dyn Fn(&Point) -> f64 + 'a>,
    y_desc: String,
}

/// The panels of `f`: one a panel key, in order of first appearance; with `second`, each
/// again with the second error on y.
fn panels(f: &Family, second: Option<Second>) -> Vec<Panel<'_>> {
    let mut keys: Vec<String> = Vec::new();
    for p in &f.points {
        if !keys.contains(&panel_of(p)) {
            keys.push(panel_of(p));
        }
    }
    let mut out = Vec::new();
    for k in keys {
        let points: Vec<&Point> = f.points.iter().filter(|p| panel_of(p) == k).collect();
        let metric = points.first().and_then(|p| p.params.get("metric")).and_then(|m| m.as_str()).unwrap_or("FLIP mean").to_string();
        out.push(Panel { caption: k.clone(), points: points.clone(), y: Box::new(|p: &Point| p.flip), y_desc: format!("{metric} vs reference") });
        if let Some(s) = second {
            out.push(Panel { caption: k.clone(), points, y: Box::new(move |p: &Point| p.extra.get(s.key).and_then(|v| v.as_f64()).unwrap_or(0.0)), y_desc: s.y_desc.to_string() });
        }
    }
    out
}

/// (columns, rows) of a grid of `n` panels.
fn grid(n: usize) -> (usize, usize) {
    let cols = if n <= 1 { 1 } else { 2 };
    (cols, n.div_ceil(cols).max(1))
}

/// The image size for `f`'s panels.
fn size_for(f: &Family, second: Option<Second>) -> (u32, u32) {
    match grid(panels(f, second).len()) {
        (1, 1) => SIZE,
        (c, r) => (c as u32 * 800, r as u32 * 560 + 40),
    }
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, plotters::coord::Shift>, f: &Family, second: Option<Second>) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let panels = panels(f, second);
    let series = methods(f);
    if panels.len() == 1 {
        panel(&root, f, &panels[0], Some(&f.title), &series)?;
        return root.present().map_err(e);
    }
    let titled = root.titled(&f.title, ("sans-serif", 22)).map_err(e)?;
    let (cols, rows) = grid(panels.len());
    let areas = titled.split_evenly((rows, cols));
    for (area, p) in areas.iter().zip(&panels) {
        panel(area, f, p, None, &series)?;
    }
    root.present().map_err(e)
}

/// An axis: linear from zero, or log10 where the values span more than `span`.
#[derive(Clone, Copy)]
struct Axis {
    log: bool,
    lo: f64,
    hi: f64,
}

impl Axis {
    fn new(values: impl Iterator<Item = f64> + Clone, span: f64, min_hi: f64) -> Self {
        // Log only where every value is positive: an exact 0 has no place on a log axis.
        let all_positive = values.clone().all(|v| v > 0.0);
        let (lo, hi) = values.filter(|v| *v > 0.0 && v.is_finite()).fold((f64::MAX, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        if all_positive && lo < f64::MAX && hi / lo > span {
            return Self { log: true, lo: (lo / 1.4).log10(), hi: (hi * 1.4).log10() };
        }
        Self { log: false, lo: 0.0, hi: (hi * 1.15).max(min_hi) }
    }

    fn at(&self, v: f64) -> f64 {
        match self.log {
            true => v.max(1e-12).log10(),
            false => v,
        }
    }

    fn tick(&self, v: f64) -> String {
        match self.log {
            true => sig3(10f64.powf(v), 8),
            false => sig3(v, 8),
        }
    }
}

/// The label of a front point: its own, and those of the configurations that made the same
/// image, shared leading words written once (`N x1/x2/x4`).
fn front_label(p: &Point) -> String {
    let mut names = vec![label_of(p)];
    names.extend(p.params.get("same_image_as").and_then(|v| v.as_array()).into_iter().flatten().filter_map(|v| v.as_str().map(String::from)));
    let head = |s: &str| s.rsplit_once(' ').map(|(h, _)| h.to_string());
    match head(&names[0]) {
        Some(h) if names.len() > 1 && names.iter().all(|n| head(n).as_deref() == Some(h.as_str())) => {
            let tails: Vec<&str> = names.iter().map(|n| n.rsplit_once(' ').map_or(n.as_str(), |(_, t)| t)).collect();
            format!("{h} {}", tails.join("/"))
        }
        _ => names.join(" = "),
    }
}

fn panel<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, f: &Family, p: &Panel, caption: Option<&str>, series: &[&str]) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let xs = Axis::new(p.points.iter().map(|q| q.ratio), 20.0, 1.2);
    let ys = Axis::new(p.points.iter().map(|q| (p.y)(q)), 30.0, 1e-3);
    let mut builder = ChartBuilder::on(area);
    builder.margin(16).x_label_area_size(44).y_label_area_size(64);
    let caption = caption.map(String::from).unwrap_or_else(|| p.caption.clone());
    if !caption.is_empty() {
        builder.caption(&caption, ("sans-serif", if caption == f.title { 22 } else { 16 }));
    }
    let mut chart = builder.build_cartesian_2d(xs.lo..xs.hi, ys.lo..ys.hi).map_err(e)?;
    let baseline = p.points.first().and_then(|q| q.params.get("baseline")).and_then(|b| b.as_str()).unwrap_or(&f.baseline).to_string();
    let x_fmt = |v: &f64| xs.tick(*v);
    let y_fmt = |v: &f64| ys.tick(*v);
    chart
        .configure_mesh()
        .x_desc(format!("time / baseline ({baseline}){}", if xs.log { ", log" } else { "" }))
        .y_desc(format!("{}{}", p.y_desc, if ys.log { ", log" } else { "" }))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    let xy = |q: &Point| (xs.at(q.ratio), ys.at((p.y)(q)));
    // One Pareto front per subject, in its series' colour when it is one series.
    let mut subjects: Vec<String> = Vec::new();
    for q in &p.points {
        if !subjects.contains(&subject_of(q)) {
            subjects.push(subject_of(q));
        }
    }
    let mut fronts = Vec::new();
    for (k, s) in subjects.iter().enumerate() {
        let pts: Vec<Point> = p.points.iter().filter(|q| subject_of(q) == **s).map(|q| Point { flip: (p.y)(q), ..(*q).clone() }).collect();
        let front: Vec<&Point> = pareto(&pts).into_iter().map(|i| p.points.iter().filter(|q| subject_of(q) == **s).nth(i).expect("index")).copied().collect();
        let one_series = pts.iter().all(|q| q.method == pts[0].method);
        let colour = if one_series { palette(series.iter().position(|m| *m == pts[0].method).unwrap_or(0)) } else { BLACK };
        let line = chart.draw_series(LineSeries::new(front.iter().map(|q| xy(q)), colour.stroke_width(1))).map_err(e)?;
        if k == 0 {
            line.label("Pareto front (one a subject)").legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK));
        }
        fronts.extend(front);
    }
    for (si, name) in series.iter().enumerate() {
        let colour = palette(si);
        let pts: Vec<&&Point> = p.points.iter().filter(|q| q.method == *name).collect();
        if pts.is_empty() {
            continue;
        }
        // Whiskers: the time's min to max over the sweeps.
        for q in &pts {
            let (lo, hi) = q.spread.ratio_range(q.ratio);
            let y = xy(q).1;
            chart.draw_series(std::iter::once(PathElement::new([(xs.at(lo), y), (xs.at(hi), y)], colour.stroke_width(1)))).map_err(e)?;
        }
        chart
            .draw_series(pts.iter().map(|q| Circle::new(xy(q), 5, colour.filled())))
            .map_err(e)?
            .label(*name)
            .legend(move |(x, y)| Circle::new((x + 8, y), 5, colour.filled()));
    }
    for q in &fronts {
        chart.draw_series(std::iter::once(Circle::new(xy(q), 8, BLACK.stroke_width(2)))).map_err(e)?;
    }
    let pixels: Vec<(i32, i32)> = p.points.iter().map(|q| chart.backend_coord(&xy(q))).collect();
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let within = Rect { x: xr.start as f64, y: yr.start as f64, w: (xr.end - xr.start) as f64, h: (yr.end - yr.start) as f64 };
    let (position, legend) = legend_corner(within, p, series, &pixels);
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(position)
        .draw()
        .map_err(e)?;
    overlay::obstacle(legend);
    for (q, &at) in p.points.iter().zip(&pixels) {
        overlay::tip(q, at, &p.y_desc);
    }
    for q in &fronts {
        overlay::label(&front_label(q), chart.backend_coord(&xy(q)), within);
    }
    Ok(())
}

/// Where the panel's legend goes: the corner of `within` whose legend box (estimated as
/// plotters lays it out, a row a series) covers the fewest of the points at `pixels`.
fn legend_corner(within: Rect, p: &Panel, series: &[&str], pixels: &[(i32, i32)]) -> (SeriesLabelPosition, Rect) {
    let rows = series.iter().filter(|m| p.points.iter().any(|q| q.method == **m)).count() + 1;
    let widest = series.iter().map(|m| m.chars().count()).chain(["Pareto front (one a subject)".len()]).max().unwrap_or(0);
    let (w, h) = (widest as f64 * 8.0 + 62.0, rows as f64 * 20.0 + 16.0);
    let (right, bottom) = (within.x + within.w - w, within.y + within.h - h);
    let corners = [
        (SeriesLabelPosition::UpperRight, Rect { x: right, y: within.y, w, h }),
        (SeriesLabelPosition::UpperLeft, Rect { x: within.x, y: within.y, w, h }),
        (SeriesLabelPosition::LowerRight, Rect { x: right, y: bottom, w, h }),
        (SeriesLabelPosition::LowerLeft, Rect { x: within.x, y: bottom, w, h }),
    ];
    corners.into_iter().min_by_key(|(_, r)| pixels.iter().filter(|&&at| r.contains(at)).count()).expect("four corners")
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

/// As [`svg`], with a second panel when one is given.
pub fn svg_with(f: &Family, second: Option<Second>) -> Result<String> {
    svg_of(f, size_for(f, second), |root| draw(root, f, second))
}

/// As [`png()`], with a second panel when one is given.
pub fn png_with(f: &Family, second: Option<Second>) -> Result<Vec<u8>> {
    png_of(f, size_for(f, second), |root| draw(root, f, second))
}

/// `f`'s chart as SVG text, `size` pixels, drawn by `draw` (each chart module's own layout).
pub(crate) fn svg_of(f: &Family, size: (u32, u32), draw: impl FnOnce(DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> std::result::Result<(), String>) -> Result<String> {
    let mut out = String::new();
    let (drawn, overlay) = overlay::collect(|| {
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        draw(root)
    });
    drawn.map_err(|e| Error::Usage(format!("drawing {}.svg: {e}", f.name)))?;
    overlay.into_svg(&mut out);
    Ok(out)
}

/// `f`'s chart as PNG bytes, `size` pixels, drawn by `draw`.
pub(crate) fn png_of(f: &Family, size: (u32, u32), draw: impl FnOnce(DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> std::result::Result<(), String>) -> Result<Vec<u8>> {
    let mut rgb = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        let (drawn, overlay) = overlay::collect(|| draw(root.clone()));
        let labelled = drawn.and_then(|()| overlay.draw(&root)).and_then(|()| root.present().map_err(|e| e.to_string()));
        labelled.map_err(|e| Error::Usage(format!("drawing {}.png: {e}", f.name)))?;
    }
    let img = image::RgbImage::from_raw(size.0, size.1, rgb).ok_or_else(|| Error::Usage("chart buffer size".into()))?;
    ashlar_diff::png_bytes(&img).map_err(|source| Error::Io { path: format!("{}.png", f.name).into(), source })
}
