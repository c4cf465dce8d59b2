//! Stage 2 solver: closed forms, curved random chains, Jacobians, solvers, JSON.

use nalgebra::Rotation3;
use pathcuts::math::{Float, Vec3};
use pathcuts::scene::Interaction;
use pathcuts::solve::testing::{Rng, curved_chain, flat_triangle};
use pathcuts::solve::{
    BlockTridiagonal, Cost, LeastSquares, LstsqWorkspace, Problem, RejectReason, SolveOptions,
    SolveStats, SpecularVertex, constraint_jacobian, solve, solve_from, solve_json,
};

const R: Interaction = Interaction::Reflect;
const T: Interaction = Interaction::Refract;

fn rotated(p: &Problem, rot: &Rotation3<Float>, shift: Vec3) -> Problem {
    let tp = |x: &Vec3| rot * x + shift;
    Problem::new(
        tp(&p.start),
        tp(&p.end),
        p.vertices
            .iter()
            .map(|v| SpecularVertex::new(v.kind, v.eta, v.p.map(|x| tp(&x)), v.n.map(|n| rot * n)))
            .collect(),
    )
}

/// Bisection for `a` in [0, d]: eta_a sin(theta_a) = eta_b sin(theta_b), the
/// light at height h1 over the plane (index eta_a), the receiver h2 below
/// at horizontal distance d (index eta_b).
fn snell_offset(h1: Float, h2: Float, d: Float, eta_a: Float, eta_b: Float) -> Float {
    let g = |a: Float| {
        eta_a * a / (a * a + h1 * h1).sqrt() - eta_b * (d - a) / ((d - a).powi(2) + h2 * h2).sqrt()
    };
    let (mut lo, mut hi) = (0.0, d);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if g(m) > 0.0 { hi = m } else { lo = m }
    }
    0.5 * (lo + hi)
}

#[test]
fn planar_refraction_matches_snell_both_ways() {
    let rot = Rotation3::from_euler_angles(0.3, -0.7, 1.1);
    let shift = Vec3::new(0.4, -1.0, 2.0);
    // In the cases marked false the start (below the light) is far from the
    // solution and path cuts' half-vector points away from the normal there:
    // only the normalization-free cost converges from the centroid; the
    // path-cuts cost is started 0.2 units from the answer instead.
    for (entering, h1, h2, d, pc_ok) in [
        (true, 1.0, 2.0, 1.5, true),
        (false, 0.7, 1.3, 0.9, true),
        (true, 3.0, 1.0, 2.0, false),
        (false, 2.0, 0.3, 1.0, true),
        (true, 3.0, 0.5, 4.0, false),
    ] {
        let eta = 1.5;
        // Light on the outside (+z) when entering, inside (-z) when leaving.
        let s = if entering { 1.0 } else { -1.0 };
        let (ea, eb) = if entering { (1.0, eta) } else { (eta, 1.0) };
        let a = snell_offset(h1, h2, d, ea, eb);
        let base = Problem::new(
            Vec3::new(0.0, 0.0, s * h1),
            Vec3::new(d, 0.0, -s * h2),
            vec![flat_triangle(T, eta)],
        );
        let p = rotated(&base, &rot, shift);
        let want = rot * Vec3::new(a, 0.0, 0.0) + shift;
        for cost in Cost::ALL {
            for solver in LeastSquares::ALL {
                let opts = SolveOptions {
                    cost,
                    solver,
                    length_scale: p.extent(),
                    ..Default::default()
                };
                let init = if pc_ok || cost == Cost::NormalizationFree {
                    [1.0 / 3.0, 1.0 / 3.0]
                } else {
                    [1.0 / 3.0 + a / 20.0 - 0.01, 1.0 / 3.0]
                };
                let sol = solve_from(&p, &[init], &opts).unwrap_or_else(|e| {
                    panic!("{entering} {h1} {h2} {d} {cost:?} {solver:?}: {e:?}")
                });
                assert!(
                    (sol.points[0] - want).norm() < 1e-10,
                    "{cost:?} {solver:?}: {:?} vs {want:?}",
                    sol.points[0]
                );
                assert!(sol.residual < 1e-10);
            }
        }
    }
}

#[test]
fn plane_mirror_matches_image_method() {
    let rot = Rotation3::from_euler_angles(-0.4, 0.2, 2.0);
    let shift = Vec3::new(1.0, 2.0, -3.0);
    let mut rng = Rng::new(7);
    for _ in 0..20 {
        let s = Vec3::new(
            rng.range(-3.0, 3.0),
            rng.range(-3.0, 3.0),
            rng.range(0.2, 3.0),
        );
        let e = Vec3::new(
            rng.range(-3.0, 3.0),
            rng.range(-3.0, 3.0),
            rng.range(0.2, 3.0),
        );
        let image = Vec3::new(e.x, e.y, -e.z);
        let want = s + (image - s) * (s.z / (s.z - image.z));
        let p = rotated(
            &Problem::new(s, e, vec![flat_triangle(R, 1.0)]),
            &rot,
            shift,
        );
        for cost in Cost::ALL {
            let opts = SolveOptions {
                cost,
                length_scale: p.extent(),
                ..Default::default()
            };
            let sol = solve_from(&p, &[[1.0 / 3.0, 1.0 / 3.0]], &opts).expect("converges");
            assert!(
                (sol.points[0] - (rot * want + shift)).norm() < 1e-10,
                "{cost:?}"
            );
        }
    }
}

/// Independent check of a solution with the normalized interpolated normal:
/// coplanarity of (w_i, w_o, n), and equal angles (R) or Snell's law (T).
fn check_laws(p: &Problem, points: &[Vec3], uv: &[[Float; 2]]) {
    let path: Vec<Vec3> = std::iter::once(p.start)
        .chain(points.iter().copied())
        .chain([p.end])
        .collect();
    for (i, vx) in p.vertices.iter().enumerate() {
        let x = path[i + 1];
        let wi = (path[i] - x).normalize();
        let wo = (path[i + 2] - x).normalize();
        let mut n = vx.shading_normal(uv[i][0], uv[i][1]).normalize();
        let outside = wi.dot(&vx.geometric_normal()) > 0.0;
        if !outside {
            n = -n;
        }
        assert!(
            wi.cross(&wo).dot(&n).abs() < 1e-9,
            "coplanarity at vertex {i}"
        );
        let (sin_i, sin_o) = (wi.cross(&n).norm(), wo.cross(&n).norm());
        match vx.kind {
            Interaction::Reflect => {
                assert!(
                    (wi.dot(&n) - wo.dot(&n)).abs() < 1e-9,
                    "reflection angles at {i}"
                );
                assert!(wo.dot(&n) > 0.0);
            }
            Interaction::Refract => {
                let (ea, eb) = if outside {
                    (1.0, vx.eta)
                } else {
                    (vx.eta, 1.0)
                };
                assert!(
                    (ea * sin_i - eb * sin_o).abs() < 1e-9,
                    "Snell at vertex {i}: {} vs {}",
                    ea * sin_i,
                    eb * sin_o
                );
                assert!(wo.dot(&n) < 0.0, "transmitted side at {i}");
            }
        }
    }
}

fn random_kinds(rng: &mut Rng, k: usize) -> Vec<Interaction> {
    (0..k)
        .map(|_| if rng.uniform() < 0.5 { R } else { T })
        .collect()
}

#[test]
fn curved_random_chains_satisfy_the_laws() {
    let mut rng = Rng::new(11);
    let (mut tried, mut found, mut found_traced) = (0, 0, 0);
    while tried < 300 {
        let k = 1 + tried % 4;
        let kinds = random_kinds(&mut rng, k);
        let Some((p, truth)) = curved_chain(&mut rng, &kinds) else {
            continue;
        };
        tried += 1;
        let opts = SolveOptions {
            length_scale: p.extent(),
            seed_grid: 3,
            ..Default::default()
        };
        let mut stats = SolveStats::default();
        let sols = solve(&p, &opts, &mut stats);
        assert_eq!(stats.starts, 6);
        assert_eq!(stats.solutions + stats.total_rejected(), stats.starts);
        found += usize::from(!sols.is_empty());
        let traced = p.points(&truth);
        for s in &sols {
            assert!(s.residual < 1e-10);
            check_laws(&p, &s.points, &s.uv);
            if s.points
                .iter()
                .zip(&traced)
                .all(|(a, b)| (a - b).norm() < 1e-8)
            {
                found_traced += 1;
            }
        }
        // Started next to the traced path, Newton must find it.
        let near: Vec<[Float; 2]> = truth.iter().map(|q| [q[0] + 0.01, q[1] - 0.01]).collect();
        let s = solve_from(&p, &near, &opts).expect("converges from near the traced path");
        for (a, b) in s.points.iter().zip(&traced) {
            assert!((a - b).norm() < 1e-9);
        }
    }
    println!(
        "curved chains: {found}/{tried} solved from the grid, {found_traced} traced paths found"
    );
    assert!(found >= tried * 8 / 10, "{found}/{tried}");
    assert!(found_traced >= tried * 7 / 10, "{found_traced}/{tried}");
}

#[test]
fn both_costs_find_the_same_solution() {
    let mut rng = Rng::new(5);
    let mut compared = 0;
    while compared < 100 {
        let kinds = random_kinds(&mut rng, 1 + compared % 2);
        let Some((p, truth)) = curved_chain(&mut rng, &kinds) else {
            continue;
        };
        compared += 1;
        let init: Vec<[Float; 2]> = truth.iter().map(|q| [q[0] + 0.01, q[1] + 0.01]).collect();
        let mut pts = Vec::new();
        for cost in Cost::ALL {
            let opts = SolveOptions {
                cost,
                length_scale: p.extent(),
                ..Default::default()
            };
            pts.push(solve_from(&p, &init, &opts).expect("converges").points);
        }
        for (a, b) in pts[0].iter().zip(&pts[1]) {
            assert!((a - b).norm() < 1e-9, "{kinds:?} {a:?} {b:?} {truth:?}");
        }
    }
}

#[test]
fn jacobian_matches_central_differences() {
    let mut rng = Rng::new(3);
    let mut checked = 0;
    while checked < 60 {
        let kinds = random_kinds(&mut rng, 1 + checked % 5);
        let Some((p, truth)) = curved_chain(&mut rng, &kinds) else {
            continue;
        };
        checked += 1;
        let uv: Vec<[Float; 2]> = truth
            .iter()
            .map(|q| [q[0] + rng.range(-0.1, 0.1), q[1] + rng.range(-0.1, 0.1)])
            .collect();
        let h = 1e-6;
        for cost in Cost::ALL {
            let cj = constraint_jacobian(&p, &uv, cost);
            let dense = cj.unknowns.to_dense();
            let scale = dense.amax().max(1.0);
            let res = |p: &Problem, uv: &[[Float; 2]]| constraint_jacobian(p, uv, cost).residual;
            for j in 0..2 * p.len() {
                let mut a = uv.clone();
                let mut b = uv.clone();
                a[j / 2][j % 2] += h;
                b[j / 2][j % 2] -= h;
                let (ra, rb) = (res(&p, &a), res(&p, &b));
                for r in 0..3 * p.len() {
                    let fd = (ra[r] - rb[r]) / (2.0 * h);
                    assert!(
                        (fd - dense[(r, j)]).abs() < 1e-6 * scale,
                        "{cost:?} d{r}/d{j}: fd {fd} ad {}",
                        dense[(r, j)]
                    );
                }
            }
            // With respect to the end point (last vertex) and the start (first vertex).
            for (is_end, m) in [(true, cj.d_end), (false, cj.d_start)] {
                for c in 0..3 {
                    let mut pa = p.clone();
                    let mut pb = p.clone();
                    if is_end {
                        pa.end[c] += h;
                        pb.end[c] -= h;
                    } else {
                        pa.start[c] += h;
                        pb.start[c] -= h;
                    }
                    let (ra, rb) = (res(&pa, &uv), res(&pb, &uv));
                    let base = if is_end { 3 * (p.len() - 1) } else { 0 };
                    for r in 0..3 {
                        let fd = (ra[base + r] - rb[base + r]) / (2.0 * h);
                        assert!(
                            (fd - m[(r, c)]).abs() < 1e-6 * scale,
                            "{cost:?} endpoint: fd {fd} ad {}",
                            m[(r, c)]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn block_tridiagonal_dense_and_product_agree() {
    let mut rng = Rng::new(9);
    let mut j = BlockTridiagonal::default();
    j.resize(4);
    for b in &mut j.blocks {
        for m in b.iter_mut() {
            m.iter_mut().for_each(|x| *x = rng.range(-1.0, 1.0));
        }
    }
    j.blocks[0][0].fill(0.0);
    j.blocks[3][2].fill(0.0);
    let x: Vec<Float> = (0..8).map(|_| rng.range(-1.0, 1.0)).collect();
    let mut y = vec![0.0; 12];
    j.mul_vec(&x, &mut y);
    let yd = j.to_dense() * nalgebra::DVector::from_column_slice(&x);
    for (a, b) in y.iter().zip(yd.iter()) {
        assert!((a - b).abs() < 1e-14);
    }
}

fn random_block_tridiagonal(rng: &mut Rng, k: usize) -> BlockTridiagonal {
    let mut j = BlockTridiagonal::default();
    j.resize(k);
    for (i, b) in j.blocks.iter_mut().enumerate() {
        for (s, m) in b.iter_mut().enumerate() {
            m.iter_mut().for_each(|x| *x = rng.range(-1.0, 1.0));
            if s == 1 {
                // Diagonally dominant: well conditioned.
                m[(0, 0)] += 4.0;
                m[(1, 1)] += 4.0;
            }
            if (i == 0 && s == 0) || (i + 1 == k && s == 2) {
                m.fill(0.0);
            }
        }
    }
    j
}

#[test]
fn least_squares_solvers_agree() {
    let mut rng = Rng::new(21);
    let mut ws = LstsqWorkspace::default();
    for k in [1usize, 2, 3, 4, 7, 12, 31] {
        for _ in 0..20 {
            let j = random_block_tridiagonal(&mut rng, k);
            let b: Vec<Float> = (0..3 * k).map(|_| rng.range(-1.0, 1.0)).collect();
            let mut xs = Vec::new();
            for m in LeastSquares::ALL {
                let mut x = vec![0.0; 2 * k];
                m.solve(&j, &b, &mut x, &mut ws).expect("full rank");
                xs.push(x);
            }
            // The least-squares optimality condition J^T (J x - b) = 0.
            let dense = j.to_dense();
            let r = &dense * nalgebra::DVector::from_column_slice(&xs[0])
                - nalgebra::DVector::from_column_slice(&b);
            assert!((dense.transpose() * r).amax() < 1e-12);
            for (m, x) in LeastSquares::ALL.iter().zip(&xs).skip(1) {
                for (a, c) in x.iter().zip(&xs[0]) {
                    assert!((a - c).abs() < 1e-9, "{m:?} k {k}: {a} vs {c}");
                }
            }
        }
    }
}

/// `Auto` is QR up to three vertices and the banded normal equations
/// above: bit for bit the same step as the method it picks.
#[test]
fn auto_picks_qr_for_short_chains_and_banded_for_long() {
    let mut rng = Rng::new(22);
    let mut ws = LstsqWorkspace::default();
    for k in [1usize, 2, 3, 4, 9, 30] {
        let j = random_block_tridiagonal(&mut rng, k);
        let b: Vec<Float> = (0..3 * k).map(|_| rng.range(-1.0, 1.0)).collect();
        let picked = if k <= 3 {
            LeastSquares::Qr
        } else {
            LeastSquares::BandedNormalEquations
        };
        assert_eq!(LeastSquares::Auto.resolve(k), picked);
        let (mut x, mut y) = (vec![0.0; 2 * k], vec![0.0; 2 * k]);
        LeastSquares::Auto.solve(&j, &b, &mut x, &mut ws).unwrap();
        picked.solve(&j, &b, &mut y, &mut ws).unwrap();
        assert_eq!(x, y, "k = {k}");
    }
    assert_eq!(LeastSquares::from_name("auto"), Some(LeastSquares::Auto));
    assert_eq!(SolveOptions::default().solver, LeastSquares::Auto);
}

#[test]
fn rank_deficient_systems_are_reported() {
    let mut j = BlockTridiagonal::default();
    j.resize(2);
    j.blocks[0][1] = nalgebra::Matrix3x2::new(1.0, 2.0, 2.0, 4.0, 3.0, 6.0);
    j.blocks[1][1] = nalgebra::Matrix3x2::new(1.0, 0.0, 0.0, 1.0, 0.0, 0.0);
    let b = vec![1.0; 6];
    let mut x = vec![0.0; 4];
    let mut ws = LstsqWorkspace::default();
    for m in [
        LeastSquares::Qr,
        LeastSquares::NormalEquations,
        LeastSquares::Banded,
        LeastSquares::BandedNormalEquations,
    ] {
        assert!(m.solve(&j, &b, &mut x, &mut ws).is_err(), "{m:?}");
    }
    // SVD returns the minimum-norm solution: (x0, x1) along (1, 2).
    LeastSquares::Svd
        .solve(&j, &b, &mut x, &mut ws)
        .expect("svd");
    assert!((x[0] * 2.0 - x[1]).abs() < 1e-9);
    assert!((x[0] + 2.0 * x[1] - 3.0 / 7.0).abs() < 1e-9);
}

#[test]
fn solvers_agree_on_whole_solves() {
    let mut rng = Rng::new(17);
    let mut compared = 0;
    while compared < 80 {
        let kinds = random_kinds(&mut rng, 1 + compared % 6);
        let Some((p, truth)) = curved_chain(&mut rng, &kinds) else {
            continue;
        };
        compared += 1;
        let init: Vec<[Float; 2]> = truth.iter().map(|q| [q[0] + 0.02, q[1] - 0.02]).collect();
        let sols: Vec<_> = LeastSquares::ALL
            .iter()
            .map(|&solver| {
                let opts = SolveOptions {
                    solver,
                    length_scale: p.extent(),
                    ..Default::default()
                };
                solve_from(&p, &init, &opts).expect("converges")
            })
            .collect();
        for s in &sols[1..] {
            for (a, b) in s.uv.iter().flatten().zip(sols[0].uv.iter().flatten()) {
                assert!((a - b).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn acceptance_rejects_bad_paths() {
    let opts = SolveOptions {
        length_scale: 3.0,
        ..Default::default()
    };
    let c = [[1.0 / 3.0, 1.0 / 3.0]];
    // Both endpoints above a refracting plane.
    let p = Problem::new(
        Vec3::new(-1.0, 0.0, 1.0),
        Vec3::new(1.0, 0.0, 1.0),
        vec![flat_triangle(T, 1.5)],
    );
    assert!(solve_from(&p, &c, &opts).is_err());
    // A mirror with the receiver behind it.
    let p = Problem::new(
        Vec3::new(-1.0, 0.0, 1.0),
        Vec3::new(1.0, 0.0, -1.0),
        vec![flat_triangle(R, 1.0)],
    );
    assert!(solve_from(&p, &c, &opts).is_err());
    // The mirror point (0, 0, 0) outside a small triangle far away.
    let mut small = flat_triangle(R, 1.0);
    small.p = small.p.map(|x| x * 0.01 + Vec3::new(3.0, 0.0, 0.0));
    let p = Problem::new(
        Vec3::new(-1.0, 0.0, 1.0),
        Vec3::new(1.0, 0.0, 1.0),
        vec![small],
    );
    let err = solve_from(&p, &c, &opts).unwrap_err();
    assert!(
        matches!(
            err,
            RejectReason::OutsideTriangle | RejectReason::Diverged | RejectReason::Stalled
        ),
        "{err:?}"
    );
    // A wrong-length start.
    assert_eq!(
        solve_from(&p, &[], &opts).unwrap_err(),
        RejectReason::InvalidStart
    );
}

#[test]
fn seed_grid_and_dedup() {
    let p = Problem::new(
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(1.0, 0.0, -1.0),
        vec![flat_triangle(T, 1.5)],
    );
    let mut stats = SolveStats::default();
    let opts = SolveOptions {
        seed_grid: 4,
        length_scale: 3.0,
        ..Default::default()
    };
    let sols = solve(&p, &opts, &mut stats);
    assert_eq!(pathcuts::solve::seed_grid(4).len(), 10);
    assert_eq!(sols.len(), 1);
    assert_eq!(stats.starts, 10);
    assert_eq!(stats.rejected(RejectReason::Duplicate), 9);
}

#[test]
fn json_interface() {
    let text = r#"{"start": [0, 0, 1], "end": [1, 0, -1],
        "vertices": [{"kind": "T", "eta": 1.5,
           "positions": [[-10,-10,0],[10,-10,0],[0,10,0]], "normals": [[0,0,1],[0,0,1],[0,0,1]]}],
        "cost": "path-cuts", "solver": "banded", "seed_grid": 2}"#;
    let out = solve_json(text).expect("valid");
    let sols = out["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 1);
    let x = sols[0]["points"][0][0].as_f64().unwrap();
    let a = snell_offset(1.0, 1.0, 1.0, 1.0, 1.5);
    assert!((x - a).abs() < 1e-10);
    assert_eq!(out["rejected"].as_array().unwrap().len(), 2);
    assert_eq!(out["rejected"][0]["reason"], "duplicate");

    let with_init = text.replace(r#""seed_grid": 2"#, r#""init": [[0.5, 0.4]]"#);
    let out = solve_json(&with_init).unwrap();
    assert_eq!(out["solutions"].as_array().unwrap().len(), 1);
    assert_eq!(out["rejected"].as_array().unwrap().len(), 0);

    // The walk from the first vertex finds the same refraction point.
    let reduced = with_init.replace(r#""cost""#, r#""method": "reduced", "cost""#);
    let out = solve_json(&reduced).unwrap();
    let x = out["solutions"][0]["points"][0][0].as_f64().unwrap();
    assert!((x - a).abs() < 1e-10, "{x} vs {a}");

    for (bad, field) in [
        (
            text.replace("\"cost\"", "\"method\": \"walk\", \"cost\""),
            "method",
        ),
        (text.replace("\"cost\"", "\"costs\""), "costs"),
        (text.replace("[0, 0, 1]", "[0, 1]"), "start"),
        (text.replace("[[-10,-10,0],", "["), "vertices[0].positions"),
        (text.replace("\"T\"", "\"X\""), "vertices[0].kind"),
        (text.replace("\"banded\"", "\"lu\""), "solver"),
        (
            text.replace("\"seed_grid\": 2", "\"init\": [[0.5]]"),
            "init[0]",
        ),
        (
            text.replace("\"seed_grid\": 2", "\"init\": [[0.5, 0.5], [0.1, 0.1]]"),
            "init",
        ),
        (text.replace("[0, 0, 1]", "[0, 0, 1e999]"), "JSON"),
        (text.replace("[0, 0, 1]", "[0, 0, NaN]"), "JSON"),
        (
            text.replace("\"eta\": 1.5", "\"eta\": \"x\""),
            "vertices[0].eta",
        ),
        (
            text.replace("\"eta\": 1.5", "\"eta\": 1.5, \"foo\": 1"),
            "foo",
        ),
    ] {
        let e = solve_json(&bad).unwrap_err();
        assert!(e.contains(field), "{e} should name {field}");
    }
}
