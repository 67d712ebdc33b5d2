//! The cheapest lobe datapath within a target error, proven by exhaustive sweeps.
//!
//! **The space** ([`space`]): the lobe format UQ1.F is fixed, and so is the input format
//! UQ1.I unless the error counts the input's own quantization ([`input`]: then every input
//! width of `in_frac_min..=in_frac` is searched, the error of a code taken over the real
//! inputs it stands for); the `mul` stage and the squarings sq1..sq3 take any fraction width
//! in `F..=F + extra`, sq4 is F; every rounding stage takes any mode of the given list; with
//! truncation allowed, each squaring drops `t ∈ {0, ⌊t_max/2⌋, t_max − 2, t_max − 1, t_max}` columns (`"mean"`
//! compensation). The error of a config is its exhaustive max |lobe − reference(x_q, n)| in
//! LSB of 2^−F over every input code and every n of the range ([`eval`]).
//!
//! **The search** ([`search`]) visits the points in increasing cost (ties in the space's
//! fixed order); the first one whose exhaustive error is at most the target wins, and its
//! complete sweep is the proof. A point is rejected only by a measured error over the target
//! (at a sample that failed an earlier point, or in the first row of its own sweep that goes
//! over) or by a proven lower bound above it; pruning changes how fast the search gets there,
//! never the winner (tested against the unpruned search, which sweeps every point fully):
//!
//! - the **analytic bound** (`Pipeline::lobe_error_bound`, ≥ the error of every sample):
//!   the cheapest point whose bound (against cos^n plus max |cos^n − cs_16|, with
//!   `--input-error` plus the quantization's) is ≤ the target meets it, so no dearer point is ever
//!   visited; it is still swept when reached, like every winner;
//! - **monotonicity of the cost** ([`cost`], tested): a wider stage is never cheaper, so the
//!   cut's untruncated points bound every dearer width; the cost order is computed once for
//!   every target of the front (it does not depend on the target);
//! - **lit scan and early exit**: a point is scanned over its lit codes
//!   ([`eval::lit_scan`]) before its sweep, and the sweep stops at the first row over the
//!   target; the sample found is tried first on the next points;
//! - a **lower bound** ([`search::reference_floor`]): no F-bit lobe is closer to the
//!   reference than the reference's distance to the F-bit grid, and (against cos^n) no point
//!   is closer than `max |cos^n − cs_16| − its bound`; a target below it is impossible.
//!
//! The cost ([`Objective`]): `bits` ([`cost_bits`]) counts partial-product, adder and register
//! bits; `ice40-luts` and `ecp5` are linear models of them fitted to `glint hw` ([`area`]).

pub mod area;
pub mod cost;
pub mod eval;
pub mod frontier;
pub mod input;
pub mod model;
pub mod output;
pub mod search;
pub mod space;

pub use area::{AreaModel, Objective};
pub use cost::{cost_bits, Features};
pub use eval::Measure;
pub use input::InputError;
pub use search::{
    search, search_targets, search_unpruned, uniform_best, Found, Outcome, SearchStats,
};
pub use space::{candidates, space, Cand};

use crate::datapath::{N_MAX, N_MIN};
use crate::format::Round;
use std::ops::RangeInclusive;

/// The reference the lobe is measured against: `cs16` (the f64 cs_16 at the input code, the
/// datapath's own quantization error) or `cos_n` (x^n, adding cs_16's approximation error).
pub use crate::exact::Reference;

/// Parse a reference name (`cs16`, `cos_n`).
pub fn parse_reference(s: &str) -> crate::Result<Reference> {
    match s {
        "cs16" | "cs_16" => Ok(Reference::Cs16),
        "cos_n" | "cosn" => Ok(Reference::CosN),
        _ => Err(crate::Error::Input(format!(
            "'{s}' is not a reference (allowed: cs16, cos_n)"
        ))),
    }
}

/// What to search.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Input fraction bits I: the widest input searched (the only one with
    /// [`InputError::Exclude`]).
    pub in_frac: u32,
    /// The narrowest input searched (= `in_frac` with [`InputError::Exclude`]).
    pub in_frac_min: u32,
    /// Whether the error counts the input's own quantization ([`input`]).
    pub input_error: InputError,
    /// Lobe fraction bits F.
    pub out_frac: u32,
    /// The target: max error ≤ this many LSB of 2^−F.
    pub target_lsb: f64,
    /// The exponents every config must meet the target at.
    pub n: RangeInclusive<u16>,
    /// The rounding modes a stage may use.
    pub roundings: Vec<Round>,
    /// Whether squarings may be truncated.
    pub allow_truncation: bool,
    /// Internal widths searched: `F..=F + extra`.
    pub extra: u32,
    /// The reference.
    pub reference: Reference,
}

/// The part of a [`Problem`] an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// `target_lsb`.
    Target,
    /// `in_frac`.
    InFrac,
    /// `out_frac`.
    OutFrac,
    /// `extra`.
    Extra,
    /// `n`.
    N,
    /// `roundings`.
    Roundings,
    /// `in_frac_min` with `input_error`.
    InputError,
}

impl Field {
    /// The library's name of the field.
    pub fn concept(self) -> &'static str {
        match self {
            Field::Target => "the target error (LSB)",
            Field::InFrac => "the input fraction bits",
            Field::OutFrac => "the output fraction bits",
            Field::Extra => "the extra internal bits",
            Field::N => "the exponent range",
            Field::Roundings => "the rounding modes",
            Field::InputError => "the input width range",
        }
    }
}

/// A problem that cannot be searched: the field and what is wrong with its value.
#[derive(Debug, Clone, PartialEq)]
pub struct ProblemError {
    /// The field.
    pub field: Field,
    /// The value and what is allowed (no field name).
    pub msg: String,
}

impl std::fmt::Display for ProblemError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.field.concept(), self.msg)
    }
}

impl From<ProblemError> for crate::Error {
    fn from(e: ProblemError) -> crate::Error {
        crate::Error::Input(e.to_string())
    }
}

/// The narrowest and widest input and output fraction widths a problem may ask for.
pub const FRAC_RANGE: RangeInclusive<u32> = 4..=24;
/// The default of `extra`: internal widths `F..=F + 6` (at 12 output bits the faithful
/// configs need internal stages up to 18 bits).
pub const DEFAULT_EXTRA: u32 = 6;
/// The widest internal stage (the kernel's narrow path).
pub const MAX_INTERNAL: u32 = 31;

impl Problem {
    /// A problem with the defaults: every n, `trunc` and `half-up`, no truncation,
    /// [`DEFAULT_EXTRA`] extra bits, against cs_16.
    pub fn new(in_frac: u32, out_frac: u32, target_lsb: f64) -> Problem {
        Problem {
            in_frac,
            in_frac_min: in_frac,
            input_error: InputError::Exclude,
            out_frac,
            target_lsb,
            n: N_MIN..=N_MAX,
            roundings: vec![Round::Trunc, Round::HalfUp],
            allow_truncation: false,
            extra: DEFAULT_EXTRA,
            reference: Reference::Cs16,
        }
    }

    /// The input widths searched: `in_frac_min..=in_frac` (the given one with
    /// [`InputError::Exclude`]: measured at the code, a narrower input only looks better).
    pub fn in_fracs(&self) -> RangeInclusive<u32> {
        self.in_frac_min..=self.in_frac
    }

    /// Check the problem: the bad field and its value.
    pub fn check(&self) -> Result<(), ProblemError> {
        let bad = |field, msg: String| Err(ProblemError { field, msg });
        if !(self.target_lsb > 0.0 && self.target_lsb.is_finite()) {
            return bad(
                Field::Target,
                format!(
                    "{} is not allowed (a positive number of LSB, e.g. 1 for faithful)",
                    self.target_lsb
                ),
            );
        }
        for (field, f) in [
            (Field::InFrac, self.in_frac_min),
            (Field::InFrac, self.in_frac),
            (Field::OutFrac, self.out_frac),
        ] {
            if !FRAC_RANGE.contains(&f) {
                return bad(field, format!("{f} is out of range (allowed 4..=24)"));
            }
        }
        if self.in_frac_min > self.in_frac {
            return bad(
                Field::InFrac,
                format!(
                    "{}..={} is an empty range (allowed A..=B with A <= B)",
                    self.in_frac_min, self.in_frac
                ),
            );
        }
        if self.input_error == InputError::Exclude && self.in_frac_min != self.in_frac {
            return bad(
                Field::InputError,
                format!(
                    "{}..={} is searched only when the input's quantization counts (nearest or trunc; measured at the code, a narrower input only looks better)",
                    self.in_frac_min, self.in_frac
                ),
            );
        }
        if self.out_frac + self.extra > MAX_INTERNAL {
            return bad(
                Field::Extra,
                format!(
                    "{} with {} output bits exceeds {MAX_INTERNAL} internal fraction bits",
                    self.extra, self.out_frac
                ),
            );
        }
        if self.n.is_empty() || *self.n.start() < N_MIN || *self.n.end() > N_MAX {
            let (a, b) = (self.n.start(), self.n.end());
            return bad(
                Field::N,
                format!("{a}..={b} is not allowed (a non-empty range within {N_MIN}..={N_MAX})"),
            );
        }
        if self.roundings.is_empty() {
            return bad(Field::Roundings, "is empty (at least one mode)".into());
        }
        Ok(())
    }
}
