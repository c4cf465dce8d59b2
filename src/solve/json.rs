//! The JSON problem interface behind `pathcuts solve PROBLEM.json`.
//!
//! Input:
//! `{"start": [x,y,z], "end": [x,y,z], "vertices": [{"kind": "R"|"T",
//! "eta": 1.5, "positions": [[..],[..],[..]], "normals": [[..],[..],[..]]}, ..],
//! "cost": "normalization-free"|"path-cuts", "solver": "auto"|"qr"|"normal-equations"|"svd"|"banded",
//! "method": "auto"|"full-path"|"reduced", "init": [[u,v], ..], "seed_grid": n}`
//! (the last five optional; normals used as given). Output: `{"solutions": [{"uv", "points", "iterations",
//! "residual"}], "rejected": [{"reason", "start", "uv", "iterations", "vertex"}]}`.

use serde_json::{Map, Value, json};

use super::accept::SolveStats;
use super::chain::{Problem, SpecularVertex};
use super::cost::Cost;
use super::lstsq::LeastSquares;
use super::method::Method;
use super::newton::{SolveOptions, Workspace};
use super::starts::seed_grid;
use crate::math::{Float, Vec3};
use crate::scene::Interaction;

fn number(v: &Value, what: &str) -> Result<Float, String> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(format!("{what}: expected a finite number, got {v}")),
    }
}

fn array<'a>(v: &'a Value, len: Option<usize>, what: &str) -> Result<&'a Vec<Value>, String> {
    let a = v
        .as_array()
        .ok_or_else(|| format!("{what}: expected an array, got {v}"))?;
    match len {
        Some(n) if a.len() != n => Err(format!(
            "{what}: expected an array of {n} elements, got {}",
            a.len()
        )),
        _ => Ok(a),
    }
}

fn vec3(v: &Value, what: &str) -> Result<Vec3, String> {
    let a = array(v, Some(3), what)?;
    Ok(Vec3::new(
        number(&a[0], &format!("{what}[0]"))?,
        number(&a[1], &format!("{what}[1]"))?,
        number(&a[2], &format!("{what}[2]"))?,
    ))
}

fn vec3x3(v: &Value, what: &str) -> Result<[Vec3; 3], String> {
    let a = array(v, Some(3), what)?;
    Ok([
        vec3(&a[0], &format!("{what}[0]"))?,
        vec3(&a[1], &format!("{what}[1]"))?,
        vec3(&a[2], &format!("{what}[2]"))?,
    ])
}

fn object<'a>(v: &'a Value, what: &str, keys: &[&str]) -> Result<&'a Map<String, Value>, String> {
    let o = v
        .as_object()
        .ok_or_else(|| format!("{what}: expected an object"))?;
    if let Some(k) = o.keys().find(|k| !keys.contains(&k.as_str())) {
        return Err(format!(
            "{what}: unknown key '{k}' (expected one of {})",
            keys.join(", ")
        ));
    }
    Ok(o)
}

fn required<'a>(o: &'a Map<String, Value>, key: &str, what: &str) -> Result<&'a Value, String> {
    o.get(key)
        .ok_or_else(|| format!("{what}: missing required key '{key}'"))
}

fn vertex(v: &Value, what: &str) -> Result<SpecularVertex, String> {
    let o = object(v, what, &["kind", "eta", "positions", "normals"])?;
    let kind = match required(o, "kind", what)?.as_str() {
        Some("R") => Interaction::Reflect,
        Some("T") => Interaction::Refract,
        _ => return Err(format!("{what}.kind: expected \"R\" or \"T\"")),
    };
    let eta = match o.get("eta") {
        Some(e) => number(e, &format!("{what}.eta"))?,
        None if kind == Interaction::Reflect => 1.0,
        None => {
            return Err(format!(
                "{what}: missing required key 'eta' for a refraction"
            ));
        }
    };
    if kind == Interaction::Refract && eta <= 0.0 {
        return Err(format!(
            "{what}.eta: expected a positive index ratio, got {eta}"
        ));
    }
    let p = vec3x3(
        required(o, "positions", what)?,
        &format!("{what}.positions"),
    )?;
    let n = vec3x3(required(o, "normals", what)?, &format!("{what}.normals"))?;
    Ok(SpecularVertex::new(kind, eta, p, n))
}

/// A parsed JSON problem: the problem, its options, and the explicit start if given.
pub type ParsedProblem = (Problem, SolveOptions, Option<Vec<[Float; 2]>>);

/// The problem and options of a JSON problem (see the module docs).
pub fn parse_problem(text: &str) -> Result<ParsedProblem, String> {
    let root: Value = serde_json::from_str(text).map_err(|e| format!("invalid JSON: {e}"))?;
    let keys = [
        "start",
        "end",
        "vertices",
        "cost",
        "solver",
        "method",
        "init",
        "seed_grid",
    ];
    let o = object(&root, "problem", &keys)?;
    let start = vec3(required(o, "start", "problem")?, "start")?;
    let end = vec3(required(o, "end", "problem")?, "end")?;
    let vertices = array(required(o, "vertices", "problem")?, None, "vertices")?
        .iter()
        .enumerate()
        .map(|(i, v)| vertex(v, &format!("vertices[{i}]")))
        .collect::<Result<Vec<_>, _>>()?;
    if vertices.is_empty() {
        return Err("vertices: expected at least one specular vertex".into());
    }
    let problem = Problem::new(start, end, vertices);
    let mut options = SolveOptions {
        length_scale: problem.extent().max(Float::MIN_POSITIVE),
        ..SolveOptions::default()
    };
    if let Some(c) = o.get("cost") {
        options.cost = c.as_str().and_then(Cost::from_name).ok_or_else(|| {
            format!("cost: expected \"normalization-free\" or \"path-cuts\", got {c}")
        })?;
    }
    if let Some(s) = o.get("solver") {
        options.solver = s
            .as_str()
            .and_then(LeastSquares::from_name)
            .ok_or_else(|| {
                format!(
                    "solver: expected \"auto\", \"qr\", \"normal-equations\", \"svd\" or \"banded\", got {s}"
                )
            })?;
    }
    if let Some(m) = o.get("method") {
        options.method = m.as_str().and_then(Method::from_name).ok_or_else(|| {
            format!("method: expected \"auto\", \"full-path\" or \"reduced\", got {m}")
        })?;
    }
    let mut init = None;
    if let Some(v) = o.get("init") {
        let a = array(v, Some(problem.len()), "init (one [u, v] per vertex)")?;
        let mut uv = Vec::with_capacity(a.len());
        for (i, q) in a.iter().enumerate() {
            let q = array(q, Some(2), &format!("init[{i}]"))?;
            uv.push([
                number(&q[0], &format!("init[{i}][0]"))?,
                number(&q[1], &format!("init[{i}][1]"))?,
            ]);
        }
        init = Some(uv);
    }
    if let Some(g) = o.get("seed_grid") {
        options.seed_grid = g
            .as_u64()
            .filter(|n| (1..=64).contains(n))
            .ok_or_else(|| format!("seed_grid: expected an integer in 1..=64, got {g}"))?
            as u32;
    }
    Ok((problem, options, init))
}

fn uv_json(uv: &[[Float; 2]]) -> Value {
    Value::from(uv.iter().map(|q| json!([q[0], q[1]])).collect::<Vec<_>>())
}

/// Solves a JSON problem: from `init` if given (then also from the grid if
/// `seed_grid` is given), else from the `seed_grid` starts (default 1: the
/// centroid). `Err` names the offending field.
pub fn solve_json(text: &str) -> Result<Value, String> {
    let (problem, options, init) = parse_problem(text)?;
    let k = problem.len();
    let mut starts = init.clone().unwrap_or_default();
    let root: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    if init.is_none() || root.get("seed_grid").is_some() {
        for g in seed_grid(options.seed_grid) {
            starts.extend(std::iter::repeat_n(g, k));
        }
    }
    let mut ws = Workspace::new();
    let mut stats = SolveStats::default();
    let mut sols = Vec::new();
    let mut rejected = Vec::new();
    ws.solve_starts_with(
        &problem,
        &starts,
        &options,
        &mut stats,
        &mut sols,
        |init, a| {
            let mut r = json!({
                "reason": a.result.err().map(|r| r.name()).unwrap_or("none"),
                "start": uv_json(init),
                "uv": uv_json(&a.uv),
                "iterations": a.iterations,
            });
            if let Some(v) = a.vertex {
                r["vertex"] = json!(v);
            }
            if a.residual.is_finite() {
                r["residual"] = json!(a.residual);
            }
            rejected.push(r);
        },
    );
    let solutions: Vec<Value> = sols
        .iter()
        .map(|s| {
            json!({
                "uv": uv_json(&s.uv),
                "points": s.points.iter().map(|p| json!([p.x, p.y, p.z])).collect::<Vec<_>>(),
                "iterations": s.iterations,
                "residual": s.residual,
            })
        })
        .collect();
    Ok(json!({ "solutions": solutions, "rejected": rejected }))
}
