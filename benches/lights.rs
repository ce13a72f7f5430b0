//! Criterion benchmark for issue 27's light sampler question: choosing one emitter among n by
//! power with raio's cumulative table (`raio::light::power::PowerTable`, binary search, O(log n))
//! against an alias table (Walker's method as Vose builds it, O(1): one bucket, one coin), at
//! n = 16, 4096, 65,536 and 1,048,576 emitters of random power, 4096 draws an iteration. The
//! alias table lives here only, as the thing measured against: the renderer keeps the
//! cumulative table (docs/path.md says why).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use raio::light::power::PowerTable;
use raio::sampler::PixelRng;

/// Walker's alias table: bucket i keeps its own emitter with probability `keep[i]`, else gives
/// `alias[i]`.
struct AliasTable {
    keep: Vec<f32>,
    alias: Vec<u32>,
    probability: Vec<f32>,
}

impl AliasTable {
    fn new(powers: &[f32]) -> AliasTable {
        let n = powers.len();
        let total: f64 = powers.iter().map(|&p| f64::from(p)).sum();
        let scaled: Vec<f64> = powers
            .iter()
            .map(|&p| f64::from(p) * n as f64 / total)
            .collect();
        let mut keep = vec![1.0f64; n];
        let mut alias: Vec<u32> = (0..n as u32).collect();
        let (mut small, mut large): (Vec<usize>, Vec<usize>) =
            (0..n).partition(|&i| scaled[i] < 1.0);
        let mut weight = scaled.clone();
        while let (Some(s), Some(&l)) = (small.pop(), large.last()) {
            keep[s] = weight[s];
            alias[s] = l as u32;
            weight[l] -= 1.0 - weight[s];
            if weight[l] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        AliasTable {
            keep: keep.iter().map(|&k| k as f32).collect(),
            alias,
            probability: powers
                .iter()
                .map(|&p| (f64::from(p) / total) as f32)
                .collect(),
        }
    }

    /// The emitter `u` ∈ [0, 1) chooses, with its probability.
    fn sample(&self, u: f32) -> (usize, f32) {
        let scaled = u * self.keep.len() as f32;
        let bucket = (scaled as usize).min(self.keep.len() - 1);
        let coin = scaled - bucket as f32;
        let i = if coin < self.keep[bucket] {
            bucket
        } else {
            self.alias[bucket] as usize
        };
        (i, self.probability[i])
    }
}

fn powers(n: usize) -> Vec<f32> {
    let mut rng = PixelRng::new(1, 2, 3);
    (0..n).map(|_| 0.01 + rng.next_f32().powi(3)).collect()
}

/// Checks both tables draw emitter i with its power's share (to 1 % over 2²² draws, n = 16).
fn check() {
    let p = powers(16);
    let (cumulative, alias) = (PowerTable::new(&p), AliasTable::new(&p));
    let draws = 1 << 22;
    let (mut a, mut b) = (vec![0u32; 16], vec![0u32; 16]);
    for k in 0..draws {
        let u = (k as f32 + 0.5) / draws as f32;
        a[cumulative.sample(u).unwrap().0] += 1;
        b[alias.sample(u).0] += 1;
    }
    for i in 0..16 {
        let want = f64::from(alias.probability[i]);
        for got in [a[i], b[i]] {
            let share = f64::from(got) / f64::from(draws);
            assert!(
                (share / want - 1.0).abs() < 0.01,
                "emitter {i}: {share} against {want}"
            );
        }
    }
}

fn light_choice(c: &mut Criterion) {
    check();
    let mut group = c.benchmark_group("light choice");
    let draws = 4096;
    group.throughput(Throughput::Elements(draws));
    let mut rng = PixelRng::new(7, 0, 0);
    let us: Vec<f32> = (0..draws).map(|_| rng.next_f32()).collect();
    for n in [16usize, 4096, 65_536, 1_048_576] {
        let p = powers(n);
        let (cumulative, alias) = (PowerTable::new(&p), AliasTable::new(&p));
        group.bench_with_input(BenchmarkId::new("cumulative", n), &us, |b, us| {
            b.iter(|| {
                us.iter()
                    .map(|&u| cumulative.sample(u).map_or(0, |s| s.0))
                    .sum::<usize>()
            })
        });
        group.bench_with_input(BenchmarkId::new("alias", n), &us, |b, us| {
            b.iter(|| us.iter().map(|&u| alias.sample(u).0).sum::<usize>())
        });
    }
    group.finish();
}

criterion_group!(benches, light_choice);
criterion_main!(benches);
