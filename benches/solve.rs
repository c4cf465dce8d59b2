//! Stage 2 solver: time per converged solve and iterations, for chains of
//! k = 1..30 refractions through the `plates` stack, per cost and
//! least-squares method (full-path Newton); then full-path Newton against
//! the walk from the first vertex (variable reduction) on the generator's
//! hard plates, with their convergence rates. Every vertex starts from
//! (1/3, 1/3).
//!
//! `cargo bench --bench solve -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion};
use pathcuts::solve::testing::{Hard, hard_chains, plates};
use pathcuts::solve::{Cost, LeastSquares, Method, Problem, SolveOptions, Workspace};

const KS: [usize; 7] = [1, 2, 3, 5, 10, 20, 30];

fn init(p: &Problem) -> Vec<[f64; 2]> {
    vec![[1.0 / 3.0, 1.0 / 3.0]; p.len()]
}

fn options(p: &Problem, cost: Cost, solver: LeastSquares) -> SolveOptions {
    SolveOptions {
        cost,
        solver,
        method: Method::FullPath,
        length_scale: p.extent(),
        ..Default::default()
    }
}

/// Chain lengths of the method comparison.
const METHOD_KS: [usize; 5] = [1, 2, 5, 10, 30];

/// 200 hard plates of k refractions, each solved once per method: how
/// many traced paths each method finds (full path, reduced, auto), and the
/// chains every method solves.
fn hard(k: usize) -> ([usize; 3], Vec<Problem>) {
    let chains = hard_chains(k as u64, k, Hard::Plates, 200);
    let mut ws = Workspace::new();
    let methods = [Method::FullPath, Method::Reduced, Method::Auto];
    let mut rates = [0; 3];
    let mut both = Vec::new();
    for (p, truth) in &chains {
        let found = methods.map(|m| {
            let o = SolveOptions {
                method: m,
                ..options(p, Cost::NormalizationFree, LeastSquares::Banded)
            };
            ws.solve_from(p, &init(p), &o).is_ok_and(|s| {
                s.points
                    .iter()
                    .zip(&p.points(truth))
                    .all(|(a, b)| (a - b).norm() < 1e-7 * p.extent())
            })
        });
        for (r, f) in rates.iter_mut().zip(found) {
            *r += usize::from(f);
        }
        if found.iter().all(|&f| f) {
            both.push(p.clone());
        }
    }
    (rates, both)
}

fn method_table(hard: &[([usize; 3], Vec<Problem>)]) {
    println!("| k | full-path | reduced | auto (of 200 hard plates) |");
    println!("|---|---|---|---|");
    for (k, (rates, _)) in METHOD_KS.iter().zip(hard) {
        println!("| {k} | {} | {} | {} |", rates[0], rates[1], rates[2]);
    }
}

fn bench_methods(c: &mut Criterion, hard: &[([usize; 3], Vec<Problem>)]) {
    let mut group = c.benchmark_group("solve/method");
    for (k, (_, ok)) in METHOD_KS.iter().zip(hard) {
        if ok.is_empty() {
            continue;
        }
        for (name, method, solver) in [
            ("full-path", Method::FullPath, LeastSquares::Banded),
            (
                "full-path-normal",
                Method::FullPath,
                LeastSquares::BandedNormalEquations,
            ),
            ("reduced", Method::Reduced, LeastSquares::Banded),
        ] {
            let mut ws = Workspace::new();
            let inits: Vec<_> = ok.iter().map(init).collect();
            let opts: Vec<_> = ok
                .iter()
                .map(|p| SolveOptions {
                    method,
                    ..options(p, Cost::NormalizationFree, solver)
                })
                .collect();
            let mut i = 0;
            group.bench_function(BenchmarkId::new(name, k), |b| {
                b.iter(|| {
                    i = (i + 1) % ok.len();
                    black_box(ws.solve_from(&ok[i], &inits[i], &opts[i]).is_ok())
                })
            });
        }
    }
    group.finish();
}

/// 32 solvable problems of k refractions, and those that `cost` solves.
fn problems(k: usize, cost: Cost) -> (usize, Vec<Problem>) {
    let all: Vec<Problem> = plates(2026)
        .truncated(k)
        .random_problems(k as u64, 32)
        .into_iter()
        .map(|(p, _)| p)
        .collect();
    let mut ws = Workspace::new();
    let n = all.len();
    let ok = all
        .into_iter()
        .filter(|p| {
            ws.solve_from(p, &init(p), &options(p, cost, LeastSquares::Qr))
                .is_ok()
        })
        .collect();
    (n, ok)
}

fn convergence_table() {
    println!("| k | cost | converged | mean iterations |");
    println!("|---|------|-----------|-----------------|");
    let mut ws = Workspace::new();
    for k in KS {
        for cost in Cost::ALL {
            let (n, ok) = problems(k, cost);
            let its: u32 = ok
                .iter()
                .map(|p| {
                    ws.solve_from(p, &init(p), &options(p, cost, LeastSquares::Banded))
                        .map_or(0, |s| s.iterations)
                })
                .sum();
            println!(
                "| {k} | {} | {}/{n} | {:.1} |",
                cost.name(),
                ok.len(),
                f64::from(its) / ok.len().max(1) as f64
            );
        }
    }
}

fn bench(c: &mut Criterion) {
    for cost in Cost::ALL {
        let mut group = c.benchmark_group(format!("solve/{}", cost.name()));
        for k in KS {
            let (_, ok) = problems(k, cost);
            if ok.is_empty() {
                continue;
            }
            for solver in LeastSquares::ALL {
                let mut ws = Workspace::new();
                let inits: Vec<_> = ok.iter().map(init).collect();
                let opts: Vec<_> = ok.iter().map(|p| options(p, cost, solver)).collect();
                let mut i = 0;
                group.bench_function(BenchmarkId::new(solver.name(), k), |b| {
                    b.iter(|| {
                        i = (i + 1) % ok.len();
                        black_box(ws.solve_from(&ok[i], &inits[i], &opts[i]).is_ok())
                    })
                });
            }
        }
        group.finish();
    }
}

fn main() {
    convergence_table();
    let hard: Vec<_> = METHOD_KS.iter().map(|&k| hard(k)).collect();
    method_table(&hard);
    let mut c = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(20)
        .configure_from_args();
    bench(&mut c);
    bench_methods(&mut c, &hard);
    c.final_summary();
}
