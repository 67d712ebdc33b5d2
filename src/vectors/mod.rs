//! Golden test vectors: generation (`glint vectors`), the manifest, verification of a DUT's
//! results (`glint verify`) and the regression check of committed sets (`glint check`).
//!
//! A set is `NAME.hex` (or `.csv`/`.jsonl`) plus the manifest `NAME.json` (and, for a table
//! coefficient, the ROM `NAME.coef.hex`). Its content is a pure function of the manifest's
//! config, count, seed, format and flags: the hard cases of the pipeline first, then seeded
//! random inputs, 7 in 8 of them drawn from the lit part of the lobe (d = 1 − x < 16/n; 6 in
//! 8 concentrated towards the peak so that most lobes are not rounded to 0), or
//! with `exhaustive` every x code × every n (× every N·L code).
//!
//! Outputs come from [`crate::kernel::Kernel::eval`] (taps from [`Pipeline::eval`]); chunks
//! are generated and formatted in parallel and written in order.

mod check;
mod gen;
pub mod hex;
mod layout;
mod verify;

pub use check::{check_dir, check_set, CheckReport};
pub use gen::{SplitMix64, MAX_EXHAUSTIVE};
pub use layout::{Field, Layout, VecFormat};
pub use verify::{verify, DutFields, VerifyReport};

use crate::datapath::{CoefForm, Config, Pipeline};
use crate::error::{Error, Result};
use crate::kernel::Kernel;
use gen::{class_names, exhaustive_count, Plan, CHUNK};
use hex::{write_hex_lines, Column};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// What to generate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Spec {
    /// Total number of vectors (hard cases included); ignored when `exhaustive`.
    pub count: u64,
    /// Every x code × every n (× every N·L code) instead of hard cases + random.
    pub exhaustive: bool,
    /// Seed of the random part.
    pub seed: u64,
    /// Add every stage's output as a field.
    pub taps: bool,
    /// The text format of the data file.
    pub format: VecFormat,
}

impl Default for Spec {
    fn default() -> Spec {
        Spec {
            count: 100_000,
            exhaustive: false,
            seed: 1,
            taps: false,
            format: VecFormat::Readmemh,
        }
    }
}

/// The number of vectors of one coverage class.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Coverage {
    /// The class name (`corner`, `clamp-edge`, `tie-<stage>`, `random-lit`, `random-uniform`, `exhaustive`).
    pub class: String,
    /// Vectors of the class.
    pub count: u64,
}

/// A file of the set and its SHA-256 (lowercase hex).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileRef {
    /// The file name, relative to the manifest's directory.
    pub file: String,
    /// Its SHA-256, lowercase hex.
    pub sha256: String,
}

/// What the reference RTL needs to run the set: `tb_cs16` parameters (`NAME=VALUE` for
/// `hdl_ref/run_*.sh`; `COEF_ROM` is relative to the manifest's directory) and the latency.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rtl {
    /// Parameter name → value, ready for `NAME=VALUE`.
    pub params: BTreeMap<String, String>,
    /// Cycles from an accepted input to its output (6 + has nl + has coef).
    pub latency: u32,
}

/// The manifest `NAME.json` of a vector set.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// The glint version that wrote the set.
    pub glint_version: String,
    /// The full normalized datapath config.
    pub config: Config,
    /// The text format of the data file.
    pub format: VecFormat,
    /// The data file (in the manifest's directory) and its SHA-256.
    pub data: FileRef,
    /// Number of vectors (lines; the csv header is not counted).
    pub count: u64,
    /// Seed of the random part.
    pub seed: u64,
    /// Every input code instead of hard cases + random.
    pub exhaustive: bool,
    /// Every stage's output is a field.
    pub taps: bool,
    /// Packed width of a vector in bits, and hex digits per `readmemh` line.
    pub width: u32,
    /// ⌈width / 4⌉.
    pub hex_digits: u32,
    /// The fields, MSB first.
    pub fields: Vec<Field>,
    /// In the order the classes appear in the file (hard cases first).
    pub coverage: Vec<Coverage>,
    /// What `hdl_ref/tb_cs16.v` needs to run the set.
    pub rtl: Rtl,
    /// The coefficient ROM (1009 lines, line i = c(16 + i)) for a table coefficient.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coef_rom: Option<FileRef>,
}

impl Manifest {
    /// Read a manifest file (one-line error naming the file).
    pub fn load(path: &Path) -> Result<Manifest> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| {
            Error::Invalid(format!(
                "{}: not a glint vector manifest: {e}",
                path.display()
            ))
        })
    }

    /// The spec that regenerates this set.
    pub fn spec(&self) -> Spec {
        Spec {
            count: self.count,
            exhaustive: self.exhaustive,
            seed: self.seed,
            taps: self.taps,
            format: self.format,
        }
    }

    /// The layout of its vectors.
    pub fn layout(&self) -> Layout {
        let width = self.fields.iter().map(|f| f.width).sum();
        Layout {
            fields: self.fields.clone(),
            width,
        }
    }
}

fn sha_hex(h: Sha256) -> String {
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of bytes, lowercase hex.
///
/// ```
/// assert_eq!(glint::vectors::sha256_hex(b"abc"),
///     "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
/// ```
pub fn sha256_hex(bytes: &[u8]) -> String {
    let mut h = Sha256::new();
    h.update(bytes);
    sha_hex(h)
}

/// The `tb_cs16` parameters of a pipeline and a layout (see `hdl_ref/README.md`).
pub fn rtl_params(
    p: &Pipeline,
    layout: &Layout,
    rom_file: Option<&str>,
) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        m.insert(k.to_string(), v);
    };
    put("F_IN", p.f_in.to_string());
    put("F_MUL", p.f_mul.to_string());
    put("RND_MUL", p.mul.round.rtl_code().to_string());
    for (k, s) in p.sq.iter().enumerate() {
        put(&format!("F_SQ{}", k + 1), s.to.to_string());
        put(&format!("RND_SQ{}", k + 1), s.round.rtl_code().to_string());
    }
    put("HAS_NL", (p.nl.is_some() as u32).to_string());
    if let Some(s) = &p.nl {
        put("F_NLIN", s.input_frac.to_string());
        put("F_NL", s.frac.to_string());
        put("RND_NL", s.round.rtl_code().to_string());
    }
    put("HAS_COEF", (p.coef.is_some() as u32).to_string());
    if let Some(c) = &p.coef {
        put("C_FRAC", c.coef.format.frac.to_string());
        put("C_INT", c.coef.format.int.to_string());
        match &c.coef.form {
            CoefForm::Linear { a, b } => {
                put("COEF_KIND", "0".into());
                put("COEF_A", a.to_string());
                put("COEF_B", b.to_string());
            }
            CoefForm::Table => {
                put("COEF_KIND", "1".into());
                put("COEF_ROM", rom_file.unwrap_or("coef_rom.hex").to_string());
            }
        }
        put("F_OUT", c.out.frac.to_string());
        put("I_OUT", c.out.int.to_string());
        put("RND_OUT", c.round.rtl_code().to_string());
        put("OVF_OUT", c.overflow.rtl_code().to_string());
    }
    let lsb = |n: &str| layout.field(n).map(|f| f.lsb);
    let lobe = layout.field("lobe").unwrap();
    put("OUT_LSB", lsb("out").unwrap().to_string());
    put("LOBE_LSB", lobe.lsb.to_string());
    put(
        "NL_LSB",
        lsb("nl").unwrap_or(lobe.lsb + lobe.width).to_string(),
    );
    put("N_LSB", lsb("n").unwrap().to_string());
    put("X_LSB", lsb("x").unwrap().to_string());
    put("VEC_W", layout.width.to_string());
    m
}

/// The coefficient ROM file of a table coefficient: 1009 lines, line i = c(16 + i) in hex.
pub fn coef_rom(p: &Pipeline) -> Option<Vec<u8>> {
    let c = p.coef.as_ref()?;
    if c.coef.form != CoefForm::Table {
        return None;
    }
    let table: Vec<u64> = c.coef.table.iter().map(|&v| v as u64).collect();
    let mut buf = Vec::new();
    write_hex_lines(&[Column::new(&table, c.coef.format.width())], &mut buf);
    Some(buf)
}

/// The name a set's files get: the config name, which must be a plain file name.
fn set_name(cfg: &Config) -> Result<&str> {
    let n = cfg.name.as_str();
    let ok = !n.is_empty()
        && n != "."
        && n != ".."
        && n.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | '+'));
    if ok {
        Ok(n)
    } else {
        Err(Error::Invalid(format!(
            "config name '{n}' cannot be a file name (allowed: letters, digits, - _ . +)"
        )))
    }
}

/// Generate the data of a set and feed it, in order, to `sink`; returns the manifest (with
/// the data file's SHA-256, without writing anything).
///
/// ```
/// use glint::{datapath::{Config, Pipeline}, vectors::{generate, Spec}};
/// let p = Pipeline::new(&Config::preset("q8").unwrap()).unwrap();
/// let mut bytes = Vec::new();
/// let m = generate(&p, &Spec { count: 5000, ..Spec::default() }, |b| {
///     bytes.extend_from_slice(b);
///     Ok(())
/// }).unwrap();
/// assert_eq!(bytes.iter().filter(|&&b| b == b'\n').count(), 5000);
/// assert_eq!(m.coverage.iter().map(|c| c.count).sum::<u64>(), 5000);
/// assert_eq!(m.data.sha256, glint::vectors::sha256_hex(&bytes));
/// ```
pub fn generate(
    p: &Pipeline,
    spec: &Spec,
    mut sink: impl FnMut(&[u8]) -> Result<()>,
) -> Result<Manifest> {
    let cfg = p.config().clone();
    let name = set_name(&cfg)?.to_string();
    let layout = Layout::new(p, spec.taps);
    let (plan, count) = if spec.exhaustive {
        let c = exhaustive_count(p);
        if c > MAX_EXHAUSTIVE {
            return Err(Error::Invalid(format!(
                "--exhaustive would write {c} vectors for config {name}, more than the limit of {MAX_EXHAUSTIVE} (2^28); use --count"
            )));
        }
        (Plan::Exhaustive, c)
    } else {
        if spec.count > MAX_EXHAUSTIVE {
            return Err(Error::Invalid(format!(
                "--count {} is more than the limit of {MAX_EXHAUSTIVE} (2^28) vectors per set; split it into several sets with different --seed",
                spec.count
            )));
        }
        let hard = p.hard_cases();
        if spec.count < hard.len() as u64 {
            return Err(Error::Invalid(format!(
                "--count {} is smaller than the {} hard cases of config {name} (allowed: at least {})",
                spec.count,
                hard.len(),
                hard.len()
            )));
        }
        (
            Plan::Sampled {
                hard,
                seed: spec.seed,
            },
            spec.count,
        )
    };
    let names = class_names(match &plan {
        Plan::Sampled { hard, .. } => hard,
        Plan::Exhaustive => &[],
    });
    let kernel = Kernel::new(p);
    let mut hasher = Sha256::new();
    let mut class_counts = vec![0u64; names.len()];
    if spec.format == VecFormat::Csv {
        let header: Vec<&str> = layout.fields.iter().map(|f| f.name.as_str()).collect();
        let line = format!("{}\n", header.join(","));
        hasher.update(line.as_bytes());
        sink(line.as_bytes())?;
    }
    let chunks = count.div_ceil(CHUNK as u64);
    let group = (rayon::current_num_threads() as u64 * 2).max(2);
    let mut c0 = 0;
    while c0 < chunks {
        let c1 = (c0 + group).min(chunks);
        let parts: Vec<(Vec<u8>, Vec<u64>)> = (c0..c1)
            .into_par_iter()
            .map(|c| {
                let start = c * CHUNK as u64;
                let len = (count - start).min(CHUNK as u64) as usize;
                let inp = plan.chunk(p, &names, start, len);
                let mut counts = vec![0u64; names.len()];
                for &k in &inp.class {
                    counts[k as usize] += 1;
                }
                (format_chunk(&kernel, &layout, spec, &inp), counts)
            })
            .collect();
        for (bytes, counts) in parts {
            hasher.update(&bytes);
            sink(&bytes)?;
            for (t, c) in class_counts.iter_mut().zip(counts) {
                *t += c;
            }
        }
        c0 = c1;
    }
    let coverage = names
        .into_iter()
        .zip(class_counts)
        .filter(|(_, c)| *c > 0)
        .map(|(class, count)| Coverage { class, count })
        .collect();
    let rom = coef_rom(p);
    let rom_name = format!("{name}.coef.hex");
    let coef_rom = rom.as_ref().map(|r| FileRef {
        file: rom_name.clone(),
        sha256: sha256_hex(r),
    });
    let latency = 6 + p.nl.is_some() as u32 + p.coef.is_some() as u32;
    Ok(Manifest {
        glint_version: env!("CARGO_PKG_VERSION").to_string(),
        config: cfg,
        format: spec.format,
        data: FileRef {
            file: format!("{name}.{}", spec.format.extension()),
            sha256: sha_hex(hasher),
        },
        count,
        seed: spec.seed,
        exhaustive: spec.exhaustive,
        taps: spec.taps,
        width: layout.width,
        hex_digits: layout.hex_digits(),
        fields: layout.fields.clone(),
        coverage,
        rtl: Rtl {
            params: rtl_params(p, &layout, rom.as_ref().map(|_| rom_name.as_str())),
            latency,
        },
        coef_rom,
    })
}

/// Evaluate and format one chunk of inputs.
fn format_chunk(k: &Kernel, layout: &Layout, spec: &Spec, inp: &gen::Inputs) -> Vec<u8> {
    let len = inp.x.len();
    let p = k.pipeline();
    let (mut lobe, mut out) = (vec![0u64; len], vec![0u64; len]);
    let nl = p.nl.as_ref().map(|_| inp.nl.as_slice());
    k.eval(&inp.x, &inp.n, nl, &mut lobe, &mut out);
    // columns in layout order
    let mut cols: Vec<Vec<u64>> = Vec::with_capacity(layout.fields.len());
    let ntaps = layout.fields.len() - 4 - p.nl.is_some() as usize;
    if ntaps > 0 {
        let mut taps = vec![Vec::with_capacity(len); ntaps];
        for i in 0..len {
            let t = p
                .eval(inp.x[i], inp.n[i] as u32, nl.map(|v| v[i]))
                .expect("generated inputs are in range");
            for (col, tap) in taps.iter_mut().zip(&t.taps) {
                col.push(tap.bits as u64);
            }
        }
        cols.extend(taps);
    }
    cols.push(inp.x.clone());
    cols.push(inp.n.iter().map(|&n| n as u64).collect());
    if p.nl.is_some() {
        cols.push(inp.nl.clone());
    }
    cols.push(lobe);
    cols.push(out);
    let mut buf = Vec::with_capacity(len * (layout.hex_digits() as usize + 1));
    match spec.format {
        VecFormat::Readmemh => {
            let c: Vec<Column> = cols
                .iter()
                .zip(&layout.fields)
                .map(|(c, f)| Column::new(c, f.width))
                .collect();
            write_hex_lines(&c, &mut buf);
        }
        VecFormat::Csv => decimal_lines(&cols, |_| String::new(), ("", "\n"), &mut buf),
        VecFormat::Jsonl => {
            let key = |j: usize| format!("\"{}\":", layout.fields[j].name);
            decimal_lines(&cols, key, ("{", "}\n"), &mut buf)
        }
    }
    buf
}

/// One line per row of decimal values separated by `,`, each after its `key`, the line
/// between `open` and `close` (csv and jsonl).
fn decimal_lines(
    cols: &[Vec<u64>],
    key: impl Fn(usize) -> String,
    (open, close): (&str, &str),
    buf: &mut Vec<u8>,
) {
    let keys: Vec<String> = (0..cols.len()).map(key).collect();
    let rows = cols.first().map_or(0, |c| c.len());
    for i in 0..rows {
        buf.extend_from_slice(open.as_bytes());
        for (j, (col, k)) in cols.iter().zip(&keys).enumerate() {
            if j > 0 {
                buf.push(b',');
            }
            let _ = write!(buf, "{k}{}", col[i]);
        }
        buf.extend_from_slice(close.as_bytes());
    }
}

/// Files written atomically: each goes to a temporary file in the same directory and is
/// renamed into place only when everything was written; on error the temporaries are removed.
struct Staged {
    tmp: Vec<(PathBuf, PathBuf)>,
}

impl Staged {
    fn tmp_path(dir: &Path, name: &str) -> PathBuf {
        dir.join(format!(".{name}.tmp{}", std::process::id()))
    }
    fn rollback(&self) {
        for (t, _) in &self.tmp {
            let _ = std::fs::remove_file(t);
        }
    }
    fn commit(self) -> Result<()> {
        for (t, f) in &self.tmp {
            if let Err(e) = std::fs::rename(t, f) {
                self.rollback();
                return Err(Error::io(f, e));
            }
        }
        Ok(())
    }
}

/// Generate a set for `config` into `dir` (created if missing): the data file, the
/// coefficient ROM (table coefficients) and the manifest, all written atomically (the
/// manifest last). Returns the manifest.
pub fn write_set(config: &Config, spec: &Spec, dir: &Path) -> Result<Manifest> {
    let p = Pipeline::new(config)?;
    let name = set_name(p.config())?.to_string();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let data_path = dir.join(format!("{name}.{}", spec.format.extension()));
    let tmp = Staged::tmp_path(dir, &format!("{name}.{}", spec.format.extension()));
    let mut staged = Staged {
        tmp: vec![(tmp.clone(), data_path)],
    };
    let r = (|| -> Result<Manifest> {
        let f = std::fs::File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
        let m = generate(&p, spec, |b| w.write_all(b).map_err(|e| Error::io(&tmp, e)))?;
        w.flush().map_err(|e| Error::io(&tmp, e))?;
        if let (Some(rom), Some(r)) = (coef_rom(&p), &m.coef_rom) {
            let t = Staged::tmp_path(dir, &r.file);
            staged.tmp.push((t.clone(), dir.join(&r.file)));
            std::fs::write(&t, rom).map_err(|e| Error::io(&t, e))?;
        }
        let mpath = dir.join(format!("{name}.json"));
        let t = Staged::tmp_path(dir, &format!("{name}.json"));
        staged.tmp.push((t.clone(), mpath));
        let text = serde_json::to_string_pretty(&m).expect("manifest serializes") + "\n";
        std::fs::write(&t, text).map_err(|e| Error::io(&t, e))?;
        Ok(m)
    })();
    match r {
        Ok(m) => {
            staged.commit()?;
            Ok(m)
        }
        Err(e) => {
            staged.rollback();
            Err(e)
        }
    }
}
