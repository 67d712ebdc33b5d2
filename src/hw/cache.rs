//! The on-disk cache of results: one directory per key holding `result.json` and the logs.

use super::run::write;
use super::HwResult;
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// A fresh scratch directory inside `parent`.
pub(super) fn tempdir_in(parent: &Path) -> Result<PathBuf> {
    for i in 0..1000u32 {
        let d = parent.join(format!("run.{}.{i}", std::process::id()));
        match std::fs::create_dir(&d) {
            Ok(()) => return Ok(d),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(Error::io(&d, e)),
        }
    }
    Err(Error::Invalid(format!(
        "{}: cannot create a scratch directory",
        parent.display()
    )))
}

/// The names of the tools' logs (`*.log` files) in `dir`, sorted.
pub(super) fn log_files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".log"))
        .collect();
    v.sort();
    v
}

/// Remove the logs of an earlier run from `dir`.
pub(super) fn clear_logs(dir: &Path) {
    for l in log_files(dir) {
        let _ = std::fs::remove_file(dir.join(l));
    }
}

/// A cached result, its logs copied into `logs`; `None` if absent or unreadable.
pub(super) fn cache_get(entry: &Path, logs: &Path) -> Result<Option<HwResult>> {
    let Ok(text) = std::fs::read_to_string(entry.join("result.json")) else {
        return Ok(None);
    };
    let Ok(mut r) = serde_json::from_str::<HwResult>(&text) else {
        return Ok(None);
    };
    for l in log_files(entry) {
        let to = logs.join(&l);
        std::fs::copy(entry.join(&l), &to).map_err(|e| Error::io(&to, e))?;
    }
    r.cached = true;
    Ok(Some(r))
}

/// Store a result and its logs under `cache/key`, atomically (a scratch directory renamed).
pub(super) fn cache_put(cache: &Path, key: &str, r: &HwResult, logs: &Path) -> Result<()> {
    std::fs::create_dir_all(cache).map_err(|e| Error::io(cache, e))?;
    let tmp = tempdir_in(cache)?;
    let fill = || -> Result<()> {
        let json = serde_json::to_string_pretty(r).expect("serializable");
        write(&tmp.join("result.json"), json.as_bytes())?;
        for l in log_files(logs) {
            let to = tmp.join(&l);
            std::fs::copy(logs.join(&l), &to).map_err(|e| Error::io(&to, e))?;
        }
        Ok(())
    };
    let res = fill().and_then(|()| {
        let dest = cache.join(key);
        match std::fs::rename(&tmp, &dest) {
            Ok(()) => Ok(()),
            // Another process stored the same key first: keep theirs.
            Err(_) if dest.join("result.json").exists() => Ok(()),
            Err(e) => Err(Error::io(&dest, e)),
        }
    });
    let _ = std::fs::remove_dir_all(&tmp);
    res
}
