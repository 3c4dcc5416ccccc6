//! Surface detail and non-photorealistic shading: pure per-pixel (and image-space)
//! functions that the scene renderer composes into effects.
//!
//! - [`heightfield`]: height fields (images, or analytic flat / step / ramp profiles),
//!   bilinear sampling at texel centres, and the exact ray–height-field intersection.
//! - [`parallax`]: offset, steep, relief, parallax occlusion and cone step mapping,
//!   self-shadowing and silhouettes, behind one validated [`parallax::Tracer`].
//! - [`npr`]: Gooch warm/cool, toon ramps, outlines (N·V, inverted hull, image-space edges),
//!   crosshatching, ink and paint.
//! - [`cost`]: what parallax accuracy costs in time (`brdfkit bench parallax`,
//!   docs/parallax.md).
//!
//! Conventions: tangent space with the normal `+z` (ARCHITECTURE.md); the view vector `v`
//! and the light vector `l` point away from the surface; texture coordinates `uv ∈ [0, 1]²`
//! with row 0 of an image at `v = 0` (`lut/mod.rs`).

pub mod cost;
pub mod heightfield;
pub mod npr;
pub mod parallax;

pub use heightfield::{Address, HeightField, Ray};
pub use parallax::{ConeMap, Hit, Method, Parallax, Tracer};
