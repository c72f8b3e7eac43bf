//! Materials as the renderer shades them: Blinn-Phong values taken from MTL.

use super::environment::{EnvironmentSource, MaterialEnvironment};
use super::bump_map::{BumpMap, BumpMethod};
use super::normal_map::NormalMap;
use super::texture::{TextureSource, TextureUnit};
use crate::asset::mtl::{MapKind, MtlMaterial, REFL_CUBE_TYPES};
use super::material_maps::{self, AlphaMode, UnitRole};
use super::displacement::{Displacement, Subdivision};

#[derive(Clone, Debug, PartialEq)]
/// A Blinn-Phong material with its texture units.
pub struct Material {
    /// The MTL `newmtl` name.
    pub name: String,
    /// `Ka`, linear RGB.
    pub ambient: [f32; 3],
    /// `Kd`, linear RGB.
    pub diffuse: [f32; 3],
    /// `Ks`, linear RGB.
    pub specular: [f32; 3],
    /// `Ns`, the specular exponent.
    pub shininess: f32,
    /// `d`, opacity (1 = opaque).
    pub dissolve: f32,
    /// `Ke`, linear RGB emission, added after lighting.
    pub emission: [f32; 3],
    /// Opaque, cut out (alpha below 0.5 discarded) or blended: blended when `d` < 1, cut out
    /// with a `map_d` of hard edges, blended with a soft one (decided when textures decode).
    pub alpha: AlphaMode,
    /// Texture units 0..N, combined in order with the lit colour.
    pub units: Vec<TextureUnit>,
    /// Colour is Kd and the units alone, without lighting.
    pub unlit: bool,
    /// The material's own environment, from MTL `refl`, reflected and mixed by Ks:
    /// `refl -type sphere file` is read as an equirectangular map (what HDRI exporters
    /// write, though the MTL spec means a mirror-ball image), and the six cube maps become
    /// the layers as follows.
    ///
    /// | `refl -type`  | layer | face |
    /// | ------------- | ----- | ---- |
    /// | `cube_right`  | 0     | +X   |
    /// | `cube_left`   | 1     | −X   |
    /// | `cube_top`    | 2     | +Y   |
    /// | `cube_bottom` | 3     | −Y   |
    /// | `cube_back`   | 4     | +Z   |
    /// | `cube_front`  | 5     | −Z   |
    ///
    /// Front is −Z, what a default camera (looking along −Z) sees. A sphere map wins over
    /// cube maps; a cube with any of the six missing, or any of their files missing, is no
    /// environment (the MTL and OBJ loaders warned).
    pub environment: Option<MaterialEnvironment>,
    /// A normal map (MTL `norm`, or the scene's `[object.normal_map]`), which needs UVs.
    pub normal_map: Option<NormalMap>,
    /// A height field (MTL `bump` / `map_Bump` with `-bm`, or the scene's `[object.bump_map]`).
    /// Many exporters write a normal map into `map_Bump`: when its texels look like one,
    /// loading moves it to `normal_map` (see [`crate::Scene::decode_textures`]). A normal map
    /// wins over a bump map on the same material.
    pub bump_map: Option<BumpMap>,
    /// A displacement map (MTL `disp`, or the scene's `[object.displacement]`): the geometry
    /// moves; its shading normals come from the height field's gradient, and a normal or bump
    /// map on the same material is not applied (a warning says so).
    pub displacement: Option<Displacement>,
    /// MTL `illum` 3 to 7 ("reflection on"): with the scene's `[environment]` (or the
    /// material's own `refl`), the material mirrors it, weighted by the largest component of
    /// Ks. `illum` 0 to 2 all light with Blinn-Phong (exporters write 0 without meaning unlit).
    pub reflects: bool,
    /// A solid (3D) texture (the scene's `[object.solid]`): its colour multiplies Kd and Ka
    /// at every point of the object, in place of texture units and normal maps.
    pub solid: Option<super::SolidTexture>,
    /// A terrain's shading (`mesh = { terrain = ... }`): normals and heights from its field per
    /// fragment, coloured by a ramp or layers (see [`super::terrain`]).
    pub terrain: Option<super::terrain::TerrainShading>,
}

impl Material {
    /// Neutral grey, for faces whose material is missing.
    pub fn grey() -> Self {
        Self {
            name: "(default grey)".into(),
            ambient: [0.6; 3],
            diffuse: [0.6; 3],
            specular: [0.0; 3],
            shininess: 1.0,
            dissolve: 1.0,
            emission: [0.0; 3],
            alpha: AlphaMode::Opaque,
            units: Vec::new(),
            unlit: false,
            environment: None,
            normal_map: None,
            bump_map: None,
            displacement: None,
            reflects: false,
            solid: None,
            terrain: None,
        }
    }

    /// White and unlit-ready: what a built-in mesh gets, so its textures show as they are.
    pub fn white() -> Self {
        Self { name: "(white)".into(), ambient: [1.0; 3], diffuse: [1.0; 3], ..Self::grey() }
    }

    /// MTL values with the MTL spec's defaults for absent keys (Ka 0.2, Kd 0.8, Ks 1.0... are
    /// the spec's; we use Ks 0, which is what exporters mean by leaving it out).
    pub fn from_mtl(m: &MtlMaterial) -> Self {
        let mut units = Self::mtl_units(m);
        units.extend(material_maps::mtl_units(m));
        let dissolve = m.d.unwrap_or(1.0);
        let alpha = match (dissolve < 1.0, units.iter().any(|u| u.role == UnitRole::Alpha)) {
            (true, _) => AlphaMode::Blend,
            (false, true) => AlphaMode::Cutout,
            (false, false) => AlphaMode::Opaque,
        };
        Self {
            name: m.name.clone(),
            ambient: m.ka.unwrap_or([0.2; 3]),
            diffuse: m.kd.unwrap_or([0.8; 3]),
            specular: m.ks.unwrap_or([0.0; 3]),
            shininess: m.ns.unwrap_or(1.0),
            dissolve,
            // A map_Ke with no Ke means the map's colours (Ke 0 would hide it).
            emission: m.ke.unwrap_or(if m.map(MapKind::Ke).is_some() { [1.0; 3] } else { [0.0; 3] }),
            alpha,
            units,
            unlit: false,
            environment: Self::mtl_environment(m),
            normal_map: Self::mtl_normal_map(m),
            bump_map: Self::mtl_bump(m),
            displacement: Self::mtl_displacement(m),
            reflects: m.illum.is_some_and(|i| (3..=7).contains(&i)),
            solid: None,
            terrain: None,
        }
    }

    /// `refl` as described on [`Material::environment`], mixed by the largest component of
    /// Ks (1 without Ks: a `refl` with no Ks means a mirror).
    fn mtl_environment(m: &MtlMaterial) -> Option<MaterialEnvironment> {
        let source = match m.refl("sphere") {
            Some(s) => EnvironmentSource::Equirect(s.path.clone()),
            None => {
                // All six or none (the MTL parser warned about a partial cube).
                let faces: Option<Vec<_>> = REFL_CUBE_TYPES.iter().map(|t| m.refl(t).map(|r| r.path.clone())).collect();
                EnvironmentSource::Faces(faces?.try_into().ok()?)
            }
        };
        let files_exist = match &source {
            EnvironmentSource::Faces(f) => f.iter().all(|p| p.is_file()),
            other => other.path().is_file(),
        };
        let mix = m.ks.map_or(1.0, |k| k.into_iter().fold(0.0f32, f32::max).clamp(0.0, 1.0));
        files_exist.then(|| MaterialEnvironment::new(source, mix))
    }

    /// `norm` as a tangent-space normal map against MikkTSpace tangents (what bakers write);
    /// `-bm` scales its strength. A missing file was already warned about and is dropped.
    fn mtl_normal_map(m: &MtlMaterial) -> Option<NormalMap> {
        let map = m.map(MapKind::Norm).filter(|t| t.path.is_file())?;
        let mut n = NormalMap::new(TextureSource::File(map.path.clone()));
        if let Some(bm) = map.options.bm {
            n.strength = bm;
        }
        Some(n)
    }

    /// `bump`/`map_Bump` as a derivative bump map scaled by `-bm` (1 without).
    fn mtl_bump(m: &MtlMaterial) -> Option<BumpMap> {
        let map = m.map(MapKind::Bump).filter(|t| t.path.is_file())?;
        Some(BumpMap::new(TextureSource::File(map.path.clone()), map.options.bm.unwrap_or(1.0), BumpMethod::Derivatives))
    }

    /// `disp` with `-mm base gain` as bias and scale (0 and 1 without), tessellated
    /// adaptively where the device can.
    fn mtl_displacement(m: &MtlMaterial) -> Option<Displacement> {
        let map = m.map(MapKind::Disp).filter(|t| t.path.is_file())?;
        let [bias, scale] = map.options.mm.unwrap_or([0.0, 1.0]);
        Some(Displacement::new(TextureSource::File(map.path.clone()), scale, bias, Subdivision::Adaptive))
    }

    /// `map_Kd` becomes unit 0, with its `-s`/`-o` as the UV transform and `-clamp` as wrap.
    /// A missing file was already warned about; the unit is dropped and Kd shows.
    fn mtl_units(m: &MtlMaterial) -> Vec<TextureUnit> {
        m.map(MapKind::Kd).filter(|t| t.path.is_file()).map(|t| material_maps::unit(t, UnitRole::Color)).into_iter().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::asset::{mtl, AssetRoot};
    use std::path::PathBuf;

    fn materials(name: &str, text: &str, files: &[&str]) -> (PathBuf, Vec<Material>) {
        let dir = std::env::temp_dir().join(format!("ashlar-material-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for f in files {
            std::fs::write(dir.join(f), b"not decoded here").unwrap();
        }
        let root = AssetRoot::confined(dir.clone());
        let parsed = mtl::parse(&dir.join("m.mtl"), text, &root).unwrap();
        (dir, parsed.iter().map(Material::from_mtl).collect())
    }

    #[test]
    fn mtl_refl_cube_maps_onto_layers_and_ks_is_the_mix() {
        let names = ["top", "bottom", "front", "back", "left", "right"];
        let text: String = names.iter().map(|n| format!("refl -type cube_{n} {n}.png\n")).collect();
        let files: Vec<String> = names.iter().map(|n| format!("{n}.png")).collect();
        let files: Vec<&str> = files.iter().map(String::as_str).collect();
        let (dir, m) = materials("cube", &format!("newmtl a\nKs 0.3 0.7 0.2\n{text}newmtl b\nKs 2\n{text}"), &files);
        let env = m[0].environment.as_ref().unwrap();
        let layers = ["right", "left", "top", "bottom", "back", "front"].map(|n| dir.join(format!("{n}.png")));
        assert_eq!(env.source, EnvironmentSource::Faces(layers));
        assert_eq!(env.mix, 0.7);
        assert_eq!(m[1].environment.as_ref().unwrap().mix, 1.0, "clamped");
        assert_eq!(Material::grey().environment, None);
    }

    #[test]
    fn mtl_refl_sphere_is_equirect_and_incomplete_cubes_are_ignored() {
        let text = "newmtl s\nrefl -type sphere sky.hdr\nnewmtl five\nKs 0.5\nrefl -type cube_top t.png\nrefl -type cube_bottom t.png\n\
            refl -type cube_front t.png\nrefl -type cube_back t.png\nrefl -type cube_left t.png\n\
            newmtl gone\nrefl -type sphere missing.hdr\nnewmtl none\nKd 1 1 1\n";
        let (dir, m) = materials("sphere", text, &["sky.hdr", "t.png"]);
        let env = m[0].environment.as_ref().unwrap();
        assert_eq!((env.source.clone(), env.mix), (EnvironmentSource::Equirect(dir.join("sky.hdr")), 1.0));
        assert_eq!(m[1].environment, None, "five of six cube maps");
        assert_eq!(m[2].environment, None, "a missing file is dropped");
        assert_eq!(m[3].environment, None);
    }

    #[test]
    fn mtl_maps_become_units_with_roles_and_map_d_decides_the_alpha_mode() {
        let text = "newmtl all\nmap_Kd kd.png\nmap_Ka ka.png\nmap_Ks ks.png\nmap_Ns -imfchan r ns.png\nmap_Ke ke.png\nmap_d d.png\n\
            disp -mm 0.1 0.5 h.png\nnewmtl glass\nd 0.4\nnewmtl glow\nmap_Ke ke.png\nnewmtl gone\nmap_d missing.png\n";
        let (_, m) = materials("roles", text, &["kd.png", "ka.png", "ks.png", "ns.png", "ke.png", "d.png", "h.png"]);
        let roles: Vec<UnitRole> = m[0].units.iter().map(|u| u.role).collect();
        use UnitRole::*;
        assert_eq!(roles, [Color, Ambient, Specular, Shininess, Emission, Alpha]);
        use crate::model::material_maps::Channel;
        assert_eq!(m[0].units[3].channel, Some(Channel::R));
        assert_eq!(m[0].units[5].channel, None, "picked from the texels when decoded");
        assert_eq!(m[0].units[3].texture.color_space, crate::model::ColorSpace::Linear, "Ns is data");
        assert_eq!(m[0].units[2].texture.color_space, crate::model::ColorSpace::Srgb, "Ks is a colour");
        assert_eq!(m[0].alpha, AlphaMode::Cutout);
        let d = m[0].displacement.as_ref().unwrap();
        assert_eq!((d.bias, d.scale, d.subdivide), (0.1, 0.5, Subdivision::Adaptive));
        assert_eq!(m[1].alpha, AlphaMode::Blend);
        assert_eq!(m[2].emission, [1.0; 3], "map_Ke without Ke shows the map");
        assert_eq!((m[3].alpha, m[3].units.len()), (AlphaMode::Opaque, 0), "a missing map_d is dropped");
    }
}
