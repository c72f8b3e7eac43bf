//! The OBJ+MTL loader, triangulation (with generated normals) and obj2json on arbitrary bytes:
//! none may panic.
//! Input: OBJ bytes, optionally followed by a NUL and the bytes every MTL (and texture) read
//! returns, so one input drives both parsers.
#![no_main]

use std::path::Path;

use ashlar::asset::obj::{self, ObjOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (obj_bytes, mtl) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], Some(data[i + 1..].to_vec())),
        None => (data, None),
    };
    let read = |_: &Path| Ok(mtl.clone());
    if let Ok(model) = obj::parse(Path::new("fuzz/input.obj"), obj_bytes, &ObjOptions::default(), &read) {
        let _ = ashlar_tools::obj2json::convert(&model, false, true);
        let _ = ashlar_tools::obj2json::convert(&model, true, false);
        // The renderer's mesh: generated normals (smoothing groups, creases) for files without vn.
        let _ = ashlar::model::Mesh::from_obj(&model);
    }
});
