//! Every compute shader parses and validates with naga, no GPU needed; the table covers shaders/.

use georay::kernels::SHADERS;

#[test]
fn every_wgsl_file_validates_with_naga() {
    for (name, source) in SHADERS {
        let module = naga::front::wgsl::parse_str(source)
            .unwrap_or_else(|e| panic!("{name}.wgsl: {}", e.emit_to_string(source)));
        let mut validator =
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all());
        validator.validate(&module).unwrap_or_else(|e| panic!("{name}.wgsl invalid: {e:?}"));
        assert!(
            module.entry_points.iter().any(|ep| ep.name == *name),
            "{name}.wgsl must have an entry point named {name} (file stem = kernel name)"
        );
    }
}

#[test]
fn shader_table_lists_every_file_in_shaders_folder() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "wgsl").then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = SHADERS.iter().map(|(n, _)| n.to_string()).collect();
    listed.sort();
    assert_eq!(on_disk, listed, "kernels::SHADERS must list every shaders/*.wgsl");
}
