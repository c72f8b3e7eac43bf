//! Shader build step.
//!
//! Every shader in `shaders/` is compiled to SPIR-V twice, by naga (GLSL front end, SPIR-V back
//! end) and by glslang (built from source by the `glslang` crate), and both sets are embedded in
//! the library. Naga's reflection of each module (descriptor bindings, push-constant block, vertex
//! inputs) is embedded next to the words; the runtime builds its descriptor-set and pipeline
//! layouts from it, so the two sides cannot disagree.
//!
//! Naga's GLSL front end has no `#include`, no combined samplers, no specialization constants and
//! no tessellation or geometry stages. Hence:
//! - `#include "x.glsl"` is expanded here, with a line map so that errors name the right file;
//! - permutations are `#define` sets (see [`VARIANTS`]);
//! - stages naga cannot read are listed in [`GLSLANG_ONLY`] with the reason.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Shader permutations: (file, variant name, defines). A file not listed here gets one variant,
/// `default`, with no defines.
type Variant = (&'static str, &'static str, &'static [(&'static str, &'static str)]);
const VARIANTS: &[Variant] = &[
    ("mesh.vert", "plain", &[("HAS_UV", "0"), ("TANGENTS", "0")]),
    ("mesh.vert", "uv", &[("HAS_UV", "1"), ("TANGENTS", "0")]),
    ("mesh.vert", "uv_seed", &[("HAS_UV", "1"), ("TANGENTS", "1")]),
    ("mesh.vert", "uv_mikk", &[("HAS_UV", "1"), ("TANGENTS", "2")]),
    ("mesh.frag", "units0", &[("UNITS", "0"), ("ENV", "0"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units1", &[("UNITS", "1"), ("ENV", "0"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units2", &[("UNITS", "2"), ("ENV", "0"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units3", &[("UNITS", "3"), ("ENV", "0"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units4", &[("UNITS", "4"), ("ENV", "0"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units5", &[("UNITS", "5"), ("ENV", "0"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units6", &[("UNITS", "6"), ("ENV", "0"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units7", &[("UNITS", "7"), ("ENV", "0"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units8", &[("UNITS", "8"), ("ENV", "0"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units0_env", &[("UNITS", "0"), ("ENV", "1"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units1_env", &[("UNITS", "1"), ("ENV", "1"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units2_env", &[("UNITS", "2"), ("ENV", "1"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units3_env", &[("UNITS", "3"), ("ENV", "1"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units4_env", &[("UNITS", "4"), ("ENV", "1"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units5_env", &[("UNITS", "5"), ("ENV", "1"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units6_env", &[("UNITS", "6"), ("ENV", "1"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units7_env", &[("UNITS", "7"), ("ENV", "1"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units8_env", &[("UNITS", "8"), ("ENV", "1"), ("NORMAL_MAP", "0")]),
    ("mesh.frag", "units0_nseed", &[("UNITS", "0"), ("ENV", "0"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units1_nseed", &[("UNITS", "1"), ("ENV", "0"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units2_nseed", &[("UNITS", "2"), ("ENV", "0"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units3_nseed", &[("UNITS", "3"), ("ENV", "0"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units4_nseed", &[("UNITS", "4"), ("ENV", "0"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units5_nseed", &[("UNITS", "5"), ("ENV", "0"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units6_nseed", &[("UNITS", "6"), ("ENV", "0"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units7_nseed", &[("UNITS", "7"), ("ENV", "0"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units8_nseed", &[("UNITS", "8"), ("ENV", "0"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units0_env_nseed", &[("UNITS", "0"), ("ENV", "1"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units1_env_nseed", &[("UNITS", "1"), ("ENV", "1"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units2_env_nseed", &[("UNITS", "2"), ("ENV", "1"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units3_env_nseed", &[("UNITS", "3"), ("ENV", "1"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units4_env_nseed", &[("UNITS", "4"), ("ENV", "1"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units5_env_nseed", &[("UNITS", "5"), ("ENV", "1"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units6_env_nseed", &[("UNITS", "6"), ("ENV", "1"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units7_env_nseed", &[("UNITS", "7"), ("ENV", "1"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units8_env_nseed", &[("UNITS", "8"), ("ENV", "1"), ("NORMAL_MAP", "1")]),
    ("mesh.frag", "units0_nmikk", &[("UNITS", "0"), ("ENV", "0"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units1_nmikk", &[("UNITS", "1"), ("ENV", "0"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units2_nmikk", &[("UNITS", "2"), ("ENV", "0"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units3_nmikk", &[("UNITS", "3"), ("ENV", "0"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units4_nmikk", &[("UNITS", "4"), ("ENV", "0"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units5_nmikk", &[("UNITS", "5"), ("ENV", "0"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units6_nmikk", &[("UNITS", "6"), ("ENV", "0"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units7_nmikk", &[("UNITS", "7"), ("ENV", "0"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units8_nmikk", &[("UNITS", "8"), ("ENV", "0"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units0_env_nmikk", &[("UNITS", "0"), ("ENV", "1"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units1_env_nmikk", &[("UNITS", "1"), ("ENV", "1"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units2_env_nmikk", &[("UNITS", "2"), ("ENV", "1"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units3_env_nmikk", &[("UNITS", "3"), ("ENV", "1"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units4_env_nmikk", &[("UNITS", "4"), ("ENV", "1"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units5_env_nmikk", &[("UNITS", "5"), ("ENV", "1"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units6_env_nmikk", &[("UNITS", "6"), ("ENV", "1"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units7_env_nmikk", &[("UNITS", "7"), ("ENV", "1"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units8_env_nmikk", &[("UNITS", "8"), ("ENV", "1"), ("NORMAL_MAP", "2")]),
    ("mesh.frag", "units0_bump", &[("UNITS", "0"), ("ENV", "0"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units1_bump", &[("UNITS", "1"), ("ENV", "0"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units2_bump", &[("UNITS", "2"), ("ENV", "0"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units3_bump", &[("UNITS", "3"), ("ENV", "0"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units4_bump", &[("UNITS", "4"), ("ENV", "0"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units5_bump", &[("UNITS", "5"), ("ENV", "0"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units6_bump", &[("UNITS", "6"), ("ENV", "0"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units7_bump", &[("UNITS", "7"), ("ENV", "0"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units8_bump", &[("UNITS", "8"), ("ENV", "0"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units0_env_bump", &[("UNITS", "0"), ("ENV", "1"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units1_env_bump", &[("UNITS", "1"), ("ENV", "1"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units2_env_bump", &[("UNITS", "2"), ("ENV", "1"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units3_env_bump", &[("UNITS", "3"), ("ENV", "1"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units4_env_bump", &[("UNITS", "4"), ("ENV", "1"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units5_env_bump", &[("UNITS", "5"), ("ENV", "1"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units6_env_bump", &[("UNITS", "6"), ("ENV", "1"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units7_env_bump", &[("UNITS", "7"), ("ENV", "1"), ("NORMAL_MAP", "3")]),
    ("mesh.frag", "units8_env_bump", &[("UNITS", "8"), ("ENV", "1"), ("NORMAL_MAP", "3")]),
];

/// Files compiled by glslang alone, with the reason. Naga's GLSL front end reads vertex, fragment
/// and compute shaders only; a tessellation or geometry shader missing from this list fails the
/// build, so the gap is always written down.
const GLSLANG_ONLY: &[(&str, &str)] = &[];

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let shader_dir = root.join("shaders");
    println!("cargo:rerun-if-changed=shaders");
    println!("cargo:rerun-if-changed=build.rs");

    let mut files: Vec<PathBuf> = std::fs::read_dir(&shader_dir)
        .expect("read shaders/")
        .map(|e| e.expect("read shaders/ entry").path())
        .filter(|p| stage_of(p).is_some())
        .collect();
    files.sort();

    let mut generated = String::from("// Generated by build.rs from shaders/. Do not edit.\n");
    generated.push_str("pub static SHADERS: &[EmbeddedShader] = &[\n");
    let mut failures = Vec::new();
    for path in &files {
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        println!("cargo:rerun-if-changed={}", path.display());
        for (variant, defines) in variants_of(&file) {
            match compile(&root, path, &file, variant, &defines) {
                Ok(entry) => generated.push_str(&entry),
                Err(e) => failures.push(e),
            }
        }
    }
    generated.push_str("];\n");
    if !failures.is_empty() {
        for f in &failures {
            // `cargo:warning` shows each message even though the build then fails.
            for line in f.lines() {
                println!("cargo:warning={line}");
            }
        }
        eprintln!("{}", failures.join("\n"));
        panic!("{} shader(s) failed to compile; see the messages above", failures.len());
    }
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("shaders.rs");
    std::fs::write(out, generated).expect("write shaders.rs");
}

#[derive(Clone, Copy, PartialEq)]
enum Stage {
    Vertex,
    Fragment,
    Compute,
    TessControl,
    TessEval,
    Geometry,
}

fn stage_of(path: &Path) -> Option<Stage> {
    Some(match path.extension()?.to_str()? {
        "vert" => Stage::Vertex,
        "frag" => Stage::Fragment,
        "comp" => Stage::Compute,
        "tesc" => Stage::TessControl,
        "tese" => Stage::TessEval,
        "geom" => Stage::Geometry,
        _ => return None,
    })
}

fn variants_of(file: &str) -> Vec<(&'static str, Vec<(String, String)>)> {
    let listed: Vec<_> = VARIANTS
        .iter()
        .filter(|(f, _, _)| *f == file)
        .map(|(_, name, defs)| {
            (*name, defs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect())
        })
        .collect();
    if listed.is_empty() {
        vec![("default", Vec::new())]
    } else {
        listed
    }
}

/// Source with `#include`s expanded; `lines[i]` is the (file, 1-based line) of output line i+1.
struct Expanded {
    text: String,
    lines: Vec<(PathBuf, u32)>,
}

impl Expanded {
    /// Maps a 1-based line of the expanded text back to `file:line`.
    fn locate(&self, root: &Path, line: u32) -> String {
        match self.lines.get(line.saturating_sub(1) as usize) {
            Some((file, l)) => format!("{}:{l}", file.strip_prefix(root).unwrap_or(file).display()),
            None => format!("<expanded>:{line}"),
        }
    }
}

fn expand(path: &Path, out: &mut Expanded, depth: u32) -> Result<(), String> {
    if depth > 16 {
        return Err(format!("{}: #include nested too deeply", path.display()));
    }
    println!("cargo:rerun-if-changed={}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    for (i, line) in text.lines().enumerate() {
        let here = (path.to_path_buf(), i as u32 + 1);
        if let Some(rest) = line.trim_start().strip_prefix("#include") {
            let name = rest.trim().trim_matches('"');
            if name.is_empty() || !rest.trim().starts_with('"') {
                return Err(format!("{}:{}: expected #include \"file\"", path.display(), i + 1));
            }
            let inc = path.parent().unwrap().join(name);
            if !inc.exists() {
                return Err(format!("{}:{}: included file {name} not found", path.display(), i + 1));
            }
            expand(&inc, out, depth + 1)?;
        } else {
            out.text.push_str(line);
            out.text.push('\n');
            out.lines.push(here);
        }
    }
    Ok(())
}

fn compile(
    root: &Path,
    path: &Path,
    file: &str,
    variant: &str,
    defines: &[(String, String)],
) -> Result<String, String> {
    let stage = stage_of(path).unwrap();
    let mut src = Expanded { text: String::new(), lines: Vec::new() };
    expand(path, &mut src, 0)?;

    // Run both compilers before reporting, so one build shows every compiler's complaints.
    let glslang_words = compile_glslang(root, &src, stage, defines);
    let glslang_only = GLSLANG_ONLY.iter().find(|(f, _)| *f == file);
    let naga = match (stage, glslang_only) {
        (Stage::Vertex | Stage::Fragment | Stage::Compute, None) => {
            compile_naga(root, &src, stage, defines).map(Some)
        }
        (_, Some(_)) => Ok(None),
        _ => Err(format!(
            "shaders/{file}: naga cannot compile this stage; list it in GLSLANG_ONLY with the reason"
        )),
    };
    let (glslang_words, naga) = match (glslang_words, naga) {
        (Ok(g), Ok(n)) => (g, n),
        (g, n) => return Err([g.err(), n.err()].into_iter().flatten().collect::<Vec<_>>().join("\n")),
    };
    let Some((naga_words, reflection)) = naga else {
        return Ok(entry(file, variant, stage, &glslang_words, None, "Reflection::EMPTY".into()));
    };
    Ok(entry(file, variant, stage, &glslang_words, Some(&naga_words), reflection))
}

fn entry(
    file: &str,
    variant: &str,
    stage: Stage,
    glslang: &[u32],
    naga: Option<&[u32]>,
    reflection: String,
) -> String {
    let stage = match stage {
        Stage::Vertex => "Vertex",
        Stage::Fragment => "Fragment",
        Stage::Compute => "Compute",
        Stage::TessControl => "TessControl",
        Stage::TessEval => "TessEval",
        Stage::Geometry => "Geometry",
    };
    let words = |w: &[u32]| {
        let mut s = String::from("&[");
        for (i, x) in w.iter().enumerate() {
            if i % 8 == 0 {
                s.push_str("\n        ");
            }
            write!(s, "{x:#010x}, ").unwrap();
        }
        s.push_str("\n    ]");
        s
    };
    format!(
        "EmbeddedShader {{\n    file: {file:?},\n    variant: {variant:?},\n    stage: ShaderStage::{stage},\n    \
         glslang: {},\n    naga: {},\n    reflection: {reflection},\n}},\n",
        words(glslang),
        naga.map(|w| format!("Some({})", words(w))).unwrap_or_else(|| "None".into()),
    )
}

fn compile_glslang(
    root: &Path,
    src: &Expanded,
    stage: Stage,
    defines: &[(String, String)],
) -> Result<Vec<u32>, String> {
    use glslang::*;
    let compiler = Compiler::acquire().ok_or("glslang failed to initialise")?;
    let options = CompilerOptions {
        source_language: SourceLanguage::GLSL,
        target: Target::Vulkan { version: VulkanVersion::Vulkan1_3, spirv_version: SpirvVersion::SPIRV1_3 },
        version_profile: None,
        messages: ShaderMessage::DEFAULT | ShaderMessage::SPV_RULES | ShaderMessage::VULKAN_RULES,
    };
    let stage = match stage {
        Stage::Vertex => ShaderStage::Vertex,
        Stage::Fragment => ShaderStage::Fragment,
        Stage::Compute => ShaderStage::Compute,
        Stage::TessControl => ShaderStage::TesselationControl,
        Stage::TessEval => ShaderStage::TesselationEvaluation,
        Stage::Geometry => ShaderStage::Geometry,
    };
    let source = ShaderSource::from(src.text.clone());
    let defs: Vec<(&str, Option<&str>)> =
        defines.iter().map(|(k, v)| (k.as_str(), Some(v.as_str()))).collect();
    let fail = |what: &str, log: &str| -> String {
        let mut out = String::new();
        for line in log.lines().filter(|l| l.starts_with("ERROR:") || l.starts_with("WARNING:")) {
            // glslang writes "ERROR: 0:LINE: message"; point LINE at the real file.
            let mapped = line.split_once(": ").map(|x| x.1).and_then(|rest| {
                let mut parts = rest.splitn(3, ':');
                let _string_no = parts.next()?;
                let l: u32 = parts.next()?.trim().parse().ok()?;
                Some(format!("{}: glslang: {}", src.locate(root, l), parts.next()?.trim()))
            });
            writeln!(out, "{}", mapped.unwrap_or_else(|| format!("glslang: {line}"))).unwrap();
        }
        if out.is_empty() {
            out = format!("{}: glslang {what} failed: {log}", src.locate(root, 1));
        }
        out.trim_end().to_string()
    };
    let input = ShaderInput::new(&source, stage, &options, Some(&defs[..]), None)
        .map_err(|e| format!("{}: glslang: {e}", src.locate(root, 1)))?;
    let shader = compiler.create_shader(input).map_err(|e| match e {
        error::GlslangError::ParseError(log) | error::GlslangError::PreprocessError(log) => {
            fail("parse", &log.log)
        }
        other => format!("{}: glslang: {other}", src.locate(root, 1)),
    })?;
    shader.compile().map_err(|e| match e {
        error::GlslangError::LinkError(log) => fail("link", &log.log),
        other => format!("{}: glslang: {other}", src.locate(root, 1)),
    })
}

fn compile_naga(
    root: &Path,
    src: &Expanded,
    stage: Stage,
    defines: &[(String, String)],
) -> Result<(Vec<u32>, String), String> {
    use naga::back::spv;
    let naga_stage = match stage {
        Stage::Vertex => naga::ShaderStage::Vertex,
        Stage::Fragment => naga::ShaderStage::Fragment,
        _ => naga::ShaderStage::Compute,
    };
    let mut options = naga::front::glsl::Options::from(naga_stage);
    options.defines.extend(defines.iter().cloned());
    let line_of = |span: naga::Span| span.location(&src.text).line_number;
    let module = naga::front::glsl::Frontend::default()
        .parse(&options, &src.text)
        .map_err(|errs| {
            errs.errors
                .iter()
                .map(|e| format!("{}: naga: {}", src.locate(root, line_of(e.meta)), e.kind))
                .collect::<Vec<_>>()
                .join("\n")
        })?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| {
        let line = e.spans().next().map(|(s, _)| line_of(*s)).unwrap_or(1);
        format!("{}: naga validation: {}", src.locate(root, line), error_chain(e.as_inner()))
    })?;

    // Every flag chosen on purpose: the GLSL is written for Vulkan's clip space, so no Y flip
    // (naga's default ADJUST_COORDINATE_SPACE), and DEBUG is off in every profile so debug and
    // release builds embed the same words.
    let spv_options = spv::Options {
        lang_version: (1, 3),
        flags: spv::WriterFlags::LABEL_VARYINGS | spv::WriterFlags::CLAMP_FRAG_DEPTH,
        // No binding map: every resource keeps the set and binding the GLSL declares.
        fake_missing_bindings: true,
        ..spv::Options::default()
    };
    let pipeline = spv::PipelineOptions { shader_stage: naga_stage, entry_point: "main".into() };
    let words = spv::write_vec(&module, &info, &spv_options, Some(&pipeline))
        .map_err(|e| format!("{}: naga SPIR-V output: {e}", src.locate(root, 1)))?;
    Ok((words, reflect(&module, naga_stage)))
}

fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        write!(s, ": {c}").unwrap();
        cur = c.source();
    }
    s
}

/// Emits a `Reflection` literal: descriptor bindings, the push-constant block and vertex inputs.
fn reflect(module: &naga::Module, stage: naga::ShaderStage) -> String {
    use naga::{AddressSpace, ImageClass, TypeInner};
    let mut bindings = BTreeMap::new();
    let mut push_constant = 0u32;
    for (_, var) in module.global_variables.iter() {
        let ty = &module.types[var.ty];
        let size = match ty.inner {
            TypeInner::Struct { span, .. } => span,
            _ => 0,
        };
        if var.space == AddressSpace::Immediate {
            push_constant = size;
            continue;
        }
        let Some(rb) = &var.binding else { continue };
        let name = var.name.clone().unwrap_or_default();
        let kind = match (&var.space, &ty.inner) {
            (AddressSpace::Uniform, _) => format!("BindingKind::UniformBuffer {{ size: {size} }}"),
            (AddressSpace::Storage { .. }, _) => "BindingKind::StorageBuffer".to_string(),
            (AddressSpace::Handle, TypeInner::Sampler { .. }) => "BindingKind::Sampler".into(),
            (AddressSpace::Handle, TypeInner::Image { dim, class, arrayed }) => {
                let dim = match (dim, arrayed) {
                    (naga::ImageDimension::D1, _) => "D1",
                    (naga::ImageDimension::D2, false) => "D2",
                    (naga::ImageDimension::D2, true) => "D2Array",
                    (naga::ImageDimension::D3, _) => "D3",
                    (naga::ImageDimension::Cube, _) => "Cube",
                };
                match class {
                    ImageClass::Storage { .. } => format!("BindingKind::StorageImage(ImageDim::{dim})"),
                    _ => format!("BindingKind::SampledImage(ImageDim::{dim})"),
                }
            }
            _ => continue,
        };
        bindings.insert(
            (rb.group, rb.binding),
            format!("Binding {{ set: {}, binding: {}, name: {name:?}, kind: {kind} }}", rb.group, rb.binding),
        );
    }
    let mut inputs = Vec::new();
    if stage == naga::ShaderStage::Vertex {
        if let Some(ep) = module.entry_points.iter().find(|e| e.stage == stage) {
            for arg in &ep.function.arguments {
                let Some(naga::Binding::Location { location, .. }) = &arg.binding else { continue };
                let format = match module.types[arg.ty].inner {
                    TypeInner::Scalar(s) => format!("{:?}1", s.kind),
                    TypeInner::Vector { size, scalar } => format!("{:?}{}", scalar.kind, size as u8),
                    _ => "Unknown".into(),
                };
                inputs.push(format!(
                    "VertexInput {{ location: {location}, name: {:?}, format: AttribFormat::{format} }}",
                    arg.name.clone().unwrap_or_default()
                ));
            }
        }
    }
    inputs.sort();
    format!(
        "Reflection {{ bindings: &[{}], push_constant_size: {push_constant}, vertex_inputs: &[{}] }}",
        bindings.into_values().collect::<Vec<_>>().join(", "),
        inputs.join(", ")
    )
}
