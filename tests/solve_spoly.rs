//! The Specular Polynomials test cases (`../shared/scenes/spoly/sp_plane`,
//! the gold slab with a wavy top over a floor; skipped where absent): every
//! path that full-path Newton finds from a 21-start seed grid, the default
//! solver finds from the centroid alone. Chains R (the scene's own) and TT
//! (the slab as glass, eta 1.5, over a flat bottom face 0.1 below it: in
//! through the wavy top, out through the bottom, as in Specular
//! Polynomials' slab), every tuple, towards a 12 x 12 grid of points on the
//! floor (R) or on a plane 1 below the bottom (TT).

use std::path::PathBuf;

use pathcuts::math::{Float, Vec3};
use pathcuts::render::World;
use pathcuts::scene::{self, Interaction, Material};
use pathcuts::solve::{self, Method, Problem, SolveOptions, SolveStats, SpecularVertex};

const SHARED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../shared/scenes/spoly/sp_plane"
);

/// Solutions from the grid missing from the default's, and the grid's count.
fn missed(problems: &[Problem]) -> (usize, usize) {
    let (mut missed, mut total) = (0, 0);
    let mut ws = solve::Workspace::new();
    for p in problems {
        let scale = p.extent();
        let default = SolveOptions {
            length_scale: scale,
            ..SolveOptions::default()
        };
        let grid = SolveOptions {
            seed_grid: 6,
            method: Method::FullPath,
            ..default
        };
        let mut st = SolveStats::default();
        let found = ws.solve(p, &default, &mut st);
        let all = ws.solve(p, &grid, &mut SolveStats::default());
        for g in all {
            total += 1;
            let same = |s: &solve::Solution| {
                s.points
                    .iter()
                    .zip(&g.points)
                    .all(|(a, b)| (a - b).norm() < 1e-7 * scale)
            };
            if !found.iter().any(same) {
                missed += 1;
            }
        }
    }
    (missed, total)
}

#[test]
fn every_grid_solution_is_found_from_the_centroid() {
    let file = PathBuf::from(SHARED).join("mytestcau_tiny.xml");
    if !file.is_file() {
        println!("skipped: {} absent", file.display());
        return;
    }
    let s = scene::load(&file).unwrap().scene;
    let world = World::new(&s);
    let light = world.lights[world.lights.len() / 2].position;
    let (slab, floor): (Vec<&scene::Triangle>, Vec<&scene::Triangle>) = s
        .triangles
        .iter()
        .partition(|t| s.materials[t.material as usize].is_specular());
    assert!(slab.len() >= 29 && !floor.is_empty());
    assert!(
        floor
            .iter()
            .all(|t| matches!(s.materials[t.material as usize], Material::Diffuse { .. }))
    );
    // Receivers: a 6 x 6 grid over the floor's bounding box, on its plane.
    let (lo, hi) = floor.iter().flat_map(|t| t.p).fold(
        (
            Vec3::repeat(Float::INFINITY),
            Vec3::repeat(-Float::INFINITY),
        ),
        |(lo, hi), p| (lo.inf(&p), hi.sup(&p)),
    );
    let (lo, hi) = (lo * 0.5, hi * 0.5);
    let ends: Vec<Vec3> = (0..144)
        .map(|i| {
            let (a, b) = ((i % 12) as Float / 11.0, (i / 12) as Float / 11.0);
            Vec3::new(lo.x + a * (hi.x - lo.x), lo.y, lo.z + b * (hi.z - lo.z))
        })
        .collect();
    // The slab faces +z (its file's up). For TT: a flat bottom face 0.1
    // below its lowest point, facing -z, and receivers on a plane 1 below
    // that, over the slab's extent.
    let (slo, shi) = slab.iter().flat_map(|t| t.p).fold(
        (
            Vec3::repeat(Float::INFINITY),
            Vec3::repeat(-Float::INFINITY),
        ),
        |(lo, hi), p| (lo.inf(&p), hi.sup(&p)),
    );
    let bottom_z = slo.z - 0.1;
    let down = Vec3::new(0.0, 0.0, -1.0);
    let bottom = SpecularVertex::new(
        Interaction::Refract,
        1.5,
        [
            Vec3::new(-20.0, -20.0, bottom_z),
            Vec3::new(0.0, 30.0, bottom_z),
            Vec3::new(20.0, -20.0, bottom_z),
        ],
        [down; 3],
    );
    let below: Vec<Vec3> = (0..144)
        .map(|i| {
            let (a, b) = ((i % 12) as Float / 11.0, (i / 12) as Float / 11.0);
            Vec3::new(
                slo.x + a * (shi.x - slo.x),
                slo.y + b * (shi.y - slo.y),
                bottom_z - 1.0,
            )
        })
        .collect();
    let mut r = Vec::new();
    let mut tt = Vec::new();
    for (end, under) in ends.iter().zip(&below) {
        for a in &slab {
            let v = SpecularVertex::from_triangle(a, Interaction::Reflect, 1.0);
            r.push(Problem::new(light, *end, vec![v]));
            let top = SpecularVertex::from_triangle(a, Interaction::Refract, 1.5);
            tt.push(Problem::new(light, *under, vec![top, bottom]));
        }
    }
    for (chain, problems) in [("R", &r), ("TT", &tt)] {
        let (miss, total) = missed(problems);
        println!("{chain}: {total} paths from the grid, {miss} missed from the centroid");
        assert!(total > 0, "{chain}: the grid found no path");
        // The R path at barycentrics (0.05, 0.14), near an edge, is found
        // only by the walk from the spread starts: from the centroid Newton,
        // Levenberg-Marquardt and the walk all end outside the triangle.
        assert_eq!(miss, 0, "{chain}: {miss} of {total} missed");
    }
}
