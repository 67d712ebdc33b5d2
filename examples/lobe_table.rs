//! A lobe table from the library alone (no command line): the q16 pipeline's lobe against
//! the f64 cs_16 and cos^n at a few exponents, every sample of a row through the batch
//! kernel and checked against the scalar model.
//!
//!     cargo run --release --no-default-features --example lobe_table

use glint::datapath::Pipeline;
use glint::kernel::Kernel;
use glint::reference::{cos_n, cs16};

fn main() -> glint::Result<()> {
    let p = Pipeline::preset("q16")?;
    let k = Kernel::new(&p);
    let one = 1u64 << p.f_in();
    let lsb = 1.0 / one as f64;
    println!("isa {}, lobe UQ1.{}", k.isa().name(), p.lobe_format().frac);
    println!(
        "{:>5} {:>8} {:>10} {:>10} {:>10}",
        "n", "x", "lobe", "cs16", "cos^n"
    );
    for n in [16u16, 64, 256, 1024] {
        // x from 1 − 16/n (where cs_16 reaches 0) to 1 in eight steps
        let x: Vec<u64> = (0..=8)
            .map(|i| one - (16 * one / n as u64) * (8 - i) / 8)
            .collect();
        let mut lobe = vec![0u64; x.len()];
        k.lobe(&x, &vec![n; x.len()], &mut lobe);
        for (&xi, &l) in x.iter().zip(&lobe) {
            assert_eq!(
                l as u128,
                p.eval(xi, n, None)?.lobe,
                "kernel = scalar model"
            );
            let (xf, lf) = (xi as f64 * lsb, p.lobe_format().to_f64(l as i128));
            let nf = n as f64;
            println!(
                "{n:>5} {xf:>8.5} {lf:>10.7} {:>10.7} {:>10.7}",
                cs16(xf, nf),
                cos_n(xf, nf)
            );
        }
    }
    Ok(())
}
