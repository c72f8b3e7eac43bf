//! Choices such as `"file.png"` or `{ noise = {...} }` that say what was wrong. serde's
//! untagged enums answer any mistake inside a table with "did not match any variant", so these
//! take the value whole, hand a table to the one variant it can be, and let that variant's
//! own error (an unknown, misspelled or missing field) reach the person, with the variant named.

use serde::de::{DeserializeOwned, Error};
use serde::{Deserialize, Deserializer};

use super::terrain::{HeightSpec, MeshSpec, TerrainTable};
use super::{AxisTable, RotateSpec, SourceSpec, SourceTable};

/// `value` as `T`, its error prefixed with the variant meant and the key inside it that was
/// wrong (serde_path_to_error tracks the path; a value error alone names no key).
fn as_variant<T: DeserializeOwned, E: Error>(value: toml::Value, meant: &str) -> Result<T, E> {
    serde_path_to_error::deserialize::<_, T>(value).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        match path.as_str() {
            "" | "." => E::custom(format!("{meant}: {}", inner.message())),
            p => E::custom(format!("{meant}: `{p}`: {}", inner.message())),
        }
    })
}

impl<'de> Deserialize<'de> for MeshSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Wrap {
            terrain: TerrainTable,
        }
        match toml::Value::deserialize(d)? {
            toml::Value::String(s) => Ok(MeshSpec::Name(s)),
            v @ toml::Value::Table(_) => Ok(MeshSpec::Terrain { terrain: as_variant::<Wrap, _>(v, "in `mesh = { terrain = {...} }`")?.terrain }),
            _ => Err(D::Error::custom("`mesh` must be a file name, a built-in (quad, plane, cube, sphere, cylinder), or { terrain = {...} }")),
        }
    }
}

impl<'de> Deserialize<'de> for HeightSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Wrap {
            noise: super::solid::NoiseTable,
        }
        match toml::Value::deserialize(d)? {
            toml::Value::String(s) => Ok(HeightSpec::File(s)),
            v @ toml::Value::Table(_) => Ok(HeightSpec::Noise { noise: as_variant::<Wrap, _>(v, "in terrain `height = { noise = {...} }`")?.noise }),
            _ => Err(D::Error::custom("`height` must be a height-map file or { noise = {...} }")),
        }
    }
}

impl<'de> Deserialize<'de> for SourceSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match toml::Value::deserialize(d)? {
            toml::Value::String(s) => Ok(SourceSpec::Path(s)),
            v @ toml::Value::Table(_) => Ok(SourceSpec::Table(as_variant::<SourceTable, _>(v, "in the `source` table")?)),
            _ => Err(D::Error::custom(
                "`source` must be a file name or a table: { checkerboard = {...} }, { color = [...] }, { normal_bumps = {...} }, { height_bumps = {...} } or { noise = {...} }",
            )),
        }
    }
}

impl<'de> Deserialize<'de> for RotateSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match toml::Value::deserialize(d)? {
            v @ toml::Value::Array(_) => Ok(RotateSpec::Euler(as_variant(v, "in `rotate = [x, y, z]` (degrees)")?)),
            v @ toml::Value::Table(_) => Ok(RotateSpec::Axis(as_variant::<AxisTable, _>(v, "in `rotate = { axis = [x, y, z], degrees = d }`")?)),
            _ => Err(D::Error::custom("`rotate` must be [x, y, z] degrees or { axis = [x, y, z], degrees = d }")),
        }
    }
}
