//! `ashlar noise`: the seed's fractal value noise ([`ashlar::model::noise`]) sampled on a grid
//! and written as an image or raw f32, so a person can look at it and a test can measure it;
//! with `--dims 1 --format png`, the seed's 1D plot of each octave and their sum.
//!
//! The grid comes from [`ashlar::render::noise_rows_on_cpu`] (f64 throughout: every value is
//! [`Noise::fractal`] at the stated position, rounded to f32 once at the end) or, with `--gpu`,
//! [`ashlar::render::GpuNoiseRows`], which take the same arguments and give the same layout,
//! a band of rows at a time, so any grid streams into its file.
//! Every parameter is checked here first, naming its flag, and the output is written
//! atomically, so bad input leaves no file.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use ashlar::model::noise::{Interp, Noise};
use crate::{Error, Result};

/// The most samples one run makes: 512³ = 2²⁷, 512 MiB of raw f32 output. Grids stream a band
/// at a time, so this bounds a run's time and output, not its memory.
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
    pub memory: crate::settings::MemoryArgs,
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
    let start = Instant::now();
    let [w, h, d] = plan.size;
    let mut outputs = ashlar::asset::Outputs::new();
    if plan.noise.dims == 1 && plan.format == NoiseFormat::Png {
        outputs.stage(&args.output, &plot_png(&plan)?)?;
        outputs.commit()?;
        eprintln!("wrote {} (1D plot of {w} samples, {} octave(s), {:.1} ms)", args.output.display(), plan.noise.octaves, start.elapsed().as_secs_f64() * 1e3);
        return Ok(());
    }
    // Every grid streams: a band of rows at a time from the CPU or the GPU goes straight into
    // the file. The host holds one band (and on the GPU its mapped buffer, on lavapipe host
    // memory too), whatever the size.
    let samples: u64 = plan.size.iter().map(|&n| n as u64).product();
    let band = samples.min(BAND_SAMPLES.max(w as u64));
    args.memory.budget()?.check(format!("--size {}", args.size), &[(band, "samples a band"), (8, "bytes (f32, and the GPU's buffer)")])?;
    let ctx = match args.gpu {
        true => {
            if !ashlar::render::noise_gpu_exact(&plan.noise) {
                eprintln!("warning: --lacunarity {} is not an integer: the GPU evaluates in plain f32, accurate near the origin only", plan.noise.lacunarity);
            }
            Some(ashlar::Context::new(&crate::settings::context_options()?)?)
        }
        false => None,
    };
    stream(&plan, ctx.as_ref(), &mut outputs, &args.output)?;
    outputs.commit()?;
    let on = if args.gpu { "the GPU" } else { "the CPU" };
    eprintln!("wrote {} ({w}x{h}x{d} {:?}, {:.1} ms on {on})", args.output.display(), plan.format, start.elapsed().as_secs_f64() * 1e3);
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

/// Writes the grid a band of rows at a time (PNG through a row stream, raw f32, EXR as its
/// encoder asks for pixels), so memory stays a band whatever the size. Images are W×(H·D):
/// slice k's row j is image row k·H + j, the grid's own row order. A value that is not finite
/// stops the write, and nothing is left.
fn stream(plan: &Plan, ctx: Option<&ashlar::Context>, outputs: &mut ashlar::asset::Outputs, out: &Path) -> Result<()> {
    let [w, h, d] = plan.size;
    let rows = h as u64 * d as u64;
    let mut bands = Bands::new(plan, ctx)?;
    let staged = match plan.format {
        NoiseFormat::Exr => {
            // The encoder asks pixel by pixel, rows in order: one band is computed at a time.
            let bands = std::sync::Mutex::new(&mut bands);
            let pixel = |x: usize, y: usize| {
                let mut b = bands.lock().unwrap_or_else(|e| e.into_inner());
                let v = b.value(x as u64, y as u64);
                [v, v, v, 1.0]
            };
            ashlar::asset::stage_exr(outputs, out, (w, rows as u32), ashlar::asset::ExrChannels::Rgb, pixel)
        }
        format => outputs.stage_with(out, |file| {
            let each = |values: &[f32]| -> Vec<u8> {
                match format {
                    NoiseFormat::Png => values.iter().map(|&v| (v.clamp(0.0, 1.0) * 255.0).round() as u8).collect(),
                    NoiseFormat::Png16 => values.iter().flat_map(|&v| (((v.clamp(0.0, 1.0) * 65535.0).round()) as u16).to_be_bytes()).collect(),
                    _ => values.iter().flat_map(|v| v.to_le_bytes()).collect(),
                }
            };
            if format == NoiseFormat::F32 {
                return bands.each(|values| file.write_all(&each(values)));
            }
            let mut enc = png::Encoder::new(file, w, rows as u32);
            enc.set_color(png::ColorType::Grayscale);
            enc.set_depth(if format == NoiseFormat::Png16 { png::BitDepth::Sixteen } else { png::BitDepth::Eight });
            let mut writer = enc.write_header().map_err(std::io::Error::other)?;
            let mut stream = writer.stream_writer().map_err(std::io::Error::other)?;
            bands.each(|values| stream.write_all(&each(values)))?;
            stream.finish().map_err(std::io::Error::other)
        }),
    };
    match (bands.failed.take(), staged) {
        (Some(e), _) => Err(e),
        (None, r) => Ok(r?),
    }
}

/// The grid's rows a band at a time, from the CPU ([`ashlar::render::noise_rows_on_cpu`]) or
/// the GPU ([`ashlar::render::GpuNoiseRows`]): the same values as the whole grid at once.
struct Bands<'p, 'c> {
    plan: &'p Plan,
    gpu: Option<ashlar::render::GpuNoiseRows<'c>>,
    /// Rows a band holds.
    band: u64,
    /// The band held: its first row, its rows and its values.
    first: u64,
    held: u64,
    cpu: Vec<f32>,
    /// What stopped the stream: a refused grid or a value that is not finite.
    failed: Option<Error>,
    progress: ashlar::asset::Progress,
}

impl<'p, 'c> Bands<'p, 'c> {
    fn new(plan: &'p Plan, ctx: Option<&'c ashlar::Context>) -> Result<Self> {
        let w = plan.size[0] as u64;
        let rows = plan.size[1] as u64 * plan.size[2] as u64;
        let band = (BAND_SAMPLES / w).clamp(1, rows);
        let gpu = ctx.map(|c| ashlar::render::GpuNoiseRows::new(c, &plan.noise, plan.size, plan.origin, plan.scale, band)).transpose()?;
        Ok(Self { plan, gpu, band, first: 0, held: 0, cpu: vec![0f32; (band * w) as usize], failed: None, progress: crate::settings::terminal_progress() })
    }

    /// Computes the band that starts at `first` and checks it.
    fn fetch(&mut self, first: u64) -> std::result::Result<(), Error> {
        let w = self.plan.size[0] as u64;
        let rows = self.plan.size[1] as u64 * self.plan.size[2] as u64;
        let n = self.band.min(rows - first);
        let p = self.plan;
        let values = &mut self.cpu[..(n * w) as usize];
        match &mut self.gpu {
            // Copied out of the mapped buffer (a band, small beside the compute), so both
            // paths hand out the same slice.
            Some(gpu) => {
                values.copy_from_slice(gpu.rows(first, n)?);
                self.progress.report("noise rows", first + n, rows);
            }
            None => {
                let progress = &self.progress;
                ashlar::render::noise_rows_on_cpu(&p.noise, p.size, p.origin, p.scale, first, values, &|r| progress.report("noise rows", r, rows))?;
            }
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            let at = first * w + i as u64;
            return Err(Error::Usage(format!("sample {at} is {}: these parameters leave f32's range; use a smaller --lacunarity, --scale or --origin", values[i])));
        }
        (self.first, self.held) = (first, n);
        Ok(())
    }

    /// The values of the band held.
    fn values(&self) -> &[f32] {
        &self.cpu[..(self.held * self.plan.size[0] as u64) as usize]
    }

    /// Hands `write` every band in order; a failure is left in `failed` and stops the write.
    fn each(&mut self, mut write: impl FnMut(&[f32]) -> std::io::Result<()>) -> std::io::Result<()> {
        let rows = self.plan.size[1] as u64 * self.plan.size[2] as u64;
        let mut first = 0;
        while first < rows {
            if let Err(e) = self.fetch(first) {
                self.failed = Some(e);
                return Err(std::io::Error::other("stopped"));
            }
            write(self.values())?;
            first += self.held;
        }
        Ok(())
    }

    /// Sample (x, row): from the band held, else its band is computed. After a failure, 0
    /// (the write is refused at the end).
    fn value(&mut self, x: u64, row: u64) -> f32 {
        if self.failed.is_some() {
            return 0.0;
        }
        if !(self.first..self.first + self.held).contains(&row) {
            if let Err(e) = self.fetch(row - row % self.band) {
                self.failed = Some(e);
                return 0.0;
            }
        }
        self.values()[((row - self.first) * self.plan.size[0] as u64 + x) as usize]
    }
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
    ashlar_diff::png_bytes(&img).map_err(|source| Error::Io { path: PathBuf::from("<noise plot>"), source })
}
