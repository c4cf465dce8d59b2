//! The `pathcuts solve` JSON problem (`pathcuts::solve::json::parse_problem`),
//! then the solver on the parsed problem with a small iteration cap
//! (`MAX_ITERATIONS`, at most `MAX_GRID` grid starts and `MAX_VERTICES`
//! vertices): every accepted solution must be finite. Small problems also
//! go through `solve_json` itself (the command's whole path, output
//! included).
#![no_main]

use libfuzzer_sys::fuzz_target;
use pathcuts::solve::json::{parse_problem, solve_json};
use pathcuts::solve::{SolveStats, Workspace, seed_grid};

const MAX_ITERATIONS: u32 = 8;
const MAX_GRID: u32 = 3;
const MAX_VERTICES: usize = 16;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok((problem, mut options, init)) = parse_problem(text) else {
        return;
    };
    let k = problem.len();
    if k > MAX_VERTICES {
        return;
    }
    let grid = options.seed_grid;
    options.max_iterations = options.max_iterations.min(MAX_ITERATIONS);
    options.seed_grid = options.seed_grid.min(MAX_GRID);
    let mut starts = init.unwrap_or_default();
    for g in seed_grid(options.seed_grid) {
        starts.extend(std::iter::repeat_n(g, k));
    }
    let mut stats = SolveStats::default();
    let sols = Workspace::new().solve_starts(&problem, &starts, &options, &mut stats);
    for s in &sols {
        assert!(
            s.uv.iter().flatten().all(|x| x.is_finite()),
            "solution with non-finite barycentrics {:?}",
            s.uv
        );
        assert!(
            s.points.iter().all(|p| p.iter().all(|c| c.is_finite())),
            "solution with non-finite points {:?}",
            s.points
        );
        assert!(
            s.residual.is_finite() && s.residual >= 0.0,
            "solution with residual {}",
            s.residual
        );
    }
    if k <= 3 && grid <= 2 {
        let out = solve_json(text).expect("solve_json refuses a problem parse_problem accepts");
        assert!(out["solutions"].is_array());
    }
});
