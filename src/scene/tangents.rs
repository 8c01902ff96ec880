//! Per-vertex tangent frames from texture coordinates, for tangent-space normal maps.
//!
//! Lengyel's method (Lengyel 2001, "Computing Tangent Space Basis Vectors for an Arbitrary
//! Mesh"): per triangle, the object-space directions of increasing `u` and `v`,
//! `T = (Δv₂·e₁ − Δv₁·e₂)/d` and `B = (Δu₁·e₂ − Δu₂·e₁)/d` with `d = Δu₁Δv₂ − Δu₂Δv₁`, summed
//! per vertex (weighted by the triangle's uv-area sign-corrected size through `d`), then
//! made orthogonal to the vertex normal (Gram–Schmidt). The fourth component is the frame's
//! handedness, `±1`, so that `B = w·(N × T)` (mirrored uv islands). Not MikkTSpace: maps baked
//! with MikkTSpace match where the uv layout has no shared vertices across seams of mirrored
//! islands, which is the common case.

use glam::{Vec3, Vec4};

use super::Mesh;

/// One tangent `(T, w)` per vertex, or `None` without texture coordinates. A vertex whose
/// triangles have degenerate uvs gets any unit vector orthogonal to its normal, `w = 1`.
pub fn tangents(mesh: &Mesh) -> Option<Vec<Vec4>> {
    let uvs = mesh.uvs.as_ref()?;
    let n = mesh.positions.len();
    let (mut t_acc, mut b_acc) = (vec![Vec3::ZERO; n], vec![Vec3::ZERO; n]);
    for tri in &mesh.indices {
        let [a, b, c] = tri.map(|i| i as usize);
        let (e1, e2) = (
            mesh.positions[b] - mesh.positions[a],
            mesh.positions[c] - mesh.positions[a],
        );
        let (d1, d2) = (uvs[b] - uvs[a], uvs[c] - uvs[a]);
        let det = d1.x * d2.y - d2.x * d1.y;
        if det == 0.0 || !det.is_finite() {
            continue;
        }
        let t = (e1 * d2.y - e2 * d1.y) / det;
        let bt = (e2 * d1.x - e1 * d2.x) / det;
        if !(t.is_finite() && bt.is_finite()) {
            continue;
        }
        for i in [a, b, c] {
            t_acc[i] += t;
            b_acc[i] += bt;
        }
    }
    Some(
        (0..n)
            .map(|i| {
                let nrm = mesh.normals[i];
                let t = t_acc[i] - nrm * nrm.dot(t_acc[i]);
                let t = t
                    .try_normalize()
                    .unwrap_or_else(|| nrm.any_orthonormal_vector());
                let w = if nrm.cross(t).dot(b_acc[i]) < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                t.extend(w)
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::primitives::plane;

    /// The plane primitive lies in y = 0 with u along +x and v along +z and normal +Y: its
    /// tangent is +X, and B = w·(N × T) = w·(Y × X) = −w·Z must be +Z (v's direction), so
    /// w = −1.
    #[test]
    fn the_planes_frame_follows_its_uvs() {
        let m = plane(3);
        for t in tangents(&m).unwrap() {
            assert!((t.truncate() - Vec3::X).length() < 1e-6, "{t}");
            assert_eq!(t.w, -1.0);
        }
        let no_uv = Mesh {
            uvs: None,
            ..plane(1)
        };
        assert!(tangents(&no_uv).is_none());
    }
}
