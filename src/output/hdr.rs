//! Float images: OpenEXR (32-bit float RGB, lossless) and Radiance `.hdr` (RGBE, 1 % steps)
//! through `image`, and reading any image back as linear values.

use std::path::Path;

use glam::Vec3;

use super::{srgb_to_linear, write_atomic, Image};
use crate::error::{Error, Result};

/// The float formats, by file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FloatFormat {
    /// `.exr`: 32-bit float channels, the values bit for bit.
    Exr,
    /// `.hdr`: Radiance RGBE, a shared 8-bit exponent (relative steps of about 1/256 … 1/128).
    Hdr,
}

impl FloatFormat {
    /// The float format a path's extension names, if any.
    pub fn of(path: &Path) -> Option<FloatFormat> {
        let e = path.extension()?.to_str()?;
        if e.eq_ignore_ascii_case("exr") {
            Some(FloatFormat::Exr)
        } else if e.eq_ignore_ascii_case("hdr") {
            Some(FloatFormat::Hdr)
        } else {
            None
        }
    }
}

impl Image {
    /// Encodes the linear values, unclamped, as `format` (`path` names the target in errors).
    pub fn encode_float(&self, format: FloatFormat, path: &Path) -> Result<Vec<u8>> {
        let data: Vec<f32> = self.pixels.iter().flat_map(|p| p.to_array()).collect();
        let buf = image::Rgb32FImage::from_raw(self.width, self.height, data).ok_or_else(|| {
            Error::Encode {
                path: path.to_path_buf(),
                message: "pixel count does not match the size".into(),
            }
        })?;
        let fmt = match format {
            FloatFormat::Exr => image::ImageFormat::OpenExr,
            FloatFormat::Hdr => image::ImageFormat::Hdr,
        };
        let mut out = std::io::Cursor::new(Vec::new());
        image::DynamicImage::ImageRgb32F(buf)
            .write_to(&mut out, fmt)
            .map_err(|e| Error::Encode {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
        Ok(out.into_inner())
    }

    /// Writes an `.exr` or `.hdr` file atomically (see [`write_atomic`]).
    pub fn save_float(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let format = FloatFormat::of(path).ok_or_else(|| Error::Encode {
            path: path.to_path_buf(),
            message: "a float image needs the extension .exr or .hdr".into(),
        })?;
        write_atomic(path, &self.encode_float(format, path)?)
    }

    /// Reads an image file as linear RGB: EXR and HDR values as stored, 8- and 16-bit
    /// formats (PNG, JPEG) decoded from sRGB. Returns whether the file held float values.
    pub fn load(path: impl AsRef<Path>) -> Result<(Image, bool)> {
        let path = path.as_ref();
        let perr = |message: String| Error::Parse {
            path: path.to_path_buf(),
            line: None,
            message,
        };
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        // Regular files of at most 1 GiB, checked before reading (as scene inputs are).
        let meta = std::fs::metadata(path).map_err(io)?;
        if !meta.is_file() || meta.len() > 1 << 30 {
            return Err(perr("not a regular file of at most 1 GiB".into()));
        }
        let bytes = std::fs::read(path).map_err(io)?;
        let img = image::ImageReader::new(std::io::Cursor::new(&bytes[..]))
            .with_guessed_format()
            .map_err(|e| perr(e.to_string()))?;
        let mut img = img;
        let mut limits = image::Limits::default();
        limits.max_alloc = Some(1 << 30);
        img.limits(limits);
        let img = img
            .decode()
            .map_err(|e| perr(format!("cannot decode: {e}")))?;
        let float = matches!(
            img,
            image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
        );
        let (width, height) = (img.width(), img.height());
        let pixels = if float {
            img.to_rgb32f().pixels().map(|p| Vec3::from(p.0)).collect()
        } else {
            img.to_rgb8()
                .pixels()
                .map(|p| Vec3::from(p.0.map(|c| srgb_to_linear(c as f32 / 255.0))))
                .collect()
        };
        Ok((
            Image {
                width,
                height,
                pixels,
            },
            float,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> Image {
        let pixels = (0..12)
            .map(|i| Vec3::new(i as f32 * 0.37, 1e-7 * i as f32, 1000.0 + i as f32 / 3.0))
            .collect();
        Image {
            width: 4,
            height: 3,
            pixels,
        }
    }

    #[test]
    fn exr_round_trips_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.exr");
        let img = ramp();
        img.save_float(&p).unwrap();
        let (back, float) = Image::load(&p).unwrap();
        assert!(float);
        assert_eq!((back.width, back.height), (4, 3));
        for (a, b) in img.pixels.iter().zip(&back.pixels) {
            assert_eq!(
                a.to_array().map(f32::to_bits),
                b.to_array().map(f32::to_bits)
            );
        }
    }

    #[test]
    fn radiance_hdr_keeps_values_within_its_exponent_steps() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.hdr");
        let img = ramp();
        img.save_float(&p).unwrap();
        let (back, float) = Image::load(&p).unwrap();
        assert!(float);
        for (a, b) in img.pixels.iter().zip(&back.pixels) {
            // RGBE: 8 mantissa bits under the largest channel's exponent.
            let tol = a.max_element() / 128.0;
            assert!((*a - *b).abs().max_element() <= tol, "{a} vs {b}");
        }
        assert!(img.save_float(dir.path().join("a.png")).is_err());
    }
}
