//! The Specular Polynomials test cases (`../shared/scenes/spoly/sp_plane`,
//! the gold slab with a wavy top over a floor; skipped where absent): every
//! path that full-path Newton finds from a 21-start seed grid, the default
//! solver finds from the centroid alone. Chains R (the scene's own) and TT
//! (the slab as glass, eta 1.5, over a flat bottom face 0.1 below it: in
//! through the wavy top, out through the bottom, as in Specular
//! Polynomials' slab), every tuple, towards a 12 x 12 grid of points on the
//! floor (R) or on a plane 1 below the bottom (TT); and the published pool
//! water (T) and the several-solution mesh `multisol.obj` (R).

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

/// The Specular Polynomials meshes folder (`../shared/scenes/spoly`).
const SPOLY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/scenes/spoly");

/// The triangles of the shared mesh `rel` (positions and unit per-vertex
/// normals), or `None` where the file is absent.
fn mesh(rel: &str) -> Option<Vec<([Vec3; 3], [Vec3; 3])>> {
    let file = PathBuf::from(SPOLY).join(rel);
    if !file.is_file() {
        println!("skipped: {} absent", file.display());
        return None;
    }
    let raw = pathcuts::scene::load::load_mesh_file(&file).unwrap();
    let normals = raw.normals.as_ref().expect("the mesh has normals");
    Some(
        raw.indices
            .iter()
            .map(|ix| {
                let p = ix.map(|i| raw.positions[i as usize]);
                let n = ix.map(|i| normals[i as usize].normalize());
                (p, n)
            })
            .collect(),
    )
}

/// The Specular Polynomials pool (`sp_pool`, chain T: the light at
/// (0, -0.25, 2) above a water surface, eta 1.33). Its own water mesh
/// (`opsr_new.obj`) was never published; the published
/// `mesh_pool_rotate/water_plane(fined).obj` (1,034 triangles, smooth
/// normals) stands in, with receivers on a 12 x 12 grid of a plane 1 below
/// the water's lowest point, over its extent.
#[test]
fn pool_water_paths_are_found_from_the_centroid() {
    let Some(water) = mesh("mesh_pool_rotate/water_plane(fined).obj") else {
        return;
    };
    let light = Vec3::new(0.0, -0.25, 2.0);
    let (lo, hi) = water.iter().flat_map(|t| t.0).fold(
        (
            Vec3::repeat(Float::INFINITY),
            Vec3::repeat(-Float::INFINITY),
        ),
        |(lo, hi), p| (lo.inf(&p), hi.sup(&p)),
    );
    let mut t = Vec::new();
    for i in 0..144 {
        let (a, b) = ((i % 12) as Float / 11.0, (i / 12) as Float / 11.0);
        let end = Vec3::new(
            lo.x + a * (hi.x - lo.x),
            lo.y + b * (hi.y - lo.y),
            lo.z - 1.0,
        );
        // Only the triangles within 1.5 (horizontally) of where the
        // straight segment crosses the water's mean height: refraction
        // bends the path by less than that here.
        let z = 0.5 * (lo.z + hi.z);
        let cross = light + (end - light) * ((light.z - z) / (light.z - end.z));
        for &(p, n) in &water {
            let c = (p[0] + p[1] + p[2]) / 3.0;
            if (c.x - cross.x).hypot(c.y - cross.y) < 1.5 {
                let v = SpecularVertex::new(Interaction::Refract, 1.33, p, n);
                t.push(Problem::new(light, end, vec![v]));
            }
        }
    }
    let (miss, total) = missed(&t);
    println!("pool T: {total} paths from the grid, {miss} missed from the centroid");
    assert!(total > 50, "the grid found {total} paths");
    assert_eq!(miss, 0, "{miss} of {total} missed");
}

/// `mesh/multisol.obj`, the Specular Polynomials mesh made to hold several
/// solutions (10 triangles whose normals turn by up to 90 degrees across
/// the strip). Reflections (R) from a light just above it towards a
/// 12 x 12 grid of points between: every path that a 21-start seed grid
/// finds in a tuple, the default finds from the centroid alone. (Here no
/// tuple holds two; the several solutions per end point lie in different
/// triangles, each its own tuple.)
#[test]
fn multisol_tuples_are_solved_from_the_centroid() {
    let Some(tris) = mesh("mesh/multisol.obj") else {
        return;
    };
    let light = Vec3::new(0.1, 0.05, 1.6);
    let mut problems = Vec::new();
    for i in 0..144 {
        let (a, b) = ((i % 12) as Float / 11.0, (i / 12) as Float / 11.0);
        let end = Vec3::new(-1.0 + 2.0 * a, -1.0 + 2.0 * b, 1.4);
        for &(p, n) in &tris {
            let v = SpecularVertex::new(Interaction::Reflect, 1.0, p, n);
            problems.push(Problem::new(light, end, vec![v]));
        }
    }
    let (miss, total) = missed(&problems);
    println!("multisol R: {total} paths from the grid, {miss} missed from the centroid");
    assert!(total > 50, "the grid found {total} paths");
    assert_eq!(miss, 0, "{miss} of {total} missed");
}
