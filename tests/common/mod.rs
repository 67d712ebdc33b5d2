//! Shared by the integration tests: running the binary, random datapath configs, and a plain
//! quadrature rule.
#![allow(dead_code)]

use glint::datapath::{CoefMulSpec, CoefSource, Config, InputSpec, NlSpec, StageSpec};
use glint::format::{Overflow, Round};
use glint::reference::Model;
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The binary under test: `GLINT_BIN` when set (to run a test against another build, e.g. to
/// show that an old one fails it), else this crate's.
pub fn bin() -> PathBuf {
    std::env::var_os("GLINT_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_glint")))
}

/// A command running the binary under test ([`bin`]) with `GLINT_NO_HW` set, so a `sweep`,
/// `merge` or `report` does not synthesize.
pub fn cmd() -> Command {
    let mut c = Command::new(bin());
    c.env("GLINT_NO_HW", "1");
    c
}

/// The repository's root.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Run the `glint` binary: (exit status, stdout, stderr). `GLINT_NO_HW` is set, so a
/// `sweep`, `merge` or `report` does not synthesize (the hardware tests run `glint` without it).
pub fn glint(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(bin())
        .args(args)
        .env("GLINT_NO_HW", "1")
        .output()
        .expect("run glint");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// `c` with its lobe chain starting from few bits (`f_in`, the multiply one more): a coarse
/// lobe at a fine output, errors of many output LSBs.
pub fn coarse(mut c: Config, f_in: u32) -> Config {
    c.input.frac = f_in;
    c.mul.frac = f_in + 1;
    c
}

/// Any rounding mode.
pub fn round() -> impl Strategy<Value = Round> {
    prop::sample::select(Round::ALL.to_vec())
}

/// A stage with a width in `lo..=hi` and any rounding.
pub fn stage(lo: u32, hi: u32) -> impl Strategy<Value = StageSpec> {
    (lo..=hi, round()).prop_map(|(frac, round)| StageSpec::new(frac, round))
}

/// A random config: every stage its own width (4..=`hi`) and rounding; any model; with or
/// without a coefficient multiply. With `overflowing`, the coefficient product goes into a
/// narrow integer part (1..=10 bits), saturating or wrapping, so that both overflow modes
/// act; without, it goes into 9 integer bits, saturating, so that no output overflows (and
/// every stage stays monotone). The coefficient source is never `safe` (its constants are
/// derived from the whole input grid, see `coef.rs`).
pub fn config(hi: u32, overflowing: bool) -> impl Strategy<Value = Config> {
    let ints = if overflowing { 1u32..=10 } else { 9u32..=9 };
    let ovfs = if overflowing {
        vec![Overflow::Saturate, Overflow::Wrap]
    } else {
        vec![Overflow::Saturate]
    };
    (
        prop::sample::select(Model::ALL.to_vec()),
        4..=hi,
        stage(4, hi),
        [stage(4, hi), stage(4, hi), stage(4, hi), stage(4, hi)],
        (4..=hi, 4..=hi, round()),
        prop::option::of((4..=hi, round(), 4..=hi, ints, prop::sample::select(ovfs))),
        prop::sample::select(vec![
            CoefSource::Paper,
            CoefSource::Classical,
            CoefSource::Exact,
        ]),
    )
        .prop_map(
            move |(model, fin, mul, square, (nli, nlf, nlr), cm, coef)| Config {
                name: "random".into(),
                model,
                coef,
                input: InputSpec { frac: fin },
                mul,
                square,
                nl: model.uses_nl().then_some(NlSpec {
                    input_frac: nli,
                    frac: nlf,
                    round: nlr,
                }),
                coef_mul: cm.map(|(frac, round, const_frac, int, overflow)| CoefMulSpec {
                    int,
                    frac,
                    round,
                    overflow,
                    const_frac: Some(const_frac),
                    const_int: Some(if overflowing { 12 } else { 9 }),
                    const_round: None,
                }),
            },
        )
}

/// ∫ f over [a, b] by the composite Simpson rule with `m` (even) panels: a yardstick written
/// independently of the library's Gauss–Legendre quadrature.
pub fn simpson<F: Fn(f64) -> f64>(f: F, a: f64, b: f64, m: usize) -> f64 {
    let h = (b - a) / m as f64;
    let inner: f64 = (1..m)
        .map(|i| if i % 2 == 1 { 4.0 } else { 2.0 } * f(a + h * i as f64))
        .sum();
    h / 3.0 * (f(a) + inner + f(b))
}

/// Every config of an optimizer problem's space with its `bits` cost, sorted by cost (ties in
/// the space's order): what a brute-force search walks.
pub fn space_by_bits(pr: &glint::optimize::Problem) -> Vec<(u64, Config)> {
    use glint::optimize::{candidates, cost_bits, space};
    let mut all: Vec<(u64, Config)> = space(pr)
        .into_iter()
        .zip(candidates(pr))
        .map(|(c, k)| (cost_bits(&k), c))
        .collect();
    all.sort_by_key(|(k, _)| *k);
    all
}
