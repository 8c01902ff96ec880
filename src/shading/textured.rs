//! The three frequencies with texture maps ([`Textures`]): the maps are sampled per fragment,
//! trilinearly at the level the pixel's exact footprint asks for ([`Footprint`]), at every
//! frequency; what the frequency decides is where the illumination is evaluated.
//!
//! - per fragment: the sampled factors scale `ka`, `kd`, `ks` of the material at the pixel,
//!   then eq. 16.14 is evaluated there ([`shade`]);
//! - per vertex (Gouraud): the equation's three terms are evaluated at the vertices
//!   ([`shade_terms`]), interpolated, and each is scaled by its map at the pixel — OpenGL's
//!   modulate with a separate specular colour, exact wherever the factors are constant;
//! - per face: the same with the terms evaluated once, at the centroid.
//!
//! A cut-out map (`map_d`) discards fragments below its cutoff before the depth test, at
//! every frequency, so what lies behind shows through.
//!
//! A metallic-roughness map (glTF) scales the model's metallic and roughness per fragment
//! only, as a normal map does.
//!
//! A normal map perturbs the normal per fragment only: the per-vertex and per-face
//! frequencies evaluate the equation where there is no pixel, so they ignore it.

use glam::{Vec2, Vec3, Vec4};

use super::SurfaceInputs;
use crate::brdf::{Material, Reflection};
use crate::illumination::{shade, shade_terms, Terms};
use crate::pipeline::shader::{Lanes, Shader, LANES};
use crate::simd::Isa;
use crate::texture::{Footprint, Textures};

/// A surface with texture coordinates and maps, drawn at `width × height` pixels.
#[derive(Clone, Copy)]
pub struct TexturedInputs<'a> {
    /// Positions, normals, material, lights, camera.
    pub surface: SurfaceInputs<'a>,
    /// One texture coordinate per position.
    pub uvs: &'a [Vec2],
    /// One tangent `(T, handedness)` per position for the normal map, or empty.
    pub tangents: &'a [Vec4],
    /// The maps.
    pub textures: &'a Textures,
    /// Image width in pixels (for the footprint).
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl TexturedInputs<'_> {
    #[inline]
    fn clip(&self, i: u32) -> Vec4 {
        self.surface.view_proj * self.surface.positions[i as usize].extend(1.0)
    }

    fn footprint(&self, t: [u32; 3]) -> Footprint {
        Footprint::new(
            t.map(|i| self.clip(i)),
            t.map(|i| self.uvs[i as usize]),
            self.width,
            self.height,
        )
    }

    /// Clip-space `w` of world point `p` alone: row 3 of `view_proj * p`, in glam's order
    /// (the same bits as the full product).
    #[inline]
    fn w_of(&self, p: Vec3) -> f32 {
        let m = &self.surface.view_proj;
        ((m.x_axis.w * p.x + m.y_axis.w * p.y) + m.z_axis.w * p.z) + m.w_axis.w
    }

    fn cuts(&self) -> bool {
        self.textures.alpha.is_some()
    }

    /// The lanes of `mask` whose `(uv, w)` pass the alpha test.
    #[inline]
    fn keep(&self, fp: &Footprint, mask: u8, uv_w: impl Fn(usize) -> UvW) -> u8 {
        let mut kept = 0;
        for i in 0..LANES {
            if mask >> i & 1 != 0 {
                let (uv, w) = uv_w(i);
                kept |= (self.textures.opaque(uv, &fp.derivatives(w, uv)) as u8) << i;
            }
        }
        kept
    }

    #[inline]
    fn terms(&self, p: Vec3, n: Vec3) -> Terms {
        let s = &self.surface;
        shade_terms(s.material, s.lighting, p, n, s.camera.view_dir(p))
    }
}

/// Texture coordinate and clip-space `w`, interpolated perspective-correctly.
type UvW = (Vec2, f32);

/// Per-fragment illumination with texture maps.
pub struct TexturedFragmentShader<'a>(pub TexturedInputs<'a>);
/// Per-vertex illumination with texture maps sampled per fragment.
pub struct TexturedVertexShader<'a>(pub TexturedInputs<'a>);
/// Per-face illumination with texture maps sampled per fragment.
pub struct TexturedFaceShader<'a>(pub TexturedInputs<'a>);

impl Shader for TexturedFragmentShader<'_> {
    /// Position, normal, (uv, tangent).
    type Varyings = (Vec3, Vec3, (Vec2, Vec4));
    type Face = Footprint;

    #[inline]
    fn vertex(&self, i: u32) -> (Vec4, Self::Varyings) {
        let s = &self.0.surface;
        let k = i as usize;
        let t = self.0.tangents.get(k).copied().unwrap_or(Vec4::ZERO);
        (
            self.0.clip(i),
            (s.positions[k], s.normals[k], (self.0.uvs[k], t)),
        )
    }

    fn face(&self, t: [u32; 3]) -> Footprint {
        self.0.footprint(t)
    }

    fn cuts(&self) -> bool {
        self.0.cuts()
    }

    fn keep<A: Isa>(&self, _: A, v: Lanes<'_, Self::Varyings>, fp: &Footprint, mask: u8) -> u8 {
        self.0.keep(fp, mask, |i| {
            let (p, _, (uv, _)) = v.get(i);
            (uv, self.0.w_of(p))
        })
    }

    #[inline]
    fn fragment(&self, (p, n, (uv, t)): &Self::Varyings, fp: &Footprint) -> Vec3 {
        let s = &self.0.surface;
        let w = self.0.w_of(*p);
        // The uv derivatives once per pixel, shared by all the maps.
        let d = fp.derivatives(w, *uv);
        let maps = self.0.textures;
        let [fa, fd, fs] = maps.factors(*uv, &d);
        let n = maps.perturbed_normal(*n, *t, *uv, &d);
        let m = s.material;
        let mut model = m.model;
        if let (Some(map), Reflection::MetallicRoughness(mr)) =
            (&maps.metallic_roughness, &mut model)
        {
            let t = map.sample(*uv, &d);
            mr.metallic *= t.z;
            mr.roughness *= t.y;
        }
        let material = Material {
            ka: m.ka * fa,
            kd: m.kd * fd,
            ks: m.ks * fs,
            model,
            two_sided: m.two_sided,
        };
        shade(&material, s.lighting, *p, n, s.camera.view_dir(*p))
    }
}

impl Shader for TexturedVertexShader<'_> {
    /// (ambient, diffuse), (specular, (uv, w)).
    type Varyings = ((Vec3, Vec3), (Vec3, UvW));
    type Face = Footprint;

    #[inline]
    fn vertex(&self, i: u32) -> (Vec4, Self::Varyings) {
        let s = &self.0.surface;
        let k = i as usize;
        let c = self.0.clip(i);
        let t = self.0.terms(s.positions[k], s.normals[k]);
        (
            c,
            ((t.ambient, t.diffuse), (t.specular, (self.0.uvs[k], c.w))),
        )
    }

    fn face(&self, t: [u32; 3]) -> Footprint {
        self.0.footprint(t)
    }

    fn cuts(&self) -> bool {
        self.0.cuts()
    }

    fn keep<A: Isa>(&self, _: A, v: Lanes<'_, Self::Varyings>, fp: &Footprint, mask: u8) -> u8 {
        self.0.keep(fp, mask, |i| v.get(i).1 .1)
    }

    #[inline]
    fn fragment(&self, ((a, d), (s, (uv, w))): &Self::Varyings, fp: &Footprint) -> Vec3 {
        let terms = Terms {
            ambient: *a,
            diffuse: *d,
            specular: *s,
        };
        terms.modulated(self.0.textures.factors(*uv, &fp.derivatives(*w, *uv)))
    }
}

impl Shader for TexturedFaceShader<'_> {
    type Varyings = UvW;
    type Face = (Terms, Footprint);

    #[inline]
    fn vertex(&self, i: u32) -> (Vec4, UvW) {
        let c = self.0.clip(i);
        (c, (self.0.uvs[i as usize], c.w))
    }

    fn face(&self, t: [u32; 3]) -> (Terms, Footprint) {
        let s = &self.0.surface;
        let [a, b, c] = t.map(|i| s.positions[i as usize]);
        let mut n = (b - a).cross(c - a);
        // As `PerFaceShader`: a sliver too thin for a cross product takes the mean normal.
        let usable = n.length_squared() > 0.0; // false for zero and NaN
        if !usable {
            n = t.iter().map(|&i| s.normals[i as usize]).sum::<Vec3>();
        }
        let terms = self.0.terms((a + b + c) / 3.0, n.normalize_or_zero());
        (terms, self.0.footprint(t))
    }

    fn cuts(&self) -> bool {
        self.0.cuts()
    }

    fn keep<A: Isa>(&self, _: A, v: Lanes<'_, UvW>, (_, fp): &Self::Face, mask: u8) -> u8 {
        self.0.keep(fp, mask, |i| v.get(i))
    }

    #[inline]
    fn fragment(&self, (uv, w): &UvW, (terms, fp): &(Terms, Footprint)) -> Vec3 {
        terms.modulated(self.0.textures.factors(*uv, &fp.derivatives(*w, *uv)))
    }
}
