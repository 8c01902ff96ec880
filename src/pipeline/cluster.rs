//! Cluster culling: runs of [`CLUSTER`] consecutive triangles whose faces all point away from
//! the viewer are skipped before any of their vertices is looked up.
//!
//! A mesh's clusters get a normal cone (axis `a`, half-angle α) and a bounding sphere (centre
//! `m`, radius `r`) once ([`ClusterCones::new`]), as GPU-driven renderers do for meshlets. A
//! face with unit normal `n` and a point `p` is a back face when `n·(p − e) > 0` for the eye
//! `e`. If the angle between `a` and every `p − e` is below 90° − α, the angle between `n` and
//! `p − e` is below 90° for every face of the cone, so the whole cluster faces away; over the
//! sphere that holds when `a·(m − e) − r > sin α · (|m − e| + r)`. A dense closed mesh seen
//! from outside has most of its back half in such clusters (the 4.19 M-triangle sphere: 3.19 M
//! back faces, which otherwise cost the front end an index fetch, three vertex lookups and an
//! exact area each).
//!
//! The cones are tested on the mesh's own positions, the per-triangle test on snapped screen
//! positions. They can disagree only on a triangle so small that snapping to the 1/256-pixel
//! grid turns it over, which the exact test would then draw as a front face; on the meshes
//! measured (the five peer scenes, `tests/draws.rs`) the images are byte-identical.

use glam::Vec3;

use super::CullMode;

/// Triangles per cluster (a divisor of the pipeline's segment size).
pub const CLUSTER: usize = 64;

/// Extra half-angle of every cone (radians), covering the rounding of the normals and of
/// the test itself.
const MARGIN: f32 = 1e-3;

/// Where the draw is seen from, in the space of the mesh's positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Viewer {
    /// A perspective eye at this point.
    At(Vec3),
    /// An orthographic view along this unit direction (from the eye toward the scene).
    Along(Vec3),
}

/// One cluster's normal cone and bounding sphere.
#[derive(Clone, Copy, Debug)]
struct Cone {
    /// Unit axis.
    axis: Vec3,
    /// sin of the half-angle plus the margin; above 1 for a cluster that is never culled.
    sin: f32,
    centre: Vec3,
    radius: f32,
}

const NEVER: Cone = Cone {
    axis: Vec3::Z,
    sin: 2.0,
    centre: Vec3::ZERO,
    radius: 0.0,
};

impl Cone {
    /// The cone of `tris` over `positions`; [`NEVER`] when a triangle has no normal (zero
    /// area, an index out of range, a non-finite position) or the normals span 90° or more.
    fn new(positions: &[Vec3], tris: &[[u32; 3]]) -> Cone {
        let mut normals = [Vec3::ZERO; CLUSTER];
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        let mut sum = Vec3::ZERO;
        for (n, t) in normals.iter_mut().zip(tris) {
            let [Some(a), Some(b), Some(c)] = t.map(|i| positions.get(i as usize).copied()) else {
                return NEVER;
            };
            let v = [a, b, c];
            // Counter-clockwise as seen from the front: the normal points toward a viewer
            // in front.
            let c = (v[1] - v[0]).cross(v[2] - v[0]);
            let len = c.length();
            if !(len > 0.0 && len.is_finite() && v.iter().all(|p| p.is_finite())) {
                return NEVER;
            }
            *n = c / len;
            sum += *n;
            for p in &v {
                lo = lo.min(*p);
                hi = hi.max(*p);
            }
        }
        let axis = sum.normalize_or_zero();
        if axis == Vec3::ZERO {
            return NEVER;
        }
        let cos = normals[..tris.len()]
            .iter()
            .map(|n| n.dot(axis))
            .fold(1.0f32, f32::min);
        if cos <= 0.0 {
            return NEVER;
        }
        let angle = cos.min(1.0).acos() + MARGIN;
        let centre = (lo + hi) * 0.5;
        let radius = tris
            .iter()
            .flatten()
            .map(|&i| positions[i as usize].distance(centre))
            .fold(0.0f32, f32::max);
        Cone {
            axis,
            sin: if angle < std::f32::consts::FRAC_PI_2 {
                angle.sin()
            } else {
                2.0
            },
            centre,
            // Rounding of the centre and the distances.
            radius: radius * (1.0 + 1e-5) + 1e-6 * centre.abs().max_element(),
        }
    }

    /// Every face of the cluster points away from `viewer` (false with NaN anywhere).
    #[inline]
    fn faces_away(&self, viewer: Viewer) -> bool {
        match viewer {
            Viewer::At(eye) => {
                let d = self.centre - eye;
                self.axis.dot(d) - self.radius > self.sin * (d.length() + self.radius)
            }
            Viewer::Along(dir) => self.axis.dot(dir) > self.sin,
        }
    }
}

/// The normal cones of a mesh's clusters, for [`DrawCall::with_clusters`](super::DrawCall::with_clusters).
#[derive(Clone, Debug)]
pub struct ClusterCones {
    cones: Vec<Cone>,
    triangles: usize,
}

impl ClusterCones {
    /// The cones of every run of [`CLUSTER`] triangles of `indices` over `positions` (the
    /// positions the draw's shader transforms).
    pub fn new(positions: &[Vec3], indices: &[[u32; 3]]) -> Self {
        ClusterCones {
            cones: crate::par::map(indices.len().div_ceil(CLUSTER), |g| {
                let end = ((g + 1) * CLUSTER).min(indices.len());
                Cone::new(positions, &indices[g * CLUSTER..end])
            }),
            triangles: indices.len(),
        }
    }

    /// Whether `cull` discards every triangle of cluster `g` seen from `viewer` (false for a
    /// cluster these cones were not made for).
    #[inline]
    pub fn culled(&self, g: usize, viewer: Viewer, cull: CullMode) -> bool {
        let Some(c) = self.cones.get(g) else {
            return false;
        };
        match cull {
            CullMode::None => false,
            CullMode::Back => c.faces_away(viewer),
            CullMode::Front => Cone {
                axis: -c.axis,
                ..*c
            }
            .faces_away(viewer),
        }
    }

    /// The number of triangles the cones were made for.
    pub fn triangles(&self) -> usize {
        self.triangles
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::primitives::{plane, uv_sphere};

    /// Whether every triangle of `tris` is a back face seen from `viewer`, in f64: n·(p − e) > 0
    /// at each vertex p (perspective), n·dir > 0 (orthographic).
    fn all_back(positions: &[Vec3], tris: &[[u32; 3]], viewer: Viewer) -> bool {
        tris.iter().all(|t| {
            let v = t.map(|i| positions[i as usize].as_dvec3());
            let n = (v[1] - v[0]).cross(v[2] - v[0]);
            match viewer {
                Viewer::At(e) => v.iter().all(|p| n.dot(*p - e.as_dvec3()) > 0.0),
                Viewer::Along(d) => n.dot(d.as_dvec3()) > 0.0,
            }
        })
    }

    /// A culled cluster holds back faces only, for viewers all around, near and far, inside
    /// and out, and orthographic; front culling is the mirror image; and over a tenth of the
    /// clusters are culled (the test is not vacuous).
    #[test]
    fn culled_clusters_hold_only_back_faces() {
        let mut meshes = vec![uv_sphere(40, 80), plane(24)];
        // A bumpy sphere: normals that vary within a cluster.
        let mut bumpy = uv_sphere(48, 96);
        for (k, p) in bumpy.positions.iter_mut().enumerate() {
            *p *= 1.0 + 0.01 * ((k as f32) * 0.05).sin();
        }
        meshes.push(bumpy);
        let mut r = 0x2545_F491u32;
        let mut next = move || {
            r ^= r << 13;
            r ^= r >> 17;
            r ^= r << 5;
            r as f32 / u32::MAX as f32 * 2.0 - 1.0
        };
        for mesh in &meshes {
            let cones = ClusterCones::new(&mesh.positions, &mesh.indices);
            let mut culled = 0;
            let mut tested = 0;
            for k in 0..60 {
                let dir = Vec3::new(next(), next(), next()).normalize();
                let dist = [0.2, 1.05, 1.5, 3.0, 30.0][k % 5];
                let viewers = [Viewer::At(dir * dist), Viewer::Along(dir)];
                for viewer in viewers {
                    for g in 0..mesh.indices.len().div_ceil(CLUSTER) {
                        let tris =
                            &mesh.indices[g * CLUSTER..((g + 1) * CLUSTER).min(mesh.indices.len())];
                        tested += 1;
                        if cones.culled(g, viewer, CullMode::Back) {
                            culled += 1;
                            assert!(
                                all_back(&mesh.positions, tris, viewer),
                                "cluster {g} {viewer:?}"
                            );
                        }
                        if cones.culled(g, viewer, CullMode::Front) {
                            let flipped: Vec<[u32; 3]> =
                                tris.iter().map(|t| [t[0], t[2], t[1]]).collect();
                            assert!(
                                all_back(&mesh.positions, &flipped, viewer),
                                "cluster {g} {viewer:?}"
                            );
                        }
                        assert!(!cones.culled(g, viewer, CullMode::None));
                    }
                }
            }
            assert!(culled * 10 > tested, "{culled} of {tested} culled");
        }
    }

    /// Clusters with a degenerate or non-finite triangle, or indices out of range, are never
    /// culled; nor are clusters past the end.
    #[test]
    fn unusable_clusters_are_never_culled() {
        let mut mesh = uv_sphere(64, 256);
        let viewers = [
            Viewer::At(Vec3::new(0.0, 0.0, -3.0)),
            Viewer::Along(Vec3::Z),
        ];
        let cones = ClusterCones::new(&mesh.positions, &mesh.indices);
        let g = (0..mesh.indices.len() / CLUSTER)
            .find(|&g| viewers.iter().all(|&v| cones.culled(g, v, CullMode::Back)))
            .expect("a cluster facing away from both viewers");
        let first = g * CLUSTER;
        let n = mesh.positions.len() as u32;
        for breakage in 0..4 {
            let mut m = mesh.clone();
            match breakage {
                0 => m.indices[first][1] = m.indices[first][0],
                1 => m.positions[m.indices[first][2] as usize] = Vec3::NAN,
                2 => m.positions[m.indices[first][2] as usize].x = f32::INFINITY,
                _ => m.indices[first][1] = n,
            }
            let cones = ClusterCones::new(&m.positions, &m.indices);
            for v in viewers {
                assert!(!cones.culled(g, v, CullMode::Back), "breakage {breakage}");
            }
        }
        mesh.indices.truncate(CLUSTER);
        let cones = ClusterCones::new(&mesh.positions, &mesh.indices);
        assert!(!cones.culled(1, viewers[0], CullMode::Back));
    }
}
