//! Every kernel code path (scalar, AVX2, AVX-512 where the CPU has them; narrow u32, wide
//! vector on 64-bit limbs and wide scalar u128) is bit-identical to the tapped scalar model `Pipeline::eval`, on random configs and
//! inputs plus the hard cases; the sweep's row statistics (`row_sums`) and energy sums
//! (`energy_sum`) on every ISA equal their plain scalar definitions; an ISA this CPU lacks is
//! reported as `SKIPPED` in the test output; and the hex writer matches `format!`.

use glint::datapath::{CoefSource, Config, Pipeline};
use glint::format::{Overflow, Round};
use glint::kernel::stats::{
    row_sums_hot, sums_exact_below, ErrRow, Row, RowSums, Sample, EXACT_BELOW, HOT, WIDE_BELOW,
};
use glint::kernel::{Isa, Kernel};
use glint::reference::{self, Model};
use glint::sweep::{SQ_SCALE, SUM_SCALE};
use glint::vectors::hex::{line_digits, write_hex_lines, Column as Field};
use proptest::prelude::*;
use std::io::Write;
use std::sync::Mutex;

mod common;
use common::config;

/// A tiny deterministic generator for filling slices.
struct Rng(u64);
impl Rng {
    fn below(&mut self, m: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (((self.0 >> 16) as u128 * m as u128) >> 48) as u64
    }
}

/// The hard cases first (x = 0, 1 LSB, 1 − 1 LSB, 1; n = 16, 17, 1023, 1024; codes either side
/// of m = 1), then random inputs, `len` in all.
fn inputs(p: &Pipeline, len: usize, seed: u64) -> (Vec<u64>, Vec<u16>, Vec<u64>) {
    let one = 1u64 << p.f_in();
    let nl_one = p.nl().map_or(1, |s| 1u64 << s.input_frac);
    let mut hard = Vec::new();
    for n in [16u32, 17, 1023, 1024, 100] {
        for x in [0, 1, one - 1, one] {
            hard.push((x, n));
        }
        // m = n·d/16 >= 1 exactly when d >= dmin
        let dmin = (16u64 << p.f_in()).div_ceil(n as u64);
        for dd in [-2i64, -1, 0, 1, 2] {
            let d = dmin as i64 + dd;
            if (0..=one as i64).contains(&d) {
                hard.push((one - d as u64, n));
            }
        }
    }
    let mut r = Rng(seed);
    let (mut x, mut n, mut nl) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..len {
        let (xi, ni) = hard
            .get(i)
            .copied()
            .unwrap_or_else(|| (r.below(one + 1), 16 + r.below(1009) as u32));
        x.push(xi);
        n.push(ni as u16);
        nl.push(match i % 5 {
            0 => nl_one,
            1 => 0,
            _ => r.below(nl_one + 1),
        });
    }
    (x, n, nl)
}

/// The kernels of `p` for every ISA this CPU has. Each ISA it lacks is reported once per
/// test as `SKIPPED: …`, written to stderr directly (past the harness's capture of
/// `eprintln!`) so that it shows in the output of a passing `cargo test`.
fn kernels(p: &Pipeline, test: &'static str) -> Vec<(Isa, Kernel)> {
    static REPORTED: Mutex<Vec<(&str, Isa)>> = Mutex::new(Vec::new());
    let mut v = vec![];
    for isa in Isa::ALL {
        match Kernel::with_isa(p, isa) {
            Some(k) => v.push((isa, k)),
            None => {
                let mut r = REPORTED.lock().unwrap();
                if !r.contains(&(test, isa)) {
                    r.push((test, isa));
                    let _ = writeln!(
                        std::io::stderr(),
                        "SKIPPED: {test}: ISA {} is not available on this CPU",
                        isa.name()
                    );
                }
            }
        }
    }
    assert_eq!(v[0].0, Isa::Scalar, "the scalar path always runs");
    v
}

/// Check every available ISA and entry point against `Pipeline::eval` on [`inputs`].
fn check(p: &Pipeline, len: usize, seed: u64) -> Result<(), TestCaseError> {
    let (x, n, nl) = inputs(p, len, seed);
    check_on(p, &x, &n, &nl)
}

/// Check every available ISA and entry point against `Pipeline::eval` on given inputs.
fn check_on(p: &Pipeline, x: &[u64], n: &[u16], nl: &[u64]) -> Result<(), TestCaseError> {
    let len = x.len();
    let has_nl = p.nl().is_some();
    let want: Vec<(u128, u128)> = (0..len)
        .map(|i| {
            let t = p.eval(x[i], n[i], has_nl.then_some(nl[i])).unwrap();
            (t.lobe, t.out)
        })
        .collect();
    for (isa, k) in kernels(p, "kernel entry points vs Pipeline::eval") {
        prop_assert_eq!(k.isa(), isa);
        let mut lobe = vec![u64::MAX; len];
        k.lobe(x, n, &mut lobe);
        let (mut l2, mut out) = (vec![u64::MAX; len], vec![u64::MAX; len]);
        k.eval(x, n, has_nl.then_some(nl), &mut l2, &mut out);
        for i in 0..len {
            let ctx = || {
                format!(
                    "isa {} i {i} x {:#x} n {} nl {:#x}",
                    isa.name(),
                    x[i],
                    n[i],
                    nl[i]
                )
            };
            prop_assert_eq!(lobe[i] as u128, want[i].0, "lobe {}", ctx());
            prop_assert_eq!(l2[i] as u128, want[i].0, "eval lobe {}", ctx());
            prop_assert_eq!(out[i] as u128, want[i].1, "eval out {}", ctx());
        }
        if k.lobe_is_narrow() {
            let x32: Vec<u32> = x.iter().map(|&v| v as u32).collect();
            let nl32: Vec<u32> = nl.iter().map(|&v| v as u32).collect();
            let mut l32 = vec![u32::MAX; len];
            k.lobe_u32(&x32, n, &mut l32);
            for i in 0..len {
                prop_assert_eq!(
                    l32[i] as u128,
                    want[i].0,
                    "lobe_u32 isa {} i {}",
                    isa.name(),
                    i
                );
            }
            if k.eval_fits_u32() {
                let (mut l, mut o) = (vec![u32::MAX; len], vec![u32::MAX; len]);
                k.eval_u32(&x32, n, has_nl.then_some(&nl32[..]), &mut l, &mut o);
                for i in 0..len {
                    prop_assert_eq!(
                        (l[i] as u128, o[i] as u128),
                        want[i],
                        "eval_u32 isa {} i {}",
                        isa.name(),
                        i
                    );
                }
            }
        }
    }
    Ok(())
}

fn len() -> impl Strategy<Value = usize> {
    prop::sample::select(vec![0usize, 1, 7, 1000, 4099])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Narrow configs (every width ≤ 31): the vectorized u32 path.
    #[test]
    fn narrow_paths_match_the_model(cfg in config(31, true), len in len(), seed in any::<u64>()) {
        let Ok(p) = Pipeline::new(&cfg) else { return Ok(()) };
        check(&p, len, seed)?;
    }

    /// Any width up to 48: exercises the u128 path and the narrow/wide boundary.
    #[test]
    fn all_widths_match_the_model(cfg in config(48, true), len in len(), seed in any::<u64>()) {
        let Ok(p) = Pipeline::new(&cfg) else { return Ok(()) };
        check(&p, len, seed)?;
    }
}

/// Uniform widths 4..=48 with every rounding and both overflow modes, every model: each
/// width on each side of the 31/32 boundary is covered deterministically.
#[test]
fn uniform_configs_every_width_and_rounding() {
    for f in 4..=48 {
        for (j, round) in Round::ALL.into_iter().enumerate() {
            let model = Model::ALL[(f as usize + j) % Model::ALL.len()];
            let mut c = Config::uniform("u", f, round, model, CoefSource::ALL[j % 3]);
            if let Some(cm) = c.coef_mul.as_mut() {
                cm.overflow = if f % 2 == 0 {
                    Overflow::Wrap
                } else {
                    Overflow::Saturate
                };
                cm.int = 1 + f % 4;
                cm.const_int = Some(12);
            }
            let p = Pipeline::new(&c).unwrap();
            check(&p, 300, f as u64 * 7 + j as u64).unwrap();
        }
    }
}

/// The vector wide path (64-bit lanes, 128-bit squares from 32-bit limbs) at 32, 33, 40, 47
/// and 48 bits: every rounding (uniform, and each stage its own), both overflow modes, every
/// model, the hard cases and 4 000 random inputs, on every ISA, against `Pipeline::eval`.
#[test]
fn wide_vector_path_matches_the_model_at_32_to_48_bits() {
    // configs whose coefficient product runs on IFMA, and on 32-bit limbs
    let mut coef_paths = [0, 0];
    for f in [32u32, 33, 40, 47, 48] {
        for (j, round) in Round::ALL.into_iter().enumerate() {
            for (o, overflow) in [Overflow::Saturate, Overflow::Wrap].into_iter().enumerate() {
                let model = Model::ALL[(j + o) % Model::ALL.len()];
                let mut c = Config::uniform("w", f, round, model, CoefSource::ALL[j % 3]);
                // every stage of the chain its own rounding in the second variant
                if o == 1 {
                    c.mul.round = Round::ALL[(j + 1) % 5];
                    for (k, st) in c.square.iter_mut().enumerate() {
                        st.round = Round::ALL[(j + k + 2) % 5];
                    }
                }
                if let Some(cm) = c.coef_mul.as_mut() {
                    cm.overflow = overflow;
                    cm.int = 1 + (f + j as u32) % 4;
                    cm.const_int = Some(12);
                }
                let p = Pipeline::new(&c).unwrap();
                assert!(
                    Kernel::new(&p).lobe_is_wide_vector(),
                    "f {f} {round:?} {overflow:?}"
                );
                assert!(
                    Kernel::new(&p).post_is_wide_vector(),
                    "f {f} {round:?} {overflow:?}: N·L and coefficient on the limb path"
                );
                if p.coef().is_some() {
                    coef_paths[Kernel::new(&p).post_coef_is_ifma() as usize] += 1;
                }
                let seed = f as u64 * 131 + j as u64 * 7 + o as u64;
                check(&p, 4099, seed).unwrap();
                // one n for every sample (a sweep's row: the coefficient is broadcast)
                let (x, _, nl) = inputs(&p, 1001, seed);
                for n in [16u16, 300 + j as u16, 1024] {
                    check_on(&p, &x, &vec![n; x.len()], &nl).unwrap();
                }
            }
        }
    }
    // `check` runs every ISA; on a CPU with IFMA the detected kernel shows both paths
    assert!(
        coef_paths[0] > 0,
        "no coefficient on the limb products: {coef_paths:?}"
    );
    if Isa::detect() == Isa::Avx512Ifma {
        assert!(coef_paths[1] > 0, "no coefficient on IFMA: {coef_paths:?}");
    }
}

/// Every rounding at the tie points, on every ISA: the hard cases' exact ties of every stage
/// (x searched so that the multiply's n·d, a squarer's operand, the N·L or the coefficient
/// product lands on exactly one half below the kept LSB), the multiply's ties with every
/// exponent of `TIE_NS` and every model, at widths of both parities either side of the
/// narrow/wide boundary. The half-even paths drop the squarers' tie term (a square's tie
/// always rounds down): the odd shifts (where squares can tie) must have such cases.
#[test]
fn every_rounding_matches_the_model_at_the_tie_points() {
    use glint::datapath::{tie_operands, HardClass, StageKind, TIE_NS};
    let (mut mul_ties, mut sq_ties) = (0, 0);
    for f in [8u32, 15, 16, 20, 31, 32, 33, 40, 47, 48] {
        for (j, round) in Round::ALL.into_iter().enumerate() {
            let model = Model::ALL[(f as usize + j) % Model::ALL.len()];
            let c = Config::uniform("t", f, round, model, CoefSource::ALL[j % 3]);
            let p = Pipeline::new(&c).unwrap();
            let nl_one = p.nl().map(|s| 1u64 << s.input_frac);
            let (mut x, mut n, mut nl) = (vec![], vec![], vec![]);
            for h in p.hard_cases() {
                if let HardClass::Tie(kind) = h.class {
                    sq_ties += matches!(
                        kind,
                        StageKind::Sq1 | StageKind::Sq2 | StageKind::Sq3 | StageKind::Sq4
                    ) as u32;
                    mul_ties += (kind == StageKind::Mul) as u32;
                }
                x.push(h.x);
                n.push(h.n);
                nl.push(h.nl.or(nl_one).unwrap_or(0));
            }
            // the multiply's ties directly: d·n ≡ 2^(s−1) mod 2^s
            let (one, s) = (1u128 << p.f_in(), p.mul().s);
            for nn in TIE_NS {
                for d in tie_operands(nn as u128, s, one, 8) {
                    x.push((one - d) as u64);
                    n.push(nn);
                    nl.push(nl_one.unwrap_or(0));
                    mul_ties += 1;
                }
            }
            check_on(&p, &x, &n, &nl).unwrap();
        }
    }
    eprintln!("{mul_ties} multiply ties, {sq_ties} squarer ties");
    assert!(mul_ties > 1000 && sq_ties > 100);
}

/// The narrow path is taken exactly when every lobe-chain width is ≤ 31.
#[test]
fn narrow_exactly_up_to_31_bits() {
    for f in [8, 16, 24, 31, 32, 40, 48] {
        let p = Pipeline::new(&Config::uniform(
            "u",
            f,
            Round::HalfEven,
            Model::Phong,
            CoefSource::Paper,
        ))
        .unwrap();
        assert_eq!(Kernel::new(&p).lobe_is_narrow(), f <= 31, "f = {f}");
    }
}

#[test]
fn detected_isa_is_the_default() {
    let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
    assert!(Isa::detect().is_available());
    assert_eq!(Kernel::new(&p).isa(), Isa::detect());
    assert!(Kernel::with_isa(&p, Isa::Scalar).is_some());
}

proptest! {
    /// Lines are the fields packed MSB-first, ⌈W/4⌉ zero-padded lowercase hex digits.
    #[test]
    fn hex_lines_match_format(
        widths in prop::collection::vec(1u32..=64, 1..4),
        rows in 0usize..50,
        seed in any::<u64>(),
    ) {
        prop_assume!(widths.iter().sum::<u32>() <= 128);
        let mut r = Rng(seed);
        let cols: Vec<Vec<u64>> = widths
            .iter()
            .map(|&w| (0..rows).map(|_| r.below(u64::MAX) & (u64::MAX >> (64 - w))).collect())
            .collect();
        let fields: Vec<Field> = cols.iter().zip(&widths).map(|(c, &w)| Field::new(c, w)).collect();
        let mut buf = b"head\n".to_vec();
        write_hex_lines(&fields, &mut buf);
        let d = line_digits(&widths);
        let mut want = String::from("head\n");
        for i in 0..rows {
            let mut w = 0u128;
            for (c, &b) in cols.iter().zip(&widths) {
                w = (w << b) | c[i] as u128;
            }
            want += &format!("{w:0d$x}\n");
        }
        prop_assert_eq!(String::from_utf8(buf).unwrap(), want);
    }
}

/// The plain scalar definition of [`Kernel::row_sums`] for a row whose `d` is `1 − x` and
/// whose `a` is `n/16`: per measured sample the four errors against
/// `reference::cs16(x, n)` and the row's cos^n, each reduced by the definitions of
/// `kernel::stats::ErrRow` (the counts and sums of `sweep::Stats::add`; the maximum's bits;
/// `max_from`, the start of the 256-sample block from `first` holding the first maximum;
/// the blocks whose maximum reaches `EXACT_BELOW`); the decreases over every pair of the row;
/// the energy over the measured samples.
fn row_model<O: Copy + Into<u64>>(r: &Row<O>, x: &[f64], n: u32) -> RowSums {
    let len = r.lobe.len();
    let u = |v: &[O], i: usize| -> u64 { v[i].into() };
    let mut s = RowSums::default();
    for i in 1..len {
        s.lobe_dec += (u(r.lobe, i) < u(r.lobe, i - 1)) as u64;
        s.out_dec += (u(r.out, i) < u(r.out, i - 1)) as u64;
    }
    let errs: Vec<[f64; 4]> = (r.first..len)
        .map(|i| {
            let cs = reference::cs16(x[i], n as f64);
            let (lf, of, cn) = (u(r.lobe, i) as f64, u(r.out, i) as f64, r.cpow[i]);
            [
                lf - cs * r.lobe_scale,
                lf - cn * r.lobe_scale,
                of - r.c * cs * r.out_scale,
                of - r.c * cn * r.out_scale,
            ]
        })
        .collect();
    for (k, er) in s.err.iter_mut().enumerate() {
        let e: Vec<f64> = errs.iter().map(|v| v[k]).collect();
        let mut m = ErrRow::default();
        for &e in &e {
            m.exact += (e.abs() <= 0.5) as u64;
            m.faithful += (e.abs() < 1.0) as u64;
            m.sum += (e * SUM_SCALE) as i64 as i128;
            m.sumsq += (e * e * SQ_SCALE) as u128;
        }
        let max = e.iter().fold(0f64, |a, e| a.max(e.abs()));
        m.max_bits = max.to_bits();
        if max > 0.0 {
            let i = e.iter().position(|e| e.abs() == max).unwrap();
            m.max_from = r.first + i / 256 * 256;
        }
        m.wide_blocks = e
            .chunks(256)
            .filter(|b| b.iter().any(|e| e.abs() >= EXACT_BELOW))
            .count() as u64;
        *er = m;
    }
    s.albedo = (r.first..len)
        .map(|i| u(r.out, i) as u128 * ((r.hw_hi[i] as u128) << 32 | r.hw_lo[i] as u128))
        .sum();
    s
}

/// The error `s` of sample `i` of a row, as [`row_model`] forms it.
fn row_error<O: Copy + Into<u64>>(r: &Row<O>, x: &[f64], n: u32, i: usize, s: usize) -> f64 {
    let cs = reference::cs16(x[i], n as f64);
    let (lf, of, cn) = (r.lobe[i].into() as f64, r.out[i].into() as f64, r.cpow[i]);
    [
        lf - cs * r.lobe_scale,
        lf - cn * r.lobe_scale,
        of - r.c * cs * r.out_scale,
        of - r.c * cn * r.out_scale,
    ][s]
}

/// One random row: `len` samples measured from `first`, with lobe and output values near
/// the references (errors of a few LSBs) or anywhere below `2^bits` (errors up to the
/// scales: `2^17` and more takes the wide sums, `2^33` and more leaves the sums undefined).
struct RowData<O> {
    x: Vec<f64>,
    d: Vec<f64>,
    cpow: Vec<f64>,
    lobe: Vec<O>,
    out: Vec<O>,
    hw_lo: Vec<u32>,
    hw_hi: Vec<u32>,
    first: usize,
    n: u32,
    c: f64,
    lobe_scale: f64,
    out_scale: f64,
}

impl<O: Copy + Into<u64> + TryFrom<u64>> RowData<O> {
    fn new(r: &mut Rng, len: usize, bits: u32, scales: (u32, u32), near: bool) -> RowData<O> {
        let fin = 4 + r.below(20) as u32;
        let n = 16 + r.below(1009) as u32;
        let x: Vec<f64> = (0..len)
            .map(|_| r.below((1 << fin) + 1) as f64 / (1u64 << fin) as f64)
            .collect();
        let c = r.below(200_000) as f64 / 1000.0;
        let (ls, os) = ((scales.0 as f64).exp2(), (scales.1 as f64).exp2());
        let cpow: Vec<f64> = x.iter().map(|&x| reference::cos_n(x, n as f64)).collect();
        let max = (1u64 << bits) - 1;
        let mut val = |want: f64| -> O {
            let v = if near {
                (want.round() as u64)
                    .saturating_add(r.below(7))
                    .saturating_sub(3)
            } else {
                r.below(max)
            };
            O::try_from(v.min(max)).ok().unwrap()
        };
        let cs: Vec<f64> = x.iter().map(|&x| reference::cs16(x, n as f64)).collect();
        let lobe = cs.iter().map(|&v| val(v * ls)).collect();
        let out = cs.iter().map(|&v| val(c * v * os)).collect();
        RowData {
            d: x.iter().map(|&x| 1.0 - x).collect(),
            hw_lo: (0..len).map(|_| r.below(1 << 32) as u32).collect(),
            hw_hi: (0..len).map(|_| r.below(1 << 16) as u32).collect(),
            first: [0, 1, len / 3, len][r.below(4) as usize].min(len),
            x,
            cpow,
            lobe,
            out,
            n,
            c,
            lobe_scale: ls,
            out_scale: os,
        }
    }
}

impl<O> RowData<O> {
    fn row(&self) -> Row<'_, O> {
        Row {
            lobe: &self.lobe,
            out: &self.out,
            first: self.first,
            d: &self.d,
            cpow: &self.cpow,
            hw_lo: &self.hw_lo,
            hw_hi: &self.hw_hi,
            a: self.n as f64 / 16.0,
            c: self.c,
            lobe_scale: self.lobe_scale,
            out_scale: self.out_scale,
        }
    }
}

/// `Kernel::row_sums` of `rows` on every ISA against [`row_model`]: every field equal, the
/// sums only where the row's |errors| stay below `sums_exact_below` (beyond it they are
/// documented as inexact and the sweep redoes them). Returns how many statistics took the
/// wide sums, how many were beyond the ISA's limit, and how many lay between `WIDE_BELOW` and
/// a larger limit (AVX-512's wider sums), to show that the rows exercise all three.
fn check_rows<O: Sample + Into<u64>>(p: &Pipeline, rows: &[RowData<O>]) -> (u64, u64, u64) {
    let (mut wide, mut beyond, mut wider) = (0, 0, 0);
    for (isa, k) in kernels(p, "row_sums and energy_sum vs their scalar definitions") {
        for (j, d) in rows.iter().enumerate() {
            let row = d.row();
            let want = row_model(&row, &d.x, d.n);
            let mut got = RowSums::default();
            k.row_sums(&row, &mut got);
            let what = format!(
                "isa {} row {j} (len {}, first {})",
                isa.name(),
                d.x.len(),
                d.first
            );
            assert_eq!(
                (got.lobe_dec, got.out_dec, got.albedo),
                (want.lobe_dec, want.out_dec, want.albedo),
                "{what}"
            );
            for (s, (g, w)) in got.err.iter().zip(&want.err).enumerate() {
                if w.max_abs() < sums_exact_below(isa) {
                    assert_eq!(g, w, "{what} statistic {s}");
                    wide += (w.wide_blocks > 0) as u64;
                    wider += (w.max_abs() >= WIDE_BELOW) as u64;
                } else {
                    let strip = |e: &ErrRow| ErrRow {
                        sum: 0,
                        sumsq: 0,
                        ..*e
                    };
                    assert_eq!(strip(g), strip(w), "{what} statistic {s}");
                    beyond += 1;
                }
            }
            // the hot groups at thresholds near each statistic's maximum: every group of
            // HOT samples holding an |error| not below the threshold is marked, and every
            // marked group lies within a block of the row reduction (256 samples, from
            // `first`) holding one
            for frac in [0.0, 0.5, 0.999, 1.0, 2.0] {
                let above: [f64; 4] = std::array::from_fn(|s| want.err[s].max_abs() * frac);
                let mut hs = RowSums::default();
                row_sums_hot(&k, &row, 0, above, &mut hs);
                assert_eq!(hs.err, got.err, "{what}");
                for (s, &above) in above.iter().enumerate() {
                    // NaN counts as not below
                    let below = |i: usize| row_error(&row, &d.x, d.n, i, s).abs() < above;
                    let hit: Vec<usize> = (row.first..d.x.len()).filter(|&i| !below(i)).collect();
                    let bit = |i: usize| (i / HOT).min(127);
                    for &i in &hit {
                        assert!(
                            hs.hot[s] >> bit(i) & 1 == 1,
                            "{what} {s} {frac}: {i} not marked"
                        );
                    }
                    for b in (0..128).filter(|&b| hs.hot[s] >> b & 1 == 1) {
                        let near = hit.iter().any(|&i| {
                            let blk = (i - row.first) / 256 * 256 + row.first;
                            let end = if b == 127 { usize::MAX } else { (b + 1) * HOT };
                            blk < end && b * HOT < blk + 256
                        });
                        assert!(near, "{what} {s} {frac}: group {b} marked without cause");
                    }
                }
            }
            let energy = k.energy_sum(&d.out, &d.hw_lo, &d.hw_hi);
            let want: u128 = (d.out.iter().zip(&d.hw_lo).zip(&d.hw_hi))
                .map(|((&o, &l), &h)| o.into() as u128 * ((h as u128) << 32 | l as u128))
                .sum();
            assert_eq!(energy, want, "{what}: energy_sum");
        }
    }
    (wide, beyond, wider)
}

/// `row_sums` and `energy_sum` per ISA, u32 and u64 samples, rows of every length class
/// (empty, below, at and above the 256-sample block and the 4096-sample energy block), near
/// and far from the references, at scales that keep the narrow sums, need the wide ones, or
/// exceed them.
#[test]
fn row_sums_and_energy_sum_match_their_scalar_definitions_on_every_isa() {
    let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
    let mut r = Rng(11);
    let lens = [0usize, 1, 7, 255, 256, 257, 1000, 4097];
    let mut rows32 = vec![];
    let mut rows64 = vec![];
    for (i, &len) in lens.iter().cycle().take(96).enumerate() {
        let near = i % 2 == 0;
        let scales = [(8, 8), (16, 20), (24, 30), (31, 31), (40, 36), (12, 26)][i / 2 % 6];
        rows32.push(RowData::<u32>::new(&mut r, len, 32, scales, near));
        rows64.push(RowData::<u64>::new(&mut r, len, 48, scales, near));
    }
    let (w32, b32, v32) = check_rows(&p, &rows32);
    let (w64, b64, v64) = check_rows(&p, &rows64);
    eprintln!(
        "wide statistics {w32} + {w64}, beyond the ISA's range {b32} + {b64}, \
         on the wider sums {v32} + {v64}"
    );
    assert!(w32 > 0 && w64 > 0 && b32 > 0 && b64 > 0);
    let avx512 = kernels(&p, "row_sums on the wider sums")
        .iter()
        .any(|(isa, _)| sums_exact_below(*isa) > WIDE_BELOW);
    assert!(!avx512 || (v32 > 0 && v64 > 0), "no row on the wider sums");
}

/// Rows of known-zero samples (lobe = output = 0, f64 cs_16 = +0) whose cos^n errors stay at
/// one magnitude per 256-sample block, from 2^−34 to 2^12 LSB, so that every block takes one
/// of the sums' paths (none, Σ e only, narrow, and, at large scales, wide): on every ISA the
/// known-zero reduction (`row_sums_hot` with `zero` = the row length) and the full one
/// (`zero` = 0) both equal [`row_model`], and the rows hit each path.
#[test]
fn known_zero_rows_match_their_scalar_definition_on_every_isa() {
    let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
    let mut r = Rng(29);
    let mut rows = vec![];
    for i in 0..24 {
        let len = [255usize, 256, 1000, 2049][i % 4];
        let n = 16 + r.below(1009) as u32;
        let (ls, os) = ([20.0, 32.0, 12.0][i % 3], [20.0, 36.0, 30.0][i / 3 % 3]);
        let (ls, os): (f64, f64) = (f64::exp2(ls), f64::exp2(os));
        let c = 0.5 + r.below(200_000) as f64 / 1000.0;
        // d ≥ 16/n: 1 − a·d ≤ 0, so cs_16 is +0
        let x: Vec<f64> = (0..len)
            .map(|_| 1.0 - 16.0 / n as f64 - r.below(1 << 20) as f64 / (1u64 << 24) as f64)
            .collect();
        let mut cpow = vec![0.0; len];
        // the first rows at one magnitude throughout (each sums path alone), then per block
        let whole = [-30.0, -27.0, -20.0, -12.0, -10.0, 0.0, 8.0, 12.0]
            .get(i)
            .copied();
        for blk in cpow.chunks_mut(256) {
            // |error| of the lobe about 2^k LSB
            let k = whole.unwrap_or(r.below(47) as f64 - 34.0);
            for v in blk {
                *v = f64::exp2(k) / ls * (1.0 + r.below(1 << 20) as f64 / (1u64 << 20) as f64);
            }
        }
        rows.push(RowData::<u32> {
            d: x.iter().map(|&x| 1.0 - x).collect(),
            hw_lo: (0..len).map(|_| r.below(1 << 32) as u32).collect(),
            hw_hi: (0..len).map(|_| r.below(1 << 16) as u32).collect(),
            first: [0, 1, len / 3][i % 3],
            lobe: vec![0; len],
            out: vec![0; len],
            x,
            cpow,
            n,
            c,
            lobe_scale: ls,
            out_scale: os,
        });
    }
    let mut seen = [false; 4];
    for (isa, k) in kernels(&p, "known-zero row sums vs their scalar definition") {
        for (j, d) in rows.iter().enumerate() {
            let row = d.row();
            let want = row_model(&row, &d.x, d.n);
            for zero in [0, d.x.len()] {
                let mut got = RowSums::default();
                row_sums_hot(&k, &row, zero, [f64::INFINITY; 4], &mut got);
                for (s, (g, w)) in got.err.iter().zip(&want.err).enumerate() {
                    // beyond sums_exact_below the sums are documented as inexact
                    let keep = |e: &ErrRow| match w.max_abs() < sums_exact_below(isa) {
                        true => *e,
                        false => ErrRow {
                            sum: 0,
                            sumsq: 0,
                            ..*e
                        },
                    };
                    let what = format!("isa {} row {j} zero {zero} statistic {s}", isa.name());
                    assert_eq!(keep(g), keep(w), "{what}");
                }
            }
            // rows whose every block took one path: none (max below 2^−24), Σ e alone (below
            // 2^−9, with a non-zero sum), narrow (squares summed, no wide block), wide
            for e in &want.err {
                let m = e.max_abs();
                seen[0] |= m > 0.0 && m < 1.0 / (1u64 << 24) as f64;
                seen[1] |= m < 1.0 / 512.0 && e.sum != 0;
                seen[2] |= e.sumsq != 0 && e.wide_blocks == 0;
                seen[3] |= e.wide_blocks > 0 && m < WIDE_BELOW;
            }
        }
    }
    assert_eq!(seen, [true; 4], "paths hit: none, Σ e only, narrow, wide");
}

/// Lit rows (cs_16 > 0, lobe and output near it) whose cos^n errors sit at one magnitude per
/// 256-sample block, from 2^−30 to 2^38 LSB — the first rows at one magnitude throughout,
/// the others changing from block to block, so that the per-block choices of the vector
/// reductions (narrow or wide sums, chosen from the previous block and checked afterwards)
/// are right, wrong in either direction, and beyond the wide sums' range: on every ISA
/// `row_sums` equals [`row_model`] (the sums where the row's errors stay below the ISA's
/// limit), and the rows reach the wide sums below and above `WIDE_BELOW`.
#[test]
fn lit_rows_with_cos_n_errors_of_every_magnitude_match_their_scalar_definition() {
    let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
    let mut r = Rng(47);
    let mut rows = vec![];
    for i in 0..40 {
        let len = [255usize, 256, 1000, 2049, 4097][i % 5];
        let n = 16 + r.below(1009) as u32;
        let (ls, os) = ([20.0, 32.0, 12.0][i % 3], [20.0, 30.0, 16.0][i / 3 % 3]);
        let (ls, os): (f64, f64) = (f64::exp2(ls), f64::exp2(os));
        let c = 0.5 + r.below(200_000) as f64 / 1000.0;
        // d < 16/n: cs_16 > 0
        let x: Vec<f64> = (0..len)
            .map(|_| 1.0 - r.below(1 << 20) as f64 / (1u64 << 20) as f64 * 16.0 / n as f64)
            .collect();
        let near = |v: f64, r: &mut Rng| (v.round() as u64 + r.below(7)).saturating_sub(3);
        let cs: Vec<f64> = x.iter().map(|&x| reference::cs16(x, n as f64)).collect();
        let lobe: Vec<u64> = cs.iter().map(|&v| near(v * ls, &mut r)).collect();
        let out: Vec<u64> = cs.iter().map(|&v| near(c * v * os, &mut r)).collect();
        let whole = [-30.0, -12.0, 4.0, 16.5, 20.0, 30.0, 32.5, 36.0]
            .get(i)
            .copied();
        let mut cpow = vec![0.0; len];
        for (b, blk) in cpow.chunks_mut(256).enumerate() {
            // the lobe's error vs cos^n about ±2^k LSB
            let k = whole.unwrap_or(r.below(69) as f64 - 30.0);
            let sign = if (b + i) % 3 == 0 { -1.0 } else { 1.0 };
            for (j, v) in blk.iter_mut().enumerate() {
                let lf = lobe[b * 256 + j] as f64;
                let e = sign * f64::exp2(k) * (1.0 + r.below(1 << 20) as f64 / (1u64 << 20) as f64);
                *v = (lf - e) / ls;
            }
        }
        rows.push(RowData::<u64> {
            d: x.iter().map(|&x| 1.0 - x).collect(),
            hw_lo: (0..len).map(|_| r.below(1 << 32) as u32).collect(),
            hw_hi: (0..len).map(|_| r.below(1 << 16) as u32).collect(),
            first: [0, 1, len / 3][i % 3],
            lobe,
            out,
            x,
            cpow,
            n,
            c,
            lobe_scale: ls,
            out_scale: os,
        });
    }
    let (wide, _, wider) = check_rows(&p, &rows);
    // cos^n statistics whose every block is wide, below and above WIDE_BELOW
    let whole_wide = |lo: f64, hi: f64| {
        rows.iter().any(|d| {
            let w = row_model(&d.row(), &d.x, d.n);
            [1, 3].iter().any(|&s| {
                let e = &w.err[s];
                let m = e.max_abs();
                m >= lo && m < hi && e.wide_blocks == d.x[d.first..].chunks(256).count() as u64
            })
        })
    };
    assert!(wide > 0 && wider > 0, "wide {wide}, wider {wider}");
    assert!(
        whole_wide(EXACT_BELOW, WIDE_BELOW),
        "no row wide throughout below WIDE_BELOW"
    );
    assert!(
        whole_wide(WIDE_BELOW, f64::INFINITY),
        "no row wide throughout above WIDE_BELOW"
    );
}
