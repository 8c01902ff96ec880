//! Procedural primitives, so tests and figures need no files. All are centred on the origin
//! with counter-clockwise (outward) front faces and exact analytic normals.

use std::f32::consts::PI;

use glam::{Vec2, Vec3};

use super::mesh::Mesh;

/// A unit UV sphere with poles on ±Y: `stacks` bands from pole to pole, `slices` around.
/// It has `2·slices·(stacks−1)` triangles (the layout of the peers' `gen_sphere`), and the
/// normals are the exact sphere normals. `stacks ≥ 2`, `slices ≥ 3` (smaller values are raised).
pub fn uv_sphere(stacks: u32, slices: u32) -> Mesh {
    let (stacks, slices) = (stacks.max(2), slices.max(3));
    let mut positions = vec![Vec3::Y];
    let mut uvs = vec![Vec2::new(0.5, 0.0)];
    for i in 1..stacks {
        let theta = PI * i as f32 / stacks as f32;
        for j in 0..slices {
            let phi = 2.0 * PI * j as f32 / slices as f32;
            positions.push(Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            ));
            uvs.push(Vec2::new(
                j as f32 / slices as f32,
                i as f32 / stacks as f32,
            ));
        }
    }
    positions.push(-Vec3::Y);
    uvs.push(Vec2::new(0.5, 1.0));
    let south = positions.len() as u32 - 1;
    let ring = |i: u32, j: u32| 1 + (i - 1) * slices + (j % slices);
    let mut indices = Vec::with_capacity((2 * slices * (stacks - 1)) as usize);
    for j in 0..slices {
        indices.push([0, ring(1, j), ring(1, j + 1)]);
    }
    for i in 1..stacks - 1 {
        for j in 0..slices {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i + 1, j),
                ring(i + 1, j + 1),
                ring(i, j + 1),
            );
            indices.push([a, b, c]);
            indices.push([a, c, d]);
        }
    }
    for j in 0..slices {
        indices.push([ring(stacks - 1, j), south, ring(stacks - 1, j + 1)]);
    }
    Mesh {
        normals: positions.clone(),
        positions,
        uvs: Some(uvs),
        indices,
    }
}

/// A cube with corners at ±1, four vertices and two triangles per face, flat face normals.
pub fn cube() -> Mesh {
    let mut m = Mesh::default();
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let mut n = Vec3::ZERO;
            n[axis] = sign;
            // Two tangents with u × v = n so the quad winds counter-clockwise seen from outside.
            let mut u = Vec3::ZERO;
            u[(axis + 1) % 3] = 1.0;
            let v = n.cross(u);
            let b = m.positions.len() as u32;
            for (s, t) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                m.positions.push(n + u * s + v * t);
                m.normals.push(n);
            }
            m.indices.push([b, b + 1, b + 2]);
            m.indices.push([b, b + 2, b + 3]);
        }
    }
    m
}

/// The square [−1, 1]² in the XZ plane (y = 0), facing +Y, cut into `n × n` cells
/// (2·n² triangles), with uvs over [0, 1]².
pub fn plane(n: u32) -> Mesh {
    let n = n.max(1);
    let mut m = Mesh {
        uvs: Some(Vec::new()),
        ..Default::default()
    };
    for i in 0..=n {
        for j in 0..=n {
            let (s, t) = (j as f32 / n as f32, i as f32 / n as f32);
            m.positions
                .push(Vec3::new(2.0 * s - 1.0, 0.0, 2.0 * t - 1.0));
            m.normals.push(Vec3::Y);
            m.uvs.as_mut().unwrap().push(Vec2::new(s, t));
        }
    }
    let idx = |i: u32, j: u32| i * (n + 1) + j;
    for i in 0..n {
        for j in 0..n {
            // (x, z) grid: going +x then +z is clockwise seen from +Y, so wind a, c, b.
            let (a, b, c, d) = (idx(i, j), idx(i, j + 1), idx(i + 1, j + 1), idx(i + 1, j));
            m.indices.push([a, c, b]);
            m.indices.push([a, d, c]);
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::mesh::face_normal;

    fn outward(m: &Mesh) -> bool {
        m.indices.iter().all(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let n = face_normal(a, b, c);
            n.length() < 1e-9 || n.dot(m.normals[t[0] as usize] + m.normals[t[1] as usize]) > 0.0
        })
    }

    #[test]
    fn sphere_counts_and_winding() {
        let s = uv_sphere(32, 64);
        assert_eq!(s.indices.len(), 3968);
        assert_eq!(s.positions.len(), 2 + 31 * 64);
        assert!(outward(&s));
        assert!(s.positions.iter().all(|p| (p.length() - 1.0).abs() < 1e-6));
    }

    #[test]
    fn cube_and_plane_face_outward() {
        assert!(outward(&cube()));
        let p = plane(4);
        assert_eq!(p.indices.len(), 32);
        assert!(outward(&p));
    }
}
