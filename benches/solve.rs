//! Stage 2 solver: time per converged solve and iterations, for chains of
//! k = 1..30 refractions through the `plates` stack, per cost and
//! least-squares method. Every vertex starts from (1/3, 1/3).
//!
//! `cargo bench --bench solve -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion};
use pathcuts::solve::testing::plates;
use pathcuts::solve::{Cost, LeastSquares, Problem, SolveOptions, Workspace};

const KS: [usize; 7] = [1, 2, 3, 5, 10, 20, 30];

fn init(p: &Problem) -> Vec<[f64; 2]> {
    vec![[1.0 / 3.0, 1.0 / 3.0]; p.len()]
}

fn options(p: &Problem, cost: Cost, solver: LeastSquares) -> SolveOptions {
    SolveOptions {
        cost,
        solver,
        length_scale: p.extent(),
        ..Default::default()
    }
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
    let mut c = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(20)
        .configure_from_args();
    bench(&mut c);
    c.final_summary();
}
