//! The shading equation (placeholder).
use crate::brdf::{Material, Reflection};
use crate::light::{Light, Lighting};
use glam::Vec3;
/// Shade.
pub fn shade(m: &Material, l: &Lighting, p: Vec3, n: Vec3, v: Vec3) -> Vec3 {
    let Reflection::Phong { n: e, .. } = m.model else { return m.kd };
    let n = n.normalize_or_zero();
    let mut c = l.ambient * m.ka;
    for light in &l.lights {
        let (ld, i) = match light {
            Light::Point(pl) => ((pl.position - p).normalize_or_zero(), pl.intensity),
            Light::Directional(d) => (-d.direction.normalize_or_zero(), d.intensity),
        };
        let ndl = n.dot(ld);
        if ndl <= 0.0 { continue; }
        let r = 2.0 * ndl * n - ld;
        c += i * (m.kd * ndl + m.ks * r.dot(v).max(0.0).powf(e));
    }
    c
}
