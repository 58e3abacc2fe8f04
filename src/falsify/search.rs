//! The search loop: random sampling, IPOP-CMA-ES with screened proposals and the kinematic
//! prior, and the (1+lambda) evolution strategy, one generation at a time through the tally.

use super::candidates::{critical, uniform};
use super::tally::Tally;
use super::{cmaes, fold, screen};
use super::{FalsifyError, Method, Options, Outcome, Progress, Property, SearchSpace, Stop};
use super::{MAX_CMAES_DIM, MAX_SHARDS};
use crate::sensing::PairRng;
use nalgebra::DVector;
use std::time::Instant;

/// Run a search. `progress` is called after every generation.
pub fn falsify(
    space: &SearchSpace,
    opts: &Options,
    progress: &dyn Fn(&Progress),
) -> Result<Outcome, FalsifyError> {
    let (si, sn) = opts.shard;
    if sn == 0 || si >= sn || sn > MAX_SHARDS {
        return Err(FalsifyError::Invalid {
            field: "shard",
            constraint: "i/N with 1 <= N <= 1000000 and 0 <= i < N",
            got: format!("{si}/{sn}"),
        });
    }
    if opts.budget == 0 {
        return Err(FalsifyError::Invalid {
            field: "budget",
            constraint: ">= 1",
            got: "0".into(),
        });
    }
    if let Some(t) = opts.time_limit {
        if !(t.is_finite() && t > 0.0) {
            return Err(FalsifyError::Invalid {
                field: "time_limit",
                constraint: "a finite number of seconds > 0",
                got: t.to_string(),
            });
        }
    }
    let d = space.dim();
    if opts.method == Method::Cmaes && d > MAX_CMAES_DIM {
        return Err(FalsifyError::Invalid {
            field: "method",
            constraint: "cmaes only with at most 2000 coordinates (its covariance is d x d); use --method random or local, fewer --knots, or --noise scenario",
            got: format!("{d} coordinates"),
        });
    }
    let mut t = Tally {
        space,
        opts,
        start: Instant::now(),
        sims: 0,
        infeasible: 0,
        unconfirmed: 0,
        best: None,
        found: None,
        others: Vec::new(),
        breakdowns: 0,
    };
    // The methods other than random sampling search with the shard's own seed.
    let seed = if sn == 1 {
        opts.seed
    } else {
        crate::sensing::mix64(opts.seed ^ si.wrapping_mul(0xa076_1d64_78bd_642f))
    };
    let report = |t: &Tally| {
        progress(&Progress {
            simulations: t.candidates(),
            budget: opts.budget,
            best: t
                .best
                .as_ref()
                .map_or(f64::INFINITY, |b| b.score.robustness),
            elapsed: t.start.elapsed().as_secs_f64(),
        })
    };
    let mut restarts = 0;
    // One generation: evaluate, report, and stop if the search is over.
    let step = |t: &mut Tally, xs: &[Vec<f64>]| -> Result<Vec<f64>, Stop> {
        let f = t.generation(xs);
        report(t);
        t.stop().map_or(Ok(f), Err)
    };
    // `count` uniform candidates from stream (seed, index0 + b, `stream`).
    let uniforms = |index0: u64, stream: usize, count: u64| -> Vec<Vec<f64>> {
        (0..count)
            .map(|b| uniform(seed, index0 + b, stream, d))
            .collect()
    };
    // Simulate a batch as one generation; the candidates with their scores.
    let scored = |t: &mut Tally, xs: Vec<Vec<f64>>| {
        let f = step(t, &xs)?;
        Ok::<_, Stop>(xs.into_iter().zip(f).collect::<Vec<(Vec<f64>, f64)>>())
    };
    // The least robust of a batch (the first of equals; the cube's centre for an empty batch).
    let least = |batch: &[(Vec<f64>, f64)]| {
        batch
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .cloned()
            .unwrap_or((vec![0.5; d], f64::INFINITY))
    };
    let stopped_by = match opts.method {
        Method::Random => {
            // A fixed batch (not the thread count): the candidates evaluated, and so the result,
            // do not depend on the machine.
            let batch = 64u64;
            let mut k = 0u64;
            loop {
                // (Truncated to the budget's rest: the same candidates are accounted.)
                let rest = opts.budget.saturating_sub(t.candidates()).clamp(1, batch);
                let xs: Vec<Vec<f64>> = (0..rest)
                    .map(|b| uniform(opts.seed, (k + b) * sn + si, 0, d))
                    .collect();
                k += batch;
                if let Err(s) = step(&mut t, &xs) {
                    break s;
                }
            }
        }
        Method::Cmaes => {
            // IPOP-CMA-ES: restart from a random mean with twice the population when the search
            // stalls or has not improved for 10 + 30 d / lambda generations.
            // Each (re)start is centred on the best of a uniform batch of 2 lambda candidates
            // (robustness has plateaus where no pair interacts; a blind start often sits on one).
            // Each generation simulates the lambda of SCREEN_FACTOR x lambda proposals that a
            // linear model of this (re)start's last 2d simulated candidates ranks lowest
            // ([`screen::select`]; d <= screen::MAX_DIM, else the first lambda).
            // For the separation requirement the batch begins with lambda more: the least
            // ballistic closest approaches of PRIOR_POOL x lambda uniform candidates
            // ([`critical`]).
            let prior = matches!(opts.property, Property::Separation | Property::Any);
            let mut lambda = cmaes::Cmaes::default_lambda(d);
            'outer: loop {
                let index0 = restarts * 1_000_003;
                let mut xs = if prior {
                    critical(space, seed, index0, lambda)
                } else {
                    Vec::new()
                };
                xs.extend(uniforms(index0, 1, 2 * lambda as u64));
                let mut archive = match scored(&mut t, xs) {
                    Ok(b) => b,
                    Err(s) => break 'outer s,
                };
                let start = least(&archive).0;
                archive.drain(..archive.len().saturating_sub(screen::window(d)));
                let mut es = cmaes::Cmaes::new(DVector::from_vec(start), 0.2, Some(lambda));
                let patience = 10 + 30 * d as u64 / es.lambda as u64;
                let (mut best, mut since) = (f64::INFINITY, 0u64);
                loop {
                    // Above screen::MAX_DIM no model: the first lambda proposals, no more drawn.
                    let screened = d <= screen::MAX_DIM;
                    let factor = if screened { screen::SCREEN_FACTOR } else { 1 };
                    let proposals: Vec<DVector<f64>> = (0..es.lambda * factor)
                        .map(|k| es.sample(seed, restarts as usize + 2, k))
                        .collect();
                    // The model sees each proposal's cube point (folded, before any repair).
                    let folded: Vec<Vec<f64>> = proposals
                        .iter()
                        .map(|x| x.iter().map(|&v| fold(v)).collect())
                        .collect();
                    let model = screened.then(|| screen::Linear::fit(&archive)).flatten();
                    let pick = screen::select(model.as_ref(), &folded, es.lambda);
                    let xs: Vec<DVector<f64>> =
                        pick.iter().map(|&k| proposals[k].clone()).collect();
                    let plain: Vec<Vec<f64>> = xs.iter().map(|x| x.as_slice().to_vec()).collect();
                    let f = match step(&mut t, &plain) {
                        Ok(f) => f,
                        Err(s) => break 'outer s,
                    };
                    archive.extend(
                        pick.iter()
                            .map(|&k| folded[k].clone())
                            .zip(f.iter().copied()),
                    );
                    // Only the last window(d) are fitted to; keep no more.
                    let excess = archive.len().saturating_sub(screen::window(d));
                    archive.drain(..excess);
                    let gen_best = f.iter().copied().fold(f64::INFINITY, f64::min);
                    if gen_best < best - 1e-12 * best.abs() {
                        best = gen_best;
                        since = 0;
                    } else {
                        since += 1;
                    }
                    es.tell(&xs, &f);
                    if es.stalled(1e-9) || since > patience {
                        break;
                    }
                }
                restarts += 1;
                lambda = 2 * es.lambda;
            }
        }
        Method::Local => {
            // (1+lambda)-ES with a success rule on an isotropic step, from the best of a random
            // batch; restart from a new batch when the step collapses.
            let lambda = 16usize;
            'outer: loop {
                let (mut parent, mut fp) =
                    match scored(&mut t, uniforms(restarts * 1_000_003, 2, 2 * lambda as u64)) {
                        Ok(b) => least(&b),
                        Err(s) => break 'outer s,
                    };
                let mut sigma = 0.1;
                let mut gen = 0u64;
                while sigma > 1e-7 {
                    let kids: Vec<Vec<f64>> = (0..lambda)
                        .map(|k| {
                            let mut rng = PairRng::new(seed, gen, 3 + restarts as usize, k);
                            parent
                                .iter()
                                .map(|p| fold(p + sigma * cmaes::gaussian(&mut rng)))
                                .collect()
                        })
                        .collect();
                    gen += 1;
                    let f = match step(&mut t, &kids) {
                        Ok(f) => f,
                        Err(s) => break 'outer s,
                    };
                    let (k, fk) = f
                        .iter()
                        .enumerate()
                        .min_by(|a, b| a.1.total_cmp(b.1))
                        .map(|(k, f)| (k, *f))
                        .unwrap_or((0, f64::INFINITY));
                    if fk < fp {
                        parent = kids[k].clone();
                        fp = fk;
                        sigma = (sigma * 1.5).min(0.5);
                    } else {
                        sigma *= 0.7;
                    }
                }
                restarts += 1;
            }
        }
    };
    if stopped_by == Stop::Infeasible {
        return Err(FalsifyError::MostlyInfeasible {
            infeasible: t.infeasible,
            candidates: t.candidates(),
            min_separation: space.min_separation,
        });
    }
    Ok(Outcome {
        space: space.fingerprint().to_string(),
        method: opts.method,
        property: opts.property,
        budget: opts.budget,
        time_limit: opts.time_limit,
        keep_going: opts.keep_going,
        stop_on_any: opts.stop_on_any,
        seed: opts.seed,
        shard: opts.shard,
        dimension: d,
        simulations: t.sims,
        infeasible: t.infeasible,
        unconfirmed: t.unconfirmed,
        restarts,
        wall_seconds: t.start.elapsed().as_secs_f64(),
        best: t.best,
        found: t.found,
        others: t.others,
        breakdowns: t.breakdowns,
        stopped_by,
    })
}
