//! Every WGSL shader parses and validates with naga, on the CPU: a shader error fails
//! `cargo test` on a machine without a GPU.

fn validate(src: &str) -> Result<(), String> {
    let module = naga::front::wgsl::parse_str(src).map_err(|e| e.emit_to_string(src))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string(src))?;
    Ok(())
}

#[test]
fn every_embedded_shader_validates() {
    assert_eq!(wmr::render::SHADERS.len(), 3);
    for (name, src) in wmr::render::SHADERS {
        if let Err(e) = validate(src) {
            panic!("{name}:\n{e}");
        }
    }
    // Every file in shaders/ is embedded (none forgotten).
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let on_disk = std::fs::read_dir(dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "wgsl")
        })
        .count();
    assert_eq!(on_disk, wmr::render::SHADERS.len());
}

#[test]
fn a_broken_shader_is_caught() {
    let src = "@fragment fn main() -> @location(0) vec4<f32> { return vec3<f32>(1.0); }";
    assert!(validate(src).is_err());
}
