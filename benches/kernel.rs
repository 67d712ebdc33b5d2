//! Criterion benches of the batch kernel (`cargo bench --bench kernel`): the lobe at 8, 16,
//! 24, 31 (u32 path) and 40 (u128 path) fraction bits × trunc/half-even, the f64 cs_16 and
//! `powf` baselines, the kernel-only exhaustive 16-bit sweep, and hex vector writing.
//! Measurement times are short: the machine's two cores are shared.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use glint::datapath::{Config, Pipeline};
use glint::format::Round;
use glint::kernel::Kernel;
use glint::reference::{cs16, Model};
use glint::vectors::hex::{write_hex_lines, Column};
use std::time::Duration;

const LEN: usize = 1 << 16;

fn inputs(f: u32) -> (Vec<u64>, Vec<u16>) {
    let mut s = 0x9e37_79b9_7f4a_7c15u64 ^ f as u64;
    let mut next = |m: u64| {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (((s >> 16) as u128 * m as u128) >> 48) as u64
    };
    let x = (0..LEN).map(|_| next((1 << f) + 1)).collect();
    let n = (0..LEN).map(|_| 16 + next(1009) as u16).collect();
    (x, n)
}

fn pipeline(f: u32, round: Round) -> Pipeline {
    let mut c = Config::uniform("b", f, round, Model::Phong, Default::default());
    c.coef_mul = None;
    Pipeline::new(&c).unwrap()
}

fn kernel(c: &mut Criterion) {
    let mut g = c.benchmark_group("kernel_lobe");
    g.throughput(Throughput::Elements(LEN as u64));
    for f in [8u32, 16, 24, 31, 40] {
        let (x, n) = inputs(f);
        for round in [Round::Trunc, Round::HalfEven] {
            let k = Kernel::new(&pipeline(f, round));
            let id = format!("{f}bit_{}_{}", round.name(), k.isa().name());
            if k.lobe_is_narrow() {
                let x32: Vec<u32> = x.iter().map(|&v| v as u32).collect();
                let mut l = vec![0u32; LEN];
                g.bench_function(format!("{id}_u32"), |b| {
                    b.iter(|| k.lobe_u32(black_box(&x32), black_box(&n), &mut l))
                });
            }
            let mut l = vec![0u64; LEN];
            g.bench_function(format!("{id}_u64"), |b| {
                b.iter(|| k.lobe(black_box(&x), black_box(&n), &mut l))
            });
        }
    }
    let (x, n) = inputs(16);
    let xf: Vec<f64> = x.iter().map(|&v| v as f64 / 65536.0).collect();
    let nf: Vec<f64> = n.iter().map(|&v| v as f64).collect();
    let mut o = vec![0f64; LEN];
    g.bench_function("f64_cs16", |b| {
        b.iter(|| {
            for ((o, &x), &n) in o.iter_mut().zip(black_box(&xf)).zip(black_box(&nf)) {
                *o = cs16(x, n);
            }
        })
    });
    g.bench_function("f64_powf", |b| {
        b.iter(|| {
            for ((o, &x), &n) in o.iter_mut().zip(black_box(&xf)).zip(black_box(&nf)) {
                *o = x.powf(n);
            }
        })
    });
    g.finish();
}

fn sweep(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep16_kernel_only");
    g.sample_size(10);
    g.throughput(Throughput::Elements(65_537 * 1009));
    let k = Kernel::new(&pipeline(16, Round::Trunc));
    let x: Vec<u32> = (0..=1u32 << 16).collect();
    let (mut nv, mut l) = (vec![0u16; x.len()], vec![0u32; x.len()]);
    g.bench_function("trunc_1thread_max_code_error", |b| {
        b.iter(|| {
            let mut worst = 0u32;
            for n in 16u16..=1024 {
                nv.fill(n);
                k.lobe_u32(&x, &nv, &mut l);
                worst = worst.max(l.iter().copied().max().unwrap());
            }
            worst
        })
    });
    g.finish();
}

fn hex(c: &mut Criterion) {
    let mut g = c.benchmark_group("hex_vectors");
    g.throughput(Throughput::Elements(LEN as u64));
    let (x, n) = inputs(16);
    let n64: Vec<u64> = n.iter().map(|&v| v as u64).collect();
    let k = Kernel::new(&pipeline(16, Round::Trunc));
    let mut l = vec![0u64; LEN];
    k.lobe(&x, &n, &mut l);
    let mut buf = Vec::with_capacity(LEN * 13);
    g.bench_function("x17_n11_lobe17", |b| {
        b.iter(|| {
            buf.clear();
            write_hex_lines(
                &[
                    Column::new(&x, 17),
                    Column::new(&n64, 11),
                    Column::new(&l, 17),
                ],
                &mut buf,
            );
            black_box(buf.len())
        })
    });
    g.finish();
}

fn short() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(800))
        .sample_size(20)
}

criterion_group! { name = benches; config = short(); targets = kernel, sweep, hex }
criterion_main!(benches);
