//! The one bisection of the crate: the first integer at which a monotone predicate holds
//! (the first lit code of a lobe, the smallest input reaching a stage value, the first code
//! with a positive cs_16 base).

/// The smallest `x` in `lo..hi` with `pred(x)`, or `hi` when there is none; `pred` must be
/// monotone (false, then true) over `lo..hi`. Evaluates `pred` about log₂(hi − lo) times,
/// never at `hi`.
///
/// ```
/// use glint::bisect::first_true;
/// assert_eq!(first_true(0, 100, |x| x * x >= 50), 8);
/// assert_eq!(first_true(0, 100, |_| false), 100);
/// assert_eq!(first_true(5, 100, |_| true), 5);
/// assert_eq!(first_true(7, 7, |_| unreachable!()), 7);
/// ```
pub fn first_true(lo: u64, hi: u64, mut pred: impl FnMut(u64) -> bool) -> u64 {
    let (mut lo, mut hi) = (lo, hi);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if pred(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
}

/// [`first_true`] by galloping up from `lo`: probes `lo`, `lo + 2`, `lo + 6`, `lo + 14`, …
/// (gaps doubling) until `pred` holds, then bisects the last gap. The same result for a monotone `pred`, in
/// about 2·log₂(result − lo) evaluations instead of log₂(hi − lo): the faster search when
/// the answer lies near `lo` (a run of searches with increasing targets, each starting where
/// the previous one ended). Never evaluates at `hi`.
///
/// ```
/// use glint::bisect::{first_true, first_true_near};
/// assert_eq!(first_true_near(0, 100, |x| x * x >= 50), 8);
/// assert_eq!(first_true_near(0, 100, |_| false), 100);
/// let mut evals = 0;
/// let at = first_true_near(1000, 1 << 40, |x| { evals += 1; x >= 1003 });
/// assert_eq!((at, at), (1003, first_true(1000, 1 << 40, |x| x >= 1003)));
/// assert!(evals <= 5, "{evals}");
/// ```
pub fn first_true_near(lo: u64, hi: u64, mut pred: impl FnMut(u64) -> bool) -> u64 {
    let (mut base, mut step) = (lo, 1u64);
    // pred is false below base
    while base < hi {
        let probe = base + (step - 1).min(hi - 1 - base);
        if pred(probe) {
            return first_true(base, probe, pred);
        }
        base = probe + 1;
        step = step.saturating_mul(2);
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::{first_true, first_true_near};

    /// Against a linear scan, for every threshold of small ranges.
    #[test]
    fn agrees_with_a_linear_scan() {
        for lo in 0..20u64 {
            for hi in lo..40 {
                for t in 0..45u64 {
                    let want = (lo..hi).find(|&x| x >= t).unwrap_or(hi);
                    assert_eq!(first_true(lo, hi, |x| x >= t), want, "{lo}..{hi} at {t}");
                    assert_eq!(
                        first_true_near(lo, hi, |x| x >= t),
                        want,
                        "{lo}..{hi} at {t}"
                    );
                }
            }
        }
        assert_eq!(first_true(0, u64::MAX, |x| x >= u64::MAX - 3), u64::MAX - 3);
        assert_eq!(
            first_true_near(0, u64::MAX, |x| x >= u64::MAX - 3),
            u64::MAX - 3
        );
        assert_eq!(first_true_near(0, u64::MAX, |_| false), u64::MAX);
    }
}
