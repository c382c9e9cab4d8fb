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
    assert_eq!(wmr_app::render::SHADERS.len(), 4);
    for (name, src) in wmr_app::render::SHADERS {
        if let Err(e) = validate(src) {
            panic!("{name}:\n{e}");
        }
    }
    // Every file in shaders/ is embedded (none forgotten): the shared declarations in each, the
    // others one entry each.
    for (name, src) in wmr_app::render::SHADERS {
        assert!(src.starts_with(wmr_app::render::COMMON_WGSL), "{name}");
    }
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
    assert_eq!(on_disk, wmr_app::render::SHADERS.len() + 1);
}

#[test]
fn a_broken_shader_is_caught() {
    let src = "@fragment fn main() -> @location(0) vec4<f32> { return vec3<f32>(1.0); }";
    assert!(validate(src).is_err());
}

/// Byte offsets of a struct's members in `common.wgsl`, by naga's layout rules.
fn wgsl_offsets(name: &str) -> (Vec<(String, u32)>, u32) {
    let module = naga::front::wgsl::parse_str(wmr_app::render::COMMON_WGSL).unwrap();
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (handle, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("{name} is declared in common.wgsl"));
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("{name} is a struct")
    };
    assert_eq!(layouter[handle].size, *span);
    let offsets = members
        .iter()
        .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
        .collect();
    (offsets, *span)
}

#[test]
fn the_shared_vertex_layout_is_the_rust_one() {
    use std::mem::{offset_of, size_of};
    use wmr_app::draw::Vertex;
    let (offsets, size) = wgsl_offsets("Vertex");
    assert_eq!(size as usize, size_of::<Vertex>());
    let rust = [
        ("pos", offset_of!(Vertex, pos)),
        ("uv", offset_of!(Vertex, uv)),
        ("color", offset_of!(Vertex, color)),
        ("clip", offset_of!(Vertex, clip)),
    ];
    for ((wname, woff), (rname, roff)) in offsets.iter().zip(rust) {
        assert_eq!((wname.as_str(), *woff as usize), (rname, roff));
    }
    assert_eq!(offsets.len(), rust.len());
    let (params, _) = wgsl_offsets("Params");
    assert_eq!(params.len(), 10);
    assert_eq!(
        wmr_app::render::compute::PARAMS_WGSL_SIZE,
        wgsl_offsets("Params").1 as usize
    );
}
