//! `--model M`: the shading model of the written config, with its coefficient stage (and the
//! N·L multiply of the modified models) after the searched lobe, and what those fixed stages
//! add to the cost.
//!
//! The search is about the lobe (its target is on the lobe, measured exactly as without a
//! model); the stages after it are the same for every point, so they add one constant to
//! every cost and never change the winner. They are: the coefficient multiply to UQ8.F
//! (`half-up`, `saturate`, the paper's constants with F fraction bits, as the `qN` presets
//! have it) and, for the modified models, the N·L multiply of a UQ1.I input to F bits
//! (`half-up`).

use super::cost::Features;
use crate::datapath::{CoefMulSpec, CoefSource, Config, NlSpec};
use crate::format::{Overflow, Round};
use crate::reference::Model;

/// `cfg` (a lobe-only config of the search) with `model`'s stages after the lobe.
///
/// ```
/// use glint::datapath::{Config, Pipeline};
/// use glint::format::Round;
/// use glint::optimize::{model::with_model, Cand};
/// use glint::reference::Model;
/// let lobe = Cand::uniform(10, 8, 10, Round::HalfUp).config("t");
/// let c = with_model(&lobe, Model::BlinnPhongModified);
/// assert_eq!(c.model, Model::BlinnPhongModified);
/// assert_eq!((c.coef_mul.unwrap().frac, c.nl.unwrap().input_frac), (8, 10));
/// // the lobe is untouched
/// let (a, b) = (Pipeline::new(&lobe).unwrap(), Pipeline::new(&c).unwrap());
/// assert_eq!(a.eval(900, 100, None).unwrap().lobe, b.eval(900, 100, Some(1 << 10)).unwrap().lobe);
/// ```
pub fn with_model(cfg: &Config, model: Model) -> Config {
    let f = cfg.square[3].frac;
    Config {
        model,
        coef: CoefSource::Paper,
        nl: model.uses_nl().then_some(NlSpec {
            input_frac: cfg.input.frac,
            frac: f,
            round: Round::HalfUp,
        }),
        coef_mul: Some(CoefMulSpec {
            int: 8,
            frac: f,
            round: Round::HalfUp,
            overflow: Overflow::Saturate,
            const_frac: None,
            const_int: None,
            const_round: None,
        }),
        ..cfg.clone()
    }
}

/// The bit counts of the stages `model` adds after an F-bit lobe of an I-bit input (counted
/// like [`Features::of`]): the coefficient multiply's (F + 1)·(8 + F) partial products, its
/// rounding adder (the F dropped columns) and its UQ8.F register; the N·L multiply's
/// (F + 1)·(I + 1), its I dropped columns and its UQ1.F register.
pub fn model_features(model: Model, in_frac: u32, out_frac: u32) -> Features {
    let (i, f) = (in_frac as f64, out_frac as f64);
    let mut x = Features {
        pp: (f + 1.0) * (8.0 + f),
        adder: f,
        reg: 8.0 + f,
    };
    if model.uses_nl() {
        x.pp += (f + 1.0) * (i + 1.0);
        x.adder += i;
        x.reg += f + 1.0;
    }
    x
}
