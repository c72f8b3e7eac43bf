//! Placed objects: `translate`, `rotate` and `scale` in a scene file, the auto camera framing
//! the transformed bounds, and bad transforms named with their line.

use crate::common;

use std::path::Path;

use ashlar::model::Scene;
use ashlar::render::render;
use glam::{Mat4, Vec3};

fn write(dir: &Path, body: &str) -> std::path::PathBuf {
    let p = dir.join("scene.toml");
    std::fs::write(&p, body).unwrap();
    p
}

/// Pixels that are not the background.
fn covered(frame: &ashlar::Frame, x0: u32, x1: u32) -> usize {
    (0..frame.height)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .filter(|&(x, y)| frame.rgba[((y * frame.width + x) * 4) as usize] > 100)
        .count()
}

#[test]
fn the_model_matrix_is_t_r_s_with_world_axis_rotations() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "[[object]]\nmesh = \"cube\"\ntranslate = [1.0, 2.0, 3.0]\nrotate = [90.0, 0.0, 90.0]\nscale = [2.0, 1.0, 1.0]\n\
         [[object]]\nmesh = \"cube\"\nrotate = { axis = [0.0, 1.0, 0.0], degrees = 90.0 }\nscale = 3.0\n",
    );
    let s = Scene::load(&p).unwrap();
    let m = s.objects[0].transform;
    let want = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0))
        * Mat4::from_rotation_z(90f32.to_radians())
        * Mat4::from_rotation_x(90f32.to_radians())
        * Mat4::from_scale(Vec3::new(2.0, 1.0, 1.0));
    assert!(m.abs_diff_eq(want, 1e-6), "{m:?}");
    // +X: scaled to 2, X-rotation keeps it, Z-rotation takes it to +Y, then moved.
    assert!(m.transform_point3(Vec3::X).abs_diff_eq(Vec3::new(1.0, 4.0, 3.0), 1e-5));
    let a = s.objects[1].transform;
    assert!(a.transform_point3(Vec3::X).abs_diff_eq(Vec3::new(0.0, 0.0, -3.0), 1e-5));
    // The scene's bounds are those of the placed cubes.
    let b = s.bounds().unwrap();
    assert!(b.max.abs_diff_eq(Vec3::new(3.0, 4.0, 4.0), 1e-5) && b.min.abs_diff_eq(Vec3::new(-3.0, -3.0, -3.0), 1e-5), "{b:?}");
}

#[test]
fn placed_objects_render_where_they_were_put_and_the_auto_camera_frames_them() {
    let dir = tempfile::tempdir().unwrap();
    let cube = |x: f32| format!("[[object]]\nmesh = \"cube\"\nunlit = true\ntranslate = [{x}, 0.0, 0.0]\nscale = 0.5\n[[object.texture]]\nsource = {{ color = [1.0, 1.0, 1.0, 1.0] }}\n");
    let body = format!("[output]\nsize = [96, 48]\nsamples = 1\nbackground = [0.0, 0.0, 0.0]\n[camera]\neye = [0.0, 0.0, 12.0]\ntarget = [0.0, 0.0, 0.0]\n{}{}", cube(-4.0), cube(4.0));
    let ctx = common::context(None);
    let (f, _) = render(&ctx, &Scene::load(&write(dir.path(), &body)).unwrap()).unwrap();
    let third = f.width / 3;
    assert!(covered(&f, 0, third) > 20, "the left cube is on the left");
    assert!(covered(&f, 2 * third, f.width) > 20, "the right cube is on the right");
    assert_eq!(covered(&f, third, 2 * third), 0, "nothing in the middle");
    // Without a camera, the framing sees the placed bounds: both cubes, nothing cut at the border.
    let framed = body.replace("[camera]\neye = [0.0, 0.0, 12.0]\ntarget = [0.0, 0.0, 0.0]\n", "");
    let (f, _) = render(&ctx, &Scene::load(&write(dir.path(), &framed)).unwrap()).unwrap();
    let border = (0..f.width).flat_map(|x| [(x, 0), (x, f.height - 1)]).chain((0..f.height).flat_map(|y| [(0, y), (f.width - 1, y)]));
    assert!(border.into_iter().all(|(x, y)| f.rgba[((y * f.width + x) * 4) as usize] < 100), "the framed scene touches the border");
    assert!(covered(&f, 0, f.width / 2) > 20 && covered(&f, f.width / 2, f.width) > 20);
    common::finish(ctx);
}

#[test]
fn non_uniform_scale_keeps_normals_perpendicular() {
    // Rotate 45 degrees about z, then stretch x by 4: the model matrix itself would tilt the
    // normal off the surface; the inverse transpose keeps it perpendicular.
    let normal = ashlar::render::ObjectPush::new(
        Mat4::from_scale(Vec3::new(4.0, 1.0, 1.0)) * Mat4::from_rotation_z(45f32.to_radians()),
    )
    .normal_matrix;
    let n = Mat4::from_cols_array_2d(&normal).transform_vector3(Vec3::new(1.0, 1.0, 0.0).normalize());
    let surface = (Mat4::from_scale(Vec3::new(4.0, 1.0, 1.0)) * Mat4::from_rotation_z(45f32.to_radians())).transform_vector3(Vec3::new(-1.0, 1.0, 0.0));
    assert!(n.dot(surface).abs() < 1e-5, "the transformed normal is perpendicular to the transformed surface");
}

#[test]
fn bad_transforms_exit_with_key_and_line() {
    let dir = tempfile::tempdir().unwrap();
    for (body, line, key) in [
        ("[[object]]\nmesh = \"cube\"\n\nscale = [1.0, 0.0, 1.0]\n", 4, "scale"),
        ("[[object]]\nmesh = \"cube\"\ntranslate = [nan, 0.0, 0.0]\n", 3, "translate"),
        ("[[object]]\nmesh = \"cube\"\nrotate = { axis = [0.0, 0.0, 0.0], degrees = 30.0 }\n", 3, "axis"),
        ("[[object]]\nmesh = \"cube\"\nrotate = [1.0, 2.0]\n", 3, "rotate"),
    ] {
        let p = write(dir.path(), body);
        let e = Scene::load(&p).err().unwrap_or_else(|| panic!("accepted: {body}")).to_string();
        assert!(e.contains(&format!("scene.toml:{line}")) && e.contains(key), "{body}: {e}");
    }
}
