//! Cameras: look-at view with a perspective or orthographic projection.
//!
//! Clip space follows Direct3D/Vulkan depth: after projection `0 ≤ z ≤ w` is visible
//! (glam's right-handed `directx` projections), and `−w ≤ x, y ≤ w`.

use glam::dcamera::rh::proj::directx as directx64;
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
        Camera::orbit(center, radius, 0.0, 0.0, 1.0)
    }

    /// The camera of [`Camera::fit_sphere`] turned about the sphere's centre by `yaw_deg`
    /// (about +Y, toward +X) and `pitch_deg` (up), and moved `zoom` times closer: the eye at
    /// `center + (sin yaw · cos pitch, sin pitch, cos yaw · cos pitch) · d / zoom`, with `d` as
    /// for `fit_sphere`. At yaw 0, pitch 0 and zoom 1 it is `fit_sphere`'s, bit for bit.
    pub fn orbit(center: Vec3, radius: f32, yaw_deg: f32, pitch_deg: f32, zoom: f32) -> Self {
        let fov: f32 = 45.0;
        // Hardening: a floor relative to the centre's magnitude (a tiny mesh far from the
        // origin would put the eye on the target in f32) and far below 1e-6 otherwise (a mesh
        // of size 1e-10 used to show as a dot in a camera fitted to a 1e-6 sphere).
        let r = radius.max(center.abs().max_element() * 1e-6).max(1e-30);
        let d = r / (fov.to_radians() * 0.5).sin() / zoom;
        let (sy, cy) = yaw_deg.to_radians().sin_cos();
        let (sp, cp) = pitch_deg.to_radians().sin_cos();
        Camera::perspective(
            center + Vec3::new(sy * cp, sp, cy * cp) * d,
            center,
            fov,
            (0.9 * (d - r)).max(d * 1e-3),
            1.1 * (d + r),
        )
    }

    /// World → view matrix (right-handed, looking down −Z).
    ///
    /// Hardening: in f64, like [`Camera::projection`]: normalising `target − eye` squares it,
    /// which overflowed f32 for a camera more than ~1e19 from its target.
    pub fn view(&self) -> Mat4 {
        glam::dcamera::rh::view::look_at_mat4(
            self.eye.as_dvec3(),
            self.target.as_dvec3(),
            self.up.as_dvec3().normalize_or(glam::DVec3::Y),
        )
        .as_mat4()
    }

    /// View → clip matrix for an image of the given aspect ratio (width / height).
    ///
    /// Hardening: built in f64 and rounded once. In f32 the `near·far` term overflowed for
    /// scenes larger than about 1e19 (a fitted camera has near and far of the scene's size),
    /// the matrix held inf and every triangle was silently dropped; the README accepts
    /// coordinates up to 1e30. (glam's `dcamera` is the f64 twin of `camera`.)
    pub fn projection(&self, aspect: f32) -> Mat4 {
        match self.projection {
            Projection::Perspective {
                fov_y_deg,
                near,
                far,
            } => directx64::perspective(
                (fov_y_deg as f64).to_radians(),
                aspect as f64,
                near as f64,
                far as f64,
            )
            .as_mat4(),
            Projection::Orthographic {
                left,
                right,
                bottom,
                top,
                near,
                far,
            } => directx64::orthographic(
                left as f64,
                right as f64,
                bottom as f64,
                top as f64,
                near as f64,
                far as f64,
            )
            .as_mat4(),
        }
    }

    /// Where the view is from, for cluster culling ([`crate::pipeline::Viewer`]); an
    /// orthographic view whose direction cannot be normalised gets a zero direction, which
    /// culls no cluster.
    pub fn viewer(&self) -> crate::pipeline::Viewer {
        match self.projection {
            Projection::Perspective { .. } => crate::pipeline::Viewer::At(self.eye),
            Projection::Orthographic { .. } => crate::pipeline::Viewer::Along(
                (self.target.as_dvec3() - self.eye.as_dvec3())
                    .normalize_or_zero()
                    .as_vec3(),
            ),
        }
    }

    /// Unit vector from a world point toward the viewer: toward the eye for perspective,
    /// the constant backward view direction for orthographic.
    #[inline]
    pub fn view_dir(&self, p: Vec3) -> Vec3 {
        let d = match self.projection {
            Projection::Perspective { .. } => self.eye - p,
            Projection::Orthographic { .. } => self.eye - self.target,
        };
        let n = d.normalize_or_zero();
        // Hardening: |d|² overflows f32 above ~1.8e19 (and underflows below ~1e-19), which
        // gave a zero view vector, hence no highlights, in huge or tiny scenes. Rescale first
        // in that (rare) case.
        if n == Vec3::ZERO && d != Vec3::ZERO {
            (d / d.abs().max_element()).normalize_or_zero()
        } else {
            n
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
        // In f64, as `view` is: in f32 the squares underflow for a camera 1e-30 from its
        // target (a tiny mesh) and "coincide" although they do not.
        let fwd = (self.target - self.eye).as_dvec3();
        if fwd.length_squared() == 0.0 && !self.is_orthographic() {
            return Err("camera: eye and target coincide".into());
        }
        if fwd.cross(self.up.as_dvec3()).length_squared() == 0.0 {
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
