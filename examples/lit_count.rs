//! The lit samples of an exhaustive sweep, counted exactly: Σₙ (2^F + 1 − first_lit(n)) over
//! each n range given, with the sweep's own work count (the samples it evaluates one by one,
//! plus one per n of each chunk's bulk part), for extrapolating a sweep's time from a slice.
//! `RANGE@K/N` gives the work of shard K/N of that sweep (its lit count is the whole range's).
//!
//!     cargo run --release --example lit_count -- q32 16..=40 1000..=1024 16..=1024 16..=40@600/1024

use glint::datapath::{Config, Pipeline};
use glint::sweep::{parse_n_range, work_total, Mode, Shard, Spec};

fn main() -> glint::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (name, ranges) = match args.split_first() {
        Some((n, r)) if !r.is_empty() => (n.as_str(), r.to_vec()),
        _ => ("q32", vec!["16..=1024".to_string()]),
    };
    let cfg = Config::preset(name)
        .ok_or_else(|| glint::Error::Input(format!("no preset config {name}")))?;
    let p = Pipeline::new(&cfg)?;
    let codes = (1u64 << p.f_in()) + 1;
    println!("{name}: {codes} codes");
    println!(
        "{:>12} {:>16} {:>16} {:>16} {:>8}",
        "n", "nominal", "lit", "sweep work", "lit %"
    );
    for r in &ranges {
        let (range, shard) = match r.split_once('@') {
            Some((a, b)) => (a, Shard::parse(b)?),
            None => (r.as_str(), Shard::ALL),
        };
        let (n_lo, n_hi) = parse_n_range(range)?;
        let lit: u64 = (n_lo..=n_hi).map(|n| codes - p.first_lit(n)).sum();
        let nominal = codes * (n_hi - n_lo + 1) as u64;
        let spec = Spec {
            n_lo,
            n_hi,
            mode: Some(Mode::Exhaustive),
            ..Spec::default()
        };
        let work = work_total(std::slice::from_ref(&cfg), &spec, shard)?;
        println!(
            "{r:>12} {nominal:>16} {lit:>16} {work:>16} {:>8.3}",
            100.0 * lit as f64 / nominal as f64
        );
    }
    Ok(())
}
