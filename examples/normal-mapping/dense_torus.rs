//! Writes the normal-mapping demo's dense mesh: ashlar's noise-displaced torus
//! (`ashlar_tools::dense_torus`) with its exact normals and wrapped UVs, as OBJ plus MTL.
//! `cargo run --release --example dense-torus -- OUT.obj [TRIANGLES]` (default 4,000,000).
use std::path::PathBuf;

use ashlar_tools::dense_torus::DenseTorus;
use ashlar_tools::obj_write::{obj_text, ObjWrite};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = PathBuf::from(args.get(1).map_or("dense.obj", String::as_str));
    let triangles: usize = args.get(2).map_or(Ok(4_000_000), |s| s.replace('_', "").parse())?;
    let torus = DenseTorus::with_triangles(triangles);
    let t = std::time::Instant::now();
    let mesh = torus.mesh();
    let made = t.elapsed();
    let mtl = out.with_extension("mtl");
    let mtl_name = mtl.file_name().and_then(|n| n.to_str()).ok_or("output name is not UTF-8")?.to_string();
    let header = format!(
        "# ashlar's demo torus: {}x{} cells, amplitude {}, {} octaves, seed {}\n",
        torus.major_segments, torus.minor_segments, torus.amplitude, torus.octaves, torus.seed
    );
    let names = [Some("torus".to_string())];
    let text = obj_text(
        &mesh,
        &ObjWrite { header: &header, mtllibs: std::slice::from_ref(&mtl_name), object: Some("torus"), material_names: &names, texcoords: true, normals: true, weld_positions: true },
    );
    ashlar::asset::write_atomic(&mtl, b"newmtl torus\nKa 0 0 0\nKd 0.8 0.8 0.8\nKs 0.25 0.25 0.25\nNs 32\nillum 2\n")?;
    ashlar::asset::write_atomic(&out, text.as_bytes())?;
    println!("wrote {} ({} triangles, made in {:.2} s, {:.0} MB)", out.display(), mesh.triangle_count(), made.as_secs_f64(), text.len() as f64 / 1e6);
    Ok(())
}
