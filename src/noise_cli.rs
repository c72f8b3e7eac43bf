//! `ashlar noise`: the seed's fractal value noise ([`crate::model::noise`]) sampled on a grid
//! and written as an image or raw f32, so a person can look at it and a test can measure it;
//! with `--dims 1 --format png`, the seed's 1D plot of each octave and their sum.
//!
//! The grid comes from [`crate::render::noise_on_cpu`] (f64 throughout: every value is
//! [`Noise::fractal`] at the stated position, rounded to f32 once at the end) or, with `--gpu`,
//! [`crate::render::noise_on_gpu`], which takes the same arguments and gives the same layout.
//! Every parameter is checked here first, naming its flag, and the output is written
//! atomically, so bad input leaves no file.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::model::noise::{Interp, Noise};
use crate::{Error, Result};

/// The most samples one run makes: 512³ = 2²⁷, 512 MiB as f32. The EXR's RGB copy is three
/// times that, so a maximal run stays within a couple of GiB.
pub const MAX_SAMPLES: u64 = 1 << 27;

/// The bound on any request. It is above [`MAX_SAMPLES`], so it only decides which
/// message a huge request gets: the one naming the limit.
const MAX_VOXELS: u64 = 4096 * 4096 * 4096;

/// The 1D plot draws up to 33 curves through every sample; more points than this are far
/// more than its 1024 pixels can show and only make plotting slow.
const MAX_PLOT_SAMPLES: u32 = 1 << 16;

/// The 1D plot's size, whatever W is (W is the number of samples along t).
const PLOT_SIZE: (u32, u32) = (1024, 512);

/// How the samples are written.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseFormat {
    /// 8-bit grey PNG (3D: the D slices stacked vertically, W×(H·D)); with --dims 1 the plot.
    Png,
    /// 16-bit grey PNG, laid out as png.
    Png16,
    /// f32 OpenEXR, grey in R = G = B, laid out as png.
    Exr,
    /// Raw little-endian f32, x fastest, then y, then z: W·H·D·4 bytes, no header.
    F32,
}

/// The arguments of `ashlar noise`.
#[derive(clap::Args, Debug, Clone)]
pub struct NoiseArgs {
    /// 1, 2 or 3: how many axes the noise and the grid have
    #[arg(long, value_name = "1|2|3")]
    pub dims: u32,
    /// Samples per axis, one number per dimension: W, WxH or WxHxD (at most 2^27 samples)
    #[arg(long, value_name = "W[xH[xD]]")]
    pub size: String,
    /// Lattice period n in lattice units, 1..=65536: the noise repeats every n on each axis
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub period: u32,
    /// Terms of the fractal sum, 1..=32
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub octaves: u32,
    /// How g blends neighbouring lattice values
    #[arg(long, value_name = "linear|cosine|smoothstep|quintic")]
    pub interp: Interp,
    /// Seeds the lattice hash and the per-octave offsets
    #[arg(long, value_name = "S", default_value_t = 0, allow_hyphen_values = true)]
    pub seed: u32,
    /// Frequency ratio between octaves
    #[arg(long, value_name = "L", default_value_t = 2.0, allow_hyphen_values = true)]
    pub lacunarity: f64,
    /// Amplitude ratio between octaves
    #[arg(long, value_name = "G", default_value_t = 0.5, allow_hyphen_values = true)]
    pub gain: f64,
    /// Position of sample (0, 0, 0), in lattice units; missing trailing components are 0
    #[arg(long, value_name = "X,Y,Z", default_value = "0,0,0", allow_hyphen_values = true)]
    pub origin: String,
    /// Lattice units between neighbouring samples [default: period / W, one period across
    /// the width, so the image tiles]
    #[arg(long, value_name = "F", allow_hyphen_values = true)]
    pub scale: Option<f64>,
    /// Output format [default: from OUT's extension: .png, .exr, or .f32/.raw/.bin]
    #[arg(long, value_enum)]
    pub format: Option<NoiseFormat>,
    /// Compute on the Vulkan device (shaders/noise.comp) instead of the CPU; exact to f32
    /// rounding for an integer lacunarity, plain f32 (accurate near the origin only) otherwise
    #[arg(long)]
    pub gpu: bool,
    /// The file to write
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub memory: crate::MemoryArgs,
}

/// A checked request: everything needed to compute and write, nothing left to fail on input.
#[derive(Clone, Copy, Debug)]
struct Plan {
    noise: Noise,
    /// W, H, D; axes beyond `dims` are 1.
    size: [u32; 3],
    /// Where sample (0, 0, 0) is taken, as given.
    origin: [f64; 3],
    scale: f64,
    format: NoiseFormat,
}

/// Runs `ashlar noise`.
pub fn run(args: &NoiseArgs) -> Result<()> {
    let plan = plan(args)?;
    let plot = plan.noise.dims == 1 && plan.format == NoiseFormat::Png;
    let streamed = !args.gpu && !plot && plan.format != NoiseFormat::Exr;
    // Streamed on the CPU: bands of rows go straight into the file, a fixed few MB at a time.
    // Else the f32 samples, the format's pixels and its encoded bytes (EXR: grey as RGB f32,
    // the image crate's only EXR layout; measured 27 bytes a sample).
    let per_sample = match (streamed, plan.format) {
        (true, _) => 0,
        (_, NoiseFormat::F32) => 8,
        (_, NoiseFormat::Png) => 6,
        (_, NoiseFormat::Png16) => 8,
        (_, NoiseFormat::Exr) => 28,
    };
    let samples: u64 = plan.size.iter().map(|&n| n as u64).product();
    args.memory.budget()?.check(format!("--size {}", args.size), &[(samples, "samples"), (per_sample, "bytes")])?;
    let start = Instant::now();
    let [w, h, d] = plan.size;
    let on = if args.gpu { "the GPU" } else { "the CPU" };
    if streamed {
        let mut outputs = crate::asset::Outputs::new();
        stream(&plan, &mut outputs, &args.output)?;
        outputs.commit()?;
        eprintln!("wrote {} ({w}x{h}x{d} {:?}, {:.1} ms on {on}, streamed)", args.output.display(), plan.format, start.elapsed().as_secs_f64() * 1e3);
        return Ok(());
    }
    let (bytes, what) = if plot {
        (plot_png(&plan)?, format!("1D plot of {w} samples, {} octave(s)", plan.noise.octaves))
    } else {
        let values = if args.gpu {
            if !crate::render::noise_gpu_exact(&plan.noise) {
                eprintln!("warning: --lacunarity {} is not an integer: the GPU evaluates in plain f32, accurate near the origin only", plan.noise.lacunarity);
            }
            let ctx = crate::Context::new(&crate::ContextOptions::from_env()?)?;
            crate::render::noise_on_gpu(&ctx, &plan.noise, plan.size, plan.origin, plan.scale)?
        } else {
            crate::render::noise_on_cpu_with(&plan.noise, plan.size, plan.origin, plan.scale, &crate::terminal_progress())?
        };
        // The checks above keep every octave finite; this is the last word, so no NaN is
        // ever written as if it were noise.
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(Error::Usage(format!("sample {i} is {}: these parameters leave f32's range; use a smaller --lacunarity, --scale or --origin", values[i])));
        }
        (encode(&values, plan.size, plan.format, &args.output)?, format!("{w}x{h}x{d} {:?}", plan.format))
    };
    let mut outputs = crate::asset::Outputs::new();
    outputs.stage(&args.output, &bytes)?;
    outputs.commit()?;
    eprintln!("wrote {} ({what}, {:.1} ms on {on})", args.output.display(), start.elapsed().as_secs_f64() * 1e3);
    Ok(())
}

/// Checks every argument, naming the one at fault.
fn plan(args: &NoiseArgs) -> Result<Plan> {
    let bad = |m: String| Error::Usage(m);
    if !(1..=3).contains(&args.dims) {
        return Err(bad(format!("--dims must be 1, 2 or 3, got {}", args.dims)));
    }
    let noise = Noise {
        dims: args.dims,
        period: args.period,
        octaves: args.octaves,
        interp: args.interp,
        seed: args.seed,
        lacunarity: args.lacunarity,
        gain: args.gain,
    };
    noise.check().map_err(bad)?;
    // Finite ratios can still overflow over 32 octaves, and an infinite frequency or
    // amplitude would fill the output with NaN.
    let last = noise.octaves as i32 - 1;
    if !noise.lacunarity.powi(last).is_finite() {
        return Err(bad(format!("`lacunarity` {:e} overflows over {} octaves; use a smaller one or fewer octaves", noise.lacunarity, noise.octaves)));
    }
    if !noise.gain.powi(last).is_finite() {
        return Err(bad(format!("`gain` {:e} overflows over {} octaves; use a smaller one or fewer octaves", noise.gain, noise.octaves)));
    }
    let size = parse_size(&args.size, args.dims)?;
    let origin = parse_origin(&args.origin)?;
    let scale = args.scale.unwrap_or(noise.period as f64 / size[0] as f64);
    let widest = *size.iter().max().unwrap_or(&1) as f64;
    if !(scale.is_finite() && (scale * widest).is_finite()) {
        return Err(bad(format!("--scale must be a finite number (and --scale × the widest axis finite), got {scale:e}")));
    }
    let reach = origin.iter().map(|o| o.abs()).fold(0.0, f64::max) + (scale * widest).abs();
    noise.check_reach(reach).map_err(bad)?;
    let format = match args.format {
        Some(f) => f,
        None => format_of(&args.output)?,
    };
    if args.dims == 1 && format == NoiseFormat::Png && args.gpu {
        return Err(bad("--gpu: the 1D plot's octave terms are drawn on the CPU; use --format png16, exr or f32 for GPU values".into()));
    }
    if args.dims == 1 && format == NoiseFormat::Png && size[0] > MAX_PLOT_SAMPLES {
        return Err(bad(format!(
            "--size {}: the 1D plot draws at most {MAX_PLOT_SAMPLES} samples; use --format png16, exr or f32 for more",
            size[0]
        )));
    }
    Ok(Plan { noise, size, origin, scale, format })
}

/// W, WxH or WxHxD with exactly `dims` axes, each at least 1, within the sample caps.
fn parse_size(s: &str, dims: u32) -> Result<[u32; 3]> {
    let shape = ["W", "WxH", "WxHxD"][dims as usize - 1];
    let parts: Vec<&str> = s.split(['x', 'X']).collect();
    if parts.len() != dims as usize {
        return Err(Error::Usage(format!("--size `{s}` has {} axis/axes but --dims is {dims}: give {shape}", parts.len())));
    }
    let mut size = [1u32; 3];
    for (a, p) in parts.iter().enumerate() {
        size[a] = match p.trim().parse::<u32>() {
            Ok(n) if n >= 1 => n,
            _ => return Err(Error::Usage(format!("--size `{s}`: each axis must be a whole number of at least 1 (give {shape})"))),
        };
    }
    let samples: u64 = size.iter().map(|&n| n as u64).product();
    if samples > MAX_VOXELS {
        return Err(Error::Usage(format!("--size `{s}` is {samples} samples, more than 4096^3 = {MAX_VOXELS}")));
    }
    if samples > MAX_SAMPLES {
        return Err(Error::Usage(format!(
            "--size `{s}` is {samples} samples, more than the cap of {MAX_SAMPLES} (512^3, 512 MiB as f32)"
        )));
    }
    Ok(size)
}

/// X[,Y[,Z]]: finite numbers; missing trailing components are 0.
fn parse_origin(s: &str) -> Result<[f64; 3]> {
    let bad = || Error::Usage(format!("--origin `{s}`: expected X,Y,Z as up to three finite numbers"));
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() > 3 {
        return Err(bad());
    }
    let mut origin = [0.0; 3];
    for (a, p) in parts.iter().enumerate() {
        origin[a] = p.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(bad)?;
    }
    Ok(origin)
}

/// The format OUT's extension names, for when --format is not given.
fn format_of(out: &Path) -> Result<NoiseFormat> {
    let ext = out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => Ok(NoiseFormat::Png),
        Some("exr") => Ok(NoiseFormat::Exr),
        Some("f32" | "raw" | "bin") => Ok(NoiseFormat::F32),
        _ => Err(Error::Usage(format!(
            "{}: cannot tell the format from the extension; give --format png|png16|exr|f32",
            out.display()
        ))),
    }
}

/// Where the plot's sample 0 is taken, as noise_on_cpu takes it. With an integral lacunarity the fractal sum is periodic
/// with the period, so the origin is reduced modulo it in f64 before the index × scale is
/// added: 1e9 + 0.37 keeps its fraction, which adding first would round away. With a
/// fractional lacunarity the sum is not periodic and reducing would change the answer, so
/// the origin is used as given (f64 still holds the fraction of 1e9 to about 1e-7).
fn base_of(noise: &Noise, origin: [f64; 3]) -> [f64; 3] {
    let n = noise.period as f64;
    if noise.lacunarity.fract() == 0.0 {
        origin.map(|o| o.rem_euclid(n))
    } else {
        origin
    }
}

/// Samples a band of rows holds while streaming: 16 MB of f32.
const BAND_SAMPLES: u64 = 1 << 22;

/// Computes the grid on the CPU a band of rows at a time and writes each band as it is made
/// (PNG through a row stream, f32 raw), so memory stays a band whatever the size. A value that
/// is not finite stops the write, and nothing is left.
fn stream(plan: &Plan, outputs: &mut crate::asset::Outputs, out: &Path) -> Result<()> {
    let [w, h, d] = plan.size;
    let rows = h as u64 * d as u64;
    let mut failed: Option<Error> = None;
    let staged = outputs.stage_with(out, |file| {
        let each = |values: &[f32]| -> Vec<u8> {
            match plan.format {
                NoiseFormat::Png => values.iter().map(|&v| (v.clamp(0.0, 1.0) * 255.0).round() as u8).collect(),
                NoiseFormat::Png16 => values.iter().flat_map(|&v| (((v.clamp(0.0, 1.0) * 65535.0).round()) as u16).to_be_bytes()).collect(),
                _ => values.iter().flat_map(|v| v.to_le_bytes()).collect(),
            }
        };
        if plan.format == NoiseFormat::F32 {
            return bands(plan, &mut failed, |values| file.write_all(&each(values)));
        }
        let mut enc = png::Encoder::new(file, w, rows as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(if plan.format == NoiseFormat::Png16 { png::BitDepth::Sixteen } else { png::BitDepth::Eight });
        let mut writer = enc.write_header().map_err(std::io::Error::other)?;
        let mut stream = writer.stream_writer().map_err(std::io::Error::other)?;
        bands(plan, &mut failed, |values| stream.write_all(&each(values)))?;
        stream.finish().map_err(std::io::Error::other)
    });
    match (failed, staged) {
        (Some(e), _) => Err(e),
        (None, r) => Ok(r?),
    }
}

/// Hands `write` the grid a band of rows at a time, in order. A value that is not finite (or
/// a refused grid) is left in `failed` and stops the write.
fn bands(plan: &Plan, failed: &mut Option<Error>, mut write: impl FnMut(&[f32]) -> std::io::Result<()>) -> std::io::Result<()> {
    let w = plan.size[0] as u64;
    let rows = plan.size[1] as u64 * plan.size[2] as u64;
    let band = (BAND_SAMPLES / w).clamp(1, rows);
    let progress = crate::terminal_progress();
    let done = |r: u64| progress.report("noise rows", r, rows);
    let mut values = vec![0f32; (band * w) as usize];
    let mut first = 0u64;
    while first < rows {
        let n = band.min(rows - first);
        let values = &mut values[..(n * w) as usize];
        if let Err(e) = crate::render::noise_rows_on_cpu(&plan.noise, plan.size, plan.origin, plan.scale, first, values, &done) {
            *failed = Some(e);
            return Err(std::io::Error::other("stopped"));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            let at = first * w + i as u64;
            *failed = Some(Error::Usage(format!("sample {at} is {}: these parameters leave f32's range; use a smaller --lacunarity, --scale or --origin", values[i])));
            return Err(std::io::Error::other("stopped"));
        }
        write(values)?;
        first += n;
    }
    Ok(())
}

/// The samples as `format`'s bytes. Images are W×(H·D): slice k's row j is image row k·H + j,
/// which is the f32 order, so the buffer needs no reordering.
fn encode(values: &[f32], size: [u32; 3], format: NoiseFormat, out: &Path) -> Result<Vec<u8>> {
    let (w, h) = (size[0], size[1] * size[2]);
    let io = |e: image::ImageError| Error::Io { path: out.to_path_buf(), source: std::io::Error::other(e) };
    let mismatch = || Error::Usage("internal: noise buffer does not match its size".into());
    let mut bytes = std::io::Cursor::new(Vec::new());
    match format {
        NoiseFormat::F32 => return Ok(values.iter().flat_map(|v| v.to_le_bytes()).collect()),
        NoiseFormat::Png => {
            let px = values.iter().map(|&v| (v.clamp(0.0, 1.0) * 255.0).round() as u8).collect();
            let img = image::GrayImage::from_raw(w, h, px).ok_or_else(mismatch)?;
            img.write_to(&mut bytes, image::ImageFormat::Png).map_err(io)?;
        }
        NoiseFormat::Png16 => {
            let px = values.iter().map(|&v| (v.clamp(0.0, 1.0) * 65535.0).round() as u16).collect();
            let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(w, h, px).ok_or_else(mismatch)?;
            img.write_to(&mut bytes, image::ImageFormat::Png).map_err(io)?;
        }
        NoiseFormat::Exr => {
            // The image crate writes EXR as RGB or RGBA only, so grey goes in all three.
            let px = values.iter().flat_map(|&v| [v; 3]).collect();
            let img = image::Rgb32FImage::from_raw(w, h, px).ok_or_else(mismatch)?;
            img.write_to(&mut bytes, image::ImageFormat::OpenExr).map_err(io)?;
        }
    }
    Ok(bytes.into_inner())
}

/// The seed's 1D figure: each octave's term gainᵏ · g(λᵏ t + offₖ), unnormalised, and their
/// normalised sum N(t), at W samples along t.
fn plot_png(plan: &Plan) -> Result<Vec<u8>> {
    use plotters::prelude::*;
    crate::chart::plot::load_font()?;
    let noise = &plan.noise;
    let base = base_of(noise, plan.origin)[0];
    let ts: Vec<f64> = (0..plan.size[0]).map(|i| base + i as f64 * plan.scale).collect();
    let (mut amplitude, mut frequency) = (1.0f64, 1.0f64);
    let mut terms: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for k in 0..noise.octaves {
        let off = noise.offset(k)[0];
        // The same products as Noise::fractal, so the terms sum (÷ Σ gainᵏ) to the curve below.
        let curve = ts.iter().map(|&t| (t, amplitude * noise.g([t * frequency + off, 0.0, 0.0]))).collect();
        terms.push((format!("k={k}: {amplitude:.4}·g({frequency}·t + {off:.3})"), curve));
        amplitude *= noise.gain;
        frequency *= noise.lacunarity;
    }
    let sum: Vec<(f64, f64)> = ts.iter().map(|&t| (t, noise.fractal([t, 0.0, 0.0]))).collect();
    let (t0, t1) = (ts[0].min(ts[ts.len() - 1]), ts[0].max(ts[ts.len() - 1]));
    let (t0, t1) = if t1 > t0 { (t0, t1) } else { (t0 - 0.5, t0 + 0.5) };
    let top = terms.iter().flat_map(|(_, c)| c.iter().map(|p| p.1)).fold(1.0f64, f64::max) * 1.05;

    let mut rgb = vec![0u8; (PLOT_SIZE.0 * PLOT_SIZE.1 * 3) as usize];
    let drawn = (|| -> std::result::Result<(), String> {
        let root = BitMapBackend::with_buffer(&mut rgb, PLOT_SIZE).into_drawing_area();
        let e = |x: DrawingAreaErrorKind<_>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (plot, legend) = root.split_horizontally(PLOT_SIZE.0 - 260);
        let title = format!(
            "period {}, {} octave(s), {:?}, seed {}, lacunarity {}, gain {}",
            noise.period, noise.octaves, noise.interp, noise.seed, noise.lacunarity, noise.gain
        );
        let mut chart = ChartBuilder::on(&plot)
            .caption(title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(48)
            .build_cartesian_2d(t0..t1, 0.0..top)
            .map_err(e)?;
        chart.configure_mesh().x_desc("t (lattice units)").label_style(("sans-serif", 13)).draw().map_err(e)?;
        for (k, (_, curve)) in terms.iter().enumerate() {
            chart.draw_series(LineSeries::new(curve.iter().copied(), Palette99::pick(k).stroke_width(1))).map_err(e)?;
        }
        chart.draw_series(LineSeries::new(sum.iter().copied(), BLACK.stroke_width(3))).map_err(e)?;
        // The legend has its own strip so it never covers the curves.
        let font = ("sans-serif", 12).into_font();
        let mut y = 24;
        // Each line: a swatch (or none for a heading) and its text.
        let mut entry = |label: &str, line: Option<(RGBAColor, u32)>| -> std::result::Result<(), String> {
            if let Some((colour, width)) = line {
                legend.draw(&PathElement::new(vec![(4, y), (28, y)], colour.stroke_width(width))).map_err(e)?;
            }
            legend.draw(&Text::new(label.to_string(), (if line.is_some() { 34 } else { 4 }, y - 7), font.clone())).map_err(e)?;
            y += 15;
            Ok(())
        };
        entry("N(t) = sum / sum of gain^k (normalised)", Some((BLACK.to_rgba(), 3)))?;
        entry("terms gain^k g(lac^k t + off_k), unnormalised:", None)?;
        const SHOWN: usize = 27;
        for (k, (label, _)) in terms.iter().enumerate().take(SHOWN) {
            entry(label, Some((Palette99::pick(k).to_rgba(), 1)))?;
        }
        if terms.len() > SHOWN {
            entry(&format!("... and {} more", terms.len() - SHOWN), None)?;
        }
        root.present().map_err(e)
    })();
    drawn.map_err(|m| Error::Usage(format!("drawing the 1D noise plot: {m}")))?;
    let img = image::RgbImage::from_raw(PLOT_SIZE.0, PLOT_SIZE.1, rgb).ok_or_else(|| Error::Usage("plot buffer size".into()))?;
    crate::diff::png_bytes(&img).map_err(|source| Error::Io { path: PathBuf::from("<noise plot>"), source })
}
