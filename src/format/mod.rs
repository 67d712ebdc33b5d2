//! Run-time fixed-point formats: quantization and overflow on raw integers.
//!
//! A value is a raw integer `raw` with a number of fraction bits `frac`; it stands for
//! `raw / 2^frac`. Every operation here is one small flat function with the rounding and
//! overflow behaviour as an explicit parameter (never global state), in the manner of
//! Berkeley SoftFloat. Raw values are `i128`, so any format up to 64 bits wide and any product
//! of two such values fits.
//!
//! # Rounding and overflow modes in other tools
//!
//! | glint | meaning | ac_fixed | ap_fixed (Vitis HLS) | VHDL-2008 `fixed_pkg` | MATLAB `fimath` |
//! |---|---|---|---|---|---|
//! | `trunc` | toward −∞ | `AC_TRN` | `AP_TRN` | `fixed_truncate` | `RoundingMethod = 'Floor'` |
//! | `ceil` | toward +∞ | — | — | — | `'Ceiling'` |
//! | `half-up` | nearest, ties toward +∞ | `AC_RND` | `AP_RND` | — | `'Nearest'` |
//! | `half-down` | nearest, ties toward −∞ | `AC_RND_MIN_INF` | `AP_RND_MIN_INF` | — | — |
//! | `half-even` | nearest, ties to even | `AC_RND_CONV` | `AP_RND_CONV` | `fixed_round` | `'Convergent'` |
//! | `saturate` | clamp to the format's range | `AC_SAT` | `AP_SAT` | `fixed_saturate` | `OverflowAction = 'Saturate'` |
//! | `wrap` | keep the low bits (two's complement) | `AC_WRAP` | `AP_WRAP` | `fixed_wrap` | `'Wrap'` |
//!
//! For the unsigned values of the cs_16 datapath, toward zero equals toward −∞ (`AC_TRN_ZERO`,
//! `AP_TRN_ZERO`, MATLAB `'Zero'`/`'Fix'` give the same bits as `trunc`), and ties away from
//! zero equals ties toward +∞ (`AC_RND_INF`, `AP_RND_INF`, MATLAB `'Round'` give the same bits
//! as `half-up`). VHDL-2008 `fixed_pkg` offers only `fixed_round` (ties to even) and
//! `fixed_truncate`.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The widest fraction a datapath stage may have.
pub const MAX_FRAC: u32 = 48;
/// The narrowest fraction a datapath stage may have.
pub const MIN_FRAC: u32 = 4;

/// How a value is rounded when fraction bits are dropped.
///
/// ```
/// use glint::format::{round_shr, Round};
/// // 2.5 (raw 5 with 1 fraction bit) to an integer:
/// assert_eq!(round_shr(5, 1, Round::Trunc), 2);
/// assert_eq!(round_shr(5, 1, Round::HalfUp), 3);
/// assert_eq!(round_shr(5, 1, Round::HalfEven), 2);
/// ```
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Round {
    /// Toward −∞ (drop the bits).
    #[default]
    Trunc = 0,
    /// Toward +∞.
    Ceil = 1,
    /// To nearest, ties toward +∞.
    HalfUp = 2,
    /// To nearest, ties toward −∞.
    HalfDown = 3,
    /// To nearest, ties to even.
    HalfEven = 4,
}

impl Round {
    /// All modes, in the order of their RTL codes.
    pub const ALL: [Round; 5] = [
        Round::Trunc,
        Round::Ceil,
        Round::HalfUp,
        Round::HalfDown,
        Round::HalfEven,
    ];

    /// The config name (`trunc`, `half-even`, ...).
    ///
    /// ```
    /// assert_eq!(glint::format::Round::HalfEven.name(), "half-even");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Round::Trunc => "trunc",
            Round::Ceil => "ceil",
            Round::HalfUp => "half-up",
            Round::HalfDown => "half-down",
            Round::HalfEven => "half-even",
        }
    }

    /// The integer code the reference RTL takes for this mode (`RND_*` of `hdl_ref/`: the
    /// explicit discriminant, 0 trunc, 1 ceil, 2 half-up, 3 half-down, 4 half-even).
    ///
    /// ```
    /// assert_eq!(glint::format::Round::HalfEven.rtl_code(), 4);
    /// ```
    pub fn rtl_code(self) -> u32 {
        self as u32
    }
}

impl fmt::Display for Round {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Round {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Round::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Round::ALL.iter().map(|r| r.name()).collect();
                format!(
                    "unknown rounding mode '{s}' (allowed: {})",
                    names.join(", ")
                )
            })
    }
}

/// What happens to a value outside a format's range.
///
/// ```
/// use glint::format::{Format, Overflow};
/// let f = Format::unsigned(2, 0); // 0..=3
/// assert_eq!(f.overflow(5, Overflow::Saturate), 3);
/// assert_eq!(f.overflow(5, Overflow::Wrap), 1);
/// ```
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Overflow {
    /// Clamp to the nearest representable value.
    #[default]
    Saturate = 0,
    /// Keep the low bits (modular, two's complement for signed formats).
    Wrap = 1,
}

impl Overflow {
    /// The config name.
    ///
    /// ```
    /// assert_eq!(glint::format::Overflow::Wrap.name(), "wrap");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Overflow::Saturate => "saturate",
            Overflow::Wrap => "wrap",
        }
    }

    /// The integer code the reference RTL takes for this mode (0 saturate, 1 wrap).
    ///
    /// ```
    /// assert_eq!(glint::format::Overflow::Wrap.rtl_code(), 1);
    /// ```
    pub fn rtl_code(self) -> u32 {
        self as u32
    }
}

/// A fixed-point format: `int` integer bits (including the sign bit when `signed`, as in
/// `ac_fixed`, `ap_fixed` and the `fixed` crate) and `frac` fraction bits.
///
/// ```
/// use glint::format::Format;
/// let q = Format::unsigned(1, 16); // UQ1.16: 0 ..= 2 − 2^-16
/// assert_eq!(q.width(), 17);
/// assert_eq!(q.max_raw(), (1 << 17) - 1);
/// let s = Format::signed(4, 4); // SQ4.4: −8 ..= 8 − 2^-4
/// assert_eq!(s.min_raw(), -128);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Format {
    /// Integer bits (including the sign bit when signed).
    pub int: u32,
    /// Fraction bits.
    pub frac: u32,
    /// Two's complement when true.
    pub signed: bool,
}

impl Format {
    /// An unsigned format.
    pub const fn unsigned(int: u32, frac: u32) -> Format {
        Format {
            int,
            frac,
            signed: false,
        }
    }

    /// A signed (two's complement) format; `int` includes the sign bit.
    pub const fn signed(int: u32, frac: u32) -> Format {
        Format {
            int,
            frac,
            signed: true,
        }
    }

    /// Total bits.
    pub const fn width(&self) -> u32 {
        self.int + self.frac
    }

    /// The smallest raw value.
    pub const fn min_raw(&self) -> i128 {
        if self.signed {
            -(1i128 << (self.width() - 1))
        } else {
            0
        }
    }

    /// The largest raw value.
    pub const fn max_raw(&self) -> i128 {
        if self.signed {
            (1i128 << (self.width() - 1)) - 1
        } else {
            (1i128 << self.width()) - 1
        }
    }

    /// Clamp `raw` into the format's range.
    ///
    /// ```
    /// use glint::format::Format;
    /// assert_eq!(Format::signed(3, 0).saturate(-9), -4);
    /// ```
    pub fn saturate(&self, raw: i128) -> i128 {
        raw.clamp(self.min_raw(), self.max_raw())
    }

    /// Keep the low `width` bits of `raw`, sign-extended for a signed format.
    ///
    /// ```
    /// use glint::format::Format;
    /// assert_eq!(Format::signed(3, 0).wrap(5), -3);
    /// assert_eq!(Format::unsigned(3, 0).wrap(-1), 7);
    /// ```
    pub fn wrap(&self, raw: i128) -> i128 {
        let w = self.width();
        let low = raw & ((1i128 << w) - 1);
        if self.signed && (low >> (w - 1)) & 1 == 1 {
            low - (1i128 << w)
        } else {
            low
        }
    }

    /// Apply an overflow mode.
    pub fn overflow(&self, raw: i128, mode: Overflow) -> i128 {
        match mode {
            Overflow::Saturate => self.saturate(raw),
            Overflow::Wrap => self.wrap(raw),
        }
    }

    /// Quantize a raw value with `from_frac` fraction bits into this format: round to
    /// `self.frac` fraction bits, then handle overflow.
    ///
    /// ```
    /// use glint::format::{Format, Overflow, Round};
    /// let f = Format::unsigned(2, 2);
    /// // 1.375 (raw 11, 3 fraction bits) → 1.5 (raw 6) with half-even
    /// assert_eq!(f.quantize(11, 3, Round::HalfEven, Overflow::Saturate), 6);
    /// // 7.0 saturates to 3.75
    /// assert_eq!(f.quantize(56, 3, Round::Trunc, Overflow::Saturate), 15);
    /// ```
    pub fn quantize(&self, raw: i128, from_frac: u32, round: Round, ovf: Overflow) -> i128 {
        self.overflow(requantize(raw, from_frac, self.frac, round), ovf)
    }

    /// [`Format::quantize`] with saturation.
    pub fn saturating_quantize(&self, raw: i128, from_frac: u32, round: Round) -> i128 {
        self.quantize(raw, from_frac, round, Overflow::Saturate)
    }

    /// [`Format::quantize`] with wrapping.
    pub fn wrapping_quantize(&self, raw: i128, from_frac: u32, round: Round) -> i128 {
        self.quantize(raw, from_frac, round, Overflow::Wrap)
    }

    /// The product of two raw values, quantized into this format.
    ///
    /// ```
    /// use glint::format::{Format, Overflow, Round};
    /// let q = Format::unsigned(1, 4);
    /// // 0.75 * 0.75 = 0.5625 = 9/16
    /// assert_eq!(q.mul(12, 4, 12, 4, Round::Trunc, Overflow::Saturate), 9);
    /// ```
    pub fn mul(
        &self,
        a: i128,
        a_frac: u32,
        b: i128,
        b_frac: u32,
        round: Round,
        ovf: Overflow,
    ) -> i128 {
        self.quantize(a * b, a_frac + b_frac, round, ovf)
    }

    /// Quantize a real number into this format. `None` for NaN. Values whose raw code would
    /// exceed ±2^120 saturate whatever the overflow mode.
    ///
    /// ```
    /// use glint::format::{Format, Overflow, Round};
    /// let q = Format::unsigned(1, 16);
    /// assert_eq!(q.from_f64(0.5, Round::HalfEven, Overflow::Saturate), Some(32768));
    /// assert_eq!(q.from_f64(9.0, Round::HalfEven, Overflow::Saturate), Some(q.max_raw()));
    /// ```
    pub fn from_f64(&self, v: f64, round: Round, ovf: Overflow) -> Option<i128> {
        if v.is_nan() {
            return None;
        }
        // Exact: an f64 is m·2^e; scale by 2^frac and round the integer part.
        let scaled = v * (self.frac as f64).exp2();
        // Beyond ±2^120 raw no format here can hold the value: it saturates whatever `ovf`.
        if scaled.abs() >= 2f64.powi(120) {
            return Some(if scaled > 0.0 {
                self.max_raw()
            } else {
                self.min_raw()
            });
        }
        let floor = scaled.floor();
        let rem = scaled - floor; // exact for |scaled| < 2^52; beyond that rem is 0
        let q = floor as i128;
        let up = match round {
            Round::Trunc => false,
            Round::Ceil => rem > 0.0,
            Round::HalfUp => rem >= 0.5,
            Round::HalfDown => rem > 0.5,
            Round::HalfEven => rem > 0.5 || (rem == 0.5 && q & 1 == 1),
        };
        Some(self.overflow(q + up as i128, ovf))
    }

    /// The real value of a raw integer in this format.
    ///
    /// ```
    /// assert_eq!(glint::format::Format::unsigned(1, 4).to_f64(8), 0.5);
    /// ```
    pub fn to_f64(&self, raw: i128) -> f64 {
        to_f64(raw, self.frac)
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = if self.signed { "SQ" } else { "UQ" };
        write!(f, "{s}{}.{}", self.int, self.frac)
    }
}

/// `raw / 2^frac` as f64 (rounded to nearest by the conversion).
///
/// ```
/// assert_eq!(glint::format::to_f64(3, 2), 0.75);
/// ```
pub fn to_f64(raw: i128, frac: u32) -> f64 {
    raw as f64 / (frac as f64).exp2()
}

/// Drop `s` fraction bits of `raw` with the given rounding: `raw / 2^s` rounded to an integer.
///
/// ```
/// use glint::format::{round_shr, Round};
/// assert_eq!(round_shr(-5, 1, Round::Trunc), -3); // −2.5 → −3 (toward −∞)
/// assert_eq!(round_shr(-5, 1, Round::HalfUp), -2); // ties toward +∞
/// assert_eq!(round_shr(7, 2, Round::HalfDown), 2); // 1.75 → 2
/// assert_eq!(round_shr(6, 2, Round::HalfDown), 1); // 1.5 → 1
/// assert_eq!(round_shr(5, 2, Round::Ceil), 2); // 1.25 → 2
/// ```
pub fn round_shr(raw: i128, s: u32, round: Round) -> i128 {
    if s == 0 {
        return raw;
    }
    let q = raw >> s; // floor
    let r = raw - (q << s); // 0 <= r < 2^s
    let h = 1i128 << (s - 1);
    let up = match round {
        Round::Trunc => false,
        Round::Ceil => r != 0,
        Round::HalfUp => r >= h,
        Round::HalfDown => r > h,
        Round::HalfEven => r > h || (r == h && q & 1 == 1),
    };
    q + up as i128
}

/// Move `raw` from `from` to `to` fraction bits: exact when `to >= from`, else [`round_shr`].
///
/// ```
/// use glint::format::{requantize, Round};
/// assert_eq!(requantize(3, 2, 4, Round::Trunc), 12);
/// assert_eq!(requantize(13, 4, 2, Round::HalfEven), 3);
/// ```
pub fn requantize(raw: i128, from: u32, to: u32, round: Round) -> i128 {
    if to >= from {
        raw << (to - from)
    } else {
        round_shr(raw, from - to, round)
    }
}

/// Whether dropping `s` bits of `raw` is a rounding tie (the dropped part is exactly one half).
///
/// ```
/// assert!(glint::format::is_tie(6, 2));
/// assert!(!glint::format::is_tie(7, 2));
/// ```
pub fn is_tie(raw: i128, s: u32) -> bool {
    s > 0 && raw & ((1i128 << s) - 1) == 1i128 << (s - 1)
}
