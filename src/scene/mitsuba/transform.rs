//! `<transform name="to_world">` (Mitsuba 0.6: `toWorld`): a list of
//! operations, each applied after the ones before it (the matrix is
//! `T_n ... T_2 T_1`), built on [`crate::scene::load::Transform`].
//!
//! - `<translate x y z/>` or `value="x, y, z"` (missing components 0);
//! - `<scale value="s"/>`, `value="sx, sy, sz"`, or `x y z` (missing 1);
//! - `<rotate x y z angle/>` or `value="ax, ay, az" angle`: right-handed
//!   rotation by `angle` degrees about the axis;
//! - `<matrix value="16 numbers"/>`: row-major 4x4 acting on column vectors
//!   (or 9 numbers: the linear part);
//! - `<lookat origin target up/>`: Mitsuba's camera frame, the columns
//!   `(left, up', dir, origin)` with `dir = normalize(target - origin)`,
//!   `left = normalize(up x dir)`, `up' = dir x left`.

use super::parse::Element;
use super::props::{Ctx, Props, attrs_only, numbers, xyz};
use crate::error::Error;
use crate::math::Vec3;
use crate::scene::load::Transform;

/// The transform parameter `name` of `props` (identity when absent).
pub fn transform_param(
    cx: &mut Ctx<'_>,
    props: &Props<'_>,
    name: &str,
) -> Result<Option<Transform>, Error> {
    match props.get(name) {
        None => Ok(None),
        Some(e) if e.tag == "transform" => parse_transform(cx, e).map(Some),
        Some(e) => Err(e.err(format!(
            "parameter '{}' is a <{}>, expected <transform>",
            e.attr("name").unwrap_or_default(),
            e.tag
        ))),
    }
}

/// Parses one `<transform>` element.
pub fn parse_transform(cx: &mut Ctx<'_>, e: &Element) -> Result<Transform, Error> {
    attrs_only(cx, e, &["name"])?;
    let mut t = Transform::identity();
    for op in &e.children {
        let step = match op.tag.as_str() {
            "translate" => {
                attrs_only(cx, op, &["x", "y", "z", "value"])?;
                Transform::translate(xyz(op, 0.0)?)
            }
            "scale" => {
                attrs_only(cx, op, &["x", "y", "z", "value"])?;
                Transform::scale(xyz(op, 1.0)?)
            }
            "rotate" => {
                attrs_only(cx, op, &["x", "y", "z", "value", "angle"])?;
                let axis = xyz(op, 0.0)?;
                let angle = op
                    .attr("angle")
                    .ok_or_else(|| op.err("<rotate> needs an angle (degrees)"))?;
                let angle = super::props::number(op, angle)?;
                Transform::rotate(axis, angle)
            }
            "matrix" => {
                attrs_only(cx, op, &["value"])?;
                let v = op
                    .attr("value")
                    .ok_or_else(|| op.err("<matrix> needs a value"))?;
                let n = numbers(op, v)?;
                let mut rows = [
                    [0.0, 0.0, 0.0, 0.0],
                    [0.0; 4],
                    [0.0; 4],
                    [0.0, 0.0, 0.0, 1.0],
                ];
                match n.len() {
                    16 => {
                        for (i, r) in rows.iter_mut().enumerate() {
                            r.copy_from_slice(&n[4 * i..4 * i + 4]);
                        }
                    }
                    9 => {
                        for (i, r) in rows.iter_mut().take(3).enumerate() {
                            r[..3].copy_from_slice(&n[3 * i..3 * i + 3]);
                        }
                    }
                    k => {
                        return Err(op.err(format!("<matrix> has {k} numbers, expected 16 or 9")));
                    }
                }
                Transform::from_rows(rows)
            }
            "lookat" => {
                attrs_only(cx, op, &["origin", "target", "up"])?;
                lookat(op)?
            }
            other => {
                cx.unsupported(op, format!("unknown transform operation <{other}>"))?;
                continue;
            }
        };
        t = step
            .and_then(|s| t.then(&s))
            .map_err(|err| op.err(format!("<{}>: {err}", op.tag)))?;
    }
    Ok(t)
}

fn vec_attr(op: &Element, key: &str) -> Result<Option<Vec3>, Error> {
    let Some(v) = op.attr(key) else {
        return Ok(None);
    };
    match numbers(op, v)?.as_slice() {
        [a, b, c] => Ok(Some(Vec3::new(*a, *b, *c))),
        _ => Err(op.err(format!("<lookat> {key} '{v}' must be 3 numbers"))),
    }
}

/// The matrix of `<lookat>`; `up` defaults to a vector perpendicular to
/// the viewing direction.
fn lookat(op: &Element) -> Result<Result<Transform, crate::scene::load::TransformError>, Error> {
    let origin = vec_attr(op, "origin")?.ok_or_else(|| op.err("<lookat> needs an origin"))?;
    let target = vec_attr(op, "target")?.ok_or_else(|| op.err("<lookat> needs a target"))?;
    let d = target - origin;
    if d.norm() == 0.0 {
        return Err(op.err("<lookat>: origin equals target"));
    }
    let dir = d.normalize();
    let up = match vec_attr(op, "up")? {
        Some(u) => u,
        None => crate::math::Frame::from_normal(dir).s,
    };
    let left = up.cross(&dir);
    if left.norm() <= 1e-12 * up.norm() {
        return Err(op.err("<lookat>: up is parallel to target - origin"));
    }
    let left = left.normalize();
    let new_up = dir.cross(&left);
    let c = [left, new_up, dir, origin];
    let rows = [
        [c[0].x, c[1].x, c[2].x, c[3].x],
        [c[0].y, c[1].y, c[2].y, c[3].y],
        [c[0].z, c[1].z, c[2].z, c[3].z],
        [0.0, 0.0, 0.0, 1.0],
    ];
    Ok(Transform::from_rows(rows))
}
