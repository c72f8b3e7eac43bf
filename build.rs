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
//! - permutations are `#define` sets (see [`variants`]);
//! - stages naga cannot read are listed in [`GLSLANG_ONLY`] with the reason. Their reflection is
//!   read from glslang's SPIR-V instead (`shaders/reflect_spirv.rs`, with `rspirv`), in the same
//!   form; that reader is also run on every other shader and checked against naga's.

#[path = "shaders/reflect_spirv.rs"]
mod reflect_spirv;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Shader permutations: (file, variant name, defines). A file not listed here gets one variant,
/// `default`, with no defines.
type Variant = (&'static str, String, Vec<(&'static str, String)>);

/// The vertex shader's streams: `plain` positions and normals; `uv` adds texture coordinates;
/// `uv_seed` / `uv_mikk` the tangent frames; `uv_base` passes the undisplaced position on for
/// derivative bumps; `uv_disp` displaces along a welded direction by a height texture.
const MESH_VERT: &[(&str, &str, &str, &str)] = &[
    ("plain", "0", "0", "0"),
    ("uv", "1", "0", "0"),
    ("uv_seed", "1", "1", "0"),
    ("uv_mikk", "1", "2", "0"),
    ("uv_base", "1", "0", "1"),
    ("uv_disp", "1", "0", "2"),
];

/// Solid-texture permutations of mesh.frag (with `units0`, no normal perturbation, opaque):
/// procedural, and stored in a 3D image; mesh.vert's `solid` variant feeds both.
const MESH_FRAG_SOLID: &[(&str, &str)] = &[("_solid", "1"), ("_solid3d", "2")];

/// The fragment shader's normal perturbations: (suffix, NORMAL_MAP): none, the seed's frame,
/// MikkTSpace's, derivative bumps, parallax occlusion, and the height field's normal over a
/// displaced surface.
const MESH_FRAG_NORMALS: &[(&str, &str)] = &[("", "0"), ("_nseed", "1"), ("_nmikk", "2"), ("_bump", "3"), ("_pom", "4"), ("_disp", "5")];

/// Every permutation: mesh.frag is the product of unit count (0..=8), environment lookup,
/// normal perturbation and alpha test, named `units{N}[_env][_nseed|_nmikk|_bump|_pom|_disp][_cutout]`,
/// plus the solid-texture variants `units0[_env]_solid[3d]`.
fn variants() -> Vec<Variant> {
    let mut v: Vec<Variant> = MESH_VERT
        .iter()
        .map(|&(name, uv, tangents, displace)| {
            ("mesh.vert", name.to_string(), vec![("HAS_UV", uv.to_string()), ("TANGENTS", tangents.to_string()), ("DISPLACE", displace.to_string())])
        })
        .collect();
    v.push(("mesh.vert", "solid".into(), vec![("HAS_UV", "0".into()), ("TANGENTS", "0".into()), ("DISPLACE", "0".into()), ("SOLID", "1".into())]));
    for (suffix, solid) in MESH_FRAG_SOLID {
        for env in [false, true] {
            let name = format!("units0{}{suffix}", if env { "_env" } else { "" });
            let defines = vec![("UNITS", "0".into()), ("ENV", (env as u32).to_string()), ("NORMAL_MAP", "0".into()), ("ALPHA_TEST", "0".into()), ("SOLID", solid.to_string())];
            v.push(("mesh.frag", name, defines));
        }
    }
    // Terrains: field normals only, a ramp, or layers; with or without a detail texture; with
    // or without the environment. Named `units0[_env]_terrain_{plain,ramp,layers}[_detail]`.
    for (kind, terrain) in [("plain", "1"), ("ramp", "2"), ("layers", "3")] {
        for env in [false, true] {
            for detail in [false, true] {
                let name = format!("units0{}_terrain_{kind}{}", if env { "_env" } else { "" }, if detail { "_detail" } else { "" });
                let defines = vec![
                    ("UNITS", "0".into()),
                    ("ENV", (env as u32).to_string()),
                    ("NORMAL_MAP", "0".into()),
                    ("ALPHA_TEST", "0".into()),
                    ("TERRAIN", terrain.into()),
                    ("DETAIL", (detail as u32).to_string()),
                ];
                v.push(("mesh.frag", name, defines));
            }
        }
    }
    // Adaptive tessellation's last stage: displacement maps, and terrains (which also pass the
    // object-space position on to mesh.frag's terrain variants).
    for (name, terrain) in [("default", "0"), ("terrain", "1")] {
        v.push(("tessellate.tese", name.into(), vec![("TERRAIN", terrain.into())]));
    }
    for (name, rgba8) in [("r8", "0"), ("rgba8", "1")] {
        v.push(("solid_bake.comp", name.into(), vec![("FORMAT_RGBA8", rgba8.into())]));
    }
    for (normal_suffix, normal) in MESH_FRAG_NORMALS {
        for env in [false, true] {
            for cutout in [false, true] {
                for units in 0..=8 {
                    let name = format!(
                        "units{units}{}{normal_suffix}{}",
                        if env { "_env" } else { "" },
                        if cutout { "_cutout" } else { "" }
                    );
                    let defines = vec![
                        ("UNITS", units.to_string()),
                        ("ENV", (env as u32).to_string()),
                        ("NORMAL_MAP", normal.to_string()),
                        ("ALPHA_TEST", (cutout as u32).to_string()),
                    ];
                    v.push(("mesh.frag", name, defines));
                }
            }
        }
    }
    v
}

/// Files compiled by glslang alone, with the reason. Naga's GLSL front end reads vertex, fragment
/// and compute shaders only; a tessellation or geometry shader missing from this list fails the
/// build, so the gap is always written down.
const GLSLANG_ONLY: &[(&str, &str)] = &[
    ("tessellate.tesc", "tessellation control: naga's GLSL front end reads vertex, fragment and compute only"),
    ("tessellate.tese", "tessellation evaluation: naga's GLSL front end reads vertex, fragment and compute only"),
];

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let shader_dir = root.join("shaders");
    println!("cargo:rerun-if-changed=shaders");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=shaders/reflect_spirv.rs");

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
            match compile(&root, path, &file, &variant, &defines) {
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

fn variants_of(file: &str) -> Vec<(String, Vec<(String, String)>)> {
    let listed: Vec<_> = variants()
        .into_iter()
        .filter(|(f, _, _)| *f == file)
        .map(|(_, name, defs)| (name, defs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()))
        .collect();
    if listed.is_empty() {
        vec![("default".to_string(), Vec::new())]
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
    // glslang's words are reflected for every shader: the only reflection of a glslang-only
    // stage, and elsewhere a check of this reader (and of the two compilers) against naga's.
    let from_spirv = reflect_spirv::reflect(&glslang_words)
        .map_err(|e| format!("{}: reflecting glslang's SPIR-V: {e}", src.locate(root, 1)))?;
    let Some((naga_words, reflection)) = naga else {
        let reason = glslang_only.map(|(_, why)| *why);
        return Ok(entry(file, variant, stage, &glslang_words, None, reason, from_spirv.literal()));
    };
    let disagree = from_spirv.disagreements(&reflection);
    if !disagree.is_empty() {
        return Err(format!(
            "shaders/{file} ({variant}): glslang's SPIR-V and naga disagree on the interface:\n  {}",
            disagree.join("\n  ")
        ));
    }
    Ok(entry(file, variant, stage, &glslang_words, Some(&naga_words), None, reflection.literal()))
}

fn entry(
    file: &str,
    variant: &str,
    stage: Stage,
    glslang: &[u32],
    naga: Option<&[u32]>,
    glslang_only: Option<&str>,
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
         glslang: {},\n    naga: {},\n    glslang_only: {glslang_only:?},\n    reflection: {reflection},\n}},\n",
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
) -> Result<(Vec<u32>, reflect_spirv::Interface), String> {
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

/// Naga's reflection: descriptor bindings, the push-constant block and vertex inputs.
fn reflect(module: &naga::Module, stage: naga::ShaderStage) -> reflect_spirv::Interface {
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
        bindings.insert((rb.group, rb.binding), (name, kind));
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
                inputs.push((*location, arg.name.clone().unwrap_or_default(), format));
            }
        }
    }
    inputs.sort();
    reflect_spirv::Interface { bindings, push_constant_size: push_constant, vertex_inputs: inputs }
}
