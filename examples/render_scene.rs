//! ashlar's own context: load a scene, render it, save it. `cargo run --example render_scene
//! -- examples/two-units.toml out.png`
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene = ashlar::Scene::load(std::path::Path::new(args.get(1).map_or("examples/two-units.toml", String::as_str)))?;
    let ctx = ashlar::Context::new(&ashlar::ContextOptions::default())?;
    let (frame, _timings) = ashlar::render(&ctx, &scene)?;
    image::save_buffer(args.get(2).map_or("scene.png", String::as_str), &frame.rgba, frame.width, frame.height, image::ExtendedColorType::Rgba8)?;
    Ok(())
}
