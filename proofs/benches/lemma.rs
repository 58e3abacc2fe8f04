//! Certification times (criterion): Lemma 4.1 with all its claims for n = 2 and n = 3 (Example
//! A's r, Delta, h, R), the tight enclosure alone, and beta for (17).
//! Run: `cargo bench -p cavoid-proofs --bench lemma`.

use cavoid_proofs::bnb::Budget;
use cavoid_proofs::lemma41::LemmaParams;
use cavoid_proofs::objective::ObjectiveParams;
use criterion::{criterion_group, criterion_main, Criterion};

fn lemma(c: &mut Criterion) {
    let mut g = c.benchmark_group("lemma_4_1");
    g.sample_size(10);
    for n in [2usize, 3] {
        let lp = LemmaParams {
            n,
            r: 3.67,
            delta: 0.15,
            h: 10.19,
            r_delta: 20.0 - 0.15,
        };
        g.bench_function(format!("certify_all_claims_n{n}"), |b| {
            b.iter(|| lp.certify(Budget::default()))
        });
        g.bench_function(format!("tight_enclosure_n{n}"), |b| {
            b.iter(|| lp.tight_enclosure(Budget::default()))
        });
    }
    g.finish();
    let o = ObjectiveParams {
        alpha: 3.0,
        sigma: 5.0,
        delta: 7.0,
    };
    c.bench_function("beta_enclosure_17", |b| b.iter(|| o.beta_enclosure()));
}

criterion_group!(benches, lemma);
criterion_main!(benches);
