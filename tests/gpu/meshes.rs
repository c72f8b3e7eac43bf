//! Real meshes (pybullet data) load through the same loader and render cleanly.

use crate::common;

use ashlar::model::Scene;
use ashlar::render::render;

#[test]
fn pybullet_meshes_load_and_render() {
    let ctx = common::context(None);
    for name in ["bunny", "plane", "sphere_smooth", "textured_sphere_smooth"] {
        let mut scene = Scene::load(&common::asset(&format!("meshes/{name}.obj"))).unwrap();
        scene.output.size = [96, 96];
        let (frame, _) = render(&ctx, &scene).unwrap();
        let bg = &frame.rgba[..4];
        let covered = frame.rgba.chunks_exact(4).filter(|p| p != &bg).count();
        // A framed model fills a good part of the image.
        assert!(covered > 96 * 96 / 10, "{name}: only {covered} pixels drawn");
        if name == "bunny" {
            common::golden::check("bunny-96", &frame);
        }
    }
    common::finish(ctx);
}

#[test]
fn plane_names_a_missing_texture_as_a_warning() {
    let model = ashlar::asset::obj::load(&common::asset("meshes/plane.obj"), &Default::default()).unwrap();
    assert!(model.warnings.iter().any(|w| w.contains("cube.tga") && w.contains("plane.mtl:12")), "{:?}", model.warnings);
    // The GIF of the textured sphere is found (the seed's own example texture is brick.gif).
    let sphere = ashlar::asset::obj::load(&common::asset("meshes/textured_sphere_smooth.obj"), &Default::default()).unwrap();
    assert!(sphere.warnings.is_empty(), "{:?}", sphere.warnings);
    let kd = sphere.materials[0].map(ashlar::asset::mtl::MapKind::Kd).unwrap();
    assert!(kd.path.ends_with("checker_huge.gif") && kd.path.exists());
}
