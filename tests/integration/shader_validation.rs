//! Every compute shader parses and validates with naga, no GPU needed, under the capabilities the
//! device is asked for; the table covers shaders/.

use georay::kernels::SHADERS;
use naga::valid::{Capabilities, ValidationFlags, Validator};

/// What every device offers: no optional shader capability.
const BASELINE: Capabilities = Capabilities::empty();
/// What `GpuContext::new` requests when the adapter has it (wgpu::Features::SHADER_INT64 |
/// SHADER_INT64_ATOMIC_MIN_MAX, keep in sync with src/gpu/context.rs), as naga capabilities.
const INT64_ATOMICS: Capabilities = Capabilities::SHADER_INT64.union(Capabilities::SHADER_INT64_ATOMIC_MIN_MAX);
/// Kernels that need 64-bit atomicMin (depth << 32 | index), directly or through an include; every
/// other kernel must validate on the baseline.
const NEEDS_INT64_ATOMICS: &[&str] = &["splat_depth_index"];

fn parse(name: &str, source: &str) -> naga::Module {
    naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{name}.wgsl: {}", e.emit_to_string(source)))
}

fn validate(module: &naga::Module, capabilities: Capabilities) -> Result<(), String> {
    let mut validator = Validator::new(ValidationFlags::all(), capabilities);
    validator.validate(module).map(|_| ()).map_err(|e| format!("{:?}", e.into_inner()))
}

#[test]
fn every_wgsl_file_validates_with_the_capabilities_it_needs() {
    for (name, source) in SHADERS {
        let module = parse(name, source);
        let capabilities = if NEEDS_INT64_ATOMICS.contains(name) { BASELINE | INT64_ATOMICS } else { BASELINE };
        validate(&module, capabilities).unwrap_or_else(|e| panic!("{name}.wgsl invalid with {capabilities:?}: {e}"));
        assert!(
            module.entry_points.iter().any(|ep| ep.name == *name),
            "{name}.wgsl must have an entry point named {name} (file stem = kernel name)"
        );
    }
}

#[test]
fn int64_atomic_shaders_fail_validation_without_int64_atomics() {
    for name in NEEDS_INT64_ATOMICS {
        let (_, source) = SHADERS.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("{name} not in SHADERS"));
        let module = parse(name, source);
        assert!(validate(&module, BASELINE).is_err(), "{name}.wgsl validates without 64-bit atomics");
        assert!(validate(&module, Capabilities::SHADER_INT64).is_err(), "{name}.wgsl needs atomic min/max too");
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
