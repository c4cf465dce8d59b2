//! The energy a specular path carries: Fresnel factors and (later) the
//! generalized geometric term.

pub mod fresnel;
