//! Exact dyadic rationals `num · 2^exp`: every reference, coefficient, input and error of the
//! datapath is one (see the module docs of [`super`]).

use num_bigint::{BigInt, BigUint, Sign};
use num_traits::{One, Signed, ToPrimitive, Zero};
use std::cmp::Ordering;
use std::fmt;

/// An exact dyadic rational `num · 2^exp`, kept reduced (`num` odd, or `num = 0` and
/// `exp = 0`), so equal values have equal representations.
///
/// ```
/// use glint::exact::Dyadic;
/// let a = Dyadic::new(6.into(), -3); // 6/8 = 3/4
/// assert_eq!(a, Dyadic::new(3.into(), -2));
/// assert_eq!(a.to_string(), "3/2^2");
/// assert_eq!(a.to_f64(), 0.75);
/// assert_eq!("3/2^2".parse::<Dyadic>().unwrap(), a);
/// assert_eq!(a.to_sci(3), "7.50e-1");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Dyadic {
    num: BigInt,
    exp: i64,
}

impl Default for Dyadic {
    fn default() -> Dyadic {
        Dyadic::zero()
    }
}

impl Dyadic {
    /// `num · 2^exp`, reduced.
    pub fn new(num: BigInt, exp: i64) -> Dyadic {
        match num.trailing_zeros() {
            None => Dyadic::zero(),
            Some(t) => Dyadic {
                num: num >> t,
                exp: exp + t as i64,
            },
        }
    }

    /// 0.
    pub fn zero() -> Dyadic {
        Dyadic {
            num: BigInt::zero(),
            exp: 0,
        }
    }

    /// An integer.
    pub fn int(v: impl Into<BigInt>) -> Dyadic {
        Dyadic::new(v.into(), 0)
    }

    /// A raw fixed-point value `raw / 2^frac`.
    ///
    /// ```
    /// use glint::exact::Dyadic;
    /// assert_eq!(Dyadic::fixed(3, 4).to_f64(), 3.0 / 16.0);
    /// ```
    pub fn fixed(raw: u128, frac: u32) -> Dyadic {
        Dyadic::new(BigInt::from(raw), -(frac as i64))
    }

    /// The exact value of a finite f64 (`None` for NaN and infinities).
    ///
    /// ```
    /// use glint::exact::Dyadic;
    /// assert_eq!(Dyadic::from_f64(0.1).unwrap().to_f64(), 0.1);
    /// assert_eq!(Dyadic::from_f64(-2.5).unwrap(), Dyadic::new((-5).into(), -1));
    /// assert!(Dyadic::from_f64(f64::NAN).is_none());
    /// ```
    pub fn from_f64(v: f64) -> Option<Dyadic> {
        if !v.is_finite() {
            return None;
        }
        let bits = v.to_bits();
        let neg = bits >> 63 == 1;
        let be = ((bits >> 52) & 0x7ff) as i64;
        let frac = bits & ((1u64 << 52) - 1);
        let (m, e) = if be == 0 {
            (frac, -1074)
        } else {
            (frac | (1u64 << 52), be - 1075)
        };
        let m = BigInt::from(m);
        Some(Dyadic::new(if neg { -m } else { m }, e))
    }

    /// The reduced numerator.
    pub fn numerator(&self) -> &BigInt {
        &self.num
    }

    /// The power of two: the value is `numerator · 2^exponent`.
    pub fn exponent(&self) -> i64 {
        self.exp
    }

    /// Whether the value is 0.
    pub fn is_zero(&self) -> bool {
        self.num.is_zero()
    }

    /// −1, 0 or 1.
    pub fn signum(&self) -> i32 {
        match self.num.sign() {
            Sign::Minus => -1,
            Sign::NoSign => 0,
            Sign::Plus => 1,
        }
    }

    /// |self|.
    pub fn abs(&self) -> Dyadic {
        Dyadic {
            num: self.num.abs(),
            exp: self.exp,
        }
    }

    /// `self · 2^k` (exact).
    pub fn shl(&self, k: i64) -> Dyadic {
        if self.is_zero() {
            return Dyadic::zero();
        }
        Dyadic {
            num: self.num.clone(),
            exp: self.exp + k,
        }
    }

    /// Both numerators on the common exponent `min(exp)`.
    fn aligned(&self, o: &Dyadic) -> (BigInt, BigInt, i64) {
        let e = self.exp.min(o.exp);
        (
            &self.num << (self.exp - e) as u64,
            &o.num << (o.exp - e) as u64,
            e,
        )
    }

    /// `self + o`.
    pub fn add(&self, o: &Dyadic) -> Dyadic {
        let (a, b, e) = self.aligned(o);
        Dyadic::new(a + b, e)
    }

    /// `self − o`.
    pub fn sub(&self, o: &Dyadic) -> Dyadic {
        let (a, b, e) = self.aligned(o);
        Dyadic::new(a - b, e)
    }

    /// `self · o`.
    pub fn mul(&self, o: &Dyadic) -> Dyadic {
        // a product of odd numerators is odd: no reduction needed
        if self.is_zero() || o.is_zero() {
            return Dyadic::zero();
        }
        Dyadic {
            num: &self.num * &o.num,
            exp: self.exp + o.exp,
        }
    }

    /// ⌊log2 |self|⌋ (`None` for 0).
    pub fn ilog2(&self) -> Option<i64> {
        (!self.is_zero()).then(|| self.num.bits() as i64 - 1 + self.exp)
    }

    /// The nearest f64, ties to even (correctly rounded, subnormals and overflow to ±∞
    /// included).
    pub fn to_f64(&self) -> f64 {
        if self.is_zero() {
            return 0.0;
        }
        let neg = self.num.sign() == Sign::Minus;
        let mag = self.num.magnitude();
        let top = mag.bits() as i64 - 1 + self.exp; // ⌊log2 |v|⌋
                                                    // the unit of the result's last mantissa bit
        let unit = (top - 52).max(-1074);
        let shift = unit - self.exp; // bits of `mag` below the unit
        let q: u64 = if shift <= 0 {
            (mag << (-shift) as u64).to_u64().unwrap_or(u64::MAX)
        } else {
            let s = shift as u64;
            let q = mag >> s;
            let r = mag - (&q << s);
            let half = BigUint::one() << (s - 1);
            let mut q = q.to_u64().unwrap_or(u64::MAX);
            if r > half || (r == half && q & 1 == 1) {
                q += 1;
            }
            q
        };
        let v = ldexp(q as f64, unit);
        if neg {
            -v
        } else {
            v
        }
    }

    /// Decimal scientific notation with `digits` (≥ 1) significant digits, correctly rounded
    /// (ties to even): `d.ddd…e±X`; `0` for zero.
    ///
    /// ```
    /// use glint::exact::Dyadic;
    /// let third_ish = Dyadic::new(1.into(), -3); // 0.125
    /// assert_eq!(third_ish.to_sci(2), "1.2e-1"); // the tie 0.125 rounds to even
    /// assert_eq!(Dyadic::int(-1000).to_sci(1), "-1e3");
    /// ```
    pub fn to_sci(&self, digits: u32) -> String {
        let digits = digits.max(1);
        if self.is_zero() {
            return "0".into();
        }
        let mag = self.num.magnitude();
        // estimate the decimal exponent E = ⌊log10 |v|⌋ from the binary one, then correct
        let top = mag.bits() as i64 - 1 + self.exp;
        let mut e10 = ((top as f64) * std::f64::consts::LOG10_2).floor() as i64;
        loop {
            // q = round(|v| · 10^(digits − 1 − E)); it must have `digits` digits
            let k = digits as i64 - 1 - e10;
            let q = round_scaled(mag, self.exp, k);
            let s = q.to_string();
            let lo = BigUint::from(10u32).pow(digits - 1);
            if q < lo {
                e10 -= 1;
                continue;
            }
            if s.len() > digits as usize {
                // either E was underestimated or rounding carried to 10^digits
                if q == BigUint::from(10u32).pow(digits) {
                    let mut s = "1".to_string();
                    if digits > 1 {
                        s.push('.');
                        s.push_str(&"0".repeat(digits as usize - 1));
                    }
                    return format!("{}{s}e{}", self.sign_str(), e10 + 1);
                }
                e10 += 1;
                continue;
            }
            let (head, tail) = s.split_at(1);
            let body = if tail.is_empty() {
                head.to_string()
            } else {
                format!("{head}.{tail}")
            };
            return format!("{}{body}e{e10}", self.sign_str());
        }
    }

    fn sign_str(&self) -> &'static str {
        if self.num.sign() == Sign::Minus {
            "-"
        } else {
            ""
        }
    }
}

/// `round_half_even(m · 2^e · 10^k)` for a non-negative integer m.
fn round_scaled(m: &BigUint, e: i64, k: i64) -> BigUint {
    // numerator / denominator with powers of 2 and 10 on the right sides
    let ten = BigUint::from(10u32);
    let mut num = m.clone();
    let mut den = BigUint::one();
    if k >= 0 {
        num *= ten.pow(k as u32);
    } else {
        den *= ten.pow((-k) as u32);
    }
    if e >= 0 {
        num <<= e as u64;
    } else {
        den <<= (-e) as u64;
    }
    let q = &num / &den;
    let r2 = (&num - &q * &den) << 1u32;
    match r2.cmp(&den) {
        Ordering::Greater => q + 1u32,
        Ordering::Equal if q.bit(0) => q + 1u32,
        _ => q,
    }
}

/// `q · 2^e` for an integer-valued f64 `q < 2^54`, exactly whenever the result is
/// representable (normal or subnormal), ±∞ on overflow.
pub(super) fn ldexp(mut q: f64, mut e: i64) -> f64 {
    // scale in steps that keep every intermediate exact: up while e > 0, down while e < 0
    while e > 0 {
        let s = e.min(960);
        q *= f64::from_bits(((1023 + s) as u64) << 52);
        e -= s;
        if q.is_infinite() {
            return q;
        }
    }
    if e < 0 {
        // q < 2^54: first to a value in [1, 2^54) times 2^−52, then the rest in one step
        // of at most 2^−1022 at a time, only the last of which may land in the subnormals
        // (exact there: the caller rounded q at the subnormal unit)
        let s = (-e).min(52);
        q *= f64::from_bits(((1023 - s) as u64) << 52);
        e += s;
        while e < 0 {
            let s = (-e).min(1022);
            q *= f64::from_bits(((1023 - s) as u64) << 52);
            e += s;
        }
    }
    q
}

impl PartialOrd for Dyadic {
    fn partial_cmp(&self, o: &Dyadic) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for Dyadic {
    fn cmp(&self, o: &Dyadic) -> Ordering {
        let (sa, sb) = (self.signum(), o.signum());
        if sa != sb || sa == 0 {
            return sa.cmp(&sb);
        }
        // same sign, both non-zero: compare magnitudes by their top bit first
        let (ta, tb) = (self.ilog2().unwrap(), o.ilog2().unwrap());
        let mag = if ta != tb {
            ta.cmp(&tb)
        } else {
            let (a, b, _) = self.aligned(o);
            a.abs().cmp(&b.abs())
        };
        if sa > 0 {
            mag
        } else {
            mag.reverse()
        }
    }
}

/// The exact value as a reduced fraction: an integer (`-12`), or `num/2^s` with `num` odd.
impl fmt::Display for Dyadic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.exp >= 0 {
            write!(f, "{}", &self.num << self.exp as u64)
        } else {
            write!(f, "{}/2^{}", self.num, -self.exp)
        }
    }
}

/// Parses what [`Dyadic`]'s `Display` writes: `INT` or `INT/2^S`.
impl std::str::FromStr for Dyadic {
    type Err = String;
    fn from_str(s: &str) -> Result<Dyadic, String> {
        let bad = || format!("'{s}' is not a dyadic fraction (INT or INT/2^S)");
        let (n, e) = match s.split_once("/2^") {
            Some((n, e)) => (n, -e.parse::<i64>().map_err(|_| bad())?),
            None => (s, 0),
        };
        let n: BigInt = n.parse().map_err(|_| bad())?;
        Ok(Dyadic::new(n, e))
    }
}
