//! The datapath: the config (serde), the built pipeline of stages, the quantized
//! coefficient, and one-sample evaluation with taps. The contract is `docs/datapath.md`.
//!
//! Invariant: [`Pipeline::eval`] is the plain scalar model, written with the functions of
//! [`stage`]; the batch paths (in `crate::kernel`) use the constants resolved here
//! ([`Requant`]) and are tested bit for bit against it.

mod bound;
mod coef;
mod config;
mod energy;
mod eval;
mod explain;
mod hard;
mod kinds;
mod pipeline;
mod requant;
pub mod stage;

pub use bound::{rounding_error, truncation_error};
pub use coef::{
    coef_f64, exponent, CoefForm, Coefficient, N_COUNT, N_MAX, N_MIN, SAFE_EXHAUSTIVE_MAX_FRAC,
};
pub use config::{
    parse_json, CoefMulSpec, CoefSource, Compensation, Config, InputSpec, NlSpec, StageSpec,
    MAX_TRUNCATE, PRESETS,
};
pub use energy::{albedo_of_sum, energy_weight, ENERGY_WEIGHT_FRAC};
pub use explain::{quantize_unit, Bits, Explain, F64Refs, StageOut};
pub(crate) use hard::inv_mod_pow2;
pub use hard::{square_tie_operands, tie_operands, HardCase, HardClass, TIE_NS};
pub use kinds::{StageInfo, StageKind, Tap, Trace};
pub use pipeline::{CoefStage, NlStage, Pipeline};
pub use requant::{Requant, SqTrunc};
