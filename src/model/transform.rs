//! Placing an object: translate, rotate, scale, composed as the model matrix T·R·S.
//!
//! Rotations are about the fixed world axes, X first, then Y, then Z, so R = Rz·Ry·Rx; or
//! about one axis by an angle. Normals are transformed by the inverse transpose (see
//! `render/uniforms.rs`), so non-uniform scale keeps them perpendicular.

use glam::{Mat4, Quat, Vec3};

/// A rotation as a scene file gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rotation {
    /// Degrees about world X, then world Y, then world Z.
    Euler([f32; 3]),
    /// Degrees about a (non-zero, not necessarily unit) axis.
    AxisAngle {
        /// The axis.
        axis: [f32; 3],
        /// The angle, right-handed about the axis.
        degrees: f32,
    },
}

/// An object's placement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Added last.
    pub translate: [f32; 3],
    /// Applied after scaling.
    pub rotate: Rotation,
    /// Per-axis scale, applied first.
    pub scale: [f32; 3],
}

impl Default for Transform {
    fn default() -> Self {
        Self { translate: [0.0; 3], rotate: Rotation::Euler([0.0; 3]), scale: [1.0; 3] }
    }
}

impl Transform {
    /// Refuses what would make a degenerate or undefined matrix, naming the key.
    pub fn validate(&self) -> Result<(), String> {
        let finite = |key: &str, v: &[f32]| match v.iter().all(|x| x.is_finite()) {
            true => Ok(()),
            false => Err(format!("`{key}` must be finite numbers")),
        };
        finite("translate", &self.translate)?;
        finite("scale", &self.scale)?;
        if self.scale.contains(&0.0) {
            return Err("`scale` must not be zero on any axis (the object would vanish and its normals be undefined)".into());
        }
        match self.rotate {
            Rotation::Euler(d) => finite("rotate", &d),
            Rotation::AxisAngle { axis, degrees } => {
                finite("rotate.axis", &axis)?;
                finite("rotate.degrees", &[degrees])?;
                // Any non-zero component is a direction: [1e-30, 0, 0] is +X (its square
                // underflows f32, so length is no test).
                match axis.iter().any(|c| *c != 0.0) {
                    true => Ok(()),
                    false => Err("`rotate.axis` must not be zero".into()),
                }
            }
        }
    }

    /// The rotation matrix R.
    pub fn rotation(&self) -> Mat4 {
        match self.rotate {
            Rotation::Euler([x, y, z]) => {
                Mat4::from_rotation_z(z.to_radians()) * Mat4::from_rotation_y(y.to_radians()) * Mat4::from_rotation_x(x.to_radians())
            }
            Rotation::AxisAngle { axis, degrees } => Mat4::from_quat(Quat::from_axis_angle(unit(Vec3::from(axis)), degrees.to_radians())),
        }
    }

    /// The model matrix T·R·S.
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_translation(Vec3::from(self.translate)) * self.rotation() * Mat4::from_scale(Vec3::from(self.scale))
    }
}

/// `v` (not zero) as a unit vector, scaled by its largest component first so that a tiny or
/// huge vector does not underflow or overflow on the way.
pub fn unit(v: Vec3) -> Vec3 {
    let m = v.abs().max_element();
    (v / m).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn order_is_scale_rotate_translate_about_world_axes() {
        let t = Transform { translate: [10.0, 0.0, 0.0], rotate: Rotation::Euler([0.0, 0.0, 90.0]), scale: [2.0, 1.0, 1.0] };
        // (1,0,0) scaled to (2,0,0), rotated 90 degrees about Z to (0,2,0), moved to (10,2,0).
        assert!(close(t.matrix().transform_point3(Vec3::X), Vec3::new(10.0, 2.0, 0.0)));
        // X first, then Y, about fixed axes: X by 90 takes Y to Z; Y by 90 then takes Z to X.
        let r = Transform { rotate: Rotation::Euler([90.0, 90.0, 0.0]), ..Default::default() };
        assert!(close(r.matrix().transform_point3(Vec3::Y), Vec3::X));
        let a = Transform { rotate: Rotation::AxisAngle { axis: [0.0, 0.0, 2.0], degrees: 90.0 }, ..Default::default() };
        assert!(close(a.matrix().transform_point3(Vec3::X), Vec3::Y));
    }

    #[test]
    fn bad_transforms_are_named() {
        let zero = Transform { scale: [1.0, 0.0, 1.0], ..Default::default() };
        assert!(zero.validate().unwrap_err().contains("scale"));
        let tiny = Transform { rotate: Rotation::AxisAngle { axis: [1e-30, 0.0, 0.0], degrees: 90.0 }, ..Default::default() };
        assert!(tiny.validate().is_ok(), "a tiny axis is a direction, not zero");
        let x = Transform { rotate: Rotation::AxisAngle { axis: [1.0, 0.0, 0.0], degrees: 90.0 }, ..Default::default() };
        assert!(tiny.matrix().abs_diff_eq(x.matrix(), 1e-6));
        let nan = Transform { translate: [f32::NAN, 0.0, 0.0], ..Default::default() };
        assert!(nan.validate().unwrap_err().contains("translate"));
        let axis = Transform { rotate: Rotation::AxisAngle { axis: [0.0; 3], degrees: 5.0 }, ..Default::default() };
        assert!(axis.validate().unwrap_err().contains("axis"));
    }
}
