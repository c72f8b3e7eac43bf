//! A perspective camera, explicit or framed around a bounding box.

use glam::{Mat4, Vec3};

use super::mesh::Bounds;

#[derive(Clone, Copy, Debug, PartialEq)]
/// A perspective camera as the renderer uses it, with its depth range.
pub struct Camera {
    /// Where the camera is.
    pub eye: Vec3,
    /// The point it looks at.
    pub target: Vec3,
    /// Which way is up in the image.
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov_y: f32,
    /// The near plane's distance.
    pub near: f32,
    /// The far plane's distance.
    pub far: f32,
}

/// The direction of the default 3/4 view: from the front-right, above.
const THREE_QUARTER: Vec3 = Vec3::new(0.6, 0.5, 0.8);

impl Camera {
    /// Frames `bounds` from a 3/4 view so its bounding sphere fits both field-of-view axes.
    pub fn framing(bounds: Bounds, fov_y: f32, aspect: f32) -> Camera {
        Self::framing_up(bounds, fov_y, aspect, Vec3::Y)
    }

    /// As [`Camera::framing`], for a model whose up is `up` (a unit axis such as +Z for scans
    /// and CAD exports): the same 3/4 view, turned so that `up` is up in the image.
    pub fn framing_up(bounds: Bounds, fov_y: f32, aspect: f32, up: Vec3) -> Camera {
        let turn = glam::Quat::from_rotation_arc(Vec3::Y, up.normalize());
        let center = bounds.center();
        let radius = bounds.radius().max(1e-6);
        let half_y = (fov_y.to_radians() * 0.5).tan();
        // The tighter of the vertical and horizontal half-angles decides the distance.
        let half = half_y.min(half_y * aspect).atan();
        let distance = radius / half.sin() * 1.05;
        let eye = center + turn * THREE_QUARTER.normalize() * distance;
        Camera {
            eye,
            target: center,
            up: up.normalize(),
            fov_y,
            near: (distance - radius * 1.5).max(distance * 0.01),
            far: distance + radius * 1.5,
        }
    }

    /// An explicit eye and target: near and far are set from the scene's bounds.
    pub fn looking_at(eye: Vec3, target: Vec3, up: Vec3, fov_y: f32, bounds: Option<Bounds>) -> Camera {
        let (near, far) = match bounds {
            Some(b) => {
                let d = (b.center() - eye).length();
                let r = b.radius().max(1e-6);
                ((d - r * 1.5).max(r * 0.001).max(1e-4), d + r * 1.5)
            }
            None => (0.01, 1000.0),
        };
        Camera { eye, target, up, fov_y, near, far }
    }

    /// View-projection for Vulkan: right-handed view, depth 0..1, and Y flipped so +Y is up in
    /// the image (Vulkan's clip space points Y down).
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let view = Mat4::look_at_rh(self.eye, self.target, self.up);
        let mut proj = Mat4::perspective_rh(self.fov_y.to_radians(), aspect, self.near, self.far);
        proj.y_axis.y = -proj.y_axis.y;
        proj * view
    }

    /// The unit direction the camera looks along: the default headlight's direction.
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye).normalize_or(Vec3::NEG_Z)
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn framing_up_turns_the_three_quarter_view_with_the_model() {
        let b = Bounds { min: Vec3::new(-50.0, -50.0, 0.0), max: Vec3::new(50.0, 50.0, 1.0) };
        let y = Camera::framing(b, 45.0, 1.0);
        for up in [Vec3::Z, Vec3::NEG_Z, Vec3::X, Vec3::NEG_Y, Vec3::Y] {
            let c = Camera::framing_up(b, 45.0, 1.0, up);
            assert_eq!(c.up, up);
            let (view, yv) = ((c.eye - c.target).normalize(), (y.eye - y.target).normalize());
            // The eye's height above the model along `up` is the Y-up view's height along Y.
            assert!((view.dot(up) - yv.dot(Vec3::Y)).abs() < 1e-5, "{up}: {view}");
            assert!(((c.eye - c.target).length() - (y.eye - y.target).length()).abs() < 1e-3);
        }
    }

    use super::*;

    #[test]
    fn framed_box_is_inside_the_view() {
        let b = Bounds { min: Vec3::splat(-1.0), max: Vec3::splat(1.0) };
        for aspect in [0.5, 1.0, 2.0] {
            let c = Camera::framing(b, 45.0, aspect);
            let vp = c.view_proj(aspect);
            for i in 0..8 {
                let corner = Vec3::new(
                    if i & 1 == 0 { -1.0 } else { 1.0 },
                    if i & 2 == 0 { -1.0 } else { 1.0 },
                    if i & 4 == 0 { -1.0 } else { 1.0 },
                );
                let clip = vp * corner.extend(1.0);
                let ndc = clip.truncate() / clip.w;
                assert!(ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0, "aspect {aspect}: {ndc:?}");
                assert!((0.0..=1.0).contains(&ndc.z), "depth {ndc:?}");
            }
        }
    }

    #[test]
    fn up_is_up_in_the_image() {
        let c = Camera::looking_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 45.0, None);
        let clip = c.view_proj(1.0) * Vec3::new(0.0, 1.0, 0.0).extend(1.0);
        // Vulkan framebuffer Y grows downwards, so a point above the centre has negative NDC y.
        assert!(clip.y / clip.w < 0.0);
    }
}
