//! Cameras: look-at view with a perspective or orthographic projection.
//!
//! Clip space follows Direct3D/Vulkan depth: after projection `0 ≤ z ≤ w` is visible
//! (glam's right-handed `directx` projections), and `−w ≤ x, y ≤ w`.

use glam::camera::rh::proj::directx;
use glam::{Mat4, Vec3};
use serde::Deserialize;

/// How the camera projects.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Projection {
    /// Perspective projection with a vertical field of view in degrees.
    Perspective {
        /// Vertical field of view in degrees, in (0, 180).
        #[serde(rename = "fov")]
        fov_y_deg: f32,
        /// Distance to the near plane (> 0).
        near: f32,
        /// Distance to the far plane (> near).
        far: f32,
    },
    /// Orthographic projection of the view-space box `[left, right] × [bottom, top]`, so a
    /// scene can map world units to pixels exactly (e.g. left 0, right W, bottom H, top 0).
    Orthographic {
        /// View-space x mapped to the left image edge.
        left: f32,
        /// View-space x mapped to the right image edge.
        right: f32,
        /// View-space y mapped to the bottom image edge.
        bottom: f32,
        /// View-space y mapped to the top image edge.
        top: f32,
        /// Near plane distance (may be negative for orthographic).
        near: f32,
        /// Far plane distance.
        far: f32,
    },
}

/// A camera: position, what it looks at, which way is up, and the projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position in world space.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up direction (need not be orthogonal to the view direction).
    pub up: Vec3,
    /// The projection.
    pub projection: Projection,
}

impl Camera {
    /// A perspective camera with vertical field of view `fov_y_deg`.
    pub fn perspective(eye: Vec3, target: Vec3, fov_y_deg: f32, near: f32, far: f32) -> Self {
        Camera {
            eye,
            target,
            up: Vec3::Y,
            projection: Projection::Perspective {
                fov_y_deg,
                near,
                far,
            },
        }
    }

    /// The peers' camera for a bounding sphere: 45° vertical fov, on +Z of the centre looking
    /// down −Z, at the distance d = r / sin(22.5°) where the sphere just fills the height;
    /// near = 0.9·(d − r), far = 1.1·(d + r).
    pub fn fit_sphere(center: Vec3, radius: f32) -> Self {
        let fov: f32 = 45.0;
        let r = radius.max(1e-6);
        let d = r / (fov.to_radians() * 0.5).sin();
        Camera::perspective(
            center + Vec3::new(0.0, 0.0, d),
            center,
            fov,
            (0.9 * (d - r)).max(d * 1e-3),
            1.1 * (d + r),
        )
    }

    /// World → view matrix (right-handed, looking down −Z).
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up.normalize_or(Vec3::Y))
    }

    /// View → clip matrix for an image of the given aspect ratio (width / height).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        match self.projection {
            Projection::Perspective {
                fov_y_deg,
                near,
                far,
            } => directx::perspective(fov_y_deg.to_radians(), aspect, near, far),
            Projection::Orthographic {
                left,
                right,
                bottom,
                top,
                near,
                far,
            } => directx::orthographic(left, right, bottom, top, near, far),
        }
    }

    /// Unit vector from a world point toward the viewer: toward the eye for perspective,
    /// the constant backward view direction for orthographic.
    #[inline]
    pub fn view_dir(&self, p: Vec3) -> Vec3 {
        match self.projection {
            Projection::Perspective { .. } => (self.eye - p).normalize_or_zero(),
            Projection::Orthographic { .. } => (self.eye - self.target).normalize_or_zero(),
        }
    }

    /// `true` for an orthographic projection.
    pub fn is_orthographic(&self) -> bool {
        matches!(self.projection, Projection::Orthographic { .. })
    }

    /// Checks the parameters, naming the bad one.
    pub fn validate(&self) -> Result<(), String> {
        let finite = self.eye.is_finite() && self.target.is_finite() && self.up.is_finite();
        if !finite {
            return Err("camera: eye, target and up must be finite".into());
        }
        let fwd = self.target - self.eye;
        if fwd.length_squared() == 0.0 && !self.is_orthographic() {
            return Err("camera: eye and target coincide".into());
        }
        if fwd.cross(self.up).length_squared() == 0.0 {
            return Err("camera.up: parallel to the view direction (or zero)".into());
        }
        match self.projection {
            Projection::Perspective {
                fov_y_deg,
                near,
                far,
            } => {
                if !(fov_y_deg > 0.0 && fov_y_deg < 180.0) {
                    return Err(format!("camera.fov: must be in (0, 180), got {fov_y_deg}"));
                }
                if !(near > 0.0 && near.is_finite()) {
                    return Err(format!("camera.near: must be > 0, got {near}"));
                }
                if !(far > near && far.is_finite()) {
                    return Err(format!("camera.far: must be > near, got {far}"));
                }
            }
            Projection::Orthographic {
                left,
                right,
                bottom,
                top,
                near,
                far,
            } => {
                let all = [left, right, bottom, top, near, far];
                if all.iter().any(|v| !v.is_finite()) || left == right || bottom == top {
                    return Err("camera: orthographic bounds must be finite and non-empty".into());
                }
                if far <= near {
                    return Err(format!("camera.far: must be > near, got {far}"));
                }
            }
        }
        Ok(())
    }
}
