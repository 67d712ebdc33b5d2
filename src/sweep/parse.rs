//! The sweep's command-line lists: widths, roundings and the exponent range.

use crate::datapath::{N_MAX, N_MIN};
use crate::error::{Error, Result};
use crate::format::{Round, MAX_FRAC, MIN_FRAC};

/// Widths a family may take (every stage's fraction bits).
const WIDTHS: std::ops::RangeInclusive<u32> = MIN_FRAC..=MAX_FRAC;

/// A range `A..=B` or `A..B` as its inclusive bounds `(A, B)` or `(A, B − 1)`; `None` when
/// `s` has no `..`, `Some(Err(()))` when a bound is not a number. `A..0` gives `(A, 0)`,
/// which callers reject (empty for A > 0, out of range for A = 0).
pub(super) fn parse_range(s: &str) -> Option<std::result::Result<(u32, u32), ()>> {
    let (a, b) = s.split_once("..")?;
    let (incl, b) = match b.strip_prefix('=') {
        Some(b) => (true, b),
        None => (false, b),
    };
    let bounds = (|| {
        let a: u32 = a.trim().parse().ok()?;
        let b: u32 = b.trim().parse().ok()?;
        Some((a, if incl { b } else { b.saturating_sub(1) }))
    })();
    Some(bounds.ok_or(()))
}

/// The first element of `v` that also occurs earlier in `v`.
fn first_repeat<T: PartialEq>(v: &[T]) -> Option<&T> {
    v.iter()
        .enumerate()
        .find_map(|(i, t)| v[..i].contains(t).then_some(t))
}

/// Parse a width list: `8..=24`, `8..24`, `8,12,16` or `16`; every width in [`MIN_FRAC`]..=[`MAX_FRAC`].
///
/// ```
/// use glint::sweep::parse_widths;
/// assert_eq!(parse_widths("8..=10").unwrap(), [8, 9, 10]);
/// assert_eq!(parse_widths("8,12").unwrap(), [8, 12]);
/// assert!(parse_widths("20..=8").is_err());
/// assert!(parse_widths("2..=8").is_err());
/// assert!(parse_widths("8,8").is_err()); // two configs of one name
/// ```
pub fn parse_widths(s: &str) -> Result<Vec<u32>> {
    let bad = |why: &str| {
        Error::Input(format!(
            "widths '{s}': {why} (e.g. 8..=24 or 8,12,16; each {}..={})",
            WIDTHS.start(),
            WIDTHS.end()
        ))
    };
    let v: Vec<u32> = match parse_range(s) {
        Some(r) => {
            let (a, hi) = r.map_err(|_| bad("not a range"))?;
            if hi < a {
                return Err(bad("empty range"));
            }
            // bounds first: a range is expanded only inside the allowed widths
            if !WIDTHS.contains(&a) || !WIDTHS.contains(&hi) {
                return Err(bad("width out of range"));
            }
            (a..=hi).collect()
        }
        None if s.len() > 4096 => return Err(bad("longer than 4096 characters")),
        None => s
            .split(',')
            .map(|t| t.trim().parse().map_err(|_| bad("not a number")))
            .collect::<Result<_>>()?,
    };
    if v.is_empty() || v.iter().any(|w| !WIDTHS.contains(w)) {
        return Err(bad("width out of range"));
    }
    if let Some(w) = first_repeat(&v) {
        return Err(bad(&format!("{w} is given twice")));
    }
    Ok(v)
}

/// Parse a rounding list: `trunc,half-even`.
///
/// ```
/// use glint::{format::Round, sweep::parse_roundings};
/// assert_eq!(parse_roundings("trunc,half-even").unwrap(), [Round::Trunc, Round::HalfEven]);
/// assert!(parse_roundings("nearest").is_err());
/// assert!(parse_roundings("trunc,trunc").is_err());
/// ```
pub fn parse_roundings(s: &str) -> Result<Vec<Round>> {
    let v: Vec<Round> = s
        .split(',')
        .map(|t| {
            t.trim()
                .parse::<Round>()
                .map_err(|e| Error::Input(format!("rounding '{s}': {e}")))
        })
        .collect::<Result<_>>()?;
    if let Some(r) = first_repeat(&v) {
        return Err(Error::Input(format!(
            "rounding '{s}': {r} is given twice (each mode once)"
        )));
    }
    Ok(v)
}

/// Parse an exponent range `16..=1024` (or one n).
///
/// ```
/// assert_eq!(glint::sweep::parse_n_range("16..=64").unwrap(), (16, 64));
/// assert_eq!(glint::sweep::parse_n_range("16..64").unwrap(), (16, 63));
/// assert_eq!(glint::sweep::parse_n_range("100").unwrap(), (100, 100));
/// assert!(glint::sweep::parse_n_range("8..=64").is_err());
/// assert!(glint::sweep::parse_n_range("16..16").is_err());
/// ```
pub fn parse_n_range(s: &str) -> Result<(u16, u16)> {
    let bad = || {
        Error::Input(format!(
            "n range '{s}' is not a range within {N_MIN}..={N_MAX} (e.g. {N_MIN}..={N_MAX})"
        ))
    };
    let (a, b) = match parse_range(s) {
        Some(r) => r.map_err(|_| bad())?,
        None => {
            let a: u32 = s.trim().parse().map_err(|_| bad())?;
            (a, a)
        }
    };
    if a < u32::from(N_MIN) || b > u32::from(N_MAX) || a > b {
        return Err(bad());
    }
    // within N_MIN..=N_MAX, so both fit
    Ok((a as u16, b as u16))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every malformed or out-of-range list is refused with its own reason.
    #[test]
    fn bad_lists_name_their_reason() {
        let why = |s: &str| parse_widths(s).unwrap_err().to_string();
        assert!(why("8..x").contains("not a range"), "{}", why("8..x"));
        assert!(why("8..8").contains("empty range"));
        assert!(why("8..0").contains("empty range"));
        assert!(why("0..0").contains("width out of range"));
        assert!(why("8,x").contains("not a number"));
        assert!(why("49").contains("width out of range"));
        assert!(why("8..=10,9").contains("not a range"));
        assert_eq!(parse_widths("4..49").unwrap().len(), 45);
        for s in [
            "x",
            "16..0",
            "0..0",
            "15..=20",
            "16..=1025",
            "20..=19",
            "16..=",
            "",
        ] {
            assert!(parse_n_range(s).is_err(), "{s}");
        }
        assert_eq!(parse_n_range(" 16 ..= 1024 ").unwrap(), (16, 1024));
        assert_eq!(parse_n_range("1024..1025").unwrap(), (1024, 1024));
    }
}
