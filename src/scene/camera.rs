//! The camera: a pinhole (perspective) or an orthographic projection, one ray per pixel
//! through the pixel centre.
//!
//! | field | meaning |
//! |---|---|
//! | `position`, `look_at`, `up` | the eye, the point it looks at, the world's up (orthogonalized) |
//! | `fov_deg` | vertical field of view (perspective); the horizontal follows the aspect ratio |
//! | `height` | height of the view in scene units (orthographic) |
//!
//! Pixel `(x, y)`, row 0 at the top, maps to `s = 2 (x + 0.5)/W − 1`, `t = 1 − 2 (y + 0.5)/H`;
//! perspective: `d = normalize(f + s·tan(fov/2)·aspect·r + t·tan(fov/2)·u)` from the eye;
//! orthographic: origin `eye + s·(h/2)·aspect·r + t·(h/2)·u`, direction `f`.

use super::schema::{at, CameraSpec, Projection};
use crate::error::Result;
use glam::DVec3;
use std::path::Path;

/// A resolved camera for one image size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: DVec3,
    pub forward: DVec3,
    pub right: DVec3,
    pub up: DVec3,
    pub projection: Projection,
    /// `tan(fov/2)` (perspective) or `height/2` (orthographic).
    pub half_height: f64,
    pub aspect: f64,
    pub width: usize,
    pub height: usize,
}

impl Camera {
    /// Checks and builds `camera` for a `width × height` image.
    pub fn new(file: &Path, spec: &CameraSpec, width: usize, height: usize) -> Result<Camera> {
        let v = |a: [f64; 3]| DVec3::from_array(a);
        let (eye, target, up) = (v(spec.position), v(spec.look_at), v(spec.up));
        if !(eye.is_finite() && target.is_finite() && up.is_finite()) {
            return Err(at(
                file,
                "camera",
                "position, look_at and up must be finite",
            ));
        }
        let forward = (target - eye).try_normalize().ok_or_else(|| {
            at(
                file,
                "camera.look_at",
                "equals camera.position; expected a point to look at",
            )
        })?;
        let right = forward.cross(up).try_normalize().ok_or_else(|| {
            at(
                file,
                "camera.up",
                "is parallel to the view direction; expected another up vector",
            )
        })?;
        let up = right.cross(forward);
        let half_height = match spec.projection {
            Projection::Perspective => {
                if !(spec.fov_deg > 0.0 && spec.fov_deg < 180.0) {
                    return Err(at(
                        file,
                        "camera.fov_deg",
                        format!("got {}, expected (0, 180) degrees", spec.fov_deg),
                    ));
                }
                (spec.fov_deg.to_radians() / 2.0).tan()
            }
            Projection::Orthographic => {
                if !(spec.height > 0.0 && spec.height.is_finite()) {
                    return Err(at(
                        file,
                        "camera.height",
                        format!("got {}, expected a view height > 0", spec.height),
                    ));
                }
                spec.height / 2.0
            }
        };
        Ok(Camera {
            eye,
            forward,
            right,
            up,
            projection: spec.projection,
            half_height,
            aspect: width as f64 / height as f64,
            width,
            height,
        })
    }

    /// The ray `(origin, unit direction)` through the centre of pixel `(x, y)`.
    #[inline]
    #[must_use]
    pub fn ray(&self, x: usize, y: usize) -> (DVec3, DVec3) {
        let s = 2.0 * (x as f64 + 0.5) / self.width as f64 - 1.0;
        let t = 1.0 - 2.0 * (y as f64 + 0.5) / self.height as f64;
        let dx = s * self.half_height * self.aspect;
        let dy = t * self.half_height;
        match self.projection {
            Projection::Perspective => (
                self.eye,
                (self.forward + dx * self.right + dy * self.up).normalize(),
            ),
            Projection::Orthographic => (self.eye + dx * self.right + dy * self.up, self.forward),
        }
    }
}
