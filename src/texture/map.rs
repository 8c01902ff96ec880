//! One map statement (`map_Kd -s 2 2 1 wood.png`) and the maps of an object.

use std::sync::Arc;

use glam::{Vec2, Vec3, Vec4};

use super::{Footprint, Texture};

/// What happens outside the unit square of texture coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Wrap {
    /// The image tiles the plane (MTL default, `-clamp off`).
    #[default]
    Repeat,
    /// Coordinates are clamped to the edge texels (`-clamp on`).
    Clamp,
}

impl Wrap {
    /// The texel index for integer coordinate `i` in a level of `n` texels.
    #[inline]
    pub(crate) fn index(self, i: i64, n: u32) -> usize {
        match self {
            Wrap::Repeat => i.rem_euclid(n as i64) as usize,
            Wrap::Clamp => i.clamp(0, n as i64 - 1) as usize,
        }
    }
}

/// The options of an MTL map statement that illume applies; the others it parses and
/// ignores (`-blendu`, `-blendv`, `-bm`, `-boost`, `-cc`, `-imfchan`, `-mm`, `-t`, `-texres`,
/// `-type`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapOptions {
    /// `-o u v`: added to the texture coordinates (after the scale).
    pub offset: Vec2,
    /// `-s u v`: multiplies the texture coordinates.
    pub scale: Vec2,
    /// `-clamp on|off`.
    pub wrap: Wrap,
}

impl Default for MapOptions {
    fn default() -> Self {
        MapOptions {
            offset: Vec2::ZERO,
            scale: Vec2::ONE,
            wrap: Wrap::Repeat,
        }
    }
}

/// The rest of an MTL map line after its keyword, split into options and the file name
/// (which may contain spaces). Errors name the option.
pub fn parse_map_statement(rest: &str) -> Result<(MapOptions, String), String> {
    let words: Vec<&str> = rest.split_whitespace().collect();
    let mut o = MapOptions::default();
    let mut i = 0;
    let numbers = |from: usize, max: usize| -> Vec<f32> {
        words[from..]
            .iter()
            .take(max)
            .map_while(|w| w.parse::<f32>().ok().filter(|x| x.is_finite()))
            .collect()
    };
    while i < words.len() && words[i].starts_with('-') && words[i].len() > 1 {
        let opt = words[i];
        i += 1;
        match opt {
            "-o" | "-s" | "-t" => {
                let v = numbers(i, 3);
                if v.is_empty() {
                    return Err(format!("{opt}: expected 1 to 3 numbers"));
                }
                i += v.len();
                let uv = Vec2::new(
                    v[0],
                    v.get(1)
                        .copied()
                        .unwrap_or(if opt == "-s" { 1.0 } else { 0.0 }),
                );
                match opt {
                    "-o" => o.offset = uv,
                    "-s" => o.scale = uv,
                    _ => {}
                }
            }
            "-clamp" | "-blendu" | "-blendv" | "-cc" => {
                let on = match words.get(i) {
                    Some(&"on") => true,
                    Some(&"off") => false,
                    _ => return Err(format!("{opt}: expected on or off")),
                };
                i += 1;
                if opt == "-clamp" {
                    o.wrap = if on { Wrap::Clamp } else { Wrap::Repeat };
                }
            }
            "-bm" | "-boost" | "-texres" => {
                if numbers(i, 1).is_empty() {
                    return Err(format!("{opt}: expected a number"));
                }
                i += 1;
            }
            "-mm" => {
                if numbers(i, 2).len() != 2 {
                    return Err("-mm: expected two numbers (base, gain)".into());
                }
                i += 2;
            }
            "-imfchan" | "-type" => {
                if words.get(i).is_none() {
                    return Err(format!("{opt}: expected a value"));
                }
                i += 1;
            }
            _ => return Err(format!("unknown map option {opt}")),
        }
    }
    if i >= words.len() {
        return Err("no file name".into());
    }
    Ok((o, words[i..].join(" ")))
}

/// A texture and how a map statement samples it.
#[derive(Clone, Debug)]
pub struct TextureMap {
    /// The decoded image.
    pub texture: Arc<Texture>,
    /// Offset, scale and wrapping.
    pub options: MapOptions,
}

impl PartialEq for TextureMap {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.texture, &other.texture) && self.options == other.options
    }
}

impl TextureMap {
    /// A map of `texture` with default options (repeat, no offset or scale).
    pub fn new(texture: Texture) -> Self {
        TextureMap {
            texture: Arc::new(texture),
            options: MapOptions::default(),
        }
    }

    /// The trilinear sample at `uv` for a pixel whose uv derivatives are `d`
    /// ([`Footprint::derivatives`], computed once per pixel for all its maps).
    #[inline]
    pub fn sample(&self, uv: Vec2, d: &[f32; 4]) -> Vec4 {
        let o = &self.options;
        let t = &self.texture;
        let lod = Footprint::lod(d, o.scale, t.width(), t.height());
        t.trilinear(uv * o.scale + o.offset, lod, o.wrap)
    }
}

/// The texture maps of an object; each multiplies a coefficient of its material (MTL:
/// "the map's value is multiplied by the `K` value"). Meshes without texture coordinates
/// ignore them.
#[derive(Clone, Debug, PartialEq)]
pub struct Textures {
    /// `map_Kd`: multiplies `kd`, and `ka` when there is no `map_Ka`.
    pub kd: Option<TextureMap>,
    /// `map_Ks`: multiplies `ks`.
    pub ks: Option<TextureMap>,
    /// `map_Ka`: multiplies `ka`.
    pub ka: Option<TextureMap>,
    /// `norm`, or `map_Bump`/`bump` holding a normal map: a tangent-space normal map
    /// (linear RGB, `n = 2·rgb − 1`, +Z out of the surface), applied per fragment.
    pub normal: Option<TextureMap>,
    /// `map_d`: a cut-out ([`Encoding::Matte`](super::Encoding::Matte)); a fragment whose
    /// sampled value is below [`Textures::cutoff`] is discarded before the depth test.
    pub alpha: Option<TextureMap>,
    /// The alpha test's threshold: 0.5 by default (glTF's `alphaCutoff` default; MTL has none).
    pub cutoff: f32,
    /// glTF's `metallicRoughnessTexture` (linear): blue scales metallic, green roughness, of a
    /// [`Reflection::MetallicRoughness`](crate::brdf::Reflection::MetallicRoughness) material,
    /// per fragment.
    pub metallic_roughness: Option<TextureMap>,
}

impl Default for Textures {
    /// No maps, cutoff 0.5.
    fn default() -> Self {
        Textures {
            kd: None,
            ks: None,
            ka: None,
            normal: None,
            alpha: None,
            cutoff: 0.5,
            metallic_roughness: None,
        }
    }
}

/// The factors the maps give at one pixel: `[ka, kd, ks]`, white where a map is absent.
pub type Factors = [Vec3; 3];

impl Textures {
    /// Whether any map is set.
    pub fn is_empty(&self) -> bool {
        self.kd.is_none()
            && self.ks.is_none()
            && self.ka.is_none()
            && self.normal.is_none()
            && self.alpha.is_none()
            && self.metallic_roughness.is_none()
    }

    /// Whether the fragment at `uv` (derivatives `d`) survives the alpha test: the cut-out
    /// map's value is at least the cutoff (so NaN is cut). Always, without a map.
    #[inline]
    pub fn opaque(&self, uv: Vec2, d: &[f32; 4]) -> bool {
        match &self.alpha {
            Some(m) => m.sample(uv, d).w >= self.cutoff,
            None => true,
        }
    }

    /// The normal at a pixel: the map's tangent-space normal `2·rgb − 1` in the frame of the
    /// interpolated normal `n` and tangent `t` (`w` the handedness, `B = w·(N × T)`), with `T`
    /// made orthogonal to `N` first; `n` itself without a map or a usable frame.
    #[inline]
    pub fn perturbed_normal(&self, n: Vec3, t: Vec4, uv: Vec2, d: &[f32; 4]) -> Vec3 {
        let Some(map) = &self.normal else { return n };
        let Some(nn) = n.try_normalize() else {
            return n;
        };
        let t3 = t.truncate();
        let Some(tt) = (t3 - nn * nn.dot(t3)).try_normalize() else {
            return n;
        };
        let b = nn.cross(tt) * t.w.signum();
        let c = map.sample(uv, d).truncate() * 2.0 - Vec3::ONE;
        tt * c.x + b * c.y + nn * c.z
    }

    /// The `[ka, kd, ks]` factors at `uv` (see [`TextureMap::sample`]); the normal map is
    /// [`Textures::perturbed_normal`]'s.
    #[inline]
    pub fn factors(&self, uv: Vec2, d: &[f32; 4]) -> Factors {
        let rgb = |m: &Option<TextureMap>| m.as_ref().map(|m| m.sample(uv, d).truncate());
        let kd = rgb(&self.kd);
        let ka = rgb(&self.ka).or(kd);
        [ka, kd, rgb(&self.ks)].map(|c| c.unwrap_or(Vec3::ONE))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_statements_parse_options_and_names_with_spaces() {
        let (o, f) = parse_map_statement("wood.png").unwrap();
        assert_eq!((o, f.as_str()), (MapOptions::default(), "wood.png"));
        let (o, f) =
            parse_map_statement("-clamp on -o 0.5 0.25 0 -s 2 3 1 -bm 0.3 my wood.png").unwrap();
        assert_eq!(f, "my wood.png");
        assert_eq!(o.wrap, Wrap::Clamp);
        assert_eq!(o.offset, Vec2::new(0.5, 0.25));
        assert_eq!(o.scale, Vec2::new(2.0, 3.0));
        let (o, _) = parse_map_statement("-s 2 t.png").unwrap();
        assert_eq!(o.scale, Vec2::new(2.0, 1.0));
        let (_, f) =
            parse_map_statement("-mm 0 1 -imfchan l -type sphere -blendu off t.jpg").unwrap();
        assert_eq!(f, "t.jpg");
        for bad in [
            "",
            "-clamp",
            "-clamp maybe t.png",
            "-o t.png",
            "-s",
            "-zz 1 t.png",
            "-mm 1 t.png",
        ] {
            assert!(parse_map_statement(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn absent_maps_are_white_and_the_diffuse_map_also_scales_ambient() {
        let red = Texture::from_linear(1, 1, vec![Vec4::new(0.5, 0.0, 0.0, 1.0)]).unwrap();
        let mut t = Textures::default();
        let fp = Footprint::default();
        assert_eq!(
            t.factors(Vec2::ZERO, &fp.derivatives(1.0, Vec2::ZERO)),
            [Vec3::ONE; 3]
        );
        t.kd = Some(TextureMap::new(red));
        let r = Vec3::new(0.5, 0.0, 0.0);
        assert_eq!(
            t.factors(Vec2::ZERO, &fp.derivatives(1.0, Vec2::ZERO)),
            [r, r, Vec3::ONE]
        );
    }
}
