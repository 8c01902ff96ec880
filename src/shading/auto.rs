//! `auto`: per triangle, per-vertex or per-fragment evaluation — whichever the triangle
//! needs to stay within an error budget — so a scene pays for per-fragment shading only
//! where the illumination varies faster than linear interpolation can follow.
//!
//! The estimator (in [`AutoShader::face`], cheapest test first):
//! 1. **Highlight inside**: for each light, the half vector H at the centroid is compared
//!    with the triangle's normal cone (mean normal, spread σ = largest angle to a vertex
//!    normal). If the angle between H and the mean normal is below σ + θb, where θb is the
//!    angle at which the specular lobe falls below the budget (Phong: ½·acos((b/ks)^(1/n)),
//!    Blinn: acos((b/ks)^(1/n)), Cook–Torrance: 3m; widened by an area light's angular
//!    radius), the peak may lie inside: per fragment. For an area light this applies only
//!    when its widened lobe is *narrow*, below 2·(σ + the triangle's angular size from the eye
//!    and from the light); a broader reflection cannot hide between the sample points of
//!    test 5, which then decides.
//! 2. **Spot light footprint**: if a Warn light's axis meets the triangle's plane within its
//!    circumscribing circle (where its peak and any cone or flap edge are), or the cone/flap
//!    test differs between the vertices: per fragment.
//! 3. **Near light**: a point or spot light closer than twice the triangle's radius: per fragment.
//! 4. **Small on screen**: a triangle covering under [`SMALL_PX`] pixels² that passed 1–3
//!    is shaded per vertex — its vertices are nearly its pixel centres, and test 5 would cost
//!    more shading than it could save.
//! 5. **Interpolation error**: the model is evaluated at the centroid and the three edge
//!    midpoints and compared with the Gouraud interpolation there; above the budget: per fragment.
//!
//! Otherwise the vertex colours are interpolated. Tests 1–3 catch features that fall between
//! the sample points of test 5 (a highlight or a cone wholly inside a large triangle).

use glam::{Mat4, Vec3};

use super::batch::{BatchPlan, BatchRun};
use super::frequency::SurfaceInputs;
use crate::brdf::Reflection;
use crate::light::Light;
use crate::pipeline::shader::{ColorLanes, Lanes, Shader, LANES};
use crate::simd::Isa;

/// Screen area (pixels²) below which a triangle is always shaded per vertex.
pub const SMALL_PX: f32 = 2.0;

/// The default error budget: 2/255 per channel on clamped linear values.
pub const DEFAULT_BUDGET: f32 = 2.0 / 255.0;

/// Object-level choice made before any per-triangle work: `true` when the object's
/// triangles average under `SMALL_PX` pixels² on screen (its screen-space bounding box
/// against half its triangles, the front-facing share). Such a mesh has more vertices than
/// pixels, so lighting every vertex would cost more than lighting every fragment: the whole
/// object is shaded per fragment.
pub fn prefers_fragments(
    positions: &[Vec3],
    triangles: usize,
    view_proj: Mat4,
    width: u32,
    height: u32,
) -> bool {
    let (mut lo, mut hi) = (
        glam::Vec2::splat(f32::INFINITY),
        glam::Vec2::splat(f32::NEG_INFINITY),
    );
    for p in positions {
        let c = view_proj * p.extend(1.0);
        if c.w <= 0.0 {
            return false; // crosses the eye plane: no reliable estimate, decide per triangle
        }
        let q = glam::Vec2::new(c.x, c.y) / c.w;
        lo = lo.min(q);
        hi = hi.max(q);
    }
    let lo = lo.clamp(glam::Vec2::splat(-1.0), glam::Vec2::ONE);
    let hi = hi.clamp(glam::Vec2::splat(-1.0), glam::Vec2::ONE);
    let area =
        ((hi - lo).max(glam::Vec2::ZERO) * 0.5 * glam::Vec2::new(width as f32, height as f32))
            .element_product();
    triangles > 0 && area / (triangles as f32 * 0.5) < SMALL_PX
}

/// Chooses per-vertex or per-fragment evaluation per triangle.
pub struct AutoShader<'a> {
    s: SurfaceInputs<'a>,
    colors: Vec<Vec3>,
    budget: f32,
    half_size: [f32; 2],
    /// Centre and radius of each light's outline (area lights; zero for the others),
    /// computed once rather than per triangle.
    extents: Vec<(Vec3, f32)>,
    /// Angle below which a specular lobe is above the budget, or `None` (no specular term).
    lobe: Option<f32>,
    /// The batch path for the per-fragment triangles, when the material and lights allow it.
    plan: Option<BatchPlan>,
}

impl<'a> AutoShader<'a> {
    /// Lights every vertex once (the per-vertex colours) and prepares the estimator.
    pub fn new(s: SurfaceInputs<'a>, budget: f32, width: u32, height: u32) -> Self {
        let plan = BatchPlan::new(s.material, s.lighting, s.camera);
        let colors = vertex_colours(&s, plan.as_ref());
        let m = s.material;
        let ks = m.ks.max_element();
        let lobe = if ks <= budget {
            None
        } else {
            let r = (budget / ks).clamp(1e-12, 1.0);
            match m.model {
                Reflection::Phong { n, .. } if n > 0.0 => Some(0.5 * r.powf(1.0 / n).acos()),
                Reflection::BlinnPhong { n, .. } if n > 0.0 => Some(r.powf(1.0 / n).acos()),
                Reflection::CookTorrance(ct) => {
                    Some((3.0 * ct.roughness).min(std::f32::consts::FRAC_PI_2))
                }
                Reflection::Unlit | Reflection::Lambert => None,
                _ => Some(std::f32::consts::FRAC_PI_2),
            }
        };
        let extents = s
            .lighting
            .lights
            .iter()
            .map(|l| match l {
                Light::Area(a) => extent(&a.shape),
                _ => (Vec3::ZERO, 0.0),
            })
            .collect();
        AutoShader {
            s,
            colors,
            extents,
            budget: budget.max(0.0),
            half_size: [width as f32 * 0.5, height as f32 * 0.5],
            lobe,
            plan,
        }
    }

    fn screen_area(&self, p: [Vec3; 3], vp: Mat4) -> f32 {
        let q = p.map(|p| {
            let c = vp * p.extend(1.0);
            if c.w <= 0.0 {
                return None;
            }
            Some(glam::Vec2::new(
                c.x / c.w * self.half_size[0],
                c.y / c.w * self.half_size[1],
            ))
        });
        match q {
            [Some(a), Some(b), Some(c)] => 0.5 * (b - a).perp_dot(c - a).abs(),
            _ => f32::INFINITY,
        }
    }

    /// The estimator; `true` = per fragment.
    fn needs_fragments(&self, t: [u32; 3]) -> bool {
        let s = &self.s;
        let p = t.map(|i| s.positions[i as usize]);
        let n = t.map(|i| s.normals[i as usize]);
        if matches!(s.material.model, Reflection::Unlit) {
            return false;
        }
        let small = self.screen_area(p, s.view_proj) < SMALL_PX;
        let centroid = (p[0] + p[1] + p[2]) / 3.0;
        let radius = p.iter().map(|q| q.distance(centroid)).fold(0.0, f32::max);
        let mean = (n[0] + n[1] + n[2]).normalize_or_zero();
        let spread = n
            .iter()
            .map(|q| q.dot(mean).clamp(-1.0, 1.0).acos())
            .fold(0.0, f32::max);
        let v = s.camera.view_dir(centroid);
        let face_n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        let eye_dist = match s.camera.projection {
            crate::scene::Projection::Perspective { .. } => s.camera.eye.distance(centroid),
            crate::scene::Projection::Orthographic { .. } => f32::INFINITY,
        };
        for (light, &(area_centre, area_radius)) in s.lighting.lights.iter().zip(&self.extents) {
            let (to_light, pos) = match light {
                Light::Directional(d) => (-d.direction.normalize_or_zero(), None),
                Light::Point(pl) => (pl.position - centroid, Some(pl.position)),
                Light::Spot(sp) => (sp.position - centroid, Some(sp.position)),
                Light::Area(_) => (area_centre - centroid, None),
            };
            let l = to_light.normalize_or_zero();
            if let Some(lobe) = self.lobe {
                let h = (l + v).normalize_or_zero();
                // An area light's reflection broader than the swing of H over the triangle
                // (normal spread + angular size from the eye and from the light) cannot hide
                // between the sample points of test 5, which then decides. Point-like lights
                // keep the test: measured, relaxing it for them let Cook–Torrance's grazing
                // peak slip through.
                let (width, narrow) = if let Light::Area(_) = light {
                    let d = to_light.length().max(1e-6);
                    let width = lobe + (area_radius / d).atan();
                    let swing = spread + radius / eye_dist.max(1e-6) + radius / d;
                    (width, width < 2.0 * swing)
                } else {
                    (lobe, true)
                };
                if narrow && h.dot(mean).clamp(-1.0, 1.0).acos() < spread + width {
                    return true;
                }
            }
            if let Some(lp) = pos {
                if lp.distance(centroid) < 2.0 * radius {
                    return true;
                }
            }
            if let Light::Spot(sp) = light {
                let axis = sp.axis.normalize_or_zero();
                let denom = axis.dot(face_n);
                if denom.abs() > 1e-6 {
                    let t_hit = (centroid - sp.position).dot(face_n) / denom;
                    if t_hit > 0.0 && (sp.position + axis * t_hit).distance(centroid) < radius {
                        return true;
                    }
                }
                if sp.cone.is_some() || sp.flaps.is_some() {
                    let lit = p.map(|q| sp.incident(q).is_some());
                    if lit[0] != lit[1] || lit[1] != lit[2] {
                        return true;
                    }
                }
            }
        }
        // A triangle of a pixel or two: the sample test would cost more shading than it
        // could save, and its vertices are nearly its pixel centres.
        if small {
            return false;
        }
        let c = t.map(|i| self.colors[i as usize]);
        let clamp = |x: Vec3| x.clamp(Vec3::ZERO, Vec3::ONE);
        for w in [
            [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0],
            [0.5, 0.5, 0.0],
            [0.0, 0.5, 0.5],
            [0.5, 0.0, 0.5],
        ] {
            let q = p[0] * w[0] + p[1] * w[1] + p[2] * w[2];
            let nn = n[0] * w[0] + n[1] * w[1] + n[2] * w[2];
            let exact = s.illuminate(q, nn);
            let lerp = c[0] * w[0] + c[1] * w[1] + c[2] * w[2];
            if (clamp(exact) - clamp(lerp)).abs().max_element() > self.budget {
                return true;
            }
        }
        false
    }
}

/// Centre and radius of an area light's outline.
fn extent(shape: &crate::light::AreaShape) -> (Vec3, f32) {
    let mut pts = Vec::new();
    shape.for_each_vertex(|v| pts.push(v));
    let c = pts.iter().copied().sum::<Vec3>() / pts.len().max(1) as f32;
    (c, pts.iter().map(|q| q.distance(c)).fold(0.0, f32::max))
}

/// The Gouraud colour of every vertex, [`LANES`] at a time.
fn vertex_colours(s: &SurfaceInputs<'_>, plan: Option<&BatchPlan>) -> Vec<Vec3> {
    let n = s.positions.len();
    let groups = crate::par::map(n.div_ceil(LANES), |g| {
        crate::simd::dispatch(VertexColours {
            s,
            plan,
            idx: std::array::from_fn(|k| (g * LANES + k).min(n - 1) as u32),
        })
    });
    groups.into_iter().flatten().take(n).collect()
}

/// One group of [`vertex_colours`], compiled per instruction set.
struct VertexColours<'a, 'b> {
    s: &'a SurfaceInputs<'b>,
    plan: Option<&'a BatchPlan>,
    idx: [u32; LANES],
}

impl crate::simd::Kernel for VertexColours<'_, '_> {
    type Output = [Vec3; LANES];
    #[inline(always)]
    fn run<A: crate::simd::Isa>(self, isa: A) -> [Vec3; LANES] {
        let mut colours = [Vec3::ZERO; LANES];
        let pn = [self.s.load_lanes(self.idx)];
        self.s
            .illuminate_vertices(isa, self.plan, &pn, [&mut colours]);
        colours
    }
}

impl Shader for AutoShader<'_> {
    type Varyings = (Vec3, (Vec3, Vec3));
    type Face = bool;

    #[inline(always)]
    fn vertex(&self, i: u32) -> (glam::Vec4, Self::Varyings) {
        let k = i as usize;
        (
            self.s.view_proj * self.s.positions[k].extend(1.0),
            (self.colors[k], (self.s.positions[k], self.s.normals[k])),
        )
    }

    fn face(&self, t: [u32; 3]) -> bool {
        self.needs_fragments(t)
    }

    #[inline(always)]
    fn fragment(&self, (c, (p, n)): &Self::Varyings, per_fragment: &bool) -> Vec3 {
        if *per_fragment {
            // `shade` renormalises the interpolated normal.
            self.s.illuminate(*p, *n)
        } else {
            *c
        }
    }

    #[inline(always)]
    fn fragments<A: Isa>(
        &self,
        isa: A,
        v: Lanes<'_, Self::Varyings>,
        faces: &[bool; LANES],
        mask: u8,
        out: &mut ColorLanes,
    ) {
        let per = (0..LANES).fold(0u8, |m, i| m | (faces[i] as u8) << i) & mask;
        // Every lane gets its vertex colour; the per-fragment lanes are then overwritten.
        *out = [*v.component(0), *v.component(1), *v.component(2)];
        if per == 0 {
            return;
        }
        let run = BatchRun {
            p: [v.component(3), v.component(4), v.component(5)],
            n: [v.component(6), v.component(7), v.component(8)],
            mask: per,
            out,
        };
        self.s.illuminate_runs(isa, self.plan.as_ref(), [run]);
    }
}
