//! A set written to a stream (`glint vectors --out -`): the manifest (and the coefficient
//! ROM) to files, the data to the stream.

use super::{coef_rom, generate, Manifest, Spec};
use crate::datapath::{Config, Pipeline};
use crate::error::{Error, Result};
use crate::report::write_atomic;
use std::io::Write;
use std::path::Path;

/// Generate a set for `config` and write its data to `out`, its manifest to `manifest` (and
/// a table coefficient's ROM beside it). The manifest's `data.file` is `-`: `glint verify`
/// regenerates the golden data from its config and checks it against the SHA-256.
///
/// The set is generated twice: once for its SHA-256, then, after the manifest (and ROM) have
/// been written atomically, into `out`. So the manifest exists before the first byte is
/// written (`glint vectors --out - --manifest M | glint verify --golden M --dut -` reads
/// `M` only after the first line arrives). The second pass must hash to the first's, or it
/// is an error.
pub fn stream_set(
    config: &Config,
    spec: &Spec,
    out: &mut dyn Write,
    manifest: &Path,
) -> Result<Manifest> {
    let p = Pipeline::new(config)?;
    let mut m = generate(&p, spec, |_| Ok(()))?;
    m.data.file = "-".into();
    let m = Manifest {
        manifest_sha256: String::new(),
        ..m
    }
    .sealed();
    let dir = match manifest.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    if let (Some(rom), Some(r)) = (coef_rom(&p), &m.coef_rom) {
        let path = dir.join(&r.file);
        let text = String::from_utf8(rom).expect("a hex ROM is ASCII");
        write_atomic(&path, &text).map_err(|e| Error::io(&path, e))?;
    }
    let text = serde_json::to_string_pretty(&m).expect("manifest serializes") + "\n";
    write_atomic(manifest, &text).map_err(|e| Error::io(manifest, e))?;
    let m2 = generate(&p, spec, |b| {
        out.write_all(b)
            .map_err(|e| Error::io("standard output", e))
    })?;
    out.flush().map_err(|e| Error::io("standard output", e))?;
    if m2.data.sha256 != m.data.sha256 {
        return Err(Error::Invalid(format!(
            "the streamed data hashes to {}, the manifest's pass to {} (generation is not reproducible)",
            m2.data.sha256, m.data.sha256
        )));
    }
    Ok(m)
}
