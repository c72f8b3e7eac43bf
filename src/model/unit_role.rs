//! What a texture unit does besides colour: the material value it scales (MTL's `map_Ka`,
//! `map_Ks`, `map_Ns`, `map_Ke`, `map_d`) and the channel a scalar map reads (`-imfchan`).

/// The material value a texture unit scales.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum UnitRole {
    /// The colour so far, by the unit's combine op (`map_Kd`, and every scene unit).
    #[default]
    Color,
    /// `Ka` (`map_Ka`), multiplied.
    Ambient,
    /// `Ks` (`map_Ks`), multiplied.
    Specular,
    /// `Ns` (`map_Ns`), multiplied by one channel.
    Shininess,
    /// `Ke` (`map_Ke`), multiplied; emission is added after lighting.
    Emission,
    /// `d` (`map_d`), multiplied by one channel.
    Alpha,
}

impl UnitRole {
    /// The shader's code for the role (`material.role` in shaders/material.glsl).
    pub fn code(self) -> u32 {
        match self {
            Self::Color => 0,
            Self::Ambient => 1,
            Self::Specular => 2,
            Self::Shininess => 3,
            Self::Emission => 4,
            Self::Alpha => 5,
        }
    }

    /// Whether texels are colours (sRGB) rather than data.
    pub fn is_color(self) -> bool {
        !matches!(self, Self::Shininess | Self::Alpha)
    }
}

impl std::str::FromStr for UnitRole {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "color" => Ok(Self::Color),
            "ambient" => Ok(Self::Ambient),
            "specular" => Ok(Self::Specular),
            "shininess" => Ok(Self::Shininess),
            "emission" => Ok(Self::Emission),
            "alpha" => Ok(Self::Alpha),
            _ => Err(format!("unknown texture `role` `{s}`; expected color, ambient, specular, shininess, emission or alpha")),
        }
    }
}

/// The channel a scalar map (`map_Ns`, `map_d`) reads: MTL's `-imfchan`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Channel {
    /// Red.
    R,
    /// Green.
    G,
    /// Blue.
    B,
    /// Alpha (`-imfchan m`, "matte").
    A,
    /// Rec. 709 luminance of RGB (`-imfchan l`); the default for a map with opaque alpha.
    #[default]
    Luminance,
}

impl Channel {
    /// The shader's code (`material.channel`).
    pub fn code(self) -> u32 {
        match self {
            Self::R => 0,
            Self::G => 1,
            Self::B => 2,
            Self::A => 3,
            Self::Luminance => 4,
        }
    }

    pub(crate) fn from_imfchan(s: &str) -> Option<Self> {
        match s {
            "r" => Some(Self::R),
            "g" => Some(Self::G),
            "b" => Some(Self::B),
            "m" => Some(Self::A),
            "l" => Some(Self::Luminance),
            _ => None,
        }
    }
}

impl std::str::FromStr for Channel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "r" => Ok(Self::R),
            "g" => Ok(Self::G),
            "b" => Ok(Self::B),
            "a" => Ok(Self::A),
            "luminance" => Ok(Self::Luminance),
            _ => Err(format!("unknown texture `channel` `{s}`; expected r, g, b, a or luminance")),
        }
    }
}
