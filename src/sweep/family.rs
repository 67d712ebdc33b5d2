//! Families: base configs expanded over word widths × rounding modes.

use crate::datapath::Config;
use crate::error::{Error, Result};
use crate::format::Round;

/// Every base expanded by [`expand`], in order; an error when two members share a name (their
/// rows, replay lines and `configs/NAME.json` would be confused).
///
/// ```
/// use glint::{datapath::Config, sweep::expand_bases};
/// let q = |n| Config::preset(n).unwrap();
/// assert_eq!(expand_bases(&[q("q8"), q("q12")], Some(&[8, 10]), None).unwrap().len(), 4);
/// let e = expand_bases(&[q("q8"), q("q8")], None, None).unwrap_err();
/// assert!(e.to_string().contains("'q8' twice"), "{e}");
/// ```
pub fn expand_bases(
    bases: &[Config],
    widths: Option<&[u32]>,
    roundings: Option<&[Round]>,
) -> Result<Vec<Config>> {
    let out: Vec<Config> = bases
        .iter()
        .flat_map(|b| expand(b, widths, roundings))
        .collect();
    check_unique(&out)?;
    Ok(out)
}

/// Expand a base config into a family: every `width` (all stages' fraction bits, including
/// the input, N·L and output; the coefficient constants follow the output width unless the
/// base fixes them) × every `rounding` (all rounding stages; the constants' rounding is kept).
/// `None` keeps the base's widths or roundings. Names are `BASE-wW-ROUND`.
///
/// ```
/// use glint::{datapath::Config, format::Round, sweep::expand};
/// let f = expand(&Config::preset("q16").unwrap(), Some(&[8, 12]), Some(&[Round::HalfEven]));
/// assert_eq!(f.len(), 2);
/// assert_eq!(f[1].name, "q16-w12-half-even");
/// assert!(f[1].square.iter().all(|s| s.frac == 12 && s.round == Round::HalfEven));
/// assert_eq!(expand(&Config::preset("q8").unwrap(), None, None)[0].name, "q8");
/// ```
pub fn expand(base: &Config, widths: Option<&[u32]>, roundings: Option<&[Round]>) -> Vec<Config> {
    let ws: Vec<Option<u32>> = match widths {
        Some(w) => w.iter().map(|&w| Some(w)).collect(),
        None => vec![None],
    };
    let rs: Vec<Option<Round>> = match roundings {
        Some(r) => r.iter().map(|&r| Some(r)).collect(),
        None => vec![None],
    };
    let mut out = Vec::new();
    for &w in &ws {
        for &r in &rs {
            let mut c = base.clone();
            let mut name = base.name.clone();
            if let Some(w) = w {
                name.push_str(&format!("-w{w}"));
                c.input.frac = w;
                c.mul.frac = w;
                for s in &mut c.square {
                    s.frac = w;
                }
                if let Some(nl) = c.nl.as_mut() {
                    nl.input_frac = w;
                    nl.frac = w;
                }
                if let Some(cm) = c.coef_mul.as_mut() {
                    cm.frac = w;
                }
            }
            if let Some(r) = r {
                name.push_str(&format!("-{}", r.name()));
                c.mul.round = r;
                for s in &mut c.square {
                    s.round = r;
                }
                if let Some(nl) = c.nl.as_mut() {
                    nl.round = r;
                }
                if let Some(cm) = c.coef_mul.as_mut() {
                    cm.round = r;
                }
            }
            c.name = name;
            out.push(c);
        }
    }
    out
}

/// Most configs one family may have (a `--vary` product beyond it is an error).
pub const MAX_FAMILY: usize = 4096;

/// One step of a key path: an object key or an array index.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

/// One axis of a family: a key path of the config's JSON (`square[3].frac`, `mul.round`,
/// `coef`) and the values it takes, from `KEY=A..=B`, `KEY=A..B` or `KEY=V1,V2,…` (numbers,
/// `true`/`false`, else strings). Several axes form their Cartesian product ([`vary`]).
///
/// ```
/// use glint::{datapath::Config, sweep::{vary, Vary}};
/// let axes = [Vary::parse("square[3].frac=12..=14").unwrap(), Vary::parse("mul.round=trunc,half-up").unwrap()];
/// let f = vary(&[Config::preset("q16").unwrap()], &axes).unwrap();
/// assert_eq!(f.len(), 6);
/// assert_eq!(f[0].name, "q16-square3.frac=12-mul.round=trunc");
/// assert_eq!((f[5].square[3].frac, f[5].mul.round.name()), (14, "half-up"));
/// let e = vary(&[Config::preset("q16").unwrap()], &[Vary::parse("sqare.frac=1,2").unwrap()]).unwrap_err();
/// assert!(e.to_string().contains("'sqare' is not a key"), "{e}");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// The key path as written.
    pub key: String,
    path: Vec<Seg>,
    /// The values, in order.
    pub values: Vec<serde_json::Value>,
}

impl Vary {
    /// Parse `KEY=VALUES` (see [`Vary`]).
    pub fn parse(s: &str) -> Result<Vary> {
        let bad = |why: String| Error::Input(format!("'{s}': {why}"));
        let Some((key, vals)) = s.split_once('=') else {
            return Err(bad(
                "expected KEY=VALUES, e.g. square[3].frac=12..=16 or mul.round=trunc,half-even"
                    .into(),
            ));
        };
        let key = key.trim();
        let path = parse_key(key).map_err(|why| {
            bad(format!(
                "key '{key}': {why} (a path of config keys and [index], e.g. square[3].frac)"
            ))
        })?;
        let values: Vec<serde_json::Value> = match super::parse::parse_range(vals) {
            Some(Ok((a, b))) if a <= b => (a..=b).map(serde_json::Value::from).collect(),
            Some(_) => {
                return Err(bad(format!(
                    "values '{vals}': not a range of whole numbers A..=B or A..B with A ≤ B"
                )))
            }
            None => {
                let mut v = vec![];
                for item in vals.split(',').map(str::trim) {
                    if item.is_empty() {
                        return Err(bad(format!(
                            "values '{vals}': an empty item (a range A..=B or a list V1,V2,…)"
                        )));
                    }
                    let j = match item {
                        "true" => true.into(),
                        "false" => false.into(),
                        _ => item
                            .parse::<u64>()
                            .map(serde_json::Value::from)
                            .or_else(|_| item.parse::<f64>().map(serde_json::Value::from))
                            .unwrap_or_else(|_| item.into()),
                    };
                    if v.contains(&j) {
                        return Err(bad(format!("values '{vals}': {item} is given twice")));
                    }
                    v.push(j);
                }
                v
            }
        };
        if values.len() > MAX_FAMILY {
            return Err(bad(format!(
                "{} values (a family has at most {MAX_FAMILY} configs)",
                values.len()
            )));
        }
        Ok(Vary {
            key: key.into(),
            path,
            values,
        })
    }

    /// `KEY=VALUE` for a member's name: indices without brackets (`square3.frac=12`), so the
    /// name is a plain file name and shell word.
    fn label(&self, v: &serde_json::Value) -> String {
        let key: String = self
            .key
            .chars()
            .filter(|c| !matches!(c, '[' | ']'))
            .collect();
        format!("{key}={}", value_text(v))
    }
}

/// A JSON value as a name or table cell shows it: strings without quotes.
pub fn value_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        v => v.to_string(),
    }
}

fn parse_key(key: &str) -> std::result::Result<Vec<Seg>, String> {
    let mut path = vec![];
    for part in key.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        let ok = name
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ok {
            return Err(format!("'{part}' is not a key name"));
        }
        path.push(Seg::Key(name.into()));
        while !rest.is_empty() {
            let close = rest.find(']').filter(|_| rest.starts_with('['));
            let idx = close.and_then(|c| rest[1..c].parse::<usize>().ok());
            let (Some(c), Some(i)) = (close, idx) else {
                return Err(format!("'{part}': an index is [N]"));
            };
            path.push(Seg::Index(i));
            rest = &rest[c + 1..];
        }
    }
    Ok(path)
}

/// Set `path` in `root` to `v`: every step but the last must exist (a missing last key of an
/// object is added: the config parser then names the keys it allows).
fn set(
    root: &mut serde_json::Value,
    path: &[Seg],
    v: serde_json::Value,
) -> std::result::Result<(), String> {
    use serde_json::Value;
    let mut cur = root;
    let mut at = String::new();
    for (k, seg) in path.iter().enumerate() {
        let last = k + 1 == path.len();
        let here = if at.is_empty() {
            "the config".to_string()
        } else {
            format!("'{at}'")
        };
        cur = match (seg, cur) {
            (Seg::Key(name), Value::Object(m)) => {
                if !m.contains_key(name) && !last {
                    let keys: Vec<&str> = m.keys().map(String::as_str).collect();
                    return Err(format!(
                        "'{name}' is not a key of {here} (its keys: {})",
                        keys.join(", ")
                    ));
                }
                at = if at.is_empty() {
                    name.clone()
                } else {
                    format!("{at}.{name}")
                };
                m.entry(name.clone()).or_insert(Value::Null)
            }
            (Seg::Index(i), Value::Array(a)) => {
                let len = a.len();
                at = format!("{at}[{i}]");
                a.get_mut(*i).ok_or_else(|| {
                    format!(
                        "{here} has {len} entries: the index is 0..={}",
                        len.saturating_sub(1)
                    )
                })?
            }
            (Seg::Key(name), _) => {
                return Err(format!(
                    "{here} is not an object, so it has no key '{name}'"
                ))
            }
            (Seg::Index(i), _) => {
                return Err(format!("{here} is not a list, so it has no entry [{i}]"))
            }
        };
    }
    *cur = v;
    Ok(())
}

/// Every config of `family` for every combination of the axes' values (the first axis
/// varies slowest), named `NAME-KEY=VALUE-…`; each member is checked as a config file is
/// (key names, value types and ranges: one-line errors naming the key and what is allowed).
pub fn vary(family: &[Config], axes: &[Vary]) -> Result<Vec<Config>> {
    let combos: usize = axes.iter().map(|a| a.values.len()).product();
    if family.len() * combos > MAX_FAMILY {
        return Err(Error::Input(format!(
            "the family would have {} configs (at most {MAX_FAMILY})",
            family.len() * combos
        )));
    }
    let mut out = vec![];
    for base in family {
        let json = serde_json::to_value(base).expect("serializable");
        for k in 0..combos {
            let mut v = json.clone();
            let (mut rest, mut labels) = (k, vec![]);
            let mut picks = vec![];
            for a in axes.iter().rev() {
                picks.push((a, &a.values[rest % a.values.len()]));
                rest /= a.values.len();
            }
            picks.reverse();
            for (a, value) in picks {
                set(&mut v, &a.path, value.clone())
                    .map_err(|why| Error::Input(format!("'{}': {why}", a.key)))?;
                labels.push(a.label(value));
            }
            let name = std::iter::once(base.name.clone())
                .chain(labels)
                .collect::<Vec<_>>()
                .join("-");
            v["name"] = name.clone().into();
            out.push(Config::from_json(&v.to_string(), &name)?);
        }
    }
    check_unique(&out)?;
    Ok(out)
}

/// An error when two members of a family share a name.
fn check_unique(family: &[Config]) -> Result<()> {
    for (i, c) in family.iter().enumerate() {
        if family[..i].iter().any(|o| o.name == c.name) {
            return Err(Error::Input(format!(
                "the family has a config named '{}' twice (every member needs its own name: give the bases different \"name\"s)",
                c.name
            )));
        }
    }
    Ok(())
}
