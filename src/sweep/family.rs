//! Families: one base config expanded over word widths × rounding modes.

use crate::datapath::Config;
use crate::format::Round;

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
