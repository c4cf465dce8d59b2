//! Stage 2: the specular path solver.
//!
//! Given a tuple of triangles and the chain's fixed endpoints, find the
//! barycentrics `(u_i, v_i)` of the k specular vertices at which the law of
//! reflection or Snell's law holds with the Phong-interpolated normal
//! (the talk, "[Stage 2] root finding"). Gauss-Newton on 3k residuals in 2k
//! unknowns ([`newton`]), with a per-vertex [`Cost`] (path cuts' half-vector
//! cost or the talk's normalization-free cost), a block-tridiagonal Jacobian
//! in closed form or by forward-mode automatic differentiation
//! ([`jacobian`]), a selectable
//! least-squares step ([`LeastSquares`]), and acceptance checks ([`accept`]).
//!
//! ```
//! use pathcuts::math::Vec3;
//! use pathcuts::scene::Interaction;
//! use pathcuts::solve::{self, Problem, SolveOptions, SolveStats, SpecularVertex};
//! // A horizontal glass plane (normal +z) between a light above and a point below.
//! let up = Vec3::new(0.0, 0.0, 1.0);
//! let tri = [Vec3::new(-5.0, -5.0, 0.0), Vec3::new(5.0, -5.0, 0.0), Vec3::new(0.0, 5.0, 0.0)];
//! let problem = Problem::new(
//!     Vec3::new(0.0, 0.0, 1.0),
//!     Vec3::new(1.0, 0.0, -1.0),
//!     vec![SpecularVertex::new(Interaction::Refract, 1.5, tri, [up; 3])],
//! );
//! let sols = solve::solve(&problem, &SolveOptions::default(), &mut SolveStats::default());
//! assert_eq!(sols.len(), 1);
//! ```

pub mod accept;
mod banded;
mod banded_normal;
pub mod chain;
pub mod cost;
pub mod jacobian;
pub mod json;
mod lm;
pub mod lstsq;
pub mod method;
pub mod newton;
mod nf_jacobian;
mod reduced;
pub mod starts;
pub mod testing;

pub use accept::{RejectReason, SolveStats};
pub use chain::{Problem, SpecularVertex};
pub use cost::{Cost, scattered_direction, vertex_residual};
pub use jacobian::{BlockTridiagonal, ConstraintJacobian, constraint_jacobian};
pub use json::solve_json;

pub use lstsq::{LeastSquares, LstsqWorkspace, SingularMatrix};
pub use method::Method;
pub use newton::{Solution, SolveOptions, Workspace, solve_from};
pub use starts::{seed_grid, solve};
