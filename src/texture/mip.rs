//! A decoded texture: a mip pyramid of linear RGBA texels, sampled bilinearly and trilinearly.

use glam::{Vec2, Vec4};

use super::Wrap;

/// Largest width or height of a texture image, checked from the file header before decoding.
pub const MAX_TEXTURE_DIMENSION: u32 = 16384;
/// Largest number of texels of a texture (4096 × 4096): 64 MiB of 8-bit RGBA at level 0, a
/// third more with the pyramid. Checked from the header before decoding.
pub const MAX_TEXTURE_TEXELS: u64 = 1 << 24;

/// How a map's 8-bit values become linear values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Encoding {
    /// Colour maps (`map_Kd`, `map_Ks`, `map_Ka`): RGB decoded from sRGB (IEC 61966-2-1),
    /// alpha linear — how every viewer treats colour images.
    Srgb,
    /// Data maps (normal maps): every channel linear, `code / 255`.
    Linear,
    /// Cut-out maps (`map_d`): one linear value, `code / 255`, in every channel — the image's
    /// alpha if its colour type has one, else its first channel (grey; red of an RGB image).
    Matte,
}

/// The texels of a level: linear floats, or 8-bit codes decoded through the texture's table
/// when sampled (a quarter of the memory, so a 1024² map's level 0 is 4 MiB, not 16: texel
/// fetches were what textured frames waited on). 8-bit levels above 0 are averaged in linear
/// light and encoded again, as GPUs treat sRGB textures.
#[derive(Clone, PartialEq)]
enum Store {
    Float(Vec<Vec4>),
    Bytes(Vec<[u8; 4]>),
}

/// One level of the pyramid, row 0 at the top of the image.
#[derive(Clone, PartialEq)]
struct Level {
    width: u32,
    height: u32,
    store: Store,
}

/// A texture image as a mip pyramid of linear RGBA: level 0 is the image, each next level
/// halves both sizes (rounding down, at least 1) by averaging 2 × 2 texels in linear light.
#[derive(Clone, PartialEq)]
pub struct Texture {
    levels: Vec<Level>,
    /// Linear value of each 8-bit RGB code (for `Store::Bytes`; alpha is always `code/255`).
    lut: Box<[f32; 256]>,
    encoding: Encoding,
}

impl std::fmt::Debug for Texture {
    /// The size and level count, not the texels (a scene's `Debug` would print millions).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Texture({}x{}, {} levels)",
            self.width(),
            self.height(),
            self.level_count()
        )
    }
}

impl Texture {
    /// A texture of `width × height` linear RGBA texels, row-major, row 0 at the top of the
    /// image (which is `v = 1`); the pyramid is built from it.
    pub fn from_linear(width: u32, height: u32, texels: Vec<Vec4>) -> Result<Texture, String> {
        check_dimensions(width, height)?;
        if texels.len() as u64 != width as u64 * height as u64 {
            return Err(format!(
                "{} texels for a {width}x{height} image",
                texels.len()
            ));
        }
        if texels.iter().any(|t| !t.is_finite()) {
            return Err("a texel is not finite".into());
        }
        Ok(Texture::pyramid(
            Level {
                width,
                height,
                store: Store::Float(texels),
            },
            Encoding::Linear,
        ))
    }

    fn pyramid(level0: Level, encoding: Encoding) -> Texture {
        let lut = Box::new(std::array::from_fn(|c| match encoding {
            Encoding::Srgb => crate::output::srgb_to_linear(c as f32 / 255.0),
            Encoding::Linear | Encoding::Matte => c as f32 / 255.0,
        }));
        let mut t = Texture {
            levels: vec![level0],
            lut,
            encoding,
        };
        while let Some(next) = t.levels.last().and_then(|l| t.downsample(l)) {
            t.levels.push(next);
        }
        t
    }

    #[inline]
    fn decode_code(&self, c: [u8; 4]) -> Vec4 {
        let l = &self.lut;
        Vec4::new(
            l[c[0] as usize],
            l[c[1] as usize],
            l[c[2] as usize],
            c[3] as f32 / 255.0,
        )
    }

    fn encode(&self, v: Vec4) -> [u8; 4] {
        let rgb = |x: f32| match self.encoding {
            Encoding::Srgb => crate::output::linear_to_srgb8(x),
            Encoding::Linear | Encoding::Matte => crate::output::to_u8(x),
        };
        [rgb(v.x), rgb(v.y), rgb(v.z), crate::output::to_u8(v.w)]
    }

    #[inline]
    fn fetch(&self, l: &Level, i: usize) -> Vec4 {
        match &l.store {
            Store::Float(t) => t[i],
            Store::Bytes(c) => self.decode_code(c[i]),
        }
    }

    /// The next pyramid level: each texel the mean of the 2 × 2 texels it covers (an odd
    /// last row or column is folded into its neighbour's texel by clamping); `None` at 1 × 1.
    fn downsample(&self, l: &Level) -> Option<Level> {
        if l.width == 1 && l.height == 1 {
            return None;
        }
        let (w, h) = ((l.width / 2).max(1), (l.height / 2).max(1));
        let at = |x: u32, y: u32| {
            self.fetch(
                l,
                (y.min(l.height - 1) * l.width + x.min(l.width - 1)) as usize,
            )
        };
        let mean = |x: u32, y: u32| {
            let (x0, y0) = (2 * x, 2 * y);
            (at(x0, y0) + at(x0 + 1, y0) + at(x0, y0 + 1) + at(x0 + 1, y0 + 1)) * 0.25
        };
        let coords = (0..h).flat_map(|y| (0..w).map(move |x| (x, y)));
        let store = match l.store {
            Store::Float(_) => Store::Float(coords.map(|(x, y)| mean(x, y)).collect()),
            Store::Bytes(_) => Store::Bytes(coords.map(|(x, y)| self.encode(mean(x, y))).collect()),
        };
        Some(Level {
            width: w,
            height: h,
            store,
        })
    }

    /// A texture from 8-bit RGBA bytes (row 0 at the top) in the given encoding
    /// ([`Encoding::Matte`] takes the alpha bytes).
    pub fn from_rgba8(
        width: u32,
        height: u32,
        rgba: &[u8],
        encoding: Encoding,
    ) -> Result<Texture, String> {
        check_dimensions(width, height)?;
        if rgba.len() as u64 != 4 * width as u64 * height as u64 {
            return Err(format!(
                "{} bytes for a {width}x{height} RGBA image",
                rgba.len()
            ));
        }
        let codes = rgba
            .chunks_exact(4)
            .map(|p| match encoding {
                Encoding::Matte => [p[3]; 4],
                _ => [p[0], p[1], p[2], p[3]],
            })
            .collect();
        let level0 = Level {
            width,
            height,
            store: Store::Bytes(codes),
        };
        Ok(Texture::pyramid(level0, encoding))
    }

    /// Decodes a PNG, JPEG (or any format the `image` build reads) from memory. The header's
    /// size is checked against [`MAX_TEXTURE_DIMENSION`] and [`MAX_TEXTURE_TEXELS`] before
    /// anything is decoded, and the decoder's allocations are capped.
    pub fn decode(bytes: &[u8], encoding: Encoding) -> Result<Texture, String> {
        let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| e.to_string())?;
        if reader.format().is_none() {
            return Err("not an image file this build can decode (PNG, JPEG)".into());
        }
        let (w, h) = reader
            .into_dimensions()
            .map_err(|e| format!("cannot read the image header: {e}"))?;
        check_dimensions(w, h)?;
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| e.to_string())?;
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_TEXTURE_DIMENSION);
        limits.max_image_height = Some(MAX_TEXTURE_DIMENSION);
        // 16 bytes per texel covers 16-bit RGBA decoding and the RGBA8 conversion.
        limits.max_alloc = Some(MAX_TEXTURE_TEXELS * 16);
        reader.limits(limits);
        let img = reader.decode().map_err(|e| format!("cannot decode: {e}"))?;
        let mut rgba = img.to_rgba8();
        if encoding == Encoding::Matte && !img.color().has_alpha() {
            // A grey (or RGB) matte: its first channel is the value.
            for p in rgba.pixels_mut() {
                p.0[3] = p.0[0];
            }
        }
        Texture::from_rgba8(rgba.width(), rgba.height(), rgba.as_raw(), encoding)
    }

    /// Width of level 0.
    pub fn width(&self) -> u32 {
        self.levels[0].width
    }

    /// Height of level 0.
    pub fn height(&self) -> u32 {
        self.levels[0].height
    }

    /// Number of mip levels (1 for a 1 × 1 image).
    pub fn level_count(&self) -> usize {
        self.levels.len()
    }

    /// Texel `(x, y)` of level `level` (row 0 at the top), for tests and tools.
    pub fn texel(&self, level: usize, x: u32, y: u32) -> Vec4 {
        let l = &self.levels[level];
        self.fetch(l, (y * l.width + x) as usize)
    }

    /// Bilinear sample of one level at `uv` (`u` right, `v` up, texel centres at
    /// `((i + ½)/w, 1 − (j + ½)/h)`), wrapping as `wrap` says. Non-finite `uv` gives zero.
    #[inline]
    pub fn bilinear(&self, level: usize, uv: Vec2, wrap: Wrap) -> Vec4 {
        if !uv.is_finite() {
            return Vec4::ZERO;
        }
        let l = &self.levels[level.min(self.levels.len() - 1)];
        let (x0, x1, fs) = axis(uv.x * l.width as f32 - 0.5, l.width, wrap);
        let (y0, y1, ft) = axis((1.0 - uv.y) * l.height as f32 - 0.5, l.height, wrap);
        let w = l.width as usize;
        let (r0, r1) = (y0 * w, y1 * w);
        let [a, b, c, d] = match &l.store {
            Store::Float(t) => [t[r0 + x0], t[r0 + x1], t[r1 + x0], t[r1 + x1]],
            Store::Bytes(t) => {
                [t[r0 + x0], t[r0 + x1], t[r1 + x0], t[r1 + x1]].map(|q| self.decode_code(q))
            }
        };
        a.lerp(b, fs).lerp(c.lerp(d, fs), ft)
    }

    /// Trilinear sample at level of detail `lod` (`log2` of the footprint in level-0 texels):
    /// bilinear in the two nearest levels, blended linearly; `lod ≤ 0` (magnification) and
    /// NaN read level 0, `lod` past the last level reads the last.
    pub fn trilinear(&self, uv: Vec2, lod: f32, wrap: Wrap) -> Vec4 {
        let last = (self.levels.len() - 1) as f32;
        if lod.is_nan() || lod <= 0.0 {
            return self.bilinear(0, uv, wrap);
        }
        if lod >= last {
            return self.bilinear(self.levels.len() - 1, uv, wrap);
        }
        let l0 = floor(lod);
        let a = self.bilinear(l0 as usize, uv, wrap);
        let b = self.bilinear(l0 as usize + 1, uv, wrap);
        a.lerp(b, lod - l0)
    }
}

/// `floor(x)` for `|x| < 2^23` by integer conversion (no `floorf` call on SSE2), `x` itself
/// beyond (every such float is an integer).
#[inline]
fn floor(x: f32) -> f32 {
    if x.abs() >= 8_388_608.0 {
        return x;
    }
    let i = x as i32 as f32;
    if i > x {
        i - 1.0
    } else {
        i
    }
}

/// The two texel indices and the blend weight along one axis for texel coordinate `s` (texel
/// centres at integers) in a level of `n` texels: one float-to-integer conversion and one
/// back in the common case (the conversions were the sampler's critical path), a wrap of the
/// integer only when it falls outside the level.
#[inline]
fn axis(s: f32, n: u32, wrap: Wrap) -> (usize, usize, f32) {
    // Beyond ±2^23 a float has no fraction, and repeat has lost all precision anyway.
    let s = s.clamp(-8_388_608.0, 8_388_608.0);
    let t = s as i32;
    let ft = t as f32;
    let (i, f) = if ft > s {
        (t - 1, s - ft + 1.0)
    } else {
        (t, s - ft)
    };
    let n = n as i32;
    if i >= 0 && i + 1 < n {
        return (i as usize, i as usize + 1, f);
    }
    (
        wrap.index(i as i64, n as u32),
        wrap.index(i as i64 + 1, n as u32),
        f,
    )
}

fn check_dimensions(w: u32, h: u32) -> Result<(), String> {
    if w == 0 || h == 0 {
        return Err(format!("a {w}x{h} image has no texels"));
    }
    if w > MAX_TEXTURE_DIMENSION || h > MAX_TEXTURE_DIMENSION {
        return Err(format!(
            "{w}x{h}: above the {MAX_TEXTURE_DIMENSION} texel limit per side"
        ));
    }
    if w as u64 * h as u64 > MAX_TEXTURE_TEXELS {
        return Err(format!(
            "{w}x{h}: above the {MAX_TEXTURE_TEXELS}-texel limit (4096 x 4096)"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 × 2 texture whose texel (x, y) is (x, y, x + 4y, 1).
    fn ramp() -> Texture {
        let t = (0..2)
            .flat_map(|y| {
                (0..4).map(move |x| Vec4::new(x as f32, y as f32, (x + 4 * y) as f32, 1.0))
            })
            .collect();
        Texture::from_linear(4, 2, t).unwrap()
    }

    /// The uv of the centre of texel (x, y) of a w × h level.
    fn centre(x: u32, y: u32, w: u32, h: u32) -> Vec2 {
        Vec2::new(
            (x as f32 + 0.5) / w as f32,
            1.0 - (y as f32 + 0.5) / h as f32,
        )
    }

    #[test]
    fn texel_centres_return_the_texel() {
        let t = ramp();
        for y in 0..2 {
            for x in 0..4 {
                let got = t.bilinear(0, centre(x, y, 4, 2), Wrap::Repeat);
                assert_eq!(got, t.texel(0, x, y), "({x}, {y})");
            }
        }
    }

    #[test]
    fn a_texel_corner_is_the_mean_of_its_four() {
        let t = ramp();
        // The corner shared by texels (1, 0), (2, 0), (1, 1), (2, 1): u = 2/4, v = 1 − 1/2.
        let got = t.bilinear(0, Vec2::new(0.5, 0.5), Wrap::Clamp);
        let want =
            (t.texel(0, 1, 0) + t.texel(0, 2, 0) + t.texel(0, 1, 1) + t.texel(0, 2, 1)) / 4.0;
        assert!((got - want).abs().max_element() < 1e-6, "{got} vs {want}");
    }

    #[test]
    fn repeat_and_clamp_outside_the_unit_square() {
        let t = ramp();
        // u = 1.5 repeats to 0.5 (a texel corner between columns 1 and 2); clamped it is the
        // last column.
        let c = centre(3, 1, 4, 2);
        assert_eq!(
            t.bilinear(0, c + Vec2::new(1.0, 0.0), Wrap::Repeat),
            t.texel(0, 3, 1)
        );
        assert_eq!(
            t.bilinear(0, c + Vec2::new(-1.0, 2.0), Wrap::Repeat),
            t.texel(0, 3, 1)
        );
        assert_eq!(
            t.bilinear(0, Vec2::new(1.5, 0.25), Wrap::Clamp),
            t.texel(0, 3, 1)
        );
        assert_eq!(
            t.bilinear(0, Vec2::new(-0.5, 0.75), Wrap::Clamp),
            t.texel(0, 0, 0)
        );
        // Repeat at u = −0.5 is u = 0.5: halfway between columns 1 and 2.
        let got = t.bilinear(0, Vec2::new(-0.5, 0.25), Wrap::Repeat).x;
        assert!((got - 1.5).abs() < 1e-6, "{got}");
        assert_eq!(
            t.bilinear(0, Vec2::new(f32::NAN, 0.5), Wrap::Repeat),
            Vec4::ZERO
        );
    }

    #[test]
    fn the_pyramid_averages_in_linear_light() {
        let t = ramp();
        assert_eq!(t.level_count(), 3); // 4x2, 2x1, 1x1
                                        // Level 1 texel 0 averages x ∈ {0, 1}, y ∈ {0, 1}: (0.5, 0.5, 2.5, 1).
        assert_eq!(t.texel(1, 0, 0), Vec4::new(0.5, 0.5, 2.5, 1.0));
        assert_eq!(t.texel(2, 0, 0), Vec4::new(1.5, 0.5, 3.5, 1.0));
        // Trilinear halfway between levels 0 and 1 at texel (0, 0)'s centre.
        let uv = centre(0, 0, 4, 2);
        let a = t.bilinear(0, uv, Wrap::Clamp);
        let b = t.bilinear(1, uv, Wrap::Clamp);
        assert_eq!(t.trilinear(uv, 0.5, Wrap::Clamp), a.lerp(b, 0.5));
        assert_eq!(t.trilinear(uv, -3.0, Wrap::Clamp), a);
        assert_eq!(t.trilinear(uv, 9.0, Wrap::Clamp), t.texel(2, 0, 0));
    }

    #[test]
    fn srgb_maps_decode_to_linear() {
        let t = Texture::from_rgba8(1, 1, &[255, 188, 0, 128], Encoding::Srgb).unwrap();
        let c = t.texel(0, 0, 0);
        // sRGB code 188 is linear 0.5029 (IEC 61966-2-1); alpha stays linear.
        assert!((c.y - 0.502_886).abs() < 1e-5, "{c}");
        assert_eq!((c.x, c.z, c.w), (1.0, 0.0, 128.0 / 255.0));
        let t = Texture::from_rgba8(1, 1, &[188, 188, 188, 255], Encoding::Linear).unwrap();
        assert_eq!(t.texel(0, 0, 0).x, 188.0 / 255.0);
    }

    #[test]
    fn bad_images_are_refused() {
        assert!(Texture::from_linear(0, 0, vec![]).is_err());
        assert!(Texture::from_linear(1, 65536, vec![Vec4::ONE; 65536]).is_err());
        assert!(Texture::decode(b"not an image\n", Encoding::Srgb).is_err());
        // A PNG header claiming 20000 x 20000 (no pixel data): refused from the header.
        let mut ihdr = b"IHDR".to_vec();
        ihdr.extend(20000u32.to_be_bytes());
        ihdr.extend(20000u32.to_be_bytes());
        ihdr.extend([8, 2, 0, 0, 0]);
        let mut png = vec![0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13];
        png.extend(&ihdr);
        png.extend(crc32(&ihdr).to_be_bytes());
        for chunk in [&b"IDAT"[..], b"IEND"] {
            png.extend([0, 0, 0, 0]);
            png.extend(chunk);
            png.extend(crc32(chunk).to_be_bytes());
        }
        let e = Texture::decode(&png, Encoding::Srgb).unwrap_err();
        assert!(e.contains("20000x20000"), "{e}");
    }

    /// CRC-32 (ISO 3309, the PNG chunk checksum), bit by bit.
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = !0u32;
        for &b in bytes {
            c ^= b as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
}
