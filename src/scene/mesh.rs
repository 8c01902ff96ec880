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

    /// Smooth normals **welded by position** with a crease angle, as a modelling tool's
    /// importer makes them: vertices at the same position (a patch border, a UV seam) share
    /// their normal, which at each corner is the area-weighted sum of the face normals around
    /// that position whose angle to the corner's own face is at most `crease_deg`. A vertex
    /// whose corners get different normals (it sits on a crease) is split into one vertex per
    /// normal. `crease_deg ≥ 180` sums every face around the position, in face order, so a
    /// mesh without duplicate positions gets exactly [`Mesh::compute_smooth_normals`]'s
    /// normals; `0` keeps only coplanar neighbours (faceted). NaN counts as 180.
    pub fn with_welded_normals(&self, crease_deg: f32) -> Mesh {
        let key = |p: Vec3| (p + Vec3::ZERO).to_array().map(f32::to_bits); // −0 → +0
        let mut group_of = Vec::with_capacity(self.positions.len());
        let mut groups = std::collections::HashMap::with_capacity(self.positions.len());
        for &p in &self.positions {
            let next = groups.len() as u32;
            group_of.push(*groups.entry(key(p)).or_insert(next));
        }
        let n_groups = groups.len();
        drop(groups);
        // The faces around each group, in face order (compressed rows).
        let mut start = vec![0u32; n_groups + 1];
        for t in &self.indices {
            for &i in t {
                start[group_of[i as usize] as usize + 1] += 1;
            }
        }
        for g in 0..n_groups {
            start[g + 1] += start[g];
        }
        let mut fill = start.clone();
        let mut faces = vec![0u32; start[n_groups] as usize];
        for (f, t) in self.indices.iter().enumerate() {
            for &i in t {
                let g = group_of[i as usize] as usize;
                faces[fill[g] as usize] = f as u32;
                fill[g] += 1;
            }
        }
        let p = |i: u32| self.positions[i as usize];
        let area: Vec<Vec3> = self
            .indices
            .iter()
            .map(|t| face_normal(p(t[0]), p(t[1]), p(t[2])))
            .collect();
        let around = |g: u32| &faces[start[g as usize] as usize..start[g as usize + 1] as usize];
        if crease_deg >= 180.0 || crease_deg.is_nan() {
            let normals = group_of
                .iter()
                .map(|&g| {
                    let mut acc = Vec3::ZERO;
                    for &f in around(g) {
                        acc += area[f as usize];
                    }
                    acc.try_normalize().unwrap_or(Vec3::Z)
                })
                .collect();
            return Mesh {
                normals,
                ..self.clone()
            };
        }
        let unit: Vec<Vec3> = area.iter().map(|n| n.normalize_or_zero()).collect();
        let cos = crease_deg.max(0.0).to_radians().cos();
        let mut out = Mesh {
            positions: self.positions.clone(),
            normals: vec![Vec3::ZERO; self.positions.len()],
            uvs: self.uvs.clone(),
            indices: Vec::with_capacity(self.indices.len()),
        };
        let mut assigned = vec![false; self.positions.len()];
        let mut split = std::collections::HashMap::new();
        for (f, t) in self.indices.iter().enumerate() {
            let tri = t.map(|i| {
                let mut acc = Vec3::ZERO;
                for &h in around(group_of[i as usize]) {
                    if h as usize == f || unit[h as usize].dot(unit[f]) >= cos {
                        acc += area[h as usize];
                    }
                }
                let n = acc
                    .try_normalize()
                    .or(unit[f].try_normalize())
                    .unwrap_or(Vec3::Z);
                let k = i as usize;
                if !assigned[k] {
                    assigned[k] = true;
                    out.normals[k] = n;
                    return i;
                }
                if out.normals[k] == n {
                    return i;
                }
                *split
                    .entry((i, n.to_array().map(f32::to_bits)))
                    .or_insert_with(|| {
                        out.positions.push(self.positions[k]);
                        out.normals.push(n);
                        if let (Some(dst), Some(src)) = (out.uvs.as_mut(), self.uvs.as_ref()) {
                            dst.push(src[k]);
                        }
                        (out.positions.len() - 1) as u32
                    })
            });
            out.indices.push(tri);
        }
        for (k, a) in assigned.iter().enumerate() {
            if !a {
                out.normals[k] = Vec3::Z;
            }
        }
        out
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

    /// Whether the triangles come in an order with little spatial coherence: over a quarter
    /// of consecutive triangles have centroids more than 8 mean edge lengths apart. Decimated
    /// or re-meshed scans come so (the shipped 150 k armadillo: 84 % of pairs, the bunny:
    /// 51 %; a UV sphere 0 %, the teapot 3 %), and then each triangle's vertices, screen
    /// tiles and cluster normal cones ([`crate::pipeline::ClusterCones`]) are far from the
    /// last one's. Meshes of fewer than 256 triangles never count.
    pub fn is_scattered(&self) -> bool {
        let n = self.indices.len();
        if n < 256 {
            return false;
        }
        let p = |i: u32| self.positions[i as usize];
        let centroid = |t: &[u32; 3]| (p(t[0]) + p(t[1]) + p(t[2])) / 3.0;
        let edge = self
            .indices
            .iter()
            .map(|t| p(t[0]).distance(p(t[1])))
            .sum::<f32>()
            / n as f32;
        let far = self
            .indices
            .windows(2)
            .filter(|w| centroid(&w[0]).distance(centroid(&w[1])) > 8.0 * edge)
            .count();
        far * 4 > n - 1
    }

    /// The same triangles and vertices in an order for the caches: triangles along a Morton
    /// (Z-order) curve of their centroids (10 bits per axis of the bounding box; ties keep
    /// their order), vertices renumbered in order of first use (unused ones last). Only the
    /// draw order changes, so only a sample two triangles hit at exactly the same depth can
    /// change colour (the earlier one wins it). A mesh stored in scattered order gains both
    /// cache locality and cluster culling (its clusters become spatially coherent).
    pub fn reordered_for_locality(&self) -> Mesh {
        let Some((lo, hi)) = self.bounds() else {
            return self.clone();
        };
        let scale = 1023.0 / (hi - lo).max(Vec3::splat(f32::MIN_POSITIVE));
        let p = |i: u32| self.positions[i as usize];
        let key = |t: &[u32; 3]| {
            let c = ((p(t[0]) + p(t[1]) + p(t[2])) / 3.0 - lo) * scale;
            let q = c
                .clamp(Vec3::ZERO, Vec3::splat(1023.0))
                .to_array()
                .map(|v| spread(v as u32));
            q[0] | q[1] << 1 | q[2] << 2
        };
        let mut order: Vec<usize> = (0..self.indices.len()).collect();
        let keys: Vec<u32> = self.indices.iter().map(key).collect();
        order.sort_by_key(|&t| keys[t]);
        let mut new_of = vec![u32::MAX; self.positions.len()];
        let mut old_of = Vec::with_capacity(self.positions.len());
        let indices = order
            .iter()
            .map(|&t| {
                self.indices[t].map(|i| {
                    if new_of[i as usize] == u32::MAX {
                        new_of[i as usize] = old_of.len() as u32;
                        old_of.push(i);
                    }
                    new_of[i as usize]
                })
            })
            .collect();
        old_of.extend((0..self.positions.len() as u32).filter(|&i| new_of[i as usize] == u32::MAX));
        Mesh {
            positions: permuted(&self.positions, &old_of),
            normals: permuted(&self.normals, &old_of),
            uvs: self.uvs.as_ref().map(|uv| permuted(uv, &old_of)),
            indices,
        }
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
            if let Some(i) = uv.iter().position(|t| !t.is_finite()) {
                return bad(format!("texture coordinate {} is not finite", i + 1));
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

/// `v[old[0]], v[old[1]], …`.
fn permuted<T: Copy>(v: &[T], old: &[u32]) -> Vec<T> {
    old.iter().map(|&i| v[i as usize]).collect()
}

/// The 10 low bits of `x` spread to every third bit (bit k to bit 3k), for a Morton code.
fn spread(x: u32) -> u32 {
    let mut x = x & 0x3ff;
    x = (x | x << 16) & 0x0300_00ff;
    x = (x | x << 8) & 0x0300_f00f;
    x = (x | x << 4) & 0x030c_30c3;
    (x | x << 2) & 0x0924_9249
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::primitives::uv_sphere;

    /// A fixed pseudo-random permutation of the sphere's triangles (xorshift Fisher–Yates).
    fn shuffled(mut m: Mesh) -> Mesh {
        let mut r = 0x2545_F491u32;
        for i in (1..m.indices.len()).rev() {
            r ^= r << 13;
            r ^= r >> 17;
            r ^= r << 5;
            m.indices.swap(i, r as usize % (i + 1));
        }
        m
    }

    /// A triangle as the bits of its corners' positions and normals, in its own order.
    fn corners(m: &Mesh) -> Vec<[[u32; 6]; 3]> {
        let mut v: Vec<_> = m
            .indices
            .iter()
            .map(|t| {
                t.map(|i| {
                    let (p, n) = (m.positions[i as usize], m.normals[i as usize]);
                    [p.x, p.y, p.z, n.x, n.y, n.z].map(f32::to_bits)
                })
            })
            .collect();
        v.sort_unstable();
        v
    }

    #[test]
    fn morton_spread_puts_bit_k_at_3k() {
        for k in 0..10 {
            assert_eq!(spread(1 << k), 1 << (3 * k));
        }
        assert_eq!(spread(0x3ff), 0x0924_9249);
        assert_eq!(spread(0x400), 0, "only 10 bits");
    }

    #[test]
    fn a_uv_sphere_is_coherent_and_shuffled_it_is_not() {
        let sphere = uv_sphere(32, 64);
        assert!(!sphere.is_scattered());
        let mixed = shuffled(sphere.clone());
        assert!(mixed.is_scattered());
        assert!(!mixed.reordered_for_locality().is_scattered());
    }

    #[test]
    fn reordering_keeps_every_triangle_and_numbers_vertices_by_first_use() {
        let mixed = shuffled(uv_sphere(16, 32));
        let r = mixed.reordered_for_locality();
        assert_eq!(corners(&r), corners(&mixed));
        assert_eq!(r.positions.len(), mixed.positions.len());
        let mut next = 0;
        for &i in r.indices.iter().flatten() {
            assert!(i <= next, "vertex {i} used before {next}");
            next = next.max(i + 1);
        }
    }
}
