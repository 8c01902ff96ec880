//! The interface between the rasterizer and a shader: the [`Shader`] trait the pipeline is
//! generic over (monomorphised, so nothing is dispatched dynamically per fragment), the
//! lanes it hands fragments over in, and the runs of [`Shader::fragments_pair`].

use glam::{Vec3, Vec4};

pub use super::varyings::{Lanes, Varyings, LANES, MAX_COMPONENTS};
use crate::simd::Isa;

/// Colours of [`LANES`] fragments, channel by channel: `rgb[c][i]` is channel `c` (linear R,
/// G, B) of lane `i` — the layout a vectorised shader computes in.
pub type ColorLanes = [[f32; LANES]; 3];

/// One run of [`LANES`] fragments for [`Shader::fragments_pair`]: the arguments of one
/// [`Shader::fragments`] call.
pub struct Run<'a, V, F> {
    /// Interpolated varyings.
    pub varyings: Lanes<'a, V>,
    /// Per-face values.
    pub faces: &'a [F; LANES],
    /// Lanes to shade.
    pub mask: u8,
    /// Their colours.
    pub out: &'a mut ColorLanes,
}

/// A programmable vertex + fragment stage, in the spirit of euc's `Pipeline`.
///
/// A shader implements [`Shader::vertex`], [`Shader::face`] and [`Shader::fragment`]; the
/// other methods have defaults built on them, which a vectorised shader overrides. The
/// rasterizer computes each vertex once, [`LANES`] at a time ([`Shader::vertices`] — or
/// [`Shader::positions`], with [`Shader::varyings`] later for the groups kept triangles use,
/// see [`Shader::VARYINGS_ON_DEMAND`]), calls [`Shader::face`] once per triangle that survives
/// trivial rejection (its value is constant over the face — the flat "provoking" value), and,
/// once the tile's depth is resolved, [`Shader::fragments`] for each run of [`LANES`]
/// neighbouring pixels that kept a fragment, with the varyings interpolated
/// perspective-correctly. Its default calls [`Shader::fragment`] lane by lane.
pub trait Shader: Sync {
    /// Values interpolated across triangles.
    type Varyings: Varyings;
    /// A value computed once per face and handed unchanged to each of its fragments.
    type Face: Copy + Send + Sync + 'static;
    /// `true` (the default): fragments wait until the tile's visibility is resolved, so each
    /// pixel is shaded once, for its nearest fragment — right when shading costs more than
    /// keeping the varyings. `false`: each fragment that passes the depth test is shaded at
    /// once — right when shading is cheaper than storing its inputs (a flat face value).
    /// The image is the same either way as long as `fragments` computes each
    /// lane from that lane's inputs alone.
    const DEFERRED: bool = true;
    /// `false` (the default). `true` for a deferred shader whose shading costs no more than
    /// keeping its inputs (the colour is the interpolated varyings): the fragments of large
    /// triangles, which seldom overlap in a tile, are then shaded as they pass the depth
    /// test, and only small triangles' wait for the resolve. Same image, as for
    /// [`Shader::DEFERRED`].
    const CHEAP: bool = false;
    /// `false` (the default): the vertex stage computes every vertex's varyings
    /// ([`Shader::vertices`]). `true`: on a mesh whose triangles use nearby vertices, it
    /// computes only positions ([`Shader::positions`]), and a group of vertices gets its
    /// varyings ([`Shader::varyings`]) when a kept triangle first needs them — right when
    /// they cost much more than that check (per-vertex lighting), since most vertices of a
    /// dense mesh belong only to back faces or to triangles that cover no sample. Cluster
    /// culling ([`DrawCall::with_clusters`](crate::pipeline::DrawCall::with_clusters)) already spares the vertex stage
    /// the groups of back-facing clusters: `PerVertexShader` measured faster without. The image
    /// is the same either way.
    const VARYINGS_ON_DEMAND: bool = false;

    /// Clip-space position and varyings of vertex `index`.
    fn vertex(&self, index: u32) -> (Vec4, Self::Varyings);

    /// [`Shader::vertex`] for [`LANES`] vertices at once (indices may repeat at the end of
    /// the mesh); the vertex stage calls this. Writes lane `i`'s varyings to `var[i]` and
    /// returns the clip-space positions component by component (x, y, z, w lanes), in the
    /// vectors of `isa` — the instruction set the vertex stage runs on, as for
    /// [`Shader::fragments`] — so a vectorised shader hands them on without transposing. Its
    /// default calls `vertex` lane by lane.
    #[inline(always)]
    fn vertices<A: Isa>(
        &self,
        isa: A,
        indices: [u32; LANES],
        var: &mut [Self::Varyings; LANES],
    ) -> [A::F; 4] {
        let mut c = [[0.0; LANES]; 4];
        for (k, &i) in indices.iter().enumerate() {
            let (pos, v) = self.vertex(i);
            var[k] = v;
            for (j, comp) in c.iter_mut().enumerate() {
                comp[k] = pos[j];
            }
        }
        [
            isa.load(c[0]),
            isa.load(c[1]),
            isa.load(c[2]),
            isa.load(c[3]),
        ]
    }
    /// The clip-space positions of [`Shader::vertices`] alone, for a shader with
    /// [`Shader::VARYINGS_ON_DEMAND`]. Its default calls `vertices` and drops the varyings.
    #[inline(always)]
    fn positions<A: Isa>(&self, isa: A, indices: [u32; LANES]) -> [A::F; 4] {
        let mut var = [Self::Varyings::from_components(|_| 0.0); LANES];
        self.vertices(isa, indices, &mut var)
    }

    /// The varyings of [`Shader::vertices`] alone, for a shader with
    /// [`Shader::VARYINGS_ON_DEMAND`]. Its default takes `vertex`'s lane by lane.
    #[inline(always)]
    fn varyings<A: Isa>(&self, _isa: A, indices: [u32; LANES], var: &mut [Self::Varyings; LANES]) {
        for (v, &i) in var.iter_mut().zip(&indices) {
            *v = self.vertex(i).1;
        }
    }

    /// [`Shader::vertices`] for two groups (the vertex stage runs them in pairs). Its default
    /// makes the two calls; a shader with long dependency chains overrides it to interleave
    /// the groups' work. Must give the same values as the two calls.
    #[inline(always)]
    fn vertices_pair<A: Isa>(
        &self,
        isa: A,
        [a, b]: [[u32; LANES]; 2],
        [va, vb]: [&mut [Self::Varyings; LANES]; 2],
    ) -> [[A::F; 4]; 2] {
        [self.vertices(isa, a, va), self.vertices(isa, b, vb)]
    }
    /// The per-face value of the triangle with these vertex indices.
    fn face(&self, indices: [u32; 3]) -> Self::Face;

    /// Whether [`Shader::keep`] may cut fragments out (an alpha test); asked once per
    /// triangle. `false` (the default): every covered fragment goes to the depth test.
    #[inline(always)]
    fn cuts(&self) -> bool {
        false
    }
    /// The lanes of `mask` that survive a cut-out test (GLSL `discard` before the depth test
    /// and write: a cut fragment leaves depth and colour as they were, so what lies behind
    /// shows through). Called only when [`Shader::cuts`] is true, with each lane's varyings
    /// and the triangle's face value, before the depth test; its default keeps every lane.
    #[inline(always)]
    fn keep<A: Isa>(
        &self,
        _isa: A,
        _varyings: Lanes<'_, Self::Varyings>,
        _face: &Self::Face,
        mask: u8,
    ) -> u8 {
        mask
    }
    /// Linear RGB colour of a fragment.
    fn fragment(&self, varyings: &Self::Varyings, face: &Self::Face) -> Vec3;

    /// Colours of [`LANES`] neighbouring fragments into `out` (channel by channel): lane `i`
    /// must be written when bit `i` of `mask` is set; the other lanes hold stale (but valid)
    /// inputs and may be written or not (the rasterizer keeps only the masked lanes).
    /// `isa` is the instruction set the rasterizer runs on ([`crate::simd::dispatch`]): a
    /// vectorised shader computes with its vectors, compiled into the same clone.
    #[inline(always)]
    fn fragments<A: Isa>(
        &self,
        _isa: A,
        varyings: Lanes<'_, Self::Varyings>,
        faces: &[Self::Face; LANES],
        mask: u8,
        out: &mut ColorLanes,
    ) {
        for i in 0..LANES {
            if mask >> i & 1 != 0 {
                let c = self.fragment(&varyings.get(i), &faces[i]);
                [out[0][i], out[1][i], out[2][i]] = c.to_array();
            }
        }
    }

    /// [`Shader::fragments`] for two runs (the resolve pass shades a tile's runs in pairs).
    /// Its default makes the two calls; a shader with long dependency chains overrides it
    /// to interleave the runs' work. Must give the same colours as the two calls.
    #[inline(always)]
    fn fragments_pair<A: Isa>(&self, isa: A, runs: [Run<'_, Self::Varyings, Self::Face>; 2]) {
        for r in runs {
            self.fragments(isa, r.varyings, r.faces, r.mask, r.out);
        }
    }
}
