//! The talk's 30-refraction experiment ("Really stable and quick to
//! converge"): 15 tilted glass plates, 1,000 random solvable endpoint pairs,
//! every vertex started from (1/3, 1/3).

use pathcuts::math::Float;
use pathcuts::solve::testing::plates;
use pathcuts::solve::{Cost, LeastSquares, SolveOptions, Workspace};

#[test]
fn thirty_refractions_converge_with_the_normalization_free_cost() {
    let stack = plates(2026);
    assert_eq!(stack.faces.len(), 30);
    let problems = stack.random_problems(1, 1000);
    let mut ws = Workspace::new();
    let mut rates = Vec::new();
    for cost in Cost::ALL {
        let (mut ok, mut matched, mut iterations) = (0, 0, 0u64);
        for (p, truth) in &problems {
            let opts = SolveOptions {
                cost,
                solver: LeastSquares::Banded,
                length_scale: p.extent(),
                ..Default::default()
            };
            let init = vec![[1.0 / 3.0, 1.0 / 3.0]; p.len()];
            if let Ok(s) = ws.solve_from(p, &init, &opts) {
                ok += 1;
                iterations += u64::from(s.iterations);
                assert!(s.residual < 1e-10);
                let traced = p.points(truth);
                if s.points
                    .iter()
                    .zip(&traced)
                    .all(|(a, b)| (a - b).norm() < 1e-8)
                {
                    matched += 1;
                }
            }
        }
        let rate = ok as Float / problems.len() as Float;
        println!(
            "T^30, {}: {ok}/{} converged ({:.1}%), {matched} equal to the traced path, {:.1} iterations on average",
            cost.name(),
            problems.len(),
            100.0 * rate,
            iterations as Float / ok.max(1) as Float
        );
        rates.push((cost, rate, ok, matched));
    }
    let (_, nf_rate, nf_ok, nf_matched) = rates[0];
    assert!(
        nf_rate >= 0.95,
        "normalization-free converged in {:.1}%",
        100.0 * nf_rate
    );
    // The plates have a single solution per tuple: every accepted one is the traced path.
    assert_eq!(nf_matched, nf_ok);
    assert_eq!(rates[1].3, rates[1].2);
}

#[test]
fn plate_tuples_agree_across_solvers() {
    let stack = plates(7);
    let mut ws = Workspace::new();
    for (p, truth) in stack.random_problems(3, 20) {
        let init = vec![[1.0 / 3.0, 1.0 / 3.0]; p.len()];
        let traced = p.points(&truth);
        for solver in LeastSquares::ALL {
            let opts = SolveOptions {
                solver,
                length_scale: p.extent(),
                ..Default::default()
            };
            let s = ws.solve_from(&p, &init, &opts).expect("converges");
            for (a, b) in s.points.iter().zip(&traced) {
                assert!((a - b).norm() < 1e-8, "{solver:?}");
            }
        }
    }
}
