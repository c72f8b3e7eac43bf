#![warn(missing_docs)]
//! Image comparison for CI: FLIP, SSIM, per-pixel and edge-forgiving metrics with thresholds,
//! verdicts, heat maps and reports (HTML, JSON, JUnit). `ashlar diff` and `ashlar render
//! --reference` are thin layers over this crate, and ashlar's own golden tests use it, so an
//! engine's tests can too. It knows nothing of Vulkan: a job that only compares images builds
//! this, not the renderer.

mod batch;
mod load;
mod metrics;
mod output;
mod report;
pub mod ssim;
pub mod vtk_ssim;

use std::path::{Path, PathBuf};

use image::RgbImage;
use serde::Serialize;

pub use batch::{run as compare_dirs, summary, Entry, Summary};
pub use report::{html_report, images_dir, json_report, junit, stage_images};
pub use load::{composite, load, load_with, MAX_SIDE};
pub use metrics::{abs, flip, fuzzy, ssim, vtk_ssim, AbsFigures, FlipFigures, FuzzyFigures, SsimFigures};
pub use vtk_ssim::VtkSsim;
pub use output::{heat, json as report_json, png_bytes, triptych, write_png};

/// Which metric decides a comparison's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// NVIDIA's FLIP (mean, weighted percentiles)
    #[default]
    Flip,
    /// SSIM as Wang et al. 2004 define it (scikit-image's figure), reported as 1 − SSIM
    Ssim,
    /// f3d's comparison: VTK's vtkImageSSIM in Lab space, its "tight" error
    #[cfg_attr(feature = "clap", value(name = "vtk-ssim"))]
    #[serde(rename = "vtk-ssim")]
    VtkSsim,
    /// Per-channel absolute difference: max, RMSE, PSNR, fraction over tolerance
    Abs,
    /// Absolute difference forgiving one-pixel shifts (VK-GL-CTS fuzzyCompare style)
    Fuzzy,
}

impl Metric {
    /// The name of the metric's main figure, as [`Report::line`] prints it.
    pub fn name(self) -> &'static str {
        match self {
            Metric::Flip => "flip mean",
            Metric::Ssim => "1-ssim",
            Metric::VtkSsim => "vtk-ssim tight error",
            Metric::Abs => "abs failing fraction",
            Metric::Fuzzy => "fuzzy failing fraction",
        }
    }
}

/// Defaults and where they come from.
pub mod defaults {
    /// FLIP's pixels per degree: a 0.7 m view of a 24" 4K monitor (FLIP's reference setting).
    pub const PPD: f32 = 67.0;
    /// FLIP mean: ashlar's own golden-image default.
    pub const FLIP_MEAN: f64 = 0.01;
    /// 1 − SSIM (Wang et al.): 0.04, the figure ashlar has used since its first SSIM; it is
    /// not f3d's, whose error is a different quantity (see [`VTK_SSIM`]).
    pub const SSIM: f64 = 0.04;
    /// vtk-ssim's tight error: f3d's default `--reference-threshold` (0.04), which since f3d
    /// 3.0 is held against exactly this figure (`vtkImageSSIM::ComputeErrorMetrics`, tight).
    pub const VTK_SSIM: f64 = 0.04;
    /// Per-channel tolerance and the fraction of pixels allowed over it: Filament's renderdiff
    /// rules (maxAbsDiff 5/255, failing fraction 0.001).
    pub const PIXEL_TOLERANCE: f64 = 5.0 / 255.0;
    /// Fraction of pixels (0..1) allowed over [`PIXEL_TOLERANCE`].
    pub const MAX_FAILING_FRACTION: f64 = 0.001;
}

/// How [`compare`] judges two images; the default is FLIP mean at [`defaults::FLIP_MEAN`].
#[derive(Clone, Debug)]
pub struct DiffOptions {
    /// The metric whose figures decide the verdict.
    pub metric: Metric,
    /// The main figure's threshold; `None` takes the metric's default.
    pub threshold: Option<f64>,
    /// FLIP weighted percentiles that must stay under a value: (percentile 0..100, threshold).
    pub percentiles: Vec<(f64, f64)>,
    /// Abs and fuzzy: per-channel difference, 0..1, above which a pixel fails.
    pub pixel_tolerance: f64,
    /// Abs: fraction of pixels allowed over `pixel_tolerance`; fuzzy's threshold when none is given.
    pub max_failing_fraction: f64,
    /// FLIP: pixels per degree of visual angle.
    pub ppd: f32,
    /// Alpha is composited over this before comparing.
    pub background: [u8; 3],
    /// Resize ACTUAL to EXPECTED's size instead of refusing different sizes.
    pub resize: bool,
    /// What decoding and comparing one pair may allocate (32 bytes a pixel of each image).
    pub budget: ashlar_files::MemoryBudget,
}

impl Default for DiffOptions {
    fn default() -> Self {
        Self {
            metric: Metric::Flip,
            threshold: None,
            percentiles: Vec::new(),
            pixel_tolerance: defaults::PIXEL_TOLERANCE,
            max_failing_fraction: defaults::MAX_FAILING_FRACTION,
            ppd: defaults::PPD,
            background: [0, 0, 0],
            resize: false,
            budget: ashlar_files::MemoryBudget::UNLIMITED,
        }
    }
}

/// Why a comparison could not be made: exit code 2, distinct from a failed comparison.
#[derive(Debug, thiserror::Error)]
pub enum DiffError {
    /// An input could not be read or decoded, or has no counterpart on the other side.
    #[error("{}: {message}", path.display())]
    Unusable {
        /// The file or folder at fault.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
    /// The images differ in size and `resize` is off: expected width, height, then actual width, height.
    #[error("image sizes differ: expected {0}x{1}, actual {2}x{3} (use --resize to compare anyway)")]
    SizeMismatch(u32, u32, u32, u32),
    /// The images are smaller than the metric's window.
    #[error("the images are {width}x{height}, smaller than {what}: each side must be at least {side}")]
    TooSmall {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
        /// The least side.
        side: u32,
        /// The window.
        what: String,
    },
    /// An output (heat map, report, images beside it) was refused or could not be written.
    #[error(transparent)]
    Output(#[from] ashlar_files::OutputError),
}

/// One thing that must hold for a pass.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// What is checked: `mean`, `p<percentile>`, `1-ssim`, `failing_fraction` or `max`.
    pub name: String,
    /// The measured figure.
    pub value: f64,
    /// The largest value that passes.
    pub limit: f64,
    /// Whether `value <= limit`.
    pub passed: bool,
}

/// Every figure a comparison computed; only the chosen metric's field is `Some`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Figures {
    /// Set for [`Metric::Flip`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flip: Option<metrics::FlipFigures>,
    /// Set for [`Metric::Ssim`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ssim: Option<metrics::SsimFigures>,
    /// Set for [`Metric::VtkSsim`].
    #[serde(skip_serializing_if = "Option::is_none", rename = "vtk-ssim")]
    pub vtk_ssim: Option<VtkSsim>,
    /// Set for [`Metric::Abs`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub abs: Option<metrics::AbsFigures>,
    /// Set for [`Metric::Fuzzy`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fuzzy: Option<metrics::FuzzyFigures>,
}

/// The outcome of one comparison: main figure, verdict, checks, figures and error map.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The metric that was used.
    pub metric: Metric,
    /// The metric's main figure (FLIP mean, 1 − SSIM, vtk-ssim's tight error, or the failing
    /// fraction for abs and fuzzy).
    pub value: f64,
    /// The limit on `value`: the given threshold or the metric's default.
    pub threshold: f64,
    /// True when every check passed.
    pub passed: bool,
    /// Width of the compared images, in pixels (EXPECTED's).
    pub width: u32,
    /// Height of the compared images, in pixels (EXPECTED's).
    pub height: u32,
    /// Every limit tested; all must pass.
    pub checks: Vec<Check>,
    /// The figures the metric computed.
    pub figures: Figures,
    /// The error map: FLIP's magma colouring, or a heat map for the other metrics.
    #[serde(skip)]
    pub diff_image: RgbImage,
}

impl Report {
    /// One human line: metric, value, threshold, verdict.
    pub fn line(&self) -> String {
        let verdict = if self.passed { "PASS" } else { "FAIL" };
        let failed: Vec<&str> = self.checks.iter().filter(|c| !c.passed).map(|c| c.name.as_str()).collect();
        let why = if failed.is_empty() { String::new() } else { format!(" ({} over)", failed.join(", ")) };
        format!("{}: {:.6} (threshold {}) {verdict}{why}", self.metric.name(), self.value, self.threshold)
    }
}

fn check(name: &str, value: f64, limit: f64) -> Check {
    Check { name: name.into(), value, limit, passed: value <= limit }
}

/// Refuses images with a side below what the metric's window needs.
fn too_small(img: &RgbImage, side: u32, what: &str) -> Result<(), DiffError> {
    match img.width().min(img.height()) >= side {
        true => Ok(()),
        false => Err(DiffError::TooSmall { width: img.width(), height: img.height(), side, what: what.into() }),
    }
}

/// Compares two loaded images under `options`.
pub fn compare(expected: &RgbImage, actual: &RgbImage, options: &DiffOptions) -> Result<Report, DiffError> {
    let resized;
    let actual = if expected.dimensions() != actual.dimensions() {
        if !options.resize {
            let (a, b) = (expected.dimensions(), actual.dimensions());
            return Err(DiffError::SizeMismatch(a.0, a.1, b.0, b.1));
        }
        resized = image::imageops::resize(actual, expected.width(), expected.height(), image::imageops::FilterType::Triangle);
        &resized
    } else {
        actual
    };
    let (w, h) = expected.dimensions();
    let mut figures = Figures::default();
    let mut checks = Vec::new();
    let (value, threshold, diff_image) = match options.metric {
        Metric::Flip => {
            let asked: Vec<f64> = options.percentiles.iter().map(|p| p.0).collect();
            let (f, map) = metrics::flip(expected, actual, options.ppd, &asked);
            let t = options.threshold.unwrap_or(defaults::FLIP_MEAN);
            checks.push(check("mean", f.mean, t));
            for (&(p, limit), &(_, value)) in options.percentiles.iter().zip(&f.extra) {
                checks.push(check(&format!("p{p}"), value, limit));
            }
            figures.flip = Some(f.clone());
            (f.mean, t, map)
        }
        Metric::Ssim => {
            too_small(expected, ssim::MIN_SIDE, "ssim's Gaussian window (11x11)")?;
            let (s, map) = metrics::ssim(expected, actual);
            let t = options.threshold.unwrap_or(defaults::SSIM);
            checks.push(check("1-ssim", s.one_minus_ssim, t));
            figures.ssim = Some(s.clone());
            (s.one_minus_ssim, t, map)
        }
        Metric::VtkSsim => {
            too_small(expected, vtk_ssim::MIN_SIDE, "vtk-ssim's patch (radius 6, 13x13)")?;
            let (s, map) = metrics::vtk_ssim(expected, actual);
            let t = options.threshold.unwrap_or(defaults::VTK_SSIM);
            checks.push(check("tight", s.tight, t));
            let tight = s.tight;
            figures.vtk_ssim = Some(s);
            (tight, t, map)
        }
        Metric::Abs => {
            let (a, map) = metrics::abs(expected, actual, options.pixel_tolerance);
            checks.push(check("failing_fraction", a.failing_fraction, options.max_failing_fraction));
            // `--threshold` adds a limit on the largest difference (Filament's maxAbsDiff).
            if let Some(t) = options.threshold {
                checks.push(check("max", a.max, t));
            }
            figures.abs = Some(a.clone());
            (a.failing_fraction, options.max_failing_fraction, map)
        }
        Metric::Fuzzy => {
            let (z, map) = metrics::fuzzy(expected, actual, options.pixel_tolerance);
            let t = options.threshold.unwrap_or(options.max_failing_fraction);
            checks.push(check("failing_fraction", z.failing_fraction, t));
            figures.fuzzy = Some(z.clone());
            (z.failing_fraction, t, map)
        }
    };
    let passed = checks.iter().all(|c| c.passed);
    Ok(Report { metric: options.metric, value, threshold, passed, width: w, height: h, checks, figures, diff_image })
}

/// Loads and compares two files.
pub fn compare_files(expected: &Path, actual: &Path, options: &DiffOptions) -> Result<Report, DiffError> {
    let e = load_with(expected, options)?;
    let a = load_with(actual, options)?;
    compare(&e, &a, options)
}

/// The golden-test rule: FLIP mean ≤ 0.01 and at most 0.1% of pixels over 5/255.
pub fn golden_check(expected: &RgbImage, actual: &RgbImage) -> Result<(Report, Report), DiffError> {
    let flip = compare(expected, actual, &DiffOptions::default())?;
    let abs = compare(expected, actual, &DiffOptions { metric: Metric::Abs, ..Default::default() })?;
    Ok((flip, abs))
}
