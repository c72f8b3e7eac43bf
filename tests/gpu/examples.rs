//! Every scene in `examples/` loads and renders validation-clean; the README shows these.

use crate::common;

use ashlar::model::Scene;
use ashlar::render::render;

#[test]
fn examples_render_to_their_goldens() {
    let ctx = common::context(None);
    let mut seen = 0;
    for entry in std::fs::read_dir(common::manifest_dir().join("examples")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        seen += 1;
        let mut scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        // Half size keeps the goldens small; the scene is otherwise as written.
        scene.output.size = scene.output.size.map(|s| s / 2);
        let (frame, _) = render(&ctx, &scene).unwrap();
        let name = path.file_stem().unwrap().to_string_lossy();
        common::golden::check(&format!("example-{name}"), &frame);
    }
    assert!(seen >= 3, "examples/ should hold at least three scenes");
    common::finish(ctx);
}
