//! Per-vertex tangent frames from texture coordinates, for tangent-space normal maps.
//!
//! MikkTSpace (Mikkelsen 2008, "Simulation of Wrinkled Surfaces Revisited"), through
//! `bevy_mikktspace` (a safe port, byte-identical to the reference C code on x86): the
//! convention normal maps are baked in by Blender, Substance, xNormal and that glTF 2.0
//! prescribes when a file gives no tangents. It yields one tangent per triangle corner; a
//! vertex whose corners disagree (a seam between mirrored uv islands, where the tangents point
//! opposite ways) is split into one vertex per distinct tangent, so the rasterizer can still
//! interpolate one tangent per vertex. The fourth component is the handedness, `±1`, with
//! `B = w·(N × T)`.

use std::collections::HashMap;

use bevy_mikktspace::{Geometry, TangentSpace};
use glam::Vec4;

use super::Mesh;

/// The mesh as MikkTSpace reads it, and the tangents it writes per corner.
struct Corners<'a> {
    mesh: &'a Mesh,
    uvs: &'a [glam::Vec2],
    out: Vec<[Vec4; 3]>,
}

impl Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.indices.len()
    }
    fn num_vertices_of_face(&self, _: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions[self.mesh.indices[face][vert] as usize].to_array()
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.normals[self.mesh.indices[face][vert] as usize].to_array()
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.mesh.indices[face][vert] as usize].to_array()
    }
    fn set_tangent(&mut self, t: Option<TangentSpace>, face: usize, vert: usize) {
        // No value (a degenerate face with no neighbour to borrow from): any unit vector
        // orthogonal to the normal, as a frame that no pixel of that face can tell apart.
        let n = self.mesh.normals[self.mesh.indices[face][vert] as usize];
        self.out[face][vert] = match t {
            Some(t) => Vec4::from_array(t.tangent_encoded()),
            None => n.any_orthonormal_vector().extend(1.0),
        };
    }
}

/// The mesh with its vertices split where MikkTSpace gives their corners different tangents,
/// and one tangent `(T, w)` per vertex of that mesh; `None` without texture coordinates. A
/// mesh without such seams keeps its vertices and indices.
pub fn tangents(mesh: &Mesh) -> Option<(Mesh, Vec<Vec4>)> {
    let uvs = mesh.uvs.as_ref()?;
    let mut corners = Corners {
        mesh,
        uvs,
        out: vec![[Vec4::X; 3]; mesh.indices.len()],
    };
    // The crate's error type has no variants: generation cannot fail.
    let _ = bevy_mikktspace::generate_tangents(&mut corners);
    let mut out = mesh.clone();
    let mut tangents = vec![None; mesh.positions.len()];
    // (vertex, tangent bits) → the vertex that carries that tangent, beyond the first.
    let mut copies: HashMap<(u32, [u32; 4]), u32> = HashMap::new();
    for (tri, ts) in out.indices.iter_mut().zip(&corners.out) {
        for (i, t) in tri.iter_mut().zip(ts) {
            let v = *i as usize;
            match tangents[v] {
                None => tangents[v] = Some(*t),
                Some(first)
                    if first.to_array().map(f32::to_bits) == t.to_array().map(f32::to_bits) => {}
                Some(_) => {
                    let key = (*i, t.to_array().map(f32::to_bits));
                    *i = *copies.entry(key).or_insert_with(|| {
                        out.positions.push(mesh.positions[v]);
                        out.normals.push(mesh.normals[v]);
                        if let Some(u) = out.uvs.as_mut() {
                            u.push(uvs[v]);
                        }
                        tangents.push(Some(*t));
                        (out.positions.len() - 1) as u32
                    });
                }
            }
        }
    }
    // A vertex no triangle uses keeps any frame.
    let tangents = tangents
        .into_iter()
        .zip(&out.normals)
        .map(|(t, n)| t.unwrap_or_else(|| n.any_orthonormal_vector().extend(1.0)))
        .collect();
    Some((out, tangents))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::primitives::plane;
    use glam::{Vec2, Vec3};

    /// The plane primitive lies in y = 0 with u along +x and v along +z and normal +Y: its
    /// tangent is +X, and B = w·(N × T) = w·(Y × X) = −w·Z must be +Z (v's direction), so
    /// w = −1. No vertex is split.
    #[test]
    fn the_planes_frame_follows_its_uvs() {
        let m = plane(3);
        let (split, ts) = tangents(&m).unwrap();
        assert_eq!((split.positions, split.indices), (m.positions, m.indices));
        for t in ts {
            assert!((t.truncate() - Vec3::X).length() < 1e-6, "{t}");
            assert_eq!(t.w, -1.0);
        }
        let no_uv = Mesh {
            uvs: None,
            ..plane(1)
        };
        assert!(tangents(&no_uv).is_none());
    }

    /// Two quads side by side (x in [−1, 0] and [0, 1], normal +Y) whose uv islands mirror
    /// each other across the shared edge x = 0 (u = 1 − |x|, v = z): the left quad's u grows
    /// with x, the right one's shrinks. The seam's two vertices must split, the left corners
    /// getting T = +X and the right T = −X, both with B = w·(N × T) = +Z (v's direction), so
    /// w = −1 on the left and +1 on the right. Summing tangents per vertex would cancel there.
    #[test]
    fn a_mirrored_seam_splits_its_vertices() {
        let p = |x: f32, z: f32| Vec3::new(x, 0.0, z);
        let m = Mesh {
            positions: vec![
                p(-1., 0.),
                p(0., 0.),
                p(1., 0.),
                p(-1., 1.),
                p(0., 1.),
                p(1., 1.),
            ],
            normals: vec![Vec3::Y; 6],
            uvs: Some(vec![
                Vec2::new(0., 0.),
                Vec2::new(1., 0.),
                Vec2::new(0., 0.),
                Vec2::new(0., 1.),
                Vec2::new(1., 1.),
                Vec2::new(0., 1.),
            ]),
            // Counter-clockwise seen from +Y.
            indices: vec![[0, 4, 1], [0, 3, 4], [1, 5, 2], [1, 4, 5]],
        };
        let (split, ts) = tangents(&m).unwrap();
        assert_eq!(split.positions.len(), 8, "the seam's two vertices split");
        for (f, tri) in split.indices.iter().enumerate() {
            let (t, w) = if f < 2 {
                (Vec3::X, -1.0)
            } else {
                (-Vec3::X, 1.0)
            };
            for &i in tri {
                let got = ts[i as usize];
                assert!((got.truncate() - t).length() < 1e-5, "face {f}: {got}");
                assert_eq!(got.w, w, "face {f}");
                let b = Vec3::Y.cross(got.truncate()) * got.w;
                assert!((b - Vec3::Z).length() < 1e-5, "face {f}: B = {b}");
            }
            // A split vertex is a copy: same position, normal and uv as its source corner.
            for (&i, &o) in tri.iter().zip(&m.indices[f]) {
                let (i, o) = (i as usize, o as usize);
                assert_eq!(split.positions[i], m.positions[o]);
                assert_eq!(split.uvs.as_ref().unwrap()[i], m.uvs.as_ref().unwrap()[o]);
            }
        }
    }
}
