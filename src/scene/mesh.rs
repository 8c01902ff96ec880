//! Indexed triangle meshes: positions, normals, optional texture coordinates.

use glam::{Mat3, Mat4, Vec2, Vec3};

use crate::error::{Error, Result};

/// An indexed triangle mesh. Triangles are counter-clockwise when seen from the front.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// One unit normal per vertex (same length as `positions`).
    pub normals: Vec<Vec3>,
    /// Optional texture coordinates, one per vertex.
    pub uvs: Option<Vec<Vec2>>,
    /// Triangles as triples of vertex indices.
    pub indices: Vec<[u32; 3]>,
}

/// Twice the signed area vector of a triangle (its unnormalised face normal).
#[inline]
pub fn face_normal(a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    (b - a).cross(c - a)
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// Smooth vertex normals, **area-weighted**: each vertex gets the normalised sum of the
    /// unnormalised face normals (|n| = 2·area) of the triangles around it, the convention of
    /// the peer renderers. Vertices on no triangle (or only degenerate ones) get +Z.
    pub fn compute_smooth_normals(&mut self) {
        let mut acc = vec![Vec3::ZERO; self.positions.len()];
        for t in &self.indices {
            let [a, b, c] = t.map(|i| i as usize);
            let n = face_normal(self.positions[a], self.positions[b], self.positions[c]);
            acc[a] += n;
            acc[b] += n;
            acc[c] += n;
        }
        self.normals = acc
            .into_iter()
            .map(|n| n.try_normalize().unwrap_or(Vec3::Z))
            .collect();
    }

    /// Flat normals: every triangle gets its own three vertices carrying the face normal, so
    /// per-vertex and per-fragment shading see a faceted surface.
    pub fn to_flat(&self) -> Mesh {
        let mut out = Mesh {
            positions: Vec::with_capacity(self.indices.len() * 3),
            normals: Vec::with_capacity(self.indices.len() * 3),
            uvs: self
                .uvs
                .as_ref()
                .map(|_| Vec::with_capacity(self.indices.len() * 3)),
            indices: Vec::with_capacity(self.indices.len()),
        };
        for (k, t) in self.indices.iter().enumerate() {
            let p = t.map(|i| self.positions[i as usize]);
            let n = face_normal(p[0], p[1], p[2])
                .try_normalize()
                .unwrap_or(Vec3::Z);
            for (j, &i) in t.iter().enumerate() {
                out.positions.push(p[j]);
                out.normals.push(n);
                if let (Some(dst), Some(src)) = (out.uvs.as_mut(), self.uvs.as_ref()) {
                    dst.push(src[i as usize]);
                }
            }
            let b = (3 * k) as u32;
            out.indices.push([b, b + 1, b + 2]);
        }
        out
    }

    /// The mesh under an affine transform; normals by the inverse transpose, renormalised.
    pub fn transformed(&self, m: Mat4) -> Mesh {
        let nm = Mat3::from_mat4(m).inverse().transpose();
        Mesh {
            positions: self
                .positions
                .iter()
                .map(|&p| m.transform_point3(p))
                .collect(),
            normals: self
                .normals
                .iter()
                .map(|&n| (nm * n).try_normalize().unwrap_or(Vec3::Z))
                .collect(),
            uvs: self.uvs.clone(),
            indices: self.indices.clone(),
        }
    }

    /// Axis-aligned bounds (min, max); `None` for a mesh without vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }

    /// Checks what the rasterizer relies on: finite coordinates, indices in range, one normal
    /// (and uv) per vertex. `what` names the mesh in the message.
    pub fn validate(&self, what: &str) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidScene(format!("{what}: {m}")));
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return bad(format!(
                "vertex {} has a non-finite coordinate {:?}",
                i + 1,
                self.positions[i]
            ));
        }
        if self.positions.iter().any(|p| p.abs().max_element() > 1e30) {
            return bad("a vertex coordinate exceeds 1e30".into());
        }
        if self.normals.len() != self.positions.len() {
            return bad(format!(
                "{} normals for {} vertices",
                self.normals.len(),
                self.positions.len()
            ));
        }
        if let Some(i) = self.normals.iter().position(|n| !n.is_finite()) {
            return bad(format!("normal {} is not finite", i + 1));
        }
        if let Some(uv) = &self.uvs {
            if uv.len() != self.positions.len() {
                return bad("texture coordinates do not match the vertices".into());
            }
        }
        let n = self.positions.len() as u64;
        if let Some(t) = self
            .indices
            .iter()
            .position(|t| t.iter().any(|&i| i as u64 >= n))
        {
            return bad(format!(
                "triangle {} indexes vertex {:?} of {n}",
                t + 1,
                self.indices[t]
            ));
        }
        Ok(())
    }
}
