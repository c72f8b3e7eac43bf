//! The scene-file loader on arbitrary bytes: none may panic.
//! Input: the bytes of `scene.toml`, in a folder that also holds a textured quad
//! (`quad.obj`, `quad.mtl`, `tex.png`), so `mesh = "quad.obj"` and `source = "tex.png"` load
//! them; the built-in meshes and procedural textures need no files.
#![no_main]

use std::path::PathBuf;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

const QUAD_OBJ: &str = "mtllib quad.mtl\nv -0.7 -0.7 0\nv 0.7 -0.7 0\nv 0.7 0.7 0\nv -0.7 0.7 0\n\
vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl brick\nf 1/1 2/2 3/3 4/4\n";
const QUAD_MTL: &str = "newmtl brick\nKd 1 1 1\nmap_Kd tex.png\n";

/// A 2x2 RGBA PNG (red, green / blue, white).
const TEX_PNG: &[u8] = &[
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x02,
    0x00, 0x00, 0x00, 0x02, 0x08, 0x06, 0x00, 0x00, 0x00, 0x72, 0xb6, 0x0d, 0x24, 0x00, 0x00, 0x00, 0x12, 0x49, 0x44, 0x41,
    0x54, 0x78, 0xda, 0x63, 0xf8, 0xcf, 0xc0, 0xf0, 0x1f, 0x0c, 0x81, 0x34, 0x18, 0x00, 0x00, 0x49, 0xc8, 0x09, 0xf7, 0x03,
    0xd9, 0x64, 0xf1, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
];

/// One folder for the whole run, made on the first input; only `scene.toml` changes.
fn dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("ashlar-fuzz-scene-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("make the fuzz folder");
        std::fs::write(dir.join("quad.obj"), QUAD_OBJ).expect("write quad.obj");
        std::fs::write(dir.join("quad.mtl"), QUAD_MTL).expect("write quad.mtl");
        std::fs::write(dir.join("tex.png"), TEX_PNG).expect("write tex.png");
        dir
    })
}

fuzz_target!(|data: &[u8]| {
    let path = dir().join("scene.toml");
    std::fs::write(&path, data).expect("write scene.toml");
    let _ = ashlar::Scene::load(&path);
});
