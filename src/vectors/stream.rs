//! A set written to a stream (`glint vectors --out -`): the manifest (and the coefficient
//! ROM) to files, the data to the stream.

use super::{coef_rom, generate, Manifest, Spec};
use crate::datapath::{Config, Pipeline};
use crate::error::{Error, Result};
use crate::io::commit::FileSet;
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
    let name = manifest
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| Error::Invalid(format!("{}: no file name", manifest.display())))?;
    // the ROM and the manifest are one set: committed together, or neither
    let mut set = FileSet::begin(dir)?;
    if let (Some(rom), Some(r)) = (coef_rom(&p), &m.coef_rom) {
        set.add(&r.file, &rom)?;
    }
    let text = serde_json::to_string_pretty(&m).expect("manifest serializes") + "\n";
    set.add(name, text.as_bytes())?;
    set.commit()?;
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
