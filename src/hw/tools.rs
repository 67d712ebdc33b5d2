//! The tools of a target on `PATH`: whether they are installed, their versions, and running
//! one of them in a run directory.

use super::{flow, Target};
use crate::{Error, Result};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::{Mutex, OnceLock};

/// The install hint of a tool.
fn missing(tool: &flow::Tool) -> Error {
    Error::Invalid(format!(
        "{} not found on PATH (install: {})",
        tool.command, tool.install
    ))
}

/// A command on `PATH`, resolved to its file.
fn which(command: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(command))
        .find(|p| is_executable(p))
}

fn is_executable(p: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

/// Whether the tools of `target` are installed: a `PATH` lookup (no process is started).
/// The error names the first missing tool and how to install it.
pub fn tools_installed(target: Target) -> Result<()> {
    for t in flow::tools(target) {
        if which(t.command).is_none() {
            return Err(missing(t));
        }
    }
    Ok(())
}

/// The install hint of the tools of `target` (e.g. for a report that skips the columns).
pub fn install_hint(target: Target) -> String {
    flow::tools(target)
        .iter()
        .map(|t| t.install)
        .collect::<Vec<_>>()
        .join("; ")
}

/// A tool's version string (its first line of `--version` output), queried once per
/// process and path.
pub(super) fn tool_version(tool: &flow::Tool) -> Result<(PathBuf, String)> {
    static CACHE: OnceLock<Mutex<HashMap<PathBuf, String>>> = OnceLock::new();
    let path = which(tool.command).ok_or_else(|| missing(tool))?;
    let cache = CACHE.get_or_init(Default::default);
    if let Some(v) = cache.lock().expect("version cache").get(&path) {
        return Ok((path, v.clone()));
    }
    let o = Command::new(&path)
        .arg(tool.version_arg)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| Error::Invalid(format!("{}: cannot run it: {e}", path.display())))?;
    let text =
        String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
    let v = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .unwrap_or("")
        .to_string();
    if !o.status.success() || v.is_empty() {
        return Err(Error::Invalid(format!(
            "{} {}: no version (exit {:?})",
            path.display(),
            tool.version_arg,
            o.status.code()
        )));
    }
    cache
        .lock()
        .expect("version cache")
        .insert(path.clone(), v.clone());
    Ok((path, v))
}

/// Run a tool in `dir`, its output into `log` (the tool writes its own log with `-l`).
pub(super) fn run_tool(
    tool: &(flow::Tool, PathBuf, String),
    args: &[String],
    dir: &Path,
) -> Result<std::process::ExitStatus> {
    Command::new(&tool.1)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map_err(|e| {
            Error::Invalid(format!(
                "{} ({}): cannot run it: {e}",
                tool.0.command, tool.2
            ))
        })
}

pub(super) fn tool_error(tool: &(flow::Tool, PathBuf, String), log: &Path, what: &str) -> Error {
    Error::Invalid(format!(
        "{} ({}): {what} (log: {})",
        tool.0.command,
        tool.2,
        log.display()
    ))
}
