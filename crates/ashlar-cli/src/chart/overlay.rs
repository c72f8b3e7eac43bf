//! What a chart draws over its plots in pixel space: a hover tooltip for every point (an SVG
//! `<title>`, on the page and in the file) and text labels placed so that no two overlap.
//!
//! plotters has no `<title>` and no label placement, so the chart modules record each point
//! as they draw it ([`tip`], [`label`]) into the overlay of the chart being drawn (one per
//! thread, set by `plot::svg_of` / `plot::png_of` around the drawing). The SVG gets the overlay
//! appended as its last group (labels as `<text class="point-label">`, tooltips as invisible
//! `<circle class="point">`); the PNG gets the same labels drawn by plotters.

use std::cell::RefCell;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::Point;

/// Label text size, pixels.
pub const LABEL_PX: f64 = 11.0;
/// A width per character no DejaVu Sans or common sans-serif glyph at [`LABEL_PX`] exceeds on
/// average, so estimated boxes hold the drawn text.
const CHAR_PX: f64 = 0.68 * LABEL_PX;
const LINE_PX: f64 = LABEL_PX + 3.0;

/// A box in pixels: left, top, width, height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// Left.
    pub x: f64,
    /// Top.
    pub y: f64,
    /// Width.
    pub w: f64,
    /// Height.
    pub h: f64,
}

impl Rect {
    fn intersects(&self, o: &Rect) -> bool {
        self.x < o.x + o.w && o.x < self.x + self.w && self.y < o.y + o.h && o.y < self.y + self.h
    }

    /// Whether the pixel `p` is in the box.
    pub fn contains(&self, p: (i32, i32)) -> bool {
        let (x, y) = (p.0 as f64, p.1 as f64);
        x >= self.x && x <= self.x + self.w && y >= self.y && y <= self.y + self.h
    }

    fn inside(&self, o: &Rect) -> bool {
        self.x >= o.x && self.y >= o.y && self.x + self.w <= o.x + o.w && self.y + self.h <= o.y + o.h
    }
}

/// A placed label and the point it names.
#[derive(Clone, Debug)]
struct Placed {
    text: String,
    rect: Rect,
    anchor: (f64, f64),
}

/// One point's tooltip at its pixel position.
#[derive(Clone, Debug)]
struct Tip {
    at: (f64, f64),
    text: String,
}

/// The overlay of one chart.
#[derive(Default, Debug)]
pub struct Overlay {
    tips: Vec<Tip>,
    labels: Vec<Placed>,
    /// Boxes labels keep clear of: markers and legends.
    obstacles: Vec<Rect>,
}

thread_local! {
    static CURRENT: RefCell<Option<Overlay>> = const { RefCell::new(None) };
}

/// Runs `draw` with a fresh overlay current on this thread, and returns what it recorded.
pub fn collect<T>(draw: impl FnOnce() -> T) -> (T, Overlay) {
    CURRENT.with(|c| *c.borrow_mut() = Some(Overlay::default()));
    let out = draw();
    let overlay = CURRENT.with(|c| c.borrow_mut().take()).unwrap_or_default();
    (out, overlay)
}

fn with(f: impl FnOnce(&mut Overlay)) {
    CURRENT.with(|c| {
        if let Some(o) = c.borrow_mut().as_mut() {
            f(o);
        }
    });
}

/// The tooltip text of a point: method, parameters, time's median and spread, FLIP, RMSE.
pub fn tooltip(p: &Point, y_name: &str) -> String {
    let (lo, hi) = p.spread.ms_range(p.time_ms);
    let params: Vec<String> = p
        .params
        .as_object()
        .map(|m| m.iter().filter(|(k, _)| k.as_str() != "label").map(|(k, v)| format!("{k}={}", v.to_string().trim_matches('"'))).collect())
        .unwrap_or_default();
    format!(
        "{} ({})\ntime {} ms median of {} (min {}, max {}), {}x baseline\n{y_name} {}, RMSE {}",
        p.method,
        params.join(", "),
        super::plot::sig3(p.time_ms, 3),
        p.spread.ms.len().max(1),
        super::plot::sig3(lo, 3),
        super::plot::sig3(hi, 3),
        super::plot::sig3(p.ratio, 3),
        super::plot::sig3(p.flip, 6),
        super::plot::sig3(p.rmse, 6)
    )
}

/// Records `p`'s tooltip at backend pixel `at`, and its marker as an obstacle for labels.
pub fn tip(p: &Point, at: (i32, i32), y_name: &str) {
    let at = (at.0 as f64, at.1 as f64);
    with(|o| {
        o.obstacles.push(Rect { x: at.0 - 5.0, y: at.1 - 5.0, w: 10.0, h: 10.0 });
        o.tips.push(Tip { at, text: tooltip(p, y_name) });
    });
}

/// Marks a box (a legend) that labels keep clear of.
pub fn obstacle(r: Rect) {
    with(|o| o.obstacles.push(r));
}

/// The estimated box of `text` at [`LABEL_PX`].
pub fn text_size(text: &str) -> (f64, f64) {
    (text.chars().count() as f64 * CHAR_PX + 2.0, LINE_PX)
}

/// Places `text` for the point at `at` inside `within`: the first spot, near to far around the
/// point, that overlaps no label, marker or legend; failing that, the first that overlaps no
/// other label. Labels are placed in call order, so call for the most important first.
pub fn label(text: &str, at: (i32, i32), within: Rect) {
    let at = (at.0 as f64, at.1 as f64);
    let (w, h) = text_size(text);
    with(|o| {
        let mut fallback = None;
        for ring in [8.0, 20.0, 36.0, 56.0, 84.0, 120.0] {
            for (dx, dy) in [(1.0, -0.5), (-1.0, -0.5), (0.0, -1.0), (0.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let x = at.0 + dx * ring + if dx < 0.0 { -w } else if dx == 0.0 { -w / 2.0 } else { 0.0 };
                let y = at.1 + dy * ring + if dy == -0.5 { -h / 2.0 + ring / 2.0 } else if dy < 0.0 { -h } else { 0.0 };
                let r = Rect { x, y, w, h };
                if !r.inside(&within) || o.labels.iter().any(|l| l.rect.intersects(&r)) {
                    continue;
                }
                if !o.obstacles.iter().any(|b| b.intersects(&r)) {
                    o.labels.push(Placed { text: text.to_string(), rect: r, anchor: at });
                    return;
                }
                fallback.get_or_insert(r);
            }
        }
        if let Some(r) = fallback {
            o.labels.push(Placed { text: text.to_string(), rect: r, anchor: at });
        } else {
            log::warn!("chart label `{text}` found no free place; its point keeps its tooltip");
        }
    });
}

/// `s` as HTML/SVG text or attribute value.
pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A leader line from the point to the nearest edge of its label, where the label stands off.
fn leader(l: &Placed) -> Option<((f64, f64), (f64, f64))> {
    let r = l.rect;
    let near = (l.anchor.0.clamp(r.x, r.x + r.w), l.anchor.1.clamp(r.y, r.y + r.h));
    ((near.0 - l.anchor.0).hypot(near.1 - l.anchor.1) > 12.0).then_some((l.anchor, near))
}

impl Overlay {
    /// The overlay as an SVG group, appended before `svg`'s closing tag.
    pub fn into_svg(self, svg: &mut String) {
        let mut g = String::from("<g class=\"ashlar-overlay\">\n");
        for l in &self.labels {
            if let Some((a, b)) = leader(l) {
                g.push_str(&format!("<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#999\" stroke-width=\"1\"/>\n", a.0, a.1, b.0, b.1));
            }
            g.push_str(&format!(
                "<text class=\"point-label\" x=\"{:.1}\" y=\"{:.1}\" font-family=\"sans-serif\" font-size=\"{LABEL_PX}\" fill=\"#3c3c3c\" dominant-baseline=\"text-before-edge\">{}</text>\n",
                l.rect.x + 1.0,
                l.rect.y + 1.0,
                escape(&l.text)
            ));
        }
        for t in &self.tips {
            g.push_str(&format!(
                "<circle class=\"point\" cx=\"{:.1}\" cy=\"{:.1}\" r=\"7\" fill=\"#000\" fill-opacity=\"0\" pointer-events=\"all\"><title>{}</title></circle>\n",
                t.at.0,
                t.at.1,
                escape(&t.text)
            ));
        }
        g.push_str("</g>\n");
        let at = svg.rfind("</svg>").unwrap_or(svg.len());
        svg.insert_str(at, &g);
    }

    /// Draws the labels (and their leader lines) onto `root`, for bitmaps.
    pub fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let style = ("sans-serif", LABEL_PX as i32).into_font().color(&RGBColor(60, 60, 60));
        for l in &self.labels {
            if let Some((a, b)) = leader(l) {
                root.draw(&PathElement::new([(a.0 as i32, a.1 as i32), (b.0 as i32, b.1 as i32)], RGBColor(150, 150, 150))).map_err(|e| e.to_string())?;
            }
            root.draw(&Text::new(l.text.clone(), (l.rect.x as i32 + 1, l.rect.y as i32 + 1), style.clone())).map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// The placed labels' boxes (for tests).
    #[cfg(test)]
    pub fn label_boxes(&self) -> Vec<Rect> {
        self.labels.iter().map(|l| l.rect).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_of_points_on_top_of_one_another_never_overlap() {
        let (_, o) = collect(|| {
            let within = Rect { x: 0.0, y: 0.0, w: 600.0, h: 400.0 };
            for k in 0..12 {
                label(&format!("LINEAR_MIPMAP_LINEAR x{k}"), (300 + k % 2, 200), within);
            }
        });
        let boxes = o.label_boxes();
        assert_eq!(boxes.len(), 12);
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                assert!(!a.intersects(b), "{a:?} and {b:?}");
            }
        }
    }
}
