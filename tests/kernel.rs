//! Every kernel code path (scalar, AVX2, AVX-512 where the CPU has them; narrow u32 and wide
//! u128) is bit-identical to the tapped scalar model `Pipeline::eval`, on random configs and
//! inputs plus the hard cases; and the hex writer matches `format!`.

use glint::datapath::{CoefSource, Config, Pipeline};
use glint::format::{Overflow, Round};
use glint::kernel::hex::{line_digits, write_hex_lines, Field};
use glint::kernel::{Isa, Kernel};
use glint::reference::Model;
use proptest::prelude::*;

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
    let one = 1u64 << p.f_in;
    let nl_one = p.nl.as_ref().map_or(1, |s| 1u64 << s.input_frac);
    let mut hard = Vec::new();
    for n in [16u32, 17, 1023, 1024, 100] {
        for x in [0, 1, one - 1, one] {
            hard.push((x, n));
        }
        // m = n·d/16 >= 1 exactly when d >= dmin
        let dmin = (16u64 << p.f_in).div_ceil(n as u64);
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

/// Check every available ISA and entry point against `Pipeline::eval`.
fn check(p: &Pipeline, len: usize, seed: u64) -> Result<(), TestCaseError> {
    let (x, n, nl) = inputs(p, len, seed);
    let has_nl = p.nl.is_some();
    let want: Vec<(u128, u128)> = (0..len)
        .map(|i| {
            let t = p.eval(x[i], n[i] as u32, has_nl.then_some(nl[i])).unwrap();
            (t.lobe, t.out)
        })
        .collect();
    for isa in Isa::ALL {
        let Some(k) = Kernel::with_isa(p, isa) else {
            continue;
        };
        prop_assert_eq!(k.isa(), isa.name());
        let mut lobe = vec![u64::MAX; len];
        k.lobe(&x, &n, &mut lobe);
        let (mut l2, mut out) = (vec![u64::MAX; len], vec![u64::MAX; len]);
        k.eval(&x, &n, has_nl.then_some(&nl[..]), &mut l2, &mut out);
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
            k.lobe_u32(&x32, &n, &mut l32);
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
                k.eval_u32(&x32, &n, has_nl.then_some(&nl32[..]), &mut l, &mut o);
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
    assert_eq!(Kernel::new(&p).isa(), Isa::detect().name());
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
