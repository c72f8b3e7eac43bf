//! Wavefront MTL files into CPU materials: colours, scalars and texture maps with options.
//!
//! Written by hand rather than with tobj's MTL reader, which panics on one-value colours,
//! drops texture options into the file name and does not read `norm`, `disp` or `refl`.

use std::path::{Path, PathBuf};

use super::error::AssetError;
use super::AssetRoot;

/// Which texture-map statement a [`TextureMap`] came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapKind {
    /// `map_Ka`: ambient colour.
    Ka,
    /// `map_Kd`: diffuse colour.
    Kd,
    /// `map_Ks`: specular colour.
    Ks,
    /// `map_Ke`: emissive colour.
    Ke,
    /// `map_Ns`: specular exponent.
    Ns,
    /// `map_d`: dissolve (opacity).
    D,
    /// `map_bump` or `bump`: bump (height) map.
    Bump,
    /// `norm`: normal map.
    Norm,
    /// `disp`: displacement map.
    Disp,
    /// `refl`: reflection (environment) map; see [`TextureOptions::kind`].
    Refl,
}

impl MapKind {
    fn from_key(key: &str) -> Option<Self> {
        Some(match key.to_ascii_lowercase().as_str() {
            "map_ka" => Self::Ka,
            "map_kd" => Self::Kd,
            "map_ks" => Self::Ks,
            "map_ke" => Self::Ke,
            "map_ns" => Self::Ns,
            "map_d" => Self::D,
            // map_height is what exporters write for a height (parallax) map: the bump field.
            "map_bump" | "bump" | "map_height" => Self::Bump,
            "norm" => Self::Norm,
            "disp" => Self::Disp,
            "refl" => Self::Refl,
            _ => return None,
        })
    }

    /// The statement's key as conventionally spelled, e.g. `map_Kd` (`map_bump` for both bump forms).
    pub fn key(self) -> &'static str {
        match self {
            Self::Ka => "map_Ka",
            Self::Kd => "map_Kd",
            Self::Ks => "map_Ks",
            Self::Ke => "map_Ke",
            Self::Ns => "map_Ns",
            Self::D => "map_d",
            Self::Bump => "map_bump",
            Self::Norm => "norm",
            Self::Disp => "disp",
            Self::Refl => "refl",
        }
    }
}

/// The MTL texture options (`-bm -s -o -t -clamp ...`), `None` where not given.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TextureOptions {
    /// `-bm`: bump multiplier.
    pub bm: Option<f32>,
    /// `-boost`: mip-map sharpness boost.
    pub boost: Option<f32>,
    /// `-s`: scale of the texture coordinates (u, v, w); missing components default to 1.
    pub s: Option<[f32; 3]>,
    /// `-o`: offset (u, v, w); missing components default to 0.
    pub o: Option<[f32; 3]>,
    /// `-t`: turbulence (u, v, w); missing components default to 0.
    pub t: Option<[f32; 3]>,
    /// `-clamp on|off`: clamp texture coordinates to 0..1 instead of repeating.
    pub clamp: Option<bool>,
    /// `-blendu on|off`: horizontal texture blending.
    pub blendu: Option<bool>,
    /// `-blendv on|off`: vertical texture blending.
    pub blendv: Option<bool>,
    /// `-cc on|off`: colour correction.
    pub cc: Option<bool>,
    /// `-mm base gain`.
    pub mm: Option<[f32; 2]>,
    /// `-imfchan`: the channel a scalar or bump map reads (`r`, `g`, `b`, `m`, `l`, `z`), as written.
    pub imfchan: Option<String>,
    /// `-texres`: texture resolution to create.
    pub texres: Option<u32>,
    /// `-colorspace`: colour-space name, as written.
    pub colorspace: Option<String>,
    /// `-type` of a `refl` map: `sphere` or `cube_top`, `cube_left`, ...
    pub kind: Option<String>,
}

/// One texture-map statement of a material: file, resolved path and options.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureMap {
    /// Which statement it came from.
    pub kind: MapKind,
    /// The name as written (with `\` turned into `/`).
    pub file: String,
    /// Resolved path, relative to the MTL file's folder.
    pub path: PathBuf,
    /// The options given with the file name.
    pub options: TextureOptions,
    /// 1-based line of the statement in the MTL file, for messages.
    pub line: usize,
}

/// One `newmtl` block; `None` where the file does not give a value.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MtlMaterial {
    /// The `newmtl` name, which `usemtl` refers to.
    pub name: String,
    /// `Ka`: ambient colour, RGB (a one-value colour is grey).
    pub ka: Option<[f32; 3]>,
    /// `Kd`: diffuse colour, RGB.
    pub kd: Option<[f32; 3]>,
    /// `Ks`: specular colour, RGB.
    pub ks: Option<[f32; 3]>,
    /// `Ke`: emissive colour, RGB.
    pub ke: Option<[f32; 3]>,
    /// `Ns`: specular exponent.
    pub ns: Option<f32>,
    /// `Ni`: index of refraction.
    pub ni: Option<f32>,
    /// Dissolve; from `Tr` as 1 − Tr when only that is given.
    pub d: Option<f32>,
    /// `illum`: illumination model number.
    pub illum: Option<u32>,
    /// Texture maps, at most one per [`MapKind`] (a later statement replaces an earlier one),
    /// except `refl`: at most one per `-type`, since a cube takes six.
    pub maps: Vec<TextureMap>,
}

impl MtlMaterial {
    /// The material's map of `kind`, if it has one (for `refl`, the first of its maps).
    pub fn map(&self, kind: MapKind) -> Option<&TextureMap> {
        self.maps.iter().find(|m| m.kind == kind)
    }

    /// Every map of `kind`, in file order.
    pub fn maps_of(&self, kind: MapKind) -> impl Iterator<Item = &TextureMap> {
        self.maps.iter().filter(move |m| m.kind == kind)
    }

    /// The `refl` map whose `-type` is `ty` (ASCII case ignored).
    pub fn refl(&self, ty: &str) -> Option<&TextureMap> {
        self.maps_of(MapKind::Refl).find(|m| m.options.kind.as_deref().is_some_and(|k| k.eq_ignore_ascii_case(ty)))
    }
}

/// The `refl -type` names of a cube's six maps, in layer order (+X, −X, +Y, −Y, +Z, −Z):
///
/// | `-type`       | layer | face |
/// | ------------- | ----- | ---- |
/// | `cube_right`  | 0     | +X   |
/// | `cube_left`   | 1     | −X   |
/// | `cube_top`    | 2     | +Y   |
/// | `cube_bottom` | 3     | −Y   |
/// | `cube_back`   | 4     | +Z   |
/// | `cube_front`  | 5     | −Z   |
///
/// Front is −Z because that is what a default camera, looking along −Z, sees.
pub const REFL_CUBE_TYPES: [&str; 6] = ["cube_right", "cube_left", "cube_top", "cube_bottom", "cube_back", "cube_front"];

/// Warns about `refl` maps the model will ignore: an unknown or missing `-type`, a cube with
/// some of its six maps missing, or cube maps beside a sphere map (the sphere is used).
fn check_refl(path: &Path, m: &MtlMaterial) {
    let known = |k: &str| k.eq_ignore_ascii_case("sphere") || REFL_CUBE_TYPES.iter().any(|t| k.eq_ignore_ascii_case(t));
    for r in m.maps_of(MapKind::Refl) {
        match r.options.kind.as_deref() {
            Some(k) if known(k) => {}
            k => log::warn!(
                "{}:{}: `refl` needs -type sphere or -type {}, found {}; ignored",
                path.display(),
                r.line,
                REFL_CUBE_TYPES.join("|"),
                k.map_or("none".to_string(), |k| format!("`{k}`"))
            ),
        }
    }
    let Some(first) = m.maps_of(MapKind::Refl).find(|r| r.options.kind.as_deref().is_some_and(|k| k.to_ascii_lowercase().starts_with("cube_"))) else {
        return;
    };
    let missing: Vec<&str> = REFL_CUBE_TYPES.iter().copied().filter(|t| m.refl(t).is_none()).collect();
    if m.refl("sphere").is_some() {
        log::warn!("{}:{}: material `{}` has both `refl -type sphere` and cube maps; the sphere map is used", path.display(), first.line, m.name);
    } else if !missing.is_empty() {
        log::warn!(
            "{}:{}: material `{}` lacks `refl -type {}`; a cube needs all six, so its refl maps are ignored",
            path.display(),
            first.line,
            m.name,
            missing.join("|")
        );
    }
}

struct Ctx<'a> {
    path: &'a Path,
    line: usize,
}

impl Ctx<'_> {
    fn err(&self, msg: impl Into<String>) -> AssetError {
        AssetError::new(self.path, Some(self.line), msg)
    }
    fn num(&self, key: &str, tok: &str) -> Result<f32, AssetError> {
        match tok.parse::<f32>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(self.err(format!("`{key}`: {tok} is not a finite number"))),
            Err(_) => Err(self.err(format!("`{key}`: expected a number, found `{}`", super::quote(tok.as_bytes())))),
        }
    }
    /// `Ka r g b`, or `Ka r` meaning grey (the MTL spec allows one value).
    fn color(&self, key: &str, args: &[&str]) -> Result<Option<[f32; 3]>, AssetError> {
        match args {
            ["spectral", ..] => {
                log::warn!("{}:{}: spectral `{key}` is not supported; ignored", self.path.display(), self.line);
                Ok(None)
            }
            ["xyz", rest @ ..] => self.color(key, rest),
            [r] => {
                let v = self.num(key, r)?;
                Ok(Some([v; 3]))
            }
            [r, g, b] => Ok(Some([self.num(key, r)?, self.num(key, g)?, self.num(key, b)?])),
            _ => Err(self.err(format!("`{key}`: expected 1 or 3 numbers, found {}", args.len()))),
        }
    }
    fn scalar(&self, key: &str, args: &[&str]) -> Result<f32, AssetError> {
        match args {
            [v] => self.num(key, v),
            _ => Err(self.err(format!("`{key}`: expected one number, found {}", args.len()))),
        }
    }
}

/// Parses MTL text. `path` names the file in messages; map paths resolve against `root`.
pub fn parse(path: &Path, text: &str, root: &AssetRoot) -> Result<Vec<MtlMaterial>, AssetError> {
    let base = path.parent().unwrap_or(Path::new(""));
    let mut out: Vec<MtlMaterial> = Vec::new();
    let mut tr = None;
    let mut unknown: Vec<String> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let cx = Ctx { path, line: i + 1 };
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let (key, rest) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
        let rest = rest.trim();
        let args: Vec<&str> = rest.split_whitespace().collect();
        if key == "newmtl" {
            if let (Some(m), Some(t)) = (out.last_mut(), tr.take()) {
                m.d.get_or_insert(1.0 - t);
            }
            if let Some(m) = out.last() {
                check_refl(path, m);
            }
            if rest.is_empty() {
                return Err(cx.err("`newmtl` needs a name"));
            }
            out.push(MtlMaterial { name: rest.to_string(), ..Default::default() });
            continue;
        }
        let Some(m) = out.last_mut() else {
            return Err(cx.err(format!("`{key}` before any `newmtl`")));
        };
        match key {
            "Ka" => m.ka = cx.color(key, &args)?,
            "Kd" => m.kd = cx.color(key, &args)?,
            "Ks" => m.ks = cx.color(key, &args)?,
            "Ke" => m.ke = cx.color(key, &args)?,
            "Ns" => m.ns = Some(cx.scalar(key, &args)?),
            "Ni" => m.ni = Some(cx.scalar(key, &args)?),
            "d" => {
                // `d -halo 0.5`: the halo form keeps the factor.
                let a: Vec<&str> = args.iter().copied().filter(|a| *a != "-halo").collect();
                m.d = Some(cx.scalar(key, &a)?);
            }
            "Tr" => tr = Some(cx.scalar(key, &args)?),
            "illum" => {
                let v = args.first().and_then(|a| a.parse::<u32>().ok()).filter(|_| args.len() == 1);
                m.illum = Some(v.ok_or_else(|| cx.err("`illum`: expected one integer"))?);
            }
            _ => match MapKind::from_key(key) {
                Some(kind) => {
                    let (file, options) = parse_map(&cx, key, rest)?;
                    let path = root.resolve(base, &file).map_err(|e| cx.err(format!("`{key}`: {e}")))?;
                    // One map per kind; refl keeps one per -type, for the six cube faces.
                    let ty = |o: &TextureOptions| o.kind.as_deref().map(str::to_ascii_lowercase);
                    m.maps.retain(|x| x.kind != kind || (kind == MapKind::Refl && ty(&x.options) != ty(&options)));
                    m.maps.push(TextureMap { kind, file: file.replace('\\', "/"), path, options, line: i + 1 });
                }
                None if KNOWN_UNUSED.iter().any(|k| k.eq_ignore_ascii_case(key)) => log::debug!("{}:{}: `{key}` is not used", path.display(), i + 1),
                None => {
                    if !unknown.iter().any(|k: &String| k == key) {
                        log::warn!("{}:{}: unknown MTL statement `{key}`, ignored (warned once a file)", path.display(), i + 1);
                        unknown.push(key.to_string());
                    }
                }
            },
        }
    }
    if let (Some(m), Some(t)) = (out.last_mut(), tr) {
        m.d.get_or_insert(1.0 - t);
    }
    if let Some(m) = out.last() {
        check_refl(path, m);
    }
    Ok(out)
}

/// Statements of the MTL format and its PBR extension that are read past without a warning:
/// real exporters write them, and ashlar's Blinn-Phong model has no use for them. Any other
/// statement is warned about once a file (the README's table lists every statement).
const KNOWN_UNUSED: [&str; 14] = ["Tf", "sharpness", "Pr", "Pm", "Ps", "Pc", "Pcr", "aniso", "anisor", "map_Pr", "map_Pm", "map_Ps", "map_aat", "decal"];

/// How many arguments an option takes: (at least, at most).
fn arity(opt: &str) -> Option<(usize, usize)> {
    Some(match opt {
        "-bm" | "-boost" | "-clamp" | "-blendu" | "-blendv" | "-cc" | "-imfchan" | "-texres" | "-colorspace" | "-type" => (1, 1),
        "-mm" => (1, 2),
        "-s" | "-o" | "-t" => (1, 3),
        _ => return None,
    })
}

/// Splits a map statement into its file name and options. Options may come before or after
/// the name; the name may contain spaces.
fn parse_map(cx: &Ctx, key: &str, rest: &str) -> Result<(String, TextureOptions), AssetError> {
    let toks: Vec<(usize, &str)> = rest.split_whitespace().map(|t| (t.as_ptr() as usize - rest.as_ptr() as usize, t)).collect();
    let mut o = TextureOptions::default();
    let mut name: Option<(usize, usize)> = None; // byte range of the name within `rest`
    let mut i = 0;
    while i < toks.len() {
        let (at, tok) = toks[i];
        let Some((min, max)) = arity(tok) else {
            let end = at + tok.len();
            name = Some(name.map_or((at, end), |(s, _)| (s, end)));
            i += 1;
            continue;
        };
        // Numeric options take as many following numbers as there are, up to their maximum.
        let numeric = matches!(tok, "-bm" | "-boost" | "-mm" | "-s" | "-o" | "-t");
        let mut args = Vec::new();
        while args.len() < max && i + 1 + args.len() < toks.len() {
            let a = toks[i + 1 + args.len()].1;
            if numeric && a.parse::<f32>().is_err() {
                break;
            }
            args.push(a);
        }
        if args.len() < min {
            return Err(cx.err(format!("`{key}`: option {tok} needs an argument")));
        }
        let nums = |defaults: [f32; 3]| -> Result<[f32; 3], AssetError> {
            let mut v = defaults;
            for (slot, a) in v.iter_mut().zip(&args) {
                *slot = cx.num(tok, a)?;
            }
            Ok(v)
        };
        let onoff = |a: &str| match a {
            "on" => Ok(true),
            "off" => Ok(false),
            other => Err(cx.err(format!("`{key}`: {tok} takes on or off, found `{other}`"))),
        };
        match tok {
            "-bm" => o.bm = Some(cx.num(tok, args[0])?),
            "-boost" => o.boost = Some(cx.num(tok, args[0])?),
            "-s" => o.s = Some(nums([1.0; 3])?),
            "-o" => o.o = Some(nums([0.0; 3])?),
            "-t" => o.t = Some(nums([0.0; 3])?),
            "-mm" => {
                let v = nums([0.0, 1.0, 0.0])?;
                o.mm = Some([v[0], v[1]]);
            }
            "-clamp" => o.clamp = Some(onoff(args[0])?),
            "-blendu" => o.blendu = Some(onoff(args[0])?),
            "-blendv" => o.blendv = Some(onoff(args[0])?),
            "-cc" => o.cc = Some(onoff(args[0])?),
            "-imfchan" => o.imfchan = Some(args[0].to_string()),
            "-texres" => {
                o.texres = Some(args[0].parse().map_err(|_| cx.err(format!("`{key}`: -texres takes an integer")))?)
            }
            "-colorspace" => o.colorspace = Some(args[0].to_string()),
            "-type" => o.kind = Some(args[0].to_string()),
            _ => unreachable!("arity() lists every option"),
        }
        i += 1 + args.len();
    }
    let (s, e) = name.ok_or_else(|| cx.err(format!("`{key}`: expected a file name")))?;
    Ok((rest[s..e].to_string(), o))
}

/// Loads an MTL file; `Ok(None)` when it does not exist (the caller warns and uses grey).
pub fn load(path: &Path, root: &AssetRoot) -> Result<Option<Vec<MtlMaterial>>, AssetError> {
    match root.read(path) {
        Ok(bytes) => parse(path, &String::from_utf8_lossy(&bytes), root).map(Some),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(AssetError::new(path, None, format!("cannot read MTL file: {e}"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(text: &str) -> Result<Vec<MtlMaterial>, AssetError> {
        let root = AssetRoot::confined("m");
        parse(Path::new("m/t.mtl"), text, &root)
    }

    #[test]
    fn map_height_is_the_bump_field_and_unknown_statements_do_not_fail() {
        let m = parse_str("newmtl a\nmap_height h.png\nPr 0.5\nmade_up 1 2 3\nmade_up 4\nKd 1 0 0\n").unwrap();
        assert_eq!(m[0].maps.len(), 1);
        assert_eq!((m[0].maps[0].kind, m[0].maps[0].file.as_str()), (MapKind::Bump, "h.png"));
        assert_eq!(m[0].kd, Some([1.0, 0.0, 0.0]), "statements after unknown ones still apply");
    }

    #[test]
    fn one_value_colours_and_tr() {
        let m = &parse_str("newmtl a\nKd 0.5\nTr 0.25\n").unwrap()[0];
        assert_eq!(m.kd, Some([0.5; 3]));
        assert_eq!(m.d, Some(0.75));
        let m = &parse_str("newmtl a\nd 0.5\nTr 0.25\n").unwrap()[0];
        assert_eq!(m.d, Some(0.5), "d wins over Tr");
    }

    #[test]
    fn options_before_and_after_and_spaces_in_names() {
        let m = &parse_str("newmtl a\nmap_bump -imfchan r bumpmap2.jpg -bm 1.5\nmap_Kd -s 1 2 tex with  spaces.png\nrefl -type cube_top sky.png\n").unwrap()[0];
        let bump = m.map(MapKind::Bump).unwrap();
        assert_eq!(bump.file, "bumpmap2.jpg");
        assert_eq!((bump.options.bm, bump.options.imfchan.as_deref()), (Some(1.5), Some("r")));
        let kd = m.map(MapKind::Kd).unwrap();
        assert_eq!(kd.file, "tex with  spaces.png");
        assert_eq!(kd.options.s, Some([1.0, 2.0, 1.0]));
        assert_eq!(m.map(MapKind::Refl).unwrap().options.kind.as_deref(), Some("cube_top"));
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse_str("newmtl a\nKd 1 x 1\n").unwrap_err().to_string();
        assert!(e.starts_with("m/t.mtl:2:") && e.contains("`x`"), "{e}");
        let e = parse_str("newmtl a\nKs nan 0 0\n").unwrap_err().to_string();
        assert!(e.contains(":2:") && e.contains("finite"), "{e}");
        let e = parse_str("Kd 1 1 1\n").unwrap_err().to_string();
        assert!(e.contains(":1:") && e.contains("newmtl"), "{e}");
        let e = parse_str("newmtl a\nmap_Kd ../../etc/passwd\n").unwrap_err().to_string();
        assert!(e.contains(":2:") && e.contains(".."), "{e}");
    }

    #[test]
    fn every_refl_type_is_kept_and_a_later_one_replaces_its_own_type() {
        let text = "newmtl a\nrefl -type cube_top old.png\nrefl -type cube_left l.png\nrefl -type cube_top t.png\nmap_Kd a.png\nmap_Kd b.png\n";
        let m = &parse_str(text).unwrap()[0];
        let refl: Vec<(&str, &str)> = m.maps_of(MapKind::Refl).map(|r| (r.options.kind.as_deref().unwrap(), r.file.as_str())).collect();
        assert_eq!(refl, [("cube_left", "l.png"), ("cube_top", "t.png")]);
        assert_eq!(m.refl("CUBE_TOP").unwrap().line, 4);
        assert_eq!(m.maps_of(MapKind::Kd).map(|k| k.file.as_str()).collect::<Vec<_>>(), ["b.png"]);
    }
}
