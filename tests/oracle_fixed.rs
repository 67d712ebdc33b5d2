//! The oracle: glint's run-time-width arithmetic against the `fixed` crate's compile-time
//! typed arithmetic, bit for bit, at 8, 12, 16, 24 and 31 fraction bits. The `fixed` crate does
//! the multiplications (`wide_mul`), the rounding (`floor`, `ceil`, `round`,
//! `round_ties_even` on a type whose fraction holds exactly the dropped bits) and the overflow
//! (`saturating_from_num`, `wrapping_from_num`); glint's code is not called to compute the
//! expected side.
//!
//! `half-down` has no counterpart in `fixed`; it is checked against its definition in
//! `tests/format.rs`.

use fixed::types::extra::*;
use fixed::{FixedI32, FixedI64, FixedU128, FixedU16, FixedU32, FixedU64};
use glint::datapath::{CoefMulSpec, CoefSource, Config, Pipeline};
use glint::format::{Format, Overflow, Round};
use glint::reference::Model;
use proptest::prelude::*;

/// The four modes `fixed` can express (unsigned: `round` = ties away from zero = half-up).
const MODES: [Round; 4] = [Round::Trunc, Round::Ceil, Round::HalfUp, Round::HalfEven];

fn mode() -> impl Strategy<Value = Round> {
    prop::sample::select(MODES.to_vec())
}

/// Round a u64 raw value whose `Extra` lowest bits are to be dropped, with `fixed`'s own
/// rounding to integer on a type that has exactly `Extra` fraction bits.
macro_rules! drop_bits_u64 {
    ($Extra:ty, $bits:expr, $mode:expr) => {{
        let t = FixedU64::<$Extra>::from_bits($bits);
        let r = match $mode {
            Round::Trunc => t.floor(),
            Round::Ceil => t.ceil(),
            Round::HalfUp => t.round(),
            Round::HalfEven => t.round_ties_even(),
            Round::HalfDown => unreachable!(),
        };
        r.to_num::<u64>()
    }};
}

macro_rules! drop_bits_u128 {
    ($Extra:ty, $bits:expr, $mode:expr) => {{
        let t = FixedU128::<$Extra>::from_bits($bits);
        let r = match $mode {
            Round::Trunc => t.floor(),
            Round::Ceil => t.ceil(),
            Round::HalfUp => t.round(),
            Round::HalfEven => t.round_ties_even(),
            Round::HalfDown => unreachable!(),
        };
        r.to_num::<u128>()
    }};
}

macro_rules! oracle_suite {
    ($modname:ident, $F:ty, $F2:ty, $f:expr, $Out:ident, $OutFrac:ty, $out_int:expr) => {
        mod $modname {
            use super::*;
            const F: u32 = $f;

            /// The whole cs_16 chain in `fixed` types: returns (lobe bits, coef-stage bits).
            fn chain(x_bits: u32, n: u16, mode: Round, coef_bits: u64, ovf: Overflow) -> (u32, u64) {
                let n = u32::from(n);
                let x = FixedU32::<$F>::from_bits(x_bits);
                let d = FixedU32::<$F>::from_num(1) - x;
                // n·d exactly, then /16 as 4 more fraction bits, rounded back to F.
                let nd = d.wide_mul(FixedU32::<U0>::from_num(n)); // FixedU64<F>
                let m_bits = drop_bits_u64!(U4, nd.to_bits(), mode);
                // m ≤ 64 needs 7 integer bits: keep it in a 64-bit type (UQ1.31 cannot hold it).
                let m = FixedU64::<$F>::from_bits(m_bits);
                let one = FixedU64::<$F>::from_num(1);
                let mut s = if m >= one {
                    FixedU32::<$F>::ZERO
                } else {
                    FixedU32::<$F>::from_num(one - m)
                };
                for _ in 0..4 {
                    let sq = s.wide_mul(s); // FixedU64<2F>
                    s = FixedU32::<$F>::from_bits(drop_bits_u64!($F, sq.to_bits(), mode) as u32);
                }
                let lobe = s;
                // Coefficient multiply: lobe (F) × c(n) (F) → 2F, round to F, then overflow
                // into the fixed type $Out<$OutFrac> (its integer width is the config's).
                let wide = FixedU64::<$F>::from_num(lobe).wide_mul(FixedU64::<$F>::from_bits(coef_bits));
                let y = drop_bits_u128!($F, wide.to_bits(), mode);
                let yv = FixedU128::<$F>::from_bits(y);
                let out = match ovf {
                    Overflow::Saturate => $Out::<$OutFrac>::saturating_from_num(yv).to_bits() as u64,
                    Overflow::Wrap => $Out::<$OutFrac>::wrapping_from_num(yv).to_bits() as u64,
                };
                (lobe.to_bits(), out)
            }

            /// c(n) of the paper's linear form, from the paper's printed constants (not from
            /// glint): `fixed`'s `from_num` rounds the constants to nearest, ties to even, and
            /// `checked_mul_int` forms A·n + B exactly.
            fn paper_coef(model: Model, n: u16) -> u64 {
                let n = u32::from(n);
                let (a, b, scale) = match model {
                    Model::Phong => (1.063, 0.0, 2.0),
                    Model::BlinnPhong => (1.068, 0.96, 8.0),
                    _ => unreachable!(),
                };
                let pi = std::f64::consts::PI;
                let fa = FixedU64::<$F>::from_num(a / (scale * pi));
                let fb = FixedU64::<$F>::from_num(b / (scale * pi));
                (fa.checked_mul_int(n as u64).unwrap() + fb).to_bits()
            }

            fn config(mode: Round, ovf: Overflow, model: Model) -> Config {
                let mut c = Config::uniform("oracle", F, mode, model, CoefSource::Paper);
                c.nl = None;
                c.coef_mul = Some(CoefMulSpec {
                    int: $out_int,
                    frac: F,
                    round: mode,
                    overflow: ovf,
                    const_frac: Some(F),
                    const_int: Some(8),
                    const_round: None,
                });
                c
            }

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(3000))]

                #[test]
                fn pipeline_matches_fixed(x in 0u32..=(1u32 << F), n in 16u16..=1024, mode in mode(),
                                          wrap in any::<bool>(), blinn in any::<bool>()) {
                    let ovf = if wrap { Overflow::Wrap } else { Overflow::Saturate };
                    let model = if blinn { Model::BlinnPhong } else { Model::Phong };
                    let p = Pipeline::new(&config(mode, ovf, model)).unwrap();
                    let c = paper_coef(model, n);
                    prop_assert_eq!(p.coef().unwrap().coef.raw(n), c as u128);
                    let (lobe, out) = chain(x, n, mode, c, ovf);
                    let t = p.eval(x as u64, n, None).unwrap();
                    prop_assert_eq!(t.lobe, lobe as u128);
                    prop_assert_eq!(t.out, out as u128);
                }

                #[test]
                fn mul_quantize_matches_fixed(a in any::<u32>(), b in any::<u32>(), mode in mode(), wrap in any::<bool>()) {
                    // Unsigned: UQ(32-F).F × UQ(32-F).F → UQ(32-F).F
                    let fa = FixedU32::<$F>::from_bits(a);
                    let fb = FixedU32::<$F>::from_bits(b);
                    let p = fa.wide_mul(fb); // FixedU64<2F>
                    let r = drop_bits_u64!($F, p.to_bits(), mode);
                    let rv = FixedU64::<$F>::from_bits(r);
                    let expect = if wrap {
                        FixedU32::<$F>::wrapping_from_num(rv).to_bits()
                    } else {
                        FixedU32::<$F>::saturating_from_num(rv).to_bits()
                    };
                    let fmt = Format::unsigned(32 - F, F);
                    let ovf = if wrap { Overflow::Wrap } else { Overflow::Saturate };
                    let got = fmt.mul(a as i128, F, b as i128, F, mode, ovf);
                    prop_assert_eq!(got, expect as i128);
                }

                #[test]
                fn signed_quantize_matches_fixed(v in any::<i64>(), mode in mode(), wrap in any::<bool>()) {
                    // Signed: a value with 2F fraction bits (SQ(64-2F).2F) into SQ(32-F).F.
                    let _: Option<FixedI64<$F2>> = None;
                    let t = FixedI64::<$F>::from_bits(v);
                    let r = match mode {
                        Round::Trunc => t.floor(),
                        Round::Ceil => t.ceil(),
                        Round::HalfUp => {
                            // fixed's round() takes ties away from zero; for half-up on negative
                            // ties use floor(t + 1/2), all in fixed arithmetic.
                            (t + FixedI64::<$F>::from_num(0.5)).floor()
                        }
                        Round::HalfEven => t.round_ties_even(),
                        Round::HalfDown => unreachable!(),
                    };
                    let rv = FixedI64::<$F>::from_bits(r.to_num::<i64>());
                    let expect = if wrap {
                        FixedI32::<$F>::wrapping_from_num(rv).to_bits()
                    } else {
                        FixedI32::<$F>::saturating_from_num(rv).to_bits()
                    };
                    let fmt = Format::signed(32 - F, F);
                    let ovf = if wrap { Overflow::Wrap } else { Overflow::Saturate };
                    prop_assume!(v.checked_add(1i64 << (F)).is_some());
                    let got = fmt.quantize(v as i128, 2 * F, mode, ovf);
                    prop_assert_eq!(got, expect as i128);
                }
            }

            #[test]
            fn hard_cases_match_fixed() {
                let one = 1u32 << F;
                let xs = [0, 1, 2, one / 2, one - 2, one - 1, one];
                for mode in MODES {
                    for ovf in [Overflow::Saturate, Overflow::Wrap] {
                        let p = Pipeline::new(&config(mode, ovf, Model::Phong)).unwrap();
                        for n in [16, 17, 100, 1023, 1024] {
                            // the codes on both sides of m = 1: d = 16/n
                            let edge = ((16u64 << F) / n as u64) as u32;
                            let mut cases = xs.to_vec();
                            for dd in [edge.saturating_sub(1), edge, edge + 1] {
                                if dd <= one { cases.push(one - dd); }
                            }
                            for &x in &cases {
                                let c = paper_coef(Model::Phong, n);
                                let (lobe, out) = chain(x, n, mode, c, ovf);
                                let t = p.eval(x as u64, n, None).unwrap();
                                assert_eq!((t.lobe, t.out), (lobe as u128, out as u128),
                                    "F={F} {mode} {ovf:?} x={x:#x} n={n}");
                            }
                        }
                    }
                }
            }
        }
    };
}

// (module, F, 2F, F, output fixed type, its frac, its integer bits)
oracle_suite!(f8, U8, U16, 8, FixedU16, U8, 8);
oracle_suite!(f12, U12, U24, 12, FixedU16, U12, 4);
oracle_suite!(f16, U16, U32, 16, FixedU32, U16, 16);
oracle_suite!(f24, U24, U48, 24, FixedU32, U24, 8);
oracle_suite!(f31, U31, U62, 31, FixedU32, U31, 1);
