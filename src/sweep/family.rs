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
    let mut out: Vec<Config> = vec![];
    for b in bases {
        for c in expand(b, widths, roundings) {
            if out.iter().any(|o| o.name == c.name) {
                return Err(Error::Input(format!(
                    "the family has a config named '{}' twice (every member needs its own name: give the bases different \"name\"s)",
                    c.name
                )));
            }
            out.push(c);
        }
    }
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
