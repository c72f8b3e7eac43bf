//! What a decoded scene will hold at its peak once uploaded, summed over everything it makes
//! and checked against the budget before any upload: each file is already checked as it is
//! decoded, but textures, environments, procedural sources and volumes that each fit could
//! add up past it. On lavapipe the device's memory is host memory, so both count.
//!
//! The cost model, bytes a texel of the format uploaded (b: 4 for 8-bit, 16 for f32 images,
//! 8 for a converted cube's half floats), all held at once, as the upload batch stages every
//! texture before one submit:
//! - an image file: its decoded texels, a copy in the upload format (`flip_y` or conversion),
//!   the staging buffer, and the image with its mip chain (4/3 b);
//! - a procedural source (checkerboard, bumps): its texels, staging, image: 10/3 b;
//! - a noise texture: made on the GPU, its R32F image with mips (4/3 × 4 bytes);
//! - an environment: its decoded source, staging for it, and the cube (4/3 × 6 faces);
//! - a raw volume: the file's bytes, staging and the 3D image with mips (8/7); a voxelised one its
//!   RGBA8 3D image with mips.
//!
//! Meshes are not counted here: the OBJ loader budgets them as it parses.

use std::collections::HashSet;
use std::path::Path;

use super::{EnvironmentImage, Scene, SolidStorage, Texture, TextureSource};
use crate::asset::image::Texels;
use crate::asset::{AssetError, MemoryBudget};

/// Terms shown by name in a refusal; the rest are summed into one.
const SHOWN: usize = 4;

/// One thing the scene makes: (bytes, what).
type Term = (u128, String);

/// Refuses, naming the largest terms, a scene whose uploads would pass `budget`.
pub(crate) fn check(scene: &Scene, path: &Path, budget: &MemoryBudget) -> Result<(), AssetError> {
    let mut terms: Vec<Term> = Vec::new();
    let mut seen = HashSet::new();
    if let Some(e) = &scene.environment {
        environment(e.image.as_deref(), e.face_size(), "the environment".into(), &mut seen, &mut terms);
    }
    for o in &scene.objects {
        for m in &o.mesh.materials {
            let maps = [m.normal_map.as_ref().map(|n| &n.texture), m.bump_map.as_ref().map(|b| &b.texture), m.displacement.as_ref().map(|d| &d.texture)];
            for t in m.units.iter().map(|u| &u.texture).chain(maps.into_iter().flatten()) {
                texture(t, &mut seen, &mut terms);
            }
            if let Some(env) = &m.environment {
                environment(env.image.as_deref(), env.face_size(), format!("material `{}`'s `refl`", m.name), &mut seen, &mut terms);
            }
            if let Some(s) = &m.solid {
                solid(&s.storage, &m.name, &mut terms);
            }
        }
    }
    let total: u128 = terms.iter().map(|t| t.0).sum();
    if total <= budget.bytes as u128 {
        return Ok(());
    }
    terms.sort_by_key(|t| std::cmp::Reverse(t.0));
    let mut parts: Vec<String> = terms.iter().take(SHOWN).map(|(b, what)| format!("{what} {}", show(*b))).collect();
    if terms.len() > SHOWN {
        let rest: u128 = terms[SHOWN..].iter().map(|t| t.0).sum();
        parts.push(format!("{} more {}", terms.len() - SHOWN, show(rest)));
    }
    let needed = u64::try_from(total).unwrap_or(u64::MAX);
    let err = crate::asset::BudgetError { what: "the scene's textures, environments and volumes once uploaded".into(), needed, limit: budget.bytes, origin: budget.origin, parts: parts.join(" + ") };
    Err(AssetError::new(path, None, err.to_string()))
}

fn show(b: u128) -> String {
    crate::asset::budget::bytes(u64::try_from(b).unwrap_or(u64::MAX))
}

/// A texture's source and its explicit levels, each distinct source once.
fn texture(t: &Texture, seen: &mut HashSet<String>, terms: &mut Vec<Term>) {
    for s in std::iter::once(&t.source).chain(&t.levels) {
        let key = match s {
            TextureSource::Image { image, .. } => format!("image {:p}", std::sync::Arc::as_ptr(image)),
            TextureSource::Texels { rgba, .. } => format!("texels {:p}", rgba.as_ptr()),
            other => format!("{other:?}"),
        };
        if !seen.insert(key) {
            continue;
        }
        let sq = |n: u32| n as u128 * n as u128;
        let (bytes, what) = match s {
            TextureSource::Image { path, image } => {
                let (texels, b) = match &image.texels {
                    Texels::Rgba8(_) => (image.width as u128 * image.height as u128, 4),
                    Texels::Rgba32F(_) => (image.width as u128 * image.height as u128, 16),
                };
                // Decoded, converted, staged, and on the GPU with mips.
                (texels * b * 13 / 3, path.display().to_string())
            }
            TextureSource::Texels { width, height, .. } => (*width as u128 * *height as u128 * 4 * 10 / 3, "texels".into()),
            TextureSource::Checkerboard { size, .. } => (sq(*size) * 4 * 10 / 3, format!("checkerboard {size}²")),
            TextureSource::NormalBumps { size, .. } | TextureSource::HeightBumps { size, .. } => (sq(*size) * 4 * 10 / 3, format!("bumps {size}²")),
            TextureSource::Noise { size, .. } => (sq(*size) * 4 * 4 / 3, format!("noise {size}²")),
            TextureSource::Solid(_) | TextureSource::File(_) => continue,
        };
        terms.push((bytes, what));
    }
}

/// An environment's decoded source, its staging and its cube with mips, each image once.
fn environment(image: Option<&EnvironmentImage>, face: Option<u32>, what: String, seen: &mut HashSet<String>, terms: &mut Vec<Term>) {
    let Some(image) = image else { return };
    if !seen.insert(format!("env {:p}", image as *const EnvironmentImage)) {
        return;
    }
    let n = face.unwrap_or(1) as u128;
    let held = image.held_bytes() as u128;
    let (staged, cube) = match image {
        EnvironmentImage::Faces(f) => (held, 6 * n * n * super::FaceBytes::texel_bytes(f.hdr) as u128),
        // Uploaded as 8-bit or half floats, converted into a half-float cube.
        EnvironmentImage::Equirect { image, hdr } => (image.texels.len() as u128 * if *hdr { 2 } else { 1 }, 6 * n * n * 8),
    };
    terms.push((held + staged + cube * 4 / 3, what));
}

/// A solid texture's volume, if it has one.
fn solid(storage: &SolidStorage, material: &str, terms: &mut Vec<Term>) {
    match storage {
        SolidStorage::Procedural => {}
        SolidStorage::Voxels { resolution } => terms.push(((*resolution as u128).pow(3) * 4 * 8 / 7, format!("material `{material}`'s baked volume"))),
        SolidStorage::Raw { path, size, format, .. } => {
            let bytes = size.iter().map(|&s| s as u128).product::<u128>() * format.bytes() as u128;
            terms.push((bytes * 2 + bytes * 8 / 7, path.display().to_string()));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Material, Mesh, Object, TextureUnit};

    fn scene_with(sources: Vec<TextureSource>) -> Scene {
        let mut mesh = Mesh::default();
        let mut m = Material::grey();
        m.units = sources.into_iter().map(|s| TextureUnit::new(Texture::new(s))).collect();
        mesh.materials.push(m);
        let mut scene = Scene::of_mesh("m".into(), mesh);
        scene.objects.push(Object::new("n".into(), Mesh::default()));
        scene
    }

    #[test]
    fn textures_each_within_the_budget_are_summed() {
        let board = |size| TextureSource::Checkerboard { size, rows: 2, cols: 2 };
        let budget = MemoryBudget::new(100 << 20, "test");
        // 2048² × 4 × 10/3 = 53 MiB each: one fits in 100 MiB, two do not.
        check(&scene_with(vec![board(2048)]), Path::new("s.toml"), &budget).unwrap();
        let e = check(&scene_with(vec![board(2048), board(2049)]), Path::new("s.toml"), &budget).unwrap_err().to_string();
        assert!(e.contains("s.toml") && e.contains("checkerboard 2049²") && e.contains("checkerboard 2048²") && e.contains("100.0 MiB"), "{e}");
        // The same source twice is uploaded once.
        check(&scene_with(vec![board(2048), board(2048)]), Path::new("s.toml"), &budget).unwrap();
    }
}
