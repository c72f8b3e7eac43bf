//! `[camera]`: an explicit eye and target, or (neither given) automatic framing of the
//! scene's bounds with `up` and `fov_y`, as a Z-up model needs.

use glam::Vec3;
use serde::Deserialize;
use toml::Spanned;

use super::Ctx;
use crate::asset::AssetError;
use crate::model::scene::{CameraSpec, Framing, DEFAULT_FOV_Y};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CameraTable {
    /// With `target`; both left out, the camera is framed automatically with `up` and `fov_y`.
    eye: Option<Spanned<[f32; 3]>>,
    target: Option<Spanned<[f32; 3]>>,
    up: Option<Spanned<[f32; 3]>>,
    fov_y: Option<Spanned<f32>>,
}

impl Ctx<'_> {
    /// The explicit camera, or none and how to frame the scene instead.
    pub(super) fn camera(&self, c: &CameraTable) -> Result<(Option<CameraSpec>, Framing), AssetError> {
        let fov_y = match &c.fov_y {
            Some(f) if !(f.get_ref().is_finite() && *f.get_ref() > 0.0 && *f.get_ref() < 180.0) => {
                return self.err(f.span(), "`fov_y` must be a number of degrees between 0 and 180");
            }
            Some(f) => *f.get_ref(),
            None => DEFAULT_FOV_Y,
        };
        let up = match &c.up {
            Some(u) => self.nonzero("up", u)?,
            None => Vec3::Y,
        };
        match (&c.eye, &c.target) {
            (Some(e), Some(t)) => {
                let (eye, target) = (self.vec3("eye", e)?, self.vec3("target", t)?);
                if eye == target {
                    return self.err(t.span(), "`target` must differ from `eye`");
                }
                Ok((Some(CameraSpec { eye, target, up, fov_y }), Framing::default()))
            }
            // Automatic framing of a model whose up is `up` (a Z-up scan, say).
            (None, None) => Ok((None, Framing { up, fov_y })),
            (Some(s), None) | (None, Some(s)) => {
                self.err(s.span(), "[camera] takes `eye` and `target` together, or neither (automatic framing, with `up` and `fov_y`)")
            }
        }
    }
}
