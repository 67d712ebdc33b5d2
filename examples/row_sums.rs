//! ns per sample of the kernel (`eval_u32`) and of the row reductions (`row_sums_hot`) on
//! q20-trunc rows as an exhaustive sweep forms them: the lit codes of one n (all four errors,
//! the monotonicity pairs and the energy), and as many known-zero codes (lobe and output 0,
//! cs_16 = +0: only the two cos^n errors), best of 7 rounds on one thread.
//!
//!     cargo run --release --example row_sums

use glint::datapath::{coef_f64, CoefSource, Config, Pipeline};
use glint::kernel::stats::{row_sums_hot, Row, RowSums};
use glint::kernel::Kernel;
use glint::reference::Model;
use std::time::Instant;

/// The best of 7 rounds of `f` over `len` samples, in ns per sample.
fn best(len: usize, mut f: impl FnMut()) -> f64 {
    let reps = (5_000_000 / len).max(1);
    (0..7)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..reps {
                f();
            }
            t.elapsed().as_secs_f64() / (reps * len) as f64 * 1e9
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() -> glint::Result<()> {
    let p = Pipeline::new(&Config::preset("q20-trunc").expect("a preset"))?;
    let k = Kernel::new(&p);
    let one = 1u64 << p.f_in();
    let scale = one as f64;
    println!("isa {}", k.isa().name());
    for n in [16u16, 64, 256, 1024] {
        let x: Vec<u32> = (p.first_lit(n)..=one).map(|v| v as u32).collect();
        let len = x.len();
        let ns = vec![n; len];
        let (mut lobe, mut out) = (vec![0u32; len], vec![0u32; len]);
        let eval = best(len, || k.eval_u32(&x, &ns, None, &mut lobe, &mut out));
        let xf: Vec<f64> = x.iter().map(|&v| v as f64 / scale).collect();
        let c = coef_f64(CoefSource::Paper, Model::Phong, n as f64);
        let (hw_lo, hw_hi) = (vec![3u32; len], vec![0u32; len]);
        let d: Vec<f64> = xf.iter().map(|&v| 1.0 - v).collect();
        let cpow: Vec<f64> = xf.iter().map(|&v| v.powi(n as i32)).collect();
        let r = Row {
            lobe: &lobe,
            out: &out,
            first: 1,
            d: &d,
            cpow: &cpow,
            hw_lo: &hw_lo,
            hw_hi: &hw_hi,
            a: n as f64 / 16.0,
            c,
            lobe_scale: scale,
            out_scale: scale,
        };
        let lit = best(len, || {
            let mut rs = RowSums::default();
            row_sums_hot(&k, &r, 0, [f64::INFINITY; 4], &mut rs);
        });
        // known-zero codes: from 1 − 30/n to 1 − 16/n, where cs_16 is 0 and cos^n is not
        let kx: Vec<f64> = (0..len)
            .map(|i| 1.0 - (30.0 - 14.0 * i as f64 / len as f64) / n as f64)
            .collect();
        let kd: Vec<f64> = kx.iter().map(|&v| 1.0 - v).collect();
        let kc: Vec<f64> = kx.iter().map(|&v| v.powi(n as i32)).collect();
        let zero = vec![0u32; len];
        let r = Row {
            lobe: &zero,
            out: &zero,
            d: &kd,
            cpow: &kc,
            ..r
        };
        let known = best(len, || {
            let mut rs = RowSums::default();
            row_sums_hot(&k, &r, len, [f64::INFINITY; 4], &mut rs);
        });
        println!(
            "n {n:>4}: {len:>6} lit codes; eval {eval:.3} ns, row sums {lit:.3} ns (lit), {known:.3} ns (known-zero) per sample"
        );
    }
    Ok(())
}
