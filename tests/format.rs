//! Rounding and overflow against their definitions, with exact integer arithmetic: every
//! mode (including `half-down`, which the `fixed` crate lacks) on every small value, and at
//! random on wide ones.

use glint::format::{requantize, round_shr, Format, Overflow, Round};
use proptest::prelude::*;

/// The definition: the integer q for value v = raw / 2^s, chosen by comparing 2·raw with
/// (2q ± 1)·2^s, i.e. distances to neighbours, all exact.
fn by_definition(raw: i128, s: u32, round: Round) -> i128 {
    let den = 1i128 << s;
    let lo = raw.div_euclid(den); // floor
    let hi = if raw.rem_euclid(den) == 0 { lo } else { lo + 1 };
    if lo == hi {
        return lo;
    }
    // compare raw - lo*den with hi*den - raw
    let dlo = raw - lo * den;
    let dhi = hi * den - raw;
    match round {
        Round::Trunc => lo,
        Round::Ceil => hi,
        _ if dlo < dhi => lo,
        _ if dlo > dhi => hi,
        Round::HalfUp => hi,
        Round::HalfDown => lo,
        Round::HalfEven => {
            if lo % 2 == 0 {
                lo
            } else {
                hi
            }
        }
    }
}

#[test]
fn every_small_value_every_mode() {
    for round in Round::ALL {
        for s in 0..=6 {
            for raw in -300i128..=300 {
                assert_eq!(
                    round_shr(raw, s, round),
                    by_definition(raw, s, round),
                    "{round} raw={raw} s={s}"
                );
            }
        }
    }
}

#[test]
fn wrap_and_saturate_by_definition() {
    for signed in [false, true] {
        for int in 1..=4 {
            for frac in 0..=3 {
                let f = Format { int, frac, signed };
                let m = 1i128 << f.width();
                for raw in -100i128..=100 {
                    let w = f.overflow(raw, Overflow::Wrap);
                    assert!(f.min_raw() <= w && w <= f.max_raw());
                    assert_eq!((w - raw).rem_euclid(m), 0, "{f} {raw}");
                    let s = f.overflow(raw, Overflow::Saturate);
                    let expect = if raw > f.max_raw() {
                        f.max_raw()
                    } else if raw < f.min_raw() {
                        f.min_raw()
                    } else {
                        raw
                    };
                    assert_eq!(s, expect);
                }
            }
        }
    }
}

proptest! {
    #[test]
    fn wide_values_by_definition(raw in any::<i64>(), s in 0u32..60, r in 0usize..5) {
        let round = Round::ALL[r];
        prop_assert_eq!(round_shr(raw as i128, s, round), by_definition(raw as i128, s, round));
    }

    #[test]
    fn requantize_up_is_exact(raw in -(1i64 << 40)..(1i64 << 40), from in 0u32..20, up in 0u32..20) {
        for round in Round::ALL {
            let r = requantize(raw as i128, from, from + up, round);
            prop_assert_eq!(r, (raw as i128) << up);
            prop_assert_eq!(requantize(r, from + up, from, round), raw as i128);
        }
    }

    #[test]
    fn from_f64_matches_exact_rounding(v in -1.0e6f64..1.0e6, frac in 0u32..30, r in 0usize..5) {
        // v·2^frac is exact in f64 here (|v| < 2^20, frac < 30, 52-bit mantissa covers
        // the bits that matter); compare with rounding the exact dyadic value.
        let round = Round::ALL[r];
        let f = Format::signed(40, frac);
        let got = f.from_f64(v, round, Overflow::Saturate).unwrap();
        // v = m · 2^e exactly; scale into an integer with enough extra bits
        let extra = 60u32;
        let scaled = (v * 2f64.powi((frac + extra) as i32)).round();
        // `scaled` is exact when v has at most 52 significant bits below 2^-(frac+extra)
        prop_assume!((scaled - v * 2f64.powi((frac + extra) as i32)).abs() == 0.0);
        prop_assume!(scaled.abs() < 2f64.powi(126));
        let expect = round_shr(scaled as i128, extra, round);
        prop_assert_eq!(got, expect);
    }
}

/// The `CODE name` pairs after `key` on the one comment line of a Verilog file that has it
/// (`// Rounding codes: 0 trunc, 1 ceil, …`).
fn verilog_codes(path: &str, key: &str) -> Vec<(u32, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    let line = text
        .lines()
        .find_map(|l| l.split_once(key).map(|(_, r)| r.to_string()))
        .unwrap_or_else(|| panic!("no '{key}' line in {path}"));
    line.split(',')
        .filter_map(|part| {
            let mut w = part.split_whitespace();
            let code = w.next()?.parse().ok()?;
            let name = w.next()?.trim_end_matches(['.', ':', ')']).to_string();
            Some((code, name))
        })
        .collect()
}

/// The rounding codes the Rust enum gives the RTL are the ones the RTL's top declares
/// (`hdl_ref/cs16_pipeline.v`: `Rounding codes: 0 trunc, … 4 half-even`), and the overflow
/// codes the ones of its multiply-and-round block (`hdl_ref/cs16_mulrnd.v`: `OVF 0 saturate,
/// 1 wrap`).
#[test]
fn rtl_codes_agree_with_the_verilog() {
    let root = env!("CARGO_MANIFEST_DIR");
    let rnd = verilog_codes(
        &format!("{root}/hdl_ref/cs16_pipeline.v"),
        "Rounding codes:",
    );
    assert_eq!(rnd.len(), Round::ALL.len(), "{rnd:?}");
    for (code, name) in &rnd {
        let r: Round = name.parse().unwrap();
        assert_eq!(r.rtl_code(), *code, "{name}");
    }
    let ovf = verilog_codes(&format!("{root}/hdl_ref/cs16_mulrnd.v"), "OVF ");
    assert_eq!(ovf.len(), 2, "{ovf:?}");
    for (code, name) in &ovf {
        let o = match name.as_str() {
            "saturate" => Overflow::Saturate,
            "wrap" => Overflow::Wrap,
            other => panic!("unknown overflow {other}"),
        };
        assert_eq!(o.rtl_code(), *code, "{name}");
    }
}
