//! Batch evaluation of a built pipeline over slices (struct of arrays): the path sweeps,
//! vectors and renders use. The only place that knows the CPU's vector ISA.
//!
//! Invariant: inputs are assumed valid (x ≤ 1.0, n in 16..=1024, nl ≤ 1.0) — callers
//! validate or generate them; results are bit-identical to [`Pipeline::eval`].

use crate::datapath::Pipeline;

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
}

impl Kernel {
    /// Prepare `p` for batch evaluation.
    pub fn new(p: &Pipeline) -> Kernel {
        Kernel { p: p.clone() }
    }

    /// The pipeline.
    pub fn pipeline(&self) -> &Pipeline {
        &self.p
    }

    /// The code path in use (e.g. "scalar", "avx2", "avx512").
    pub fn isa(&self) -> &'static str {
        "scalar"
    }

    /// The lobe (sq4) of every sample. All slices have the same length.
    pub fn lobe(&self, x: &[u64], n: &[u16], lobe: &mut [u64]) {
        assert!(x.len() == n.len() && x.len() == lobe.len());
        for i in 0..x.len() {
            lobe[i] = self.p.eval_unchecked(x[i], n[i] as u32, 0).0 as u64;
        }
    }

    /// The lobe and the final output of every sample (`nl` is required when the pipeline has
    /// the N·L multiply and ignored otherwise).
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
        for i in 0..x.len() {
            let (l, o) = self
                .p
                .eval_unchecked(x[i], n[i] as u32, nl.map_or(0, |v| v[i]));
            lobe[i] = l as u64;
            out[i] = o as u64;
        }
    }
}
