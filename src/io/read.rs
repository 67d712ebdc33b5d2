//! Bounded reads of input files (see the [module docs](super)).

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

/// The size limit of a config, scene, manifest or sweep-state file (bytes).
pub const MAX_TEXT_FILE: u64 = 16 << 20;

/// The longest line a vector file (golden, DUT, csv, jsonl) may have, in bytes.
pub const MAX_LINE: usize = 64 << 10;

/// Open `path` for reading, refusing anything but a regular file (a directory, a device such
/// as `/dev/zero`, a FIFO or a socket); `what` names the file in the error. Returns the file
/// and its length.
pub fn open_regular(path: &Path, what: &str) -> Result<(File, u64)> {
    let f =
        File::open(path).map_err(|e| Error::Invalid(format!("{what} {}: {e}", path.display())))?;
    let meta = f
        .metadata()
        .map_err(|e| Error::Invalid(format!("{what} {}: {e}", path.display())))?;
    if !meta.is_file() {
        return Err(Error::Invalid(format!(
            "{what} {}: not a regular file (allowed: a regular file, not a directory or device)",
            path.display()
        )));
    }
    Ok((f, meta.len()))
}

/// Read a whole regular file of at most `limit` bytes as text (the error names the file and
/// the limit).
///
/// ```
/// let d = tempfile::tempdir().unwrap();
/// let p = d.path().join("a.json");
/// std::fs::write(&p, "{}").unwrap();
/// assert_eq!(glint::io::read::read_text(&p, "config", 10).unwrap(), "{}");
/// assert!(glint::io::read::read_text(&p, "config", 1).is_err());
/// assert!(glint::io::read::read_text("/dev/zero".as_ref(), "config", 10).is_err());
/// ```
pub fn read_text(path: &Path, what: &str, limit: u64) -> Result<String> {
    let (f, len) = open_regular(path, what)?;
    let too_big = || {
        Error::Invalid(format!(
            "{what} {}: larger than the limit of {limit} bytes",
            path.display()
        ))
    };
    if len > limit {
        return Err(too_big());
    }
    let mut s = String::new();
    f.take(limit + 1)
        .read_to_string(&mut s)
        .map_err(|e| Error::Invalid(format!("{what} {}: {e}", path.display())))?;
    if s.len() as u64 > limit {
        return Err(too_big());
    }
    Ok(s)
}

/// The lines of a vector file, read one at a time (constant memory): raw lines
/// ([`Lines::next_raw`]) or the non-empty ones with `//` comments stripped
/// ([`Lines::next_vector`]), each at most [`MAX_LINE`] bytes.
pub struct Lines<R> {
    r: R,
    buf: Vec<u8>,
    line: usize,
    what: String,
    /// Whether the last line read ended with `\n` (only the last line of a file may not).
    pub newline: bool,
}

impl<R: Read> Lines<BufReader<R>> {
    /// Lines of `r`; `what` names the file in errors.
    pub fn new(r: R, what: String) -> Self {
        Lines {
            r: BufReader::with_capacity(1 << 16, r),
            buf: Vec::new(),
            line: 0,
            what,
            newline: true,
        }
    }
}

impl<R: BufRead> Lines<R> {
    /// The next line (without its `\n`) and its 1-based number; `None` at the end.
    pub fn next_raw(&mut self) -> Result<Option<(usize, &[u8])>> {
        self.buf.clear();
        let n = (&mut self.r)
            .take(MAX_LINE as u64 + 1)
            .read_until(b'\n', &mut self.buf)
            .map_err(|e| Error::Invalid(format!("{}: {e}", self.what)))?;
        if n == 0 {
            return Ok(None);
        }
        self.line += 1;
        self.newline = self.buf.last() == Some(&b'\n');
        if self.newline {
            self.buf.pop();
        } else if self.buf.len() > MAX_LINE {
            return Err(Error::Invalid(format!(
                "{} line {}: longer than {MAX_LINE} bytes",
                self.what, self.line
            )));
        }
        Ok(Some((self.line, &self.buf)))
    }

    /// The next non-empty line with `//` comments stripped and blanks trimmed.
    pub fn next_vector(&mut self) -> Result<Option<(usize, &[u8])>> {
        loop {
            let (ln, range) = match self.next_raw()? {
                None => return Ok(None),
                Some((ln, l)) => {
                    let end = l.windows(2).position(|w| w == b"//").unwrap_or(l.len());
                    let s = &l[..end];
                    let start = s.len() - s.trim_ascii_start().len();
                    let stop = s.trim_ascii_end().len();
                    (ln, start..stop.max(start))
                }
            };
            if !range.is_empty() {
                return Ok(Some((ln, &self.buf[range])));
            }
        }
    }

    /// The inner reader.
    pub fn into_inner(self) -> R {
        self.r
    }
}
