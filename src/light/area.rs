//! Area lights without shadows: rectangles, disks and convex planar polygons of
//! uniform `radiance`.
//!
//! # Diffuse: exact (Lambert's polygon formula)
//! The irradiance at a point with unit normal `N` from a uniform polygonal emitter of
//! radiance `Le` is `E = Le·Φ` with the projected solid angle
//!
//! ```text
//! Φ = ½ Σ_i θ_i (N·Γ_i)
//! ```
//!
//! where, for consecutive vertices `r_i`, `r_{i+1}` relative to the point, `θ_i` is
//! the angle between them and `Γ_i` the unit normal of the plane through them
//! (`r_i × r_{i+1}` normalised) — Lambert 1760, the "vector irradiance" form
//! (Arvo 1995). The polygon is first clipped against the tangent plane `N·r ≥ 0`
//! (Sutherland–Hodgman, done on the fly without allocation), so lights crossing the
//! horizon contribute only their upper part. The diffuse term in [`crate::illumination::shade`]
//! is `kd·radiance·Φ`, with no `1/π`: this is Phong's convention, under which a tiny
//! light of area `A` facing the point at distance `d` acts like a point light of
//! intensity `radiance·A/d²` (since `Φ → A·(N·L)/d²`).
//!
//! Disks use a regular [`DISK_POLYGON_SIDES`]-gon whose circumradius is enlarged so its
//! area equals the disk's (`R' = r·sqrt(2π/(K·sin(2π/K)))`). On the axis the exact
//! value is `Φ = π r²/(r² + h²)`; the 64-gon's relative error there is below 1.3·10⁻⁷
//! at every height (computed in f64; the f32 evaluation adds ~10⁻⁶ of rounding, see the
//! `disk_polygon_error` test). Off the axis it stays below 10⁻⁶ except for points close
//! to the rim at heights ≪ r, where it reaches about 5·10⁻⁵ (h = 0.1r, 0.01r from the rim).
//!
//! # Specular: deterministic stratified sampling
//! The emitter is split into `samples` equal-area strata of the unit square (rows of
//! cells; see [`stratified`]) mapped area-uniformly onto the shape, each with a fixed
//! jitter from a small integer hash, so the same point always gets the same result.
//! Each sample of weight `w` (fraction of the area, `Σw = 1`) acts as a point light of
//! intensity `radiance·cosθ_light·A·w/d²`.
//!
//! Emitters are one-sided by default and emit along their normal: `edge_u × edge_v`
//! for a rectangle, `normal` for a disk, the right-hand-rule (counter-clockwise)
//! normal of the vertex order for a polygon.

use glam::Vec3;
use serde::Deserialize;

use crate::check::{check_colour, check_direction, check_point, check_positive};
use crate::light::{toward, Incident, MIN_DISTANCE};

/// Number of sides of the polygon that stands in for a disk in the diffuse formula.
pub const DISK_POLYGON_SIDES: usize = 64;

/// A uniform planar emitter.
#[derive(Clone, Debug, PartialEq)]
pub struct AreaLight {
    /// The emitting shape.
    pub shape: AreaShape,
    /// Emitted radiance (RGB); diffuse = `kd·radiance·Φ`.
    pub radiance: Vec3,
    /// Number of stratified samples for the specular term (>= 1).
    pub samples: u32,
    /// Emit from both faces (default: only along the normal).
    pub two_sided: bool,
}

/// Shape of an [`AreaLight`]. TOML: `{ rect = { corner, edge-u, edge-v } }`,
/// `{ disk = { center, normal, radius } }` or `{ polygon = { vertices = [[..], ..] } }`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(
    rename_all = "kebab-case",
    rename_all_fields = "kebab-case",
    deny_unknown_fields
)]
pub enum AreaShape {
    /// Parallelogram `corner + s·edge_u + t·edge_v`, `s, t ∈ [0, 1]`; normal `edge_u × edge_v`.
    Rect {
        /// One corner.
        corner: Vec3,
        /// First edge from the corner.
        edge_u: Vec3,
        /// Second edge from the corner.
        edge_v: Vec3,
    },
    /// Disk of `radius` about `center`, emitting along `normal`.
    Disk {
        /// Centre.
        center: Vec3,
        /// Emission normal (need not be unit).
        normal: Vec3,
        /// Radius (> 0).
        radius: f32,
    },
    /// Convex planar polygon; emits along the counter-clockwise normal of the vertex order.
    Polygon {
        /// Vertices in order (at least 3).
        vertices: Vec<Vec3>,
    },
}

/// One stratified point on an emitter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmitterSample {
    /// Point on the emitter.
    pub point: Vec3,
    /// Fraction of the emitter's area this sample stands for (weights sum to 1).
    pub weight: f32,
}

/// Calls `f(u, v, weight)` for `count` (at least 1) stratified points of the unit
/// square: `floor(√count)` rows, the samples spread as evenly as possible over the
/// rows, each cell jittered by a fixed hash of the sample index. The weight is the
/// cell's area, so the weights sum to 1. Deterministic.
pub fn stratified(count: u32, mut f: impl FnMut(f32, f32, f32)) {
    let count = count.max(1);
    let rows = ((count as f64).sqrt().floor() as u32).max(1);
    let base = count / rows;
    let extra = count % rows;
    let mut index = 0u32;
    for r in 0..rows {
        let cols = base + u32::from(r < extra);
        let w = 1.0 / (rows as f32 * cols as f32);
        for c in 0..cols {
            let (jx, jy) = jitter(index);
            index += 1;
            let u = (c as f32 + jx) / cols as f32;
            let v = (r as f32 + jy) / rows as f32;
            f(u.min(1.0), v.min(1.0), w);
        }
    }
}

/// Chris Wellons' "lowbias32" integer hash.
fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// Fixed jitter in `[0, 1)²` for sample `i`.
fn jitter(i: u32) -> (f32, f32) {
    let a = hash(i.wrapping_mul(2).wrapping_add(0x9e37_79b9));
    let b = hash(i.wrapping_mul(2).wrapping_add(0x9e37_79ba));
    let unit = |h: u32| (h >> 8) as f32 / 16_777_216.0;
    (unit(a), unit(b))
}

/// Orthonormal `(t1, t2)` with `t1 × t2 = n` for unit `n`.
fn tangents(n: Vec3) -> (Vec3, Vec3) {
    let up = if n.y.abs() < 0.999 { Vec3::Y } else { Vec3::Z };
    let t1 = up.cross(n).normalize();
    (t1, n.cross(t1))
}

/// Shirley–Chiu concentric map of `[0, 1]²` onto the unit disk (area-preserving).
fn concentric(u: f32, v: f32) -> (f32, f32) {
    let a = 2.0 * u - 1.0;
    let b = 2.0 * v - 1.0;
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let q = std::f32::consts::FRAC_PI_4;
    let (r, phi) = if a.abs() > b.abs() {
        (a, q * (b / a))
    } else {
        (b, 2.0 * q - q * (a / b))
    };
    (r * phi.cos(), r * phi.sin())
}

/// Newell's polygon normal: `Σ v_i × v_{i+1}`, of length twice the area.
fn newell(vertices: &[Vec3]) -> Vec3 {
    let n = vertices.len();
    (0..n).fold(Vec3::ZERO, |acc, i| {
        acc + vertices[i].cross(vertices[(i + 1) % n])
    })
}

impl AreaShape {
    /// Area of the shape.
    pub fn area(&self) -> f32 {
        match self {
            AreaShape::Rect { edge_u, edge_v, .. } => edge_u.cross(*edge_v).length(),
            AreaShape::Disk { radius, .. } => std::f32::consts::PI * radius * radius,
            AreaShape::Polygon { vertices } => 0.5 * newell(vertices).length(),
        }
    }

    /// Unit emission normal, `None` for a degenerate shape.
    pub fn normal(&self) -> Option<Vec3> {
        match self {
            AreaShape::Rect { edge_u, edge_v, .. } => edge_u.cross(*edge_v).try_normalize(),
            AreaShape::Disk { normal, .. } => normal.try_normalize(),
            AreaShape::Polygon { vertices } => newell(vertices).try_normalize(),
        }
    }

    /// A point of the shape's plane.
    fn plane_point(&self) -> Vec3 {
        match self {
            AreaShape::Rect { corner, .. } => *corner,
            AreaShape::Disk { center, .. } => *center,
            AreaShape::Polygon { vertices } => vertices.first().copied().unwrap_or(Vec3::ZERO),
        }
    }

    /// Calls `f` with each vertex of the outline used by the Lambert formula (a disk
    /// becomes an area-preserving [`DISK_POLYGON_SIDES`]-gon).
    pub fn for_each_vertex(&self, mut f: impl FnMut(Vec3)) {
        match self {
            AreaShape::Rect {
                corner,
                edge_u,
                edge_v,
            } => {
                f(*corner);
                f(*corner + *edge_u);
                f(*corner + *edge_u + *edge_v);
                f(*corner + *edge_v);
            }
            AreaShape::Disk {
                center,
                normal,
                radius,
            } => {
                let Some(n) = normal.try_normalize() else {
                    return;
                };
                let (t1, t2) = tangents(n);
                let k = DISK_POLYGON_SIDES as f64;
                let step = std::f64::consts::TAU / k;
                let r = *radius as f64 * (std::f64::consts::TAU / (k * step.sin())).sqrt();
                for i in 0..DISK_POLYGON_SIDES {
                    let (s, c) = (step * i as f64).sin_cos();
                    f(*center + t1 * (r * c) as f32 + t2 * (r * s) as f32);
                }
            }
            AreaShape::Polygon { vertices } => vertices.iter().copied().for_each(f),
        }
    }

    /// Area-uniform map from `(u, v) ∈ [0, 1]²` onto the shape (rect: bilinear;
    /// disk: concentric map; polygon: `u` picks a fan triangle by cumulative area,
    /// then the square-root triangle map).
    pub fn point_at(&self, u: f32, v: f32) -> Vec3 {
        match self {
            AreaShape::Rect {
                corner,
                edge_u,
                edge_v,
            } => *corner + *edge_u * u + *edge_v * v,
            AreaShape::Disk {
                center,
                normal,
                radius,
            } => {
                let Some(n) = normal.try_normalize() else {
                    return *center;
                };
                let (t1, t2) = tangents(n);
                let (x, y) = concentric(u, v);
                *center + (t1 * x + t2 * y) * *radius
            }
            AreaShape::Polygon { vertices } => {
                if vertices.len() < 3 {
                    return vertices.first().copied().unwrap_or(Vec3::ZERO);
                }
                let v0 = vertices[0];
                let tri_area =
                    |i: usize| 0.5 * (vertices[i] - v0).cross(vertices[i + 1] - v0).length();
                let total: f32 = (1..vertices.len() - 1).map(tri_area).sum();
                let mut target = u * total;
                let last = vertices.len() - 2;
                for i in 1..=last {
                    let a = tri_area(i);
                    if target <= a || i == last {
                        let t = if a > 0.0 {
                            (target / a).clamp(0.0, 1.0)
                        } else {
                            0.0
                        };
                        let s = t.sqrt();
                        return v0 * (1.0 - s)
                            + vertices[i] * (s * (1.0 - v))
                            + vertices[i + 1] * (s * v);
                    }
                    target -= a;
                }
                v0
            }
        }
    }

    /// Rejects non-finite data and degenerate shapes (zero area, zero normal,
    /// radius <= 0, < 3 vertices, non-planar or non-convex polygons).
    pub fn validate(&self) -> Result<(), String> {
        match self {
            AreaShape::Rect {
                corner,
                edge_u,
                edge_v,
            } => {
                check_point("shape.rect.corner", *corner)?;
                check_direction("shape.rect.edge-u", *edge_u)?;
                check_direction("shape.rect.edge-v", *edge_v)?;
                let a = edge_u.cross(*edge_v).length();
                if a.is_nan() || a <= 1e-6 * edge_u.length() * edge_v.length() {
                    return Err(format!(
                        "shape.rect: edge-u and edge-v must not be parallel, got area {a}"
                    ));
                }
                Ok(())
            }
            AreaShape::Disk {
                center,
                normal,
                radius,
            } => {
                check_point("shape.disk.center", *center)?;
                check_direction("shape.disk.normal", *normal)?;
                check_positive("shape.disk.radius", *radius)
            }
            AreaShape::Polygon { vertices } => {
                let field = "shape.polygon.vertices";
                if vertices.len() < 3 {
                    return Err(format!(
                        "{field}: need at least 3 vertices, got {}",
                        vertices.len()
                    ));
                }
                for v in vertices {
                    check_point(field, *v)?;
                }
                let scale = vertices
                    .iter()
                    .map(|v| (*v - vertices[0]).length())
                    .fold(0.0f32, f32::max);
                let nn = newell(vertices);
                if nn.length().is_nan() || nn.length() <= 1e-6 * scale * scale {
                    return Err(format!("{field}: polygon has zero area"));
                }
                let n = nn.normalize();
                for (i, v) in vertices.iter().enumerate() {
                    if (*v - vertices[0]).dot(n).abs() > 1e-4 * scale {
                        return Err(format!("{field}: polygon is not planar (vertex {i})"));
                    }
                }
                let k = vertices.len();
                for i in 0..k {
                    let e0 = vertices[(i + 1) % k] - vertices[i];
                    let e1 = vertices[(i + 2) % k] - vertices[(i + 1) % k];
                    if e0.cross(e1).dot(n) < -1e-5 * e0.length() * e1.length() {
                        return Err(format!(
                            "{field}: polygon is not convex (at vertex {})",
                            (i + 1) % k
                        ));
                    }
                }
                Ok(())
            }
        }
    }
}

/// Running sum of `θ_i (N·Γ_i)` over the edges of a polygon fed vertex by vertex.
struct EdgeSum {
    n: Vec3,
    first: Option<Vec3>,
    last: Vec3,
    sum: f32,
}

impl EdgeSum {
    fn push(&mut self, v: Vec3) {
        if self.first.is_some() {
            self.sum += edge_term(self.last, v, self.n);
        } else {
            self.first = Some(v);
        }
        self.last = v;
    }

    fn finish(mut self) -> f32 {
        if let Some(f) = self.first {
            self.sum += edge_term(self.last, f, self.n);
        }
        0.5 * self.sum.abs()
    }
}

/// `θ (N·Γ)` for the edge from `a` to `b` (both relative to the shaded point).
fn edge_term(a: Vec3, b: Vec3, n: Vec3) -> f32 {
    let c = a.cross(b);
    let s = c.length();
    if !s.is_finite() || s <= 0.0 {
        return 0.0;
    }
    let theta = s.atan2(a.dot(b));
    theta * n.dot(c) / s
}

/// Sutherland–Hodgman step for edge `a → b` against the half-space `N·r ≥ 0`.
fn clip_edge(a: Vec3, b: Vec3, n: Vec3, out: &mut EdgeSum) {
    let da = n.dot(a);
    let db = n.dot(b);
    let cut = |out: &mut EdgeSum| {
        let t = da / (da - db);
        out.push(a + (b - a) * t);
    };
    match (da >= 0.0, db >= 0.0) {
        (true, true) => out.push(b),
        (true, false) => cut(out),
        (false, true) => {
            cut(out);
            out.push(b);
        }
        (false, false) => {}
    }
}

impl AreaLight {
    /// Area of the emitter.
    pub fn area(&self) -> f32 {
        self.shape.area()
    }

    /// Unit emission normal, `None` for a degenerate shape.
    pub fn normal(&self) -> Option<Vec3> {
        self.shape.normal()
    }

    /// Exact projected solid angle `Φ = ½ Σ θ_i (N·Γ_i)` of the emitter as seen from
    /// `p` with unit normal `n`, after clipping to the tangent plane (so `E = radiance·Φ`).
    /// Zero when `p` is behind a one-sided emitter or in the emitter's plane (edge-on).
    pub fn projected_solid_angle(&self, p: Vec3, n: Vec3) -> f32 {
        let Some(ne) = self.normal() else {
            return 0.0;
        };
        let side = ne.dot(p - self.shape.plane_point());
        let scale = self.area().sqrt();
        if side.is_nan() || side.abs() <= 1e-6 * scale {
            return 0.0; // edge-on, or p on the light, or NaN
        }
        if !self.two_sided && side < 0.0 {
            return 0.0;
        }
        let mut acc = EdgeSum {
            n,
            first: None,
            last: Vec3::ZERO,
            sum: 0.0,
        };
        let mut first: Option<Vec3> = None;
        let mut prev = Vec3::ZERO;
        self.shape.for_each_vertex(|v| {
            let r = v - p;
            if first.is_none() {
                first = Some(r);
            } else {
                clip_edge(prev, r, n, &mut acc);
            }
            prev = r;
        });
        if let Some(f) = first {
            clip_edge(prev, f, n, &mut acc);
        }
        let phi = acc.finish();
        if phi.is_finite() {
            phi
        } else {
            0.0
        }
    }

    /// Calls `f` for each of the `samples` deterministic stratified emitter points.
    pub fn for_each_sample(&self, mut f: impl FnMut(EmitterSample)) {
        stratified(self.samples, |u, v, w| {
            f(EmitterSample {
                point: self.shape.point_at(u, v),
                weight: w,
            })
        });
    }

    /// Calls `f` with each sample seen from `p` as a point light: `L` toward the
    /// sample, intensity `radiance·cosθ_light·A·w/d²` (skipped if the sample faces away,
    /// for one-sided emitters, or coincides with `p`).
    pub fn for_each_incident(&self, p: Vec3, mut f: impl FnMut(Incident)) {
        let Some(ne) = self.normal() else {
            return;
        };
        let area = self.area();
        self.for_each_sample(|s| {
            let Some((l, d)) = toward(s.point, p) else {
                return;
            };
            let mut cos_light = -ne.dot(l);
            if self.two_sided {
                cos_light = cos_light.abs();
            }
            if cos_light.is_nan() || cos_light <= 0.0 {
                return;
            }
            let d2 = d.max(MIN_DISTANCE).powi(2);
            f(Incident {
                l,
                intensity: self.radiance * (cos_light * area * s.weight / d2),
                distance: d,
            });
        });
    }

    /// Rejects negative/NaN radiance, `samples = 0` and degenerate shapes.
    pub fn validate(&self) -> Result<(), String> {
        check_colour("radiance", self.radiance)?;
        if self.samples == 0 {
            return Err("samples: must be >= 1, got 0".into());
        }
        self.shape.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brdf::{Material, Reflection};
    use crate::illumination::shade;
    use crate::light::{Light, Lighting, PointLight};
    use std::f32::consts::PI;

    fn square(a: f32, h: f32) -> AreaLight {
        // Side 2a centred above the origin at height h, facing down (−Y).
        AreaLight {
            shape: AreaShape::Rect {
                corner: Vec3::new(-a, h, -a),
                edge_u: Vec3::new(2.0 * a, 0.0, 0.0),
                edge_v: Vec3::new(0.0, 0.0, 2.0 * a),
            },
            radiance: Vec3::ONE,
            samples: 16,
            two_sided: false,
        }
    }

    /// Square of side 2a at height h on its axis. The point-to-parallel-rectangle form
    /// factor with the normal through a corner of an a×b rectangle is
    /// F = 1/(2π)·[X/√(1+X²)·atan(Y/√(1+X²)) + Y/√(1+Y²)·atan(X/√(1+Y²))], X = a/h, Y = b/h.
    /// Four a×a quarters and Φ = π·F give Φ = 4·t·atan(t) with t = a/√(a²+h²)
    /// (→ π as h → 0, → (2a)²/h² as h → ∞).
    fn square_phi(a: f64, h: f64) -> f64 {
        let t = a / (a * a + h * h).sqrt();
        4.0 * t * t.atan()
    }

    #[test]
    fn square_light_closed_form() {
        for &(a, h) in &[
            (1.0f32, 0.1f32),
            (1.0, 0.5),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.5, 10.0),
        ] {
            let got = square(a, h).projected_solid_angle(Vec3::ZERO, Vec3::Y);
            let want = square_phi(a as f64, h as f64) as f32;
            assert!(
                (got - want).abs() < 2e-5 * want.max(1e-3),
                "a={a} h={h}: {got} vs {want}"
            );
        }
        // Through shade with a Lambert material: kd·radiance·Φ.
        let m = Material {
            ka: Vec3::ZERO,
            kd: Vec3::splat(0.5),
            ks: Vec3::ZERO,
            model: Reflection::Lambert,
            two_sided: false,
        };
        let mut l = square(1.0, 2.0);
        l.radiance = Vec3::new(1.0, 2.0, 3.0);
        let lighting = Lighting {
            ambient: Vec3::ZERO,
            lights: vec![Light::Area(l)],
        };
        let got = shade(&m, &lighting, Vec3::ZERO, Vec3::Y, Vec3::Y);
        let want = Vec3::new(0.5, 1.0, 1.5) * square_phi(1.0, 2.0) as f32;
        assert!((got - want).abs().max_element() < 1e-5, "{got} vs {want}");
    }

    /// A tiny light of area A facing the point at distance d ≈ point light radiance·A/d².
    #[test]
    fn tiny_area_light_matches_point_light() {
        let m = Material {
            model: Reflection::Lambert,
            ..Material::default()
        };
        let light = square(0.005, 3.0);
        let a = light.area();
        let area = Lighting {
            ambient: Vec3::ZERO,
            lights: vec![Light::Area(light)],
        };
        let point = Lighting {
            ambient: Vec3::ZERO,
            lights: vec![Light::Point(PointLight::new(
                Vec3::new(0.0, 3.0, 0.0),
                Vec3::splat(a / 9.0),
            ))],
        };
        for n in [Vec3::Y, Vec3::new(0.3, 1.0, 0.2).normalize()] {
            let ga = shade(&m, &area, Vec3::ZERO, n, Vec3::Y);
            let gp = shade(&m, &point, Vec3::ZERO, n, Vec3::Y);
            assert!(((ga - gp) / gp).abs().max_element() < 1e-3, "{ga} vs {gp}");
        }
    }

    /// Light half below the tangent plane: a vertical 2×2 square at z = 1 spanning
    /// y ∈ [−1, 1], facing the origin, N = +Y. Only y ∈ [0, 1] counts:
    /// Φ = ∫∫ y/(x²+y²+1)² dy dx = ½∫(1/(x²+1) − 1/(x²+2))dx = π/4 − (√2/2)·atan(1/√2).
    #[test]
    fn horizon_clipping_keeps_upper_half() {
        let full = AreaLight {
            shape: AreaShape::Rect {
                corner: Vec3::new(-1.0, -1.0, 1.0),
                edge_u: Vec3::new(0.0, 2.0, 0.0),
                edge_v: Vec3::new(2.0, 0.0, 0.0),
            },
            radiance: Vec3::ONE,
            samples: 4,
            two_sided: false,
        };
        let upper = AreaLight {
            shape: AreaShape::Rect {
                corner: Vec3::new(-1.0, 0.0, 1.0),
                edge_u: Vec3::new(0.0, 1.0, 0.0),
                edge_v: Vec3::new(2.0, 0.0, 0.0),
            },
            ..full.clone()
        };
        let want = PI / 4.0 - std::f32::consts::FRAC_1_SQRT_2 * (1.0f32 / 2f32.sqrt()).atan();
        let got = full.projected_solid_angle(Vec3::ZERO, Vec3::Y);
        assert!((got - want).abs() < 1e-5, "{got} vs {want}");
        let got_upper = upper.projected_solid_angle(Vec3::ZERO, Vec3::Y);
        assert!((got_upper - want).abs() < 1e-5, "{got_upper} vs {want}");
        // Entirely below the horizon: 0.
        let below = AreaLight {
            shape: AreaShape::Rect {
                corner: Vec3::new(-1.0, -2.0, 1.0),
                edge_u: Vec3::new(0.0, 1.0, 0.0),
                edge_v: Vec3::new(2.0, 0.0, 0.0),
            },
            ..full
        };
        assert_eq!(below.projected_solid_angle(Vec3::ZERO, Vec3::Y), 0.0);
    }

    /// Test-only sampled Lambert estimate with the shading sampler:
    /// Φ ≈ Σ_samples cosθ_light·A·w·max(N·L, 0)/d².
    fn sampled_phi(light: &AreaLight, p: Vec3, n: Vec3) -> f64 {
        let mut s = 0.0f64;
        light.for_each_incident(p, |inc| {
            s += inc.intensity.x as f64 * n.dot(inc.l).max(0.0) as f64;
        });
        s
    }

    /// Stratified estimate → exact value. Observed (this configuration): relative
    /// errors 1.0e-1, 2.0e-2, 3.1e-3, 6.0e-4 at 4, 16, 64, 256 samples — each 4× step
    /// cuts the error 5–6×, i.e. about N^-1.23 overall (faster than N^-1).
    #[test]
    fn stratified_estimate_converges() {
        let mut light = AreaLight {
            shape: AreaShape::Rect {
                corner: Vec3::new(-0.5, 1.5, -1.0),
                edge_u: Vec3::new(2.0, 0.3, 0.0),
                edge_v: Vec3::new(0.0, 0.0, 2.0),
            },
            radiance: Vec3::ONE,
            samples: 4,
            two_sided: false,
        };
        // The emitter normal is edge_u × edge_v = (0.6, −4, 0)/|·|: faces down.
        let p = Vec3::new(0.2, 0.0, 0.1);
        let n = Vec3::new(0.2, 1.0, 0.1).normalize();
        let exact = light.projected_solid_angle(p, n) as f64;
        let mut errs = Vec::new();
        for count in [4u32, 16, 64, 256] {
            light.samples = count;
            errs.push((sampled_phi(&light, p, n) - exact).abs() / exact);
        }
        let rate = (errs[0] / errs[3]).ln() / 64f64.ln();
        assert!(rate >= 1.0, "errors {errs:?}, rate {rate}");
        assert!(errs[3] < 1e-3, "errors {errs:?}");
        // Every 4× step lowers the error.
        assert!(errs.windows(2).all(|w| w[1] < w[0]), "errors {errs:?}");
    }

    /// Disk on its axis: Φ = π·sin²α = π r²/(r² + h²). The area-preserving 64-gon
    /// is within 1.3e-7 in exact arithmetic; observed in f32 ≤ 7e-7, asserted < 1e-5.
    #[test]
    fn disk_polygon_error() {
        for &h in &[0.01f32, 0.1, 0.5, 1.0, 3.0, 10.0, 100.0] {
            let d = AreaLight {
                shape: AreaShape::Disk {
                    center: Vec3::new(0.0, h, 0.0),
                    normal: Vec3::NEG_Y,
                    radius: 1.0,
                },
                radiance: Vec3::ONE,
                samples: 1,
                two_sided: false,
            };
            let got = d.projected_solid_angle(Vec3::ZERO, Vec3::Y) as f64;
            let want = std::f64::consts::PI / (1.0 + (h as f64).powi(2));
            let rel = (got - want).abs() / want;
            assert!(rel < 1e-5, "h={h}: {got} vs {want}, rel {rel}");
        }
    }

    /// A polygon equal to the square gives the square's Φ; by symmetry each of the two
    /// diagonal halves gives half of it.
    #[test]
    fn polygon_matches_rect_and_halves() {
        let (a, h) = (1.0f32, 1.5f32);
        let want = square_phi(a as f64, h as f64) as f32;
        let verts = [
            Vec3::new(-a, h, -a),
            Vec3::new(a, h, -a),
            Vec3::new(a, h, a),
            Vec3::new(-a, h, a),
        ];
        // Order chosen so the normal (counter-clockwise) is −Y.
        let poly = |v: Vec<Vec3>| AreaLight {
            shape: AreaShape::Polygon { vertices: v },
            radiance: Vec3::ONE,
            samples: 8,
            two_sided: false,
        };
        let sq = poly(verts.to_vec());
        assert!((sq.normal().unwrap() - Vec3::NEG_Y).length() < 1e-6);
        assert!(sq.validate().is_ok());
        let got = sq.projected_solid_angle(Vec3::ZERO, Vec3::Y);
        assert!((got - want).abs() < 1e-5);
        let tri = poly(vec![verts[0], verts[1], verts[2]]);
        let got = tri.projected_solid_angle(Vec3::ZERO, Vec3::Y);
        assert!((got - want / 2.0).abs() < 1e-5, "{got} vs {}", want / 2.0);
        assert!((tri.area() - 2.0).abs() < 1e-6);
    }

    #[test]
    fn one_sided_and_two_sided_emitters() {
        let mut l = square(1.0, 1.0);
        // The point above the light is behind it.
        let above = Vec3::new(0.0, 2.0, 0.0);
        assert_eq!(l.projected_solid_angle(above, -Vec3::Y), 0.0);
        let mut count = 0;
        l.for_each_incident(above, |_| count += 1);
        assert_eq!(count, 0);
        l.two_sided = true;
        let want = square_phi(1.0, 1.0) as f32;
        assert!((l.projected_solid_angle(above, -Vec3::Y) - want).abs() < 1e-5);
        l.for_each_incident(above, |_| count += 1);
        assert_eq!(count, 16);
    }

    #[test]
    fn edge_on_and_on_the_light_are_stable() {
        let l = square(1.0, 1.0);
        let m = Material::default();
        let lighting = Lighting {
            ambient: Vec3::ZERO,
            lights: vec![Light::Area(l.clone())],
        };
        // In the light's plane, outside it (edge-on), and on the light itself.
        for p in [
            Vec3::new(3.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, -1.0),
        ] {
            assert_eq!(l.projected_solid_angle(p, Vec3::Y), 0.0);
            for n in [Vec3::Y, Vec3::X, -Vec3::Y] {
                let c = shade(&m, &lighting, p, n, Vec3::X);
                assert!(c.is_finite() && c.min_element() >= 0.0, "{c}");
            }
        }
        // Almost edge-on: tiny and finite.
        let phi = l.projected_solid_angle(Vec3::new(3.0, 0.999, 0.0), Vec3::Y);
        assert!(phi.is_finite() && (0.0..1e-3).contains(&phi), "{phi}");
        // Crossing the horizon at every tilt of the normal.
        for i in 0..=36 {
            let a = (i as f32 * 5.0).to_radians();
            let n = Vec3::new(a.cos(), a.sin(), 0.0);
            let phi = l.projected_solid_angle(Vec3::new(0.0, 0.5, 0.0), n);
            assert!(
                phi.is_finite() && (0.0..=PI + 1e-4).contains(&phi),
                "{a} {phi}"
            );
        }
    }

    #[test]
    fn sampler_is_deterministic_and_weights_sum_to_one() {
        for count in 1..=40u32 {
            let mut a = Vec::new();
            let mut b = Vec::new();
            stratified(count, |u, v, w| a.push((u, v, w)));
            stratified(count, |u, v, w| b.push((u, v, w)));
            assert_eq!(a, b);
            assert_eq!(a.len(), count as usize);
            let s: f32 = a.iter().map(|x| x.2).sum();
            assert!((s - 1.0).abs() < 1e-5, "{count}: {s}");
            assert!(a
                .iter()
                .all(|&(u, v, _)| (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)));
        }
        // Samples land on the shapes.
        let disk = AreaShape::Disk {
            center: Vec3::new(1.0, 2.0, 3.0),
            normal: Vec3::new(1.0, 1.0, 0.0),
            radius: 0.5,
        };
        let n = disk.normal().unwrap();
        stratified(50, |u, v, _| {
            let q = disk.point_at(u, v) - Vec3::new(1.0, 2.0, 3.0);
            assert!(q.length() <= 0.5 + 1e-5 && q.dot(n).abs() < 1e-5);
        });
        let tri = AreaShape::Polygon {
            vertices: vec![Vec3::ZERO, Vec3::X, Vec3::Z],
        };
        stratified(50, |u, v, _| {
            let q = tri.point_at(u, v);
            assert!(q.x >= -1e-6 && q.z >= -1e-6 && q.x + q.z <= 1.0 + 1e-5 && q.y == 0.0);
        });
    }

    #[test]
    fn validation() {
        let mut l = square(1.0, 1.0);
        assert!(l.validate().is_ok());
        l.samples = 0;
        assert_eq!(l.validate().unwrap_err(), "samples: must be >= 1, got 0");
        l.samples = 4;
        l.radiance = Vec3::new(-1.0, 0.0, 0.0);
        assert_eq!(l.validate().unwrap_err(), "radiance: must be >= 0, got -1");
        l.radiance = Vec3::ONE;
        l.shape = AreaShape::Rect {
            corner: Vec3::ZERO,
            edge_u: Vec3::X,
            edge_v: Vec3::X * 2.0,
        };
        assert!(l.validate().unwrap_err().starts_with("shape.rect"));
        l.shape = AreaShape::Disk {
            center: Vec3::ZERO,
            normal: Vec3::Y,
            radius: 0.0,
        };
        assert_eq!(
            l.validate().unwrap_err(),
            "shape.disk.radius: must be > 0, got 0"
        );
        l.shape = AreaShape::Disk {
            center: Vec3::ZERO,
            normal: Vec3::ZERO,
            radius: 1.0,
        };
        assert!(l.validate().unwrap_err().starts_with("shape.disk.normal"));
        for (verts, what) in [
            (vec![Vec3::ZERO, Vec3::X], "at least 3"),
            (vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0], "zero area"),
            (
                vec![
                    Vec3::ZERO,
                    Vec3::X,
                    Vec3::new(1.0, 0.0, 1.0),
                    Vec3::new(0.0, 1.0, 1.0),
                ],
                "not planar",
            ),
            (
                vec![
                    Vec3::ZERO,
                    Vec3::new(2.0, 0.0, 0.0),
                    Vec3::new(1.0, 0.0, 0.5),
                    Vec3::new(2.0, 0.0, 2.0),
                    Vec3::new(0.0, 0.0, 2.0),
                ],
                "not convex",
            ),
            (
                vec![Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 0.0, 0.0)],
                "finite",
            ),
        ] {
            l.shape = AreaShape::Polygon { vertices: verts };
            let e = l.validate().unwrap_err();
            assert!(
                e.starts_with("shape.polygon.vertices") && e.contains(what),
                "{e}"
            );
        }
    }
}
