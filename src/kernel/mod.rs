//! Batch evaluation of a built pipeline over slices (struct of arrays): the path sweeps,
//! vectors and renders use. The only place that knows the CPU's vector ISA.
//!
//! Invariant: inputs are assumed valid (x ≤ 1.0, n in 16..=1024, nl ≤ 1.0) — callers
//! validate or generate them; results are bit-identical to [`Pipeline::eval`].
//!
//! # How it is fast
//!
//! - **Two paths, chosen once per kernel.** When every fraction width of the lobe chain is
//!   ≤ 31 (the *narrow* path), every value up to 1.0 = 2^31 fits a `u32` and every product a
//!   `u64`: the loop vectorizes with `vpmuludq` even on AVX2. Wider formats (32..=48) keep
//!   each value in a `u64` lane (the *wide vector* path): on AVX-512 IFMA each exact square
//!   (< 2^97) is two 52-bit multiply-adds (`vpmadd52luq/huq`, the rounding constant in the
//!   accumulator), elsewhere three 32-bit limb products (`vpmuludq`) as a high/low pair; a
//!   truncated or widening squarer, and the stages after the lobe there, use scalar `u128`.
//! - **Run-time ISA dispatch.** The same generic loop is compiled three times (baseline
//!   x86-64, AVX2, AVX-512) with `#[target_feature]`, plus the IFMA wide lobe written with
//!   intrinsics; [`Kernel::new`] picks the best the CPU has ([`Isa::detect`]), so a plain
//!   `cargo build --release` gets the vector code.
//! - **No per-sample config branch.** Rounding is branch-free: truncation a shift, the other
//!   modes `(p + c) >> s`, half-even rounded half up and then, at an exact tie (the low `s`
//!   bits of `p + 2^(s−1)` all zero: a mask test), the odd result made even (a masked and) —
//!   bit-identical to the contract's `(p + c + ((p >> s) & 1)) >> s` of
//!   [`crate::datapath::Requant`]. An exact square never rounds half-even differently from
//!   half-down, so the squarers carry no tie term at all. Which stages exist (N·L,
//!   coefficient, its form) and which rounding terms the chain has are const generics,
//!   fixed per call.
//!
//! [`stats`] reduces a sweep row (errors against the f64 references, monotonicity, energy)
//! with the same per-ISA compilation.

mod narrow;
pub mod stats;
mod wide;

use crate::datapath::Pipeline;
use narrow::{
    EvalConsts, Lane, LobeConsts, COEF_LINEAR, COEF_NONE, COEF_TABLE, RM_ADD, RM_TIE, RM_TRUNC,
    RM_TSQ,
};

/// A code path of the kernel: the instruction set the loops were compiled for.
///
/// ```
/// use glint::kernel::Isa;
/// assert!(Isa::Scalar.is_available());
/// assert!(Isa::detect().is_available());
/// assert_eq!(Isa::Avx512.name(), "avx512");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Isa {
    /// The baseline target (x86-64: SSE2), no run-time features.
    Scalar,
    /// AVX2.
    Avx2,
    /// AVX-512 F, BW, DQ and VL.
    Avx512,
    /// AVX-512 as [`Isa::Avx512`] plus IFMA52 (`vpmadd52luq/huq`: exact 104-bit products of
    /// 52-bit operands), which the wide vector path uses for its squares; every other loop
    /// is the AVX-512 one.
    Avx512Ifma,
}

impl Isa {
    /// Every ISA, slowest first.
    pub const ALL: [Isa; 4] = [Isa::Scalar, Isa::Avx2, Isa::Avx512, Isa::Avx512Ifma];

    /// The name `Kernel::isa` reports.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Scalar => "scalar",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
            Isa::Avx512Ifma => "avx512ifma",
        }
    }

    /// The ISA of a name (see [`Isa::name`]).
    ///
    /// ```
    /// use glint::kernel::Isa;
    /// assert_eq!(Isa::parse("avx2").unwrap(), Isa::Avx2);
    /// assert!(Isa::parse("neon").unwrap_err().to_string().contains("allowed scalar, avx2, avx512"));
    /// ```
    pub fn parse(name: &str) -> crate::Result<Isa> {
        Isa::ALL
            .into_iter()
            .find(|i| i.name() == name)
            .ok_or_else(|| {
                crate::Error::Input(format!(
                    "ISA '{name}' is unknown (allowed scalar, avx2, avx512, avx512ifma)"
                ))
            })
    }

    /// Whether this CPU can run the path.
    pub fn is_available(self) -> bool {
        match self {
            Isa::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512bw")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                    && std::arch::is_x86_feature_detected!("avx512vl")
            }
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512Ifma => {
                Isa::Avx512.is_available() && std::arch::is_x86_feature_detected!("avx512ifma")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The fastest path this CPU can run.
    pub fn detect() -> Isa {
        *Isa::ALL.iter().rev().find(|i| i.is_available()).unwrap()
    }
}

/// A loop body, compiled into each ISA's wrapper (it must be `#[inline(always)]`).
trait Job {
    fn run(self);
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::Job;

    #[target_feature(enable = "avx2")]
    pub(super) fn avx2<J: Job>(j: J) {
        j.run()
    }

    #[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
    pub(super) fn avx512<J: Job>(j: J) {
        j.run()
    }
}

/// Run `j` compiled for `isa` (which must be available: [`Kernel`] only holds available ones).
#[inline(always)]
fn dispatch<J: Job>(isa: Isa, j: J) {
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a Kernel holds `Isa::Avx512` (or `Avx512Ifma`, a superset) only if
        // `is_available` found the features.
        Isa::Avx512 | Isa::Avx512Ifma => unsafe { x86::avx512(j) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a Kernel holds `Isa::Avx2` only if `is_available` found AVX2.
        Isa::Avx2 => unsafe { x86::avx2(j) },
        _ => j.run(),
    }
}

struct NarrowLobe<'a, X, L> {
    k: &'a LobeConsts,
    x: &'a [X],
    n: &'a [u16],
    lobe: &'a mut [L],
}

impl<X: Lane, L: Lane> Job for NarrowLobe<'_, X, L> {
    #[inline(always)]
    fn run(self) {
        let (k, x, n, l) = (self.k, self.x, self.n, self.lobe);
        match (k.left_shifts(), k.mode()) {
            (_, RM_TSQ) => narrow::lobe_loop::<X, L, true, RM_TSQ>(k, x, n, l),
            (false, RM_TRUNC) => narrow::lobe_loop::<X, L, false, RM_TRUNC>(k, x, n, l),
            (false, RM_ADD) => narrow::lobe_loop::<X, L, false, RM_ADD>(k, x, n, l),
            (false, _) => narrow::lobe_loop::<X, L, false, RM_TIE>(k, x, n, l),
            (true, _) => narrow::lobe_loop::<X, L, true, RM_TIE>(k, x, n, l),
        }
    }
}

/// The slices of one batch evaluation: inputs (`nl` empty without the N·L multiply) and
/// outputs, of equal length.
pub(crate) struct Io<'a, X, O> {
    pub(crate) x: &'a [X],
    pub(crate) n: &'a [u16],
    pub(crate) nl: &'a [X],
    pub(crate) lobe: &'a mut [O],
    pub(crate) out: &'a mut [O],
}

struct NarrowEval<'a, X, O, const NL: bool, const COEF: u8> {
    k: &'a LobeConsts,
    e: &'a EvalConsts,
    io: Io<'a, X, O>,
}

impl<X: Lane, O: Lane, const NL: bool, const COEF: u8> Job for NarrowEval<'_, X, O, NL, COEF> {
    #[inline(always)]
    fn run(self) {
        let (k, e, io) = (self.k, self.e, self.io);
        match (k.left_shifts(), k.mode()) {
            (_, RM_TSQ) => narrow::eval_loop::<X, O, NL, COEF, true, RM_TSQ>(k, e, io),
            (false, RM_TRUNC) => narrow::eval_loop::<X, O, NL, COEF, false, RM_TRUNC>(k, e, io),
            (false, RM_ADD) => narrow::eval_loop::<X, O, NL, COEF, false, RM_ADD>(k, e, io),
            (false, _) => narrow::eval_loop::<X, O, NL, COEF, false, RM_TIE>(k, e, io),
            (true, _) => narrow::eval_loop::<X, O, NL, COEF, true, RM_TIE>(k, e, io),
        }
    }
}

struct WideLobe<'a> {
    p: &'a Pipeline,
    v: Option<&'a wide::VecConsts>,
    x: &'a [u64],
    n: &'a [u16],
    lobe: &'a mut [u64],
}

impl Job for WideLobe<'_> {
    #[inline(always)]
    fn run(self) {
        let (x, n, l) = (self.x, self.n, self.lobe);
        match self.v {
            Some(v) => match (v.left_shifts(), v.mode()) {
                (false, RM_TRUNC) => wide::vec_lobe_loop::<false, RM_TRUNC>(v, x, n, l),
                (false, RM_ADD) => wide::vec_lobe_loop::<false, RM_ADD>(v, x, n, l),
                (false, _) => wide::vec_lobe_loop::<false, RM_TIE>(v, x, n, l),
                (true, _) => wide::vec_lobe_loop::<true, RM_TIE>(v, x, n, l),
            },
            None if wide::truncates(self.p) => wide::lobe_loop::<true>(self.p, x, n, l),
            None => wide::lobe_loop::<false>(self.p, x, n, l),
        }
    }
}

struct WideEval<'a, const NL: bool, const COEF: bool> {
    p: &'a Pipeline,
    /// Whether the lobe is already in `io.lobe` (the vector wide loop ran first).
    vec: bool,
    io: Io<'a, u64, u64>,
}

impl<const NL: bool, const COEF: bool> Job for WideEval<'_, NL, COEF> {
    #[inline(always)]
    fn run(self) {
        let (p, io) = (self.p, self.io);
        if self.vec {
            wide::eval_loop::<NL, COEF, false, true>(p, io)
        } else if wide::truncates(p) {
            wide::eval_loop::<NL, COEF, true, false>(p, io)
        } else {
            wide::eval_loop::<NL, COEF, false, false>(p, io)
        }
    }
}

struct PostEval<'a, const NL: bool, const COEF: bool> {
    k: &'a wide::PostConsts,
    io: Io<'a, u64, u64>,
}

impl<const NL: bool, const COEF: bool> Job for PostEval<'_, NL, COEF> {
    #[inline(always)]
    fn run(self) {
        wide::post_loop::<NL, COEF>(self.k, self.io)
    }
}

/// A pipeline prepared for batch evaluation.
///
/// ```
/// use glint::{datapath::{Config, Pipeline}, kernel::Kernel};
/// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
/// let k = Kernel::new(&p);
/// let x = [0u64, 1 << 15, 1 << 16];
/// let n = [16u16, 64, 1024];
/// let mut lobe = [0u64; 3];
/// k.lobe(&x, &n, &mut lobe);
/// assert_eq!(lobe[2], 1 << 16);
/// assert_eq!(lobe[0], 0);
/// ```
#[derive(Debug, Clone)]
pub struct Kernel {
    p: Pipeline,
    isa: Isa,
    lobe_k: Option<LobeConsts>,
    eval_k: Option<EvalConsts>,
    /// The vector wide lobe (when the chain is not narrow and fits it).
    wide_k: Option<wide::VecConsts>,
    /// The stages after the vector wide lobe on u64 limbs (when they fit them).
    post_k: Option<wide::PostConsts>,
}

impl Kernel {
    /// Prepare `p` for batch evaluation on the fastest path this CPU has.
    pub fn new(p: &Pipeline) -> Kernel {
        Kernel::with_isa(p, Isa::detect()).expect("the detected ISA is available")
    }

    /// Prepare `p` for batch evaluation on `isa`; `None` if this CPU cannot run it. For tests
    /// and benchmarks that compare the paths.
    ///
    /// ```
    /// use glint::{datapath::{Config, Pipeline}, kernel::{Isa, Kernel}};
    /// let p = Pipeline::new(&Config::preset("q8").unwrap()).unwrap();
    /// assert_eq!(Kernel::with_isa(&p, Isa::Scalar).unwrap().isa(), Isa::Scalar);
    /// ```
    pub fn with_isa(p: &Pipeline, isa: Isa) -> Option<Kernel> {
        if !isa.is_available() {
            return None;
        }
        let lobe_k = LobeConsts::new(p);
        let eval_k = lobe_k.and_then(|_| EvalConsts::new(p));
        let wide_k = lobe_k.is_none().then(|| wide::VecConsts::new(p)).flatten();
        let post_k = wide_k.and_then(|_| wide::PostConsts::new(p));
        Some(Kernel {
            p: p.clone(),
            isa,
            lobe_k,
            eval_k,
            wide_k,
            post_k,
        })
    }

    /// The pipeline.
    pub fn pipeline(&self) -> &Pipeline {
        &self.p
    }

    /// The code path in use ([`Isa::name`] prints it).
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// Whether [`Kernel::lobe`] runs on the narrow (u32-storage, vectorized) path: every
    /// fraction width of the lobe chain ≤ 31. Also the condition for [`Kernel::lobe_u32`].
    ///
    /// ```
    /// use glint::{datapath::{Config, Pipeline}, kernel::Kernel};
    /// let k = |name| Kernel::new(&Pipeline::new(&Config::preset(name).unwrap()).unwrap());
    /// assert!(k("q24").lobe_is_narrow());
    /// ```
    pub fn lobe_is_narrow(&self) -> bool {
        self.lobe_k.is_some()
    }

    /// Whether a lobe chain wider than the narrow path's runs on the vector wide path (64-bit
    /// lanes, exact squares from 52-bit multiply-adds on [`Isa::Avx512Ifma`], else from 32-bit
    /// limbs); false for a narrow chain, and for a truncated or widening squarer (scalar
    /// `u128`).
    ///
    /// ```
    /// use glint::{datapath::{Config, Pipeline}, kernel::Kernel};
    /// let k = |name| Kernel::new(&Pipeline::new(&Config::preset(name).unwrap()).unwrap());
    /// assert!(k("q40").lobe_is_wide_vector() && !k("q24").lobe_is_wide_vector());
    /// ```
    pub fn lobe_is_wide_vector(&self) -> bool {
        self.wide_k.is_some()
    }

    /// Whether [`Kernel::eval`] runs the stages after a wide lobe (N·L, coefficient) on
    /// 64-bit limbs (vectorized on AVX-512) rather than on scalar `u128`.
    ///
    /// ```
    /// use glint::{datapath::{Config, Pipeline}, kernel::Kernel};
    /// let p = Pipeline::new(&Config::preset("q32").unwrap()).unwrap();
    /// assert!(Kernel::new(&p).post_is_wide_vector());
    /// ```
    pub fn post_is_wide_vector(&self) -> bool {
        self.post_k.is_some()
    }

    /// Whether the coefficient product of the vector wide path runs on IFMA's 52-bit
    /// multiplies (this kernel's ISA is [`Isa::Avx512Ifma`] and every coefficient is below
    /// 2^52); else on four 32-bit limb products.
    ///
    /// ```
    /// use glint::{datapath::{Config, Pipeline}, kernel::{Isa, Kernel}};
    /// let p = Pipeline::new(&Config::preset("q32").unwrap()).unwrap();
    /// let k = Kernel::new(&p);
    /// assert_eq!(k.post_coef_is_ifma(), k.isa() == Isa::Avx512Ifma);
    /// ```
    pub fn post_coef_is_ifma(&self) -> bool {
        self.isa == Isa::Avx512Ifma && self.post_k.as_ref().is_some_and(|k| k.coef_fits_52())
    }

    /// Whether [`Kernel::eval`] runs on the narrow path (the lobe chain, N·L and coefficient
    /// products all fit u64, the coefficient fits u32).
    pub fn eval_is_narrow(&self) -> bool {
        self.eval_k.is_some()
    }

    /// Whether [`Kernel::eval_u32`] can be used: the eval is narrow and every output fits u32.
    pub fn eval_fits_u32(&self) -> bool {
        self.eval_k
            .as_ref()
            .is_some_and(|e| e.out_max <= u32::MAX as u64)
    }

    /// The lobe (sq4) of every sample. All slices have the same length.
    pub fn lobe(&self, x: &[u64], n: &[u16], lobe: &mut [u64]) {
        assert!(x.len() == n.len() && x.len() == lobe.len());
        match &self.lobe_k {
            Some(k) => dispatch(self.isa, NarrowLobe { k, x, n, lobe }),
            #[cfg(target_arch = "x86_64")]
            None if self.isa == Isa::Avx512Ifma && self.wide_k.is_some() => {
                let v = self.wide_k.as_ref().unwrap();
                // SAFETY: a Kernel holds `Isa::Avx512Ifma` only if `is_available` found
                // AVX-512 F/BW/DQ/VL and IFMA.
                unsafe { wide::ifma::lobe_loop(v, x, n, lobe) }
            }
            None => dispatch(
                self.isa,
                WideLobe {
                    p: &self.p,
                    v: self.wide_k.as_ref(),
                    x,
                    n,
                    lobe,
                },
            ),
        }
    }

    /// The lobe of every sample, stored in u32: the fastest entry point. Panics unless
    /// [`Kernel::lobe_is_narrow`] (every lobe-chain fraction width ≤ 31) and the slices have
    /// the same length.
    ///
    /// ```
    /// use glint::{datapath::{Config, Pipeline}, kernel::Kernel};
    /// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
    /// let k = Kernel::new(&p);
    /// let x: Vec<u32> = (0..=1 << 16).collect();
    /// let n = vec![100u16; x.len()];
    /// let mut lobe = vec![0u32; x.len()];
    /// k.lobe_u32(&x, &n, &mut lobe);
    /// assert_eq!(lobe[1 << 16], 1 << 16);
    /// assert_eq!(lobe[1000] as u128, p.eval(1000, 100, None).unwrap().lobe);
    /// ```
    pub fn lobe_u32(&self, x: &[u32], n: &[u16], lobe: &mut [u32]) {
        assert!(x.len() == n.len() && x.len() == lobe.len());
        let k = self
            .lobe_k
            .as_ref()
            .expect("lobe_u32 needs every lobe-chain fraction width <= 31 (see lobe_is_narrow)");
        dispatch(self.isa, NarrowLobe { k, x, n, lobe });
    }

    /// The lobe and the final output of every sample (`nl` is required when the pipeline has
    /// the N·L multiply and ignored otherwise). Every N·L must be at most 1.0, as
    /// `Pipeline::eval` requires (checked in debug builds; beyond it the outputs are not
    /// specified).
    pub fn eval(
        &self,
        x: &[u64],
        n: &[u16],
        nl: Option<&[u64]>,
        lobe: &mut [u64],
        out: &mut [u64],
    ) {
        assert!(x.len() == n.len() && x.len() == lobe.len() && x.len() == out.len());
        assert!(self.p.nl.is_none() || nl.is_some_and(|v| v.len() == x.len()));
        let nl = nl.unwrap_or(&[]);
        debug_assert!(self.p.nl().is_none_or(|s| {
            let one = 1u64 << s.input_frac;
            nl.iter().all(|&v| v <= one)
        }));
        let io = Io {
            x,
            n,
            nl,
            lobe,
            out,
        };
        match (&self.lobe_k, &self.eval_k) {
            (Some(k), Some(e)) => self.narrow_eval(k, e, io),
            _ => {
                let (p, vec) = (&self.p, self.wide_k.is_some());
                if vec {
                    // the lobe on the vector loop first, then the stages after it per sample
                    self.lobe(io.x, io.n, &mut *io.lobe);
                }
                macro_rules! go {
                    ($nl:literal, $c:literal) => {
                        match &self.post_k {
                            #[cfg(target_arch = "x86_64")]
                            Some(k) if self.isa == Isa::Avx512Ifma && k.coef_fits_52() => {
                                // SAFETY: a Kernel holds this ISA only if `is_available` found
                                // AVX-512 F/BW/DQ/VL and IFMA; the table fits.
                                unsafe { wide::avx512::post_loop52::<$nl, $c>(k, io) }
                            }
                            #[cfg(target_arch = "x86_64")]
                            Some(k) if matches!(self.isa, Isa::Avx512 | Isa::Avx512Ifma) => {
                                // SAFETY: a Kernel holds these ISAs only if `is_available`
                                // found AVX-512 F/BW/DQ/VL.
                                unsafe { wide::avx512::post_loop::<$nl, $c>(k, io) }
                            }
                            Some(k) => dispatch(self.isa, PostEval::<$nl, $c> { k, io }),
                            None => dispatch(self.isa, WideEval::<$nl, $c> { p, vec, io }),
                        }
                    };
                }
                match (p.nl.is_some(), p.coef.is_some()) {
                    (false, false) => go!(false, false),
                    (true, false) => go!(true, false),
                    (false, true) => go!(false, true),
                    (true, true) => go!(true, true),
                }
            }
        }
    }

    /// [`Kernel::eval`] with u32 storage. Panics unless [`Kernel::eval_fits_u32`], the
    /// slices have the same length, and `nl` is given when the pipeline has the N·L multiply.
    ///
    /// ```
    /// use glint::{datapath::{Config, Pipeline}, kernel::Kernel};
    /// let p = Pipeline::new(&Config::preset("q12").unwrap()).unwrap();
    /// let k = Kernel::new(&p);
    /// assert!(k.eval_fits_u32());
    /// let (x, n) = ([4000u32, 4096], [300u16, 16]);
    /// let (mut lobe, mut out) = ([0u32; 2], [0u32; 2]);
    /// k.eval_u32(&x, &n, None, &mut lobe, &mut out);
    /// let t = p.eval(4000, 300, None).unwrap();
    /// assert_eq!((lobe[0] as u128, out[0] as u128), (t.lobe, t.out));
    /// ```
    pub fn eval_u32(
        &self,
        x: &[u32],
        n: &[u16],
        nl: Option<&[u32]>,
        lobe: &mut [u32],
        out: &mut [u32],
    ) {
        assert!(x.len() == n.len() && x.len() == lobe.len() && x.len() == out.len());
        assert!(self.p.nl.is_none() || nl.is_some_and(|v| v.len() == x.len()));
        assert!(
            self.eval_fits_u32(),
            "eval_u32 needs narrow widths and outputs that fit u32 (see eval_fits_u32)"
        );
        let (k, e) = (self.lobe_k.as_ref().unwrap(), self.eval_k.as_ref().unwrap());
        let nl = nl.unwrap_or(&[]);
        self.narrow_eval(
            k,
            e,
            Io {
                x,
                n,
                nl,
                lobe,
                out,
            },
        );
    }

    /// Reduce one sweep row (see [`stats::Row`]) on this kernel's ISA: the four error
    /// accumulators, the monotonicity counts and the energy sum, added to `res`. Bit-identical
    /// to a scalar loop over `stats::errors`.
    ///
    /// ```
    /// use glint::{datapath::{Config, Pipeline}, kernel::{stats::{Row, RowSums}, Kernel}};
    /// let k = Kernel::new(&Pipeline::new(&Config::preset("q8").unwrap()).unwrap());
    /// // x = 255/256 and 1 at n = 16: cs_16 = (255/256)^16 ≈ 240.47/256, and 1
    /// let (lobe, out) = ([240u32, 256], [240u32, 256]);
    /// let (d, cpow) = ([1.0 / 256.0, 0.0], [(255.0f64 / 256.0).powi(16), 1.0]);
    /// let r = Row { lobe: &lobe, out: &out, first: 0, d: &d, cpow: &cpow, hw_lo: &[0, 0],
    ///     hw_hi: &[2, 1], a: 1.0, c: 1.0, lobe_scale: 256.0, out_scale: 256.0 };
    /// let mut s = RowSums::default();
    /// k.row_sums(&r, &mut s);
    /// assert_eq!(s.err[0].faithful, 2);
    /// assert_eq!(s.albedo, (240u128 * 2 + 256) << 32);
    /// ```
    pub fn row_sums<O: stats::Sample>(&self, r: &stats::Row<O>, res: &mut stats::RowSums) {
        stats::run(self.isa, r, res)
    }

    /// max |error| of one [`stats::MaxRow`] as its f64 bit pattern (|e| ≥ 0, so the bits order
    /// like the values; a NaN error gives a pattern above every number), on this kernel's
    /// ISA: the lean reduction of a max-error-only sweep.
    ///
    /// ```
    /// use glint::{datapath::{Config, Pipeline}, kernel::{stats::MaxRow, Kernel}};
    /// let k = Kernel::new(&Pipeline::new(&Config::preset("q8").unwrap()).unwrap());
    /// let (v, d) = ([240u32, 256], [1.0 / 256.0, 0.0]);
    /// let r = MaxRow { v: &v, d: &d, cpow: &[], a: 1.0, c: 1.0, scale: 256.0 };
    /// let m = f64::from_bits(k.row_max(&r));
    /// assert_eq!(m, r.error(0).abs());
    /// assert!(m > 0.4 && m < 0.5);
    /// ```
    pub fn row_max<O: stats::Sample>(&self, r: &stats::MaxRow<O>) -> u64 {
        stats::run_max(self.isa, r)
    }

    /// Σ `out_i · (hw_hi_i · 2^32 + hw_lo_i)` exactly (an energy sum, see [`stats::Row`]), on
    /// this kernel's ISA. Requires out < 2^48, hw_hi < 2^16 and equal lengths.
    ///
    /// ```
    /// use glint::{datapath::{Config, Pipeline}, kernel::Kernel};
    /// let k = Kernel::new(&Pipeline::new(&Config::preset("q8").unwrap()).unwrap());
    /// assert_eq!(k.energy_sum(&[3u32, 5], &[7, 0], &[0, 1]), 21 + (5u128 << 32));
    /// ```
    pub fn energy_sum<O: stats::Sample>(&self, out: &[O], hw_lo: &[u32], hw_hi: &[u32]) -> u128 {
        stats::run_energy(self.isa, out, hw_lo, hw_hi)
    }

    fn narrow_eval<X: Lane, O: Lane>(&self, k: &LobeConsts, e: &EvalConsts, io: Io<X, O>) {
        macro_rules! go {
            ($nl:literal, $c:expr) => {
                dispatch(self.isa, NarrowEval::<X, O, $nl, { $c }> { k, e, io })
            };
        }
        let form = e.coef.as_ref().map_or(COEF_NONE, |c| c.form);
        match (e.nl.is_some(), form) {
            (false, COEF_NONE) => go!(false, COEF_NONE),
            (false, COEF_LINEAR) => go!(false, COEF_LINEAR),
            (false, _) => go!(false, COEF_TABLE),
            (true, COEF_NONE) => go!(true, COEF_NONE),
            (true, COEF_LINEAR) => go!(true, COEF_LINEAR),
            (true, _) => go!(true, COEF_TABLE),
        }
    }
}
