//! brdfkit: analytic and measured BRDFs, checked, fitted and baked for real-time shaders.
//!
//! Conventions (ARCHITECTURE.md): local frame with normal `+z` and tangent `x`; `wi` toward
//! the light, `wo` toward the viewer, both unit vectors pointing away from the surface;
//! `f_r` in 1/sr with no cosine.
//!
//! ```
//! use brdfkit::geometry::spherical_direction;
//! use brdfkit::registry;
//!
//! // GGX, α = 0.3, height-correlated Smith, F = 1 (ks = 1, kd = 0 by default).
//! let kv = registry::parse_kv(&["alpha=0.3".to_string()])?;
//! let ggx = registry::build("ggx", None, &kv)?;
//! let (wi, wo) = (
//!     spherical_direction(30f64.to_radians(), 0.0),
//!     spherical_direction(30f64.to_radians(), 180f64.to_radians()),
//! );
//! let f = ggx.eval(wi, wo);
//! assert!((f.x - 1.16163).abs() < 1e-5); // docs/models.md, point P1
//! assert!(ggx.info().claims.reciprocal && ggx.info().claims.energy_conserving);
//! # Ok::<(), brdfkit::Error>(())
//! ```
//!
//! | layer | modules |
//! |---|---|
//! | models | [`model`] (the [`Brdf`] trait, one file per model, the [`registry`]), [`microfacet`], [`fresnel`], [`geometry`] |
//! | data | [`data`] (one module per format), [`spectral`] |
//! | jobs | [`check`], [`fit`], [`survey`], [`plot`], [`cost`], [`bench`], [`scene`] (the preview renderer) |
//! | surface detail, NPR | [`surface`] (height fields, parallax methods, NPR primitives) |

pub mod bench;
pub mod check;
pub mod cost;
pub mod data;
pub mod error;
pub mod export;
pub mod fit;
pub mod fresnel;
pub mod geometry;
pub mod lut;
pub mod microfacet;
pub mod model;
pub mod plot;
pub mod scene;
pub mod simd;
pub mod spectral;
pub mod surface;
pub mod survey;
pub mod view;

pub use error::{Error, Result};
pub use model::registry;
pub use model::{Brdf, BrdfSample, Claims, ModelInfo};

/// Linear RGB triple (one value per channel). Directions are [`glam::DVec3`] too, but the
/// alias says which is which.
pub type Rgb = glam::DVec3;
