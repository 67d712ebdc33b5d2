//! Criterion benches of the exact checks (`cargo bench --bench exact`): `exact::check` (128-bit
//! enclosures, big integers only when they do not decide) and the plain big-integer
//! `exact::error_lsb`, lobe vs cs_16 and vs cos^n at n = 1024, F = 16, 32, 48, on lit codes
//! (x within 2^−6 of 1, where the lobe is non-zero). Throughput is in checks per second.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use glint::datapath::{Config, Pipeline};
use glint::exact::{check, error_lsb, measured, Prepared, Reference, Sample, Target};
use glint::format::Round;
use glint::reference::Model;
use std::time::Duration;

const LEN: usize = 1 << 12;
const N: u16 = 1024;

fn prepared(f: u32) -> (Pipeline, Vec<(u64, Prepared)>) {
    let c = Config::uniform("b", f, Round::HalfEven, Model::Phong, Default::default());
    let p = Pipeline::new(&c).unwrap();
    let one = 1u64 << f;
    let mut s = 0x9e37_79b9_7f4a_7c15u64 ^ f as u64;
    let v = (0..LEN)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let x = one - (s >> 20) % (one >> 6);
            let m = measured(&p, &Sample { x, n: N, nl: None }, Target::Lobe).unwrap();
            (x, Prepared::new(m).unwrap())
        })
        .collect();
    (p, v)
}

fn exact(c: &mut Criterion) {
    let mut g = c.benchmark_group("exact");
    g.throughput(Throughput::Elements(LEN as u64));
    for f in [16u32, 32, 48] {
        let (p, v) = prepared(f);
        for (name, r) in [("cs16", Reference::Cs16), ("cos_n", Reference::CosN)] {
            g.bench_function(format!("check/{name}/f{f}/n{N}"), |b| {
                b.iter(|| {
                    let mut slow = 0u32;
                    for (x, m) in &v {
                        slow += check(m, r, *x, p.f_in(), N).slow as u32;
                    }
                    black_box(slow)
                })
            });
        }
        g.throughput(Throughput::Elements((LEN / 16) as u64));
        g.bench_function(format!("bigint/cos_n/f{f}/n{N}"), |b| {
            b.iter(|| {
                let mut z = 0i32;
                for (x, m) in v.iter().take(LEN / 16) {
                    z += error_lsb(m.measured(), Reference::CosN, *x, p.f_in(), N).signum();
                }
                black_box(z)
            })
        });
        g.throughput(Throughput::Elements(LEN as u64));
    }
    g.finish();
}

fn short() -> Criterion {
    Criterion::default()
        .measurement_time(Duration::from_millis(800))
        .sample_size(10)
}

criterion_group! { name = benches; config = short(); targets = exact }
criterion_main!(benches);
