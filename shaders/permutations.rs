//! Every shader variant and the mesh pipelines' descriptor bindings, as one table.
//!
//! `build.rs` includes this file (`#[path]`) to know what to compile and which `#define`s each
//! variant gets; the library includes the same file to name a variant by a typed key. A key is
//! a product of axes, and every product is compiled, so a variant that does not exist cannot
//! be written down; `Shader::index` is the key's place in the generated array, whose length is
//! `Shader::COUNT` (the array's type says so, so a table and a build that disagree do not
//! compile).
//!
//! The binding numbers reach GLSL as `#define`s (see `binding::defines`) and Rust as the
//! consts below, so neither side repeats them by hand.
#![allow(dead_code)]

/// Descriptor sets and bindings of the mesh pipelines.
pub mod binding {
    /// Per-frame data: camera and lights (`frame.glsl`).
    pub const SET_FRAME: u32 = 0;
    /// One material: its uniforms, texture units and maps.
    pub const SET_MATERIAL: u32 = 1;
    /// The environment a reflective or refractive draw looks up (`environment.glsl`).
    pub const SET_ENV: u32 = 2;

    /// Set 0: the frame's uniform block.
    pub const FRAME: u32 = 0;
    /// Set 1: the material's uniform block.
    pub const MATERIAL: u32 = 0;
    /// Set 1: texture unit `i` at `UNIT + 2i`, its sampler at `UNIT + 2i + 1`.
    pub const UNIT: u32 = 1;
    /// Texture-unit slots of a textured variant; the material's count is read at run time.
    pub const MAX_UNITS: u32 = 8;
    /// Set 1: the normal map, or the heights a bump, parallax or displacement reads; its
    /// sampler follows.
    pub const NORMAL_MAP: u32 = UNIT + 2 * MAX_UNITS;
    /// Set 1: the per-triangle seam flags adaptive tessellation reads.
    pub const SEAMS: u32 = NORMAL_MAP + 2;
    /// Set 1: a stored solid texture's 3D image; its sampler follows.
    pub const SOLID: u32 = SEAMS + 1;
    /// Set 1: a terrain's height field; its colour (ramp or layers) and detail follow, each
    /// texture with its sampler after it.
    pub const TERRAIN: u32 = SOLID + 2;

    /// Set 2: the environment cube map; its sampler follows.
    pub const ENV_MAP: u32 = 0;
    /// Set 2: the environment's uniform block.
    pub const ENV_UNIFORM: u32 = 2;
    /// Set 2: the first of the glossy lobes' prefiltered cubes.
    pub const ENV_GLOSSY: u32 = 3;
    /// Glossy lobes an environment holds.
    pub const GLOSSY_LOBES: u32 = 8;

    /// The `#define`s every shader is compiled with: (name, value).
    pub fn defines() -> Vec<(String, String)> {
        let mut d: Vec<(String, u32)> = vec![
            ("SET_FRAME".into(), SET_FRAME),
            ("SET_MATERIAL".into(), SET_MATERIAL),
            ("SET_ENV".into(), SET_ENV),
            ("B_FRAME".into(), FRAME),
            ("B_MATERIAL".into(), MATERIAL),
            ("MAX_UNITS".into(), MAX_UNITS),
            ("B_NORMAL_TEX".into(), NORMAL_MAP),
            ("B_NORMAL_SAMP".into(), NORMAL_MAP + 1),
            ("B_SEAMS".into(), SEAMS),
            ("B_SOLID_TEX".into(), SOLID),
            ("B_SOLID_SAMP".into(), SOLID + 1),
            ("B_ENV_MAP".into(), ENV_MAP),
            ("B_ENV_SAMP".into(), ENV_MAP + 1),
            ("B_ENV".into(), ENV_UNIFORM),
        ];
        for (k, what) in ["FIELD", "COLOR", "DETAIL"].into_iter().enumerate() {
            d.push((format!("B_TERRAIN_{what}_TEX"), TERRAIN + 2 * k as u32));
            d.push((format!("B_TERRAIN_{what}_SAMP"), TERRAIN + 2 * k as u32 + 1));
        }
        for i in 0..MAX_UNITS {
            d.push((format!("B_UNIT{i}_TEX"), UNIT + 2 * i));
            d.push((format!("B_UNIT{i}_SAMP"), UNIT + 2 * i + 1));
        }
        for i in 0..GLOSSY_LOBES {
            d.push((format!("B_ENV_GLOSSY{i}"), ENV_GLOSSY + i));
        }
        d.into_iter().map(|(k, v)| (k, v.to_string())).collect()
    }
}

/// A fixed-size axis: its values in table order.
pub trait Axis: Copy + Sized + 'static {
    /// Every value, in table order.
    const ALL: &'static [Self];
    /// This value's place in `Axis::ALL`.
    fn ordinal(self) -> usize;
}

macro_rules! axis {
    ($(#[$m:meta])* $name:ident { $($(#[$vm:meta])* $v:ident),+ $(,)? }) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum $name { $($(#[$vm])* $v),+ }
        impl Axis for $name {
            const ALL: &'static [Self] = &[$(Self::$v),+];
            fn ordinal(self) -> usize {
                self as usize
            }
        }
    };
}

impl Axis for bool {
    const ALL: &'static [Self] = &[false, true];
    fn ordinal(self) -> usize {
        self as usize
    }
}

axis! {
    /// The vertex streams `mesh.vert` reads and passes on.
    MeshVert {
        /// Positions and normals.
        Plain,
        /// Adds texture coordinates.
        Uv,
        /// Adds the seed's tangent and bitangent.
        UvSeed,
        /// Adds MikkTSpace's tangent and sign.
        UvMikk,
        /// Passes the undisplaced position on, for derivative bumps.
        UvBase,
        /// Displaces along a welded direction by a height texture.
        UvDisp,
        /// The object-space position a solid texture or terrain reads.
        Solid,
    }
}

axis! {
    /// How `mesh.frag` perturbs the interpolated normal.
    FragNormal {
        /// Not at all.
        None,
        /// A normal map in the seed's frame.
        Seed,
        /// A normal map in MikkTSpace's frame.
        Mikk,
        /// A derivative bump map (also the shading of displaced surfaces).
        Bump,
        /// Parallax occlusion.
        Parallax,
        /// The height field's normal over a displaced surface.
        Displaced,
    }
}

axis! {
    /// A terrain's colour.
    TerrainShading {
        /// The field's normals over Kd.
        Plain,
        /// A colour ramp over height.
        Ramp,
        /// Layers banded by height and slope.
        Layers,
    }
}

axis! {
    /// What adaptive tessellation's evaluation stage passes on.
    TessEval {
        /// A displacement map's surface.
        Displacement,
        /// A terrain's, with the object-space position for `terrain.frag`.
        Terrain,
    }
}

axis! {
    /// The 3D image a solid texture is baked into.
    VoxelizeFormat {
        /// One channel: the pattern's value.
        R8,
        /// The pattern's colours.
        Rgba8,
    }
}

/// `mesh.frag`, the Blinn-Phong surface with the seed's texture units: 2 × 2 × 6 × 2 = 48
/// variants.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct MeshFrag {
    /// Binds the eight unit slots and samples as many as the material's count (0: none bound).
    pub textured: bool,
    /// Looks up the environment (set 2).
    pub env: bool,
    /// The normal perturbation.
    pub normal: FragNormal,
    /// Discards alpha below 0.5. Kept out of the other variants because a shader that can
    /// discard loses early depth testing on most GPUs.
    pub cutout: bool,
}

/// `solid.frag`: a solid texture scales Kd and Ka at the object-space position.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct SolidFrag {
    /// Sampled from a 3D image, rather than evaluated per fragment (which alone brings
    /// `noise.glsl` in).
    pub stored: bool,
    /// Looks up the environment.
    pub env: bool,
}

/// `terrain.frag`: a height-map terrain's field normals and colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct TerrainFrag {
    /// The colour.
    pub shading: TerrainShading,
    /// Looks up the environment.
    pub env: bool,
    /// Adds the detail texture.
    pub detail: bool,
}

/// One compiled shader variant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Shader {
    /// `mesh.vert`.
    MeshVert(MeshVert),
    /// `mesh.frag`.
    MeshFrag(MeshFrag),
    /// `solid.frag`.
    SolidFrag(SolidFrag),
    /// `terrain.frag`.
    TerrainFrag(TerrainFrag),
    /// `tessellate.vert`.
    TessellateVert,
    /// `tessellate.tesc`.
    TessellateControl,
    /// `tessellate.tese`.
    TessellateEval(TessEval),
    /// `skybox.vert`.
    SkyboxVert,
    /// `skybox.frag`.
    SkyboxFrag,
    /// `equirect_to_cube.comp`.
    EquirectToCube,
    /// `height_to_normal.comp`.
    HeightToNormal,
    /// `noise.comp`: fractal value noise into a buffer.
    Noise,
    /// `noise_fill.comp`: the buffer-filling loop the noise bench compares against.
    NoiseFill,
    /// `noise_image2d.comp`.
    NoiseImage2d,
    /// `noise_image3d.comp`.
    NoiseImage3d,
    /// `prefilter_cube.comp`: one glossy lobe's prefiltered cube.
    PrefilterCube,
    /// `sh_irradiance.comp`.
    ShIrradiance,
    /// `solid_voxelize.comp`.
    SolidVoxelizer(VoxelizeFormat),
}

const MESH_VERT: usize = MeshVert::ALL.len();
const MESH_FRAG: usize = 2 * 2 * FragNormal::ALL.len() * 2;
const SOLID_FRAG: usize = 2 * 2;
const TERRAIN_FRAG: usize = TerrainShading::ALL.len() * 2 * 2;
const TESS_EVAL: usize = TessEval::ALL.len();
const SOLID_BAKE: usize = VoxelizeFormat::ALL.len();

/// Mixed-radix place of `digits` (value, radix), first digit most significant.
fn place(digits: &[(usize, usize)]) -> usize {
    digits.iter().fold(0, |acc, &(v, radix)| acc * radix + v)
}

impl MeshFrag {
    fn ordinal(self) -> usize {
        place(&[(self.textured.ordinal(), 2), (self.env.ordinal(), 2), (self.normal.ordinal(), FragNormal::ALL.len()), (self.cutout.ordinal(), 2)])
    }

    fn all() -> impl Iterator<Item = Self> {
        bool::ALL.iter().flat_map(|&textured| {
            bool::ALL.iter().flat_map(move |&env| {
                FragNormal::ALL.iter().flat_map(move |&normal| bool::ALL.iter().map(move |&cutout| Self { textured, env, normal, cutout }))
            })
        })
    }
}

impl SolidFrag {
    fn ordinal(self) -> usize {
        place(&[(self.stored.ordinal(), 2), (self.env.ordinal(), 2)])
    }

    fn all() -> impl Iterator<Item = Self> {
        bool::ALL.iter().flat_map(|&stored| bool::ALL.iter().map(move |&env| Self { stored, env }))
    }
}

impl TerrainFrag {
    fn ordinal(self) -> usize {
        place(&[(self.shading.ordinal(), TerrainShading::ALL.len()), (self.env.ordinal(), 2), (self.detail.ordinal(), 2)])
    }

    fn all() -> impl Iterator<Item = Self> {
        TerrainShading::ALL.iter().flat_map(|&shading| {
            bool::ALL.iter().flat_map(move |&env| bool::ALL.iter().map(move |&detail| Self { shading, env, detail }))
        })
    }
}

/// The single-variant shaders after the families, in table order.
const SINGLES: [Shader; 12] = [
    Shader::TessellateVert,
    Shader::TessellateControl,
    Shader::SkyboxVert,
    Shader::SkyboxFrag,
    Shader::EquirectToCube,
    Shader::HeightToNormal,
    Shader::Noise,
    Shader::NoiseFill,
    Shader::NoiseImage2d,
    Shader::NoiseImage3d,
    Shader::PrefilterCube,
    Shader::ShIrradiance,
];

/// Where each family starts in the table.
const AT_MESH_FRAG: usize = MESH_VERT;
const AT_SOLID_FRAG: usize = AT_MESH_FRAG + MESH_FRAG;
const AT_TERRAIN_FRAG: usize = AT_SOLID_FRAG + SOLID_FRAG;
const AT_TESS_EVAL: usize = AT_TERRAIN_FRAG + TERRAIN_FRAG;
const AT_SOLID_BAKE: usize = AT_TESS_EVAL + TESS_EVAL;
const AT_SINGLES: usize = AT_SOLID_BAKE + SOLID_BAKE;

impl Shader {
    /// Variants in the table, the length of the generated array.
    pub const COUNT: usize = AT_SINGLES + SINGLES.len();

    /// Every variant, in table order (`all()[k.index()] == k`).
    pub fn all() -> Vec<Self> {
        let mut v: Vec<Self> = MeshVert::ALL.iter().map(|&m| Self::MeshVert(m)).collect();
        v.extend(MeshFrag::all().map(Self::MeshFrag));
        v.extend(SolidFrag::all().map(Self::SolidFrag));
        v.extend(TerrainFrag::all().map(Self::TerrainFrag));
        v.extend(TessEval::ALL.iter().map(|&t| Self::TessellateEval(t)));
        v.extend(VoxelizeFormat::ALL.iter().map(|&f| Self::SolidVoxelizer(f)));
        v.extend(SINGLES);
        v
    }

    /// This variant's place in the table.
    pub fn index(self) -> usize {
        match self {
            Self::MeshVert(m) => m.ordinal(),
            Self::MeshFrag(f) => AT_MESH_FRAG + f.ordinal(),
            Self::SolidFrag(f) => AT_SOLID_FRAG + f.ordinal(),
            Self::TerrainFrag(f) => AT_TERRAIN_FRAG + f.ordinal(),
            Self::TessellateEval(t) => AT_TESS_EVAL + t.ordinal(),
            Self::SolidVoxelizer(f) => AT_SOLID_BAKE + f.ordinal(),
            single => AT_SINGLES + SINGLES.iter().position(|&s| s == single).unwrap_or(0),
        }
    }

    /// The file in `shaders/`.
    pub fn file(self) -> &'static str {
        match self {
            Self::MeshVert(_) => "mesh.vert",
            Self::MeshFrag(_) => "mesh.frag",
            Self::SolidFrag(_) => "solid.frag",
            Self::TerrainFrag(_) => "terrain.frag",
            Self::TessellateVert => "tessellate.vert",
            Self::TessellateControl => "tessellate.tesc",
            Self::TessellateEval(_) => "tessellate.tese",
            Self::SkyboxVert => "skybox.vert",
            Self::SkyboxFrag => "skybox.frag",
            Self::EquirectToCube => "equirect_to_cube.comp",
            Self::HeightToNormal => "height_to_normal.comp",
            Self::Noise => "noise.comp",
            Self::NoiseFill => "noise_fill.comp",
            Self::NoiseImage2d => "noise_image2d.comp",
            Self::NoiseImage3d => "noise_image3d.comp",
            Self::PrefilterCube => "prefilter_cube.comp",
            Self::ShIrradiance => "sh_irradiance.comp",
            Self::SolidVoxelizer(_) => "solid_voxelize.comp",
        }
    }

    /// The variant's name within its file (`default` for a file with one): what debug labels,
    /// reports and [``render::embedded_spirv``] call it.
    pub fn variant(self) -> String {
        let on = |b: bool, s: &str| if b { s.to_string() } else { String::new() };
        match self {
            Self::MeshVert(m) => ["plain", "uv", "uv_seed", "uv_mikk", "uv_base", "uv_disp", "solid"][m.ordinal()].into(),
            Self::MeshFrag(f) => {
                let normal = ["", "_nseed", "_nmikk", "_bump", "_pom", "_disp"][f.normal.ordinal()];
                format!("{}{}{normal}{}", if f.textured { "units" } else { "units0" }, on(f.env, "_env"), on(f.cutout, "_cutout"))
            }
            Self::SolidFrag(f) => format!("{}{}", if f.stored { "stored" } else { "procedural" }, on(f.env, "_env")),
            Self::TerrainFrag(f) => {
                format!("{}{}{}", ["plain", "ramp", "layers"][f.shading.ordinal()], on(f.env, "_env"), on(f.detail, "_detail"))
            }
            Self::TessellateEval(t) => ["default", "terrain"][t.ordinal()].into(),
            Self::SolidVoxelizer(f) => ["r8", "rgba8"][f.ordinal()].into(),
            _ => "default".into(),
        }
    }

    /// The `#define`s of this variant (the bindings' come on top, from `binding::defines`).
    pub fn defines(self) -> Vec<(&'static str, String)> {
        let n = |b: bool| (b as u32).to_string();
        match self {
            Self::MeshVert(m) => {
                let (uv, tangents, displace) = match m {
                    MeshVert::Plain | MeshVert::Solid => (0, 0, 0),
                    MeshVert::Uv => (1, 0, 0),
                    MeshVert::UvSeed => (1, 1, 0),
                    MeshVert::UvMikk => (1, 2, 0),
                    MeshVert::UvBase => (1, 0, 1),
                    MeshVert::UvDisp => (1, 0, 2),
                };
                let mut d = vec![("HAS_UV", uv.to_string()), ("TANGENTS", tangents.to_string()), ("DISPLACE", displace.to_string())];
                if m == MeshVert::Solid {
                    d.push(("SOLID", "1".into()));
                }
                d
            }
            Self::MeshFrag(f) => vec![
                ("UNITS", n(f.textured)),
                ("ENV", n(f.env)),
                ("NORMAL_MAP", f.normal.ordinal().to_string()),
                ("ALPHA_TEST", n(f.cutout)),
            ],
            Self::SolidFrag(f) => vec![("UNITS", "0".into()), ("ENV", n(f.env)), ("NORMAL_MAP", "0".into()), ("ALPHA_TEST", "0".into()), ("SOLID", (1 + f.stored as u32).to_string())],
            Self::TerrainFrag(f) => vec![
                ("UNITS", "0".into()),
                ("ENV", n(f.env)),
                ("NORMAL_MAP", "0".into()),
                ("ALPHA_TEST", "0".into()),
                ("TERRAIN", (1 + f.shading.ordinal()).to_string()),
                ("DETAIL", n(f.detail)),
            ],
            Self::TessellateEval(t) => vec![("TERRAIN", t.ordinal().to_string())],
            Self::SolidVoxelizer(f) => vec![("FORMAT_RGBA8", f.ordinal().to_string())],
            _ => Vec::new(),
        }
    }
}
