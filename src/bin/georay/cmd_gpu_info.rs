//! `georay gpu-info`: the adapter, its limits and the backend `auto` resolves to.

use crate::device::Device;

/// Arguments of `georay gpu-info`.
#[derive(clap::Args)]
pub struct Args {
    /// Print a JSON object instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args, device: &Device) -> anyhow::Result<()> {
    let ctx = device.get()?;
    let auto = if ctx.is_cpu_adapter { "cpu (the only adapter is a CPU device)" } else { "gpu" };
    if args.json {
        let v = serde_json::json!({ "adapter": ctx.adapter, "auto_backend": if ctx.is_cpu_adapter { "cpu" } else { "gpu" } });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        let a = &ctx.adapter;
        println!("adapter        {}", a.name);
        println!("type           {}", a.device_type);
        println!("api            {}", a.backend);
        println!("driver         {}", a.driver);
        println!("max binding    {} MiB", a.max_storage_buffer_binding_size >> 20);
        println!("max buffer     {} MiB", a.max_buffer_size >> 20);
        println!("64-bit atomics {}", a.has_int64_atomic_min_max);
        println!("auto backend   {auto}");
    }
    Ok(())
}
