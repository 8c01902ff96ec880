//! Resolve and encode: linear RGB → 8-bit sRGB (or linear) → PNG, written atomically.

mod hdr;
mod png;
mod tonemap;

pub use hdr::FloatFormat;
pub use png::{encode_png, write_atomic};
pub use tonemap::{Exposure, ToneMap};

use glam::Vec3;

/// sRGB transfer function (IEC 61966-2-1) for one linear channel in [0, 1].
#[inline]
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Inverse of [`linear_to_srgb`].
#[inline]
pub fn srgb_to_linear(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Quantises a [0, 1] value to 8 bits, rounding to nearest.
#[inline]
pub fn to_u8(c: f32) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// Linear thresholds of the 8-bit sRGB codes: code k covers [T[k−1], T[k]), with
/// T[k] = srgb_to_linear((k + 0.5) / 255). A binary search over them is the rounding of
/// `linear_to_srgb(c)·255` without a `powf` per channel.
fn srgb_thresholds() -> &'static [f32; 255] {
    static T: std::sync::OnceLock<[f32; 255]> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        std::array::from_fn(|k| {
            let s = (k as f64 + 0.5) / 255.0;
            (if s <= 0.040_45 {
                s / 12.92
            } else {
                ((s + 0.055) / 1.055).powf(2.4)
            }) as f32
        })
    })
}

/// The definition the lookup table is checked against: a binary search over the thresholds.
#[cfg(test)]
fn linear_to_srgb8_search(c: f32) -> u8 {
    srgb_thresholds().partition_point(|&x| x <= c) as u8
}

/// Buckets of the sRGB encoder: fewer than one threshold per bucket, since the smallest gap
/// between two 8-bit sRGB thresholds (1/(255·12.92) ≈ 3.0e-4, in the linear segment) is wider
/// than a bucket (1/4096 ≈ 2.4e-4).
const SRGB_BUCKETS: usize = 4096;

/// Per bucket `[b/4096, (b+1)/4096)`: the code at its start and the one threshold inside it.
struct SrgbTable {
    base: [u8; SRGB_BUCKETS],
    step: [f32; SRGB_BUCKETS],
}

fn srgb_table() -> &'static SrgbTable {
    static T: std::sync::OnceLock<Box<SrgbTable>> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let thresholds = srgb_thresholds();
        let mut t = Box::new(SrgbTable {
            base: [0; SRGB_BUCKETS],
            step: [f32::INFINITY; SRGB_BUCKETS],
        });
        for b in 0..SRGB_BUCKETS {
            let lo = b as f32 / SRGB_BUCKETS as f32;
            let hi = (b + 1) as f32 / SRGB_BUCKETS as f32;
            let code = thresholds.partition_point(|&x| x <= lo);
            t.base[b] = code as u8;
            if let Some(&next) = thresholds.get(code) {
                if next < hi {
                    t.step[b] = next;
                }
            }
        }
        t
    })
}

/// Linear [0, 1] → 8-bit sRGB code, rounding to nearest (NaN and values ≤ 0 → 0, ≥ 1 → 255):
/// one bucket lookup and one comparison instead of a `powf` per channel.
#[inline]
pub fn linear_to_srgb8(c: f32) -> u8 {
    if c.is_nan() || c <= 0.0 {
        0
    } else if c >= 1.0 {
        255
    } else {
        let t = srgb_table();
        // c·4096 is exact (a power of two), so b is the bucket that holds c.
        let b = ((c * SRGB_BUCKETS as f32) as usize).min(SRGB_BUCKETS - 1);
        t.base[b] + (c >= t.step[b]) as u8
    }
}

/// A rendered image: linear RGB, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height` linear RGB values (unclamped).
    pub pixels: Vec<Vec3>,
}

impl Image {
    /// Linear value at (x, y).
    pub fn get(&self, x: u32, y: u32) -> Vec3 {
        self.pixels[(y * self.width + x) as usize]
    }

    /// 8-bit RGB bytes: sRGB-encoded, or the linear values unencoded when `linear`.
    pub fn to_rgb8(&self, linear: bool) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.pixels.len() * 3);
        for p in &self.pixels {
            for c in p.to_array() {
                out.push(if linear { to_u8(c) } else { linear_to_srgb8(c) });
            }
        }
        out
    }

    /// The display image under `exposure` (values in [0, 1]; see [`Exposure::apply`]).
    pub fn exposed(&self, exposure: &Exposure) -> Image {
        Image {
            width: self.width,
            height: self.height,
            pixels: self.pixels.iter().map(|&p| exposure.apply(p)).collect(),
        }
    }

    /// Writes a PNG (sRGB unless `linear`) via a temporary file renamed into place, so a
    /// failure never leaves a partial file behind.
    pub fn save_png(
        &self,
        path: impl AsRef<std::path::Path>,
        linear: bool,
    ) -> crate::error::Result<()> {
        let path = path.as_ref();
        let bytes = encode_png(self.width, self.height, &self.to_rgb8(linear), path)?;
        write_atomic(path, &bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both are step functions of c, so agreeing at every threshold, just below it, and at
    /// every bucket boundary means agreeing everywhere.
    #[test]
    fn bucket_table_equals_the_threshold_search() {
        let t = srgb_table();
        let mut points = vec![0.0, -0.0, -1.0, 1.0, 2.0, f32::NAN, f32::INFINITY, 1e-30];
        for b in 0..SRGB_BUCKETS {
            let lo = b as f32 / SRGB_BUCKETS as f32;
            points.extend([lo, lo.next_down(), lo.next_up()]);
            if t.step[b].is_finite() {
                points.extend([t.step[b], t.step[b].next_down(), t.step[b].next_up()]);
            }
        }
        for c in points {
            assert_eq!(linear_to_srgb8(c), linear_to_srgb8_search(c), "{c:e}");
        }
    }

    #[test]
    fn srgb_round_trip_and_anchors() {
        assert_eq!(linear_to_srgb(0.0), 0.0);
        assert!((linear_to_srgb(1.0) - 1.0).abs() < 1e-6);
        // 18 % grey encodes to about 46 % (IEC 61966-2-1).
        assert!((linear_to_srgb(0.18) - 0.4614).abs() < 1e-3);
        // The table lookup rounds like the formula (away from the exact thresholds).
        for i in 0..=100_000 {
            let c = i as f32 / 100_000.0;
            let exact = linear_to_srgb(c) * 255.0 + 0.5;
            if (exact - exact.round()).abs() > 1e-3 {
                assert_eq!(linear_to_srgb8(c), to_u8(linear_to_srgb(c)), "{c}");
            }
        }
        assert_eq!(linear_to_srgb8(f32::NAN), 0);
        assert_eq!(linear_to_srgb8(-1.0), 0);
        assert_eq!(linear_to_srgb8(7.0), 255);
        for i in 0..=255 {
            let c = i as f32 / 255.0;
            assert_eq!(to_u8(linear_to_srgb(srgb_to_linear(c))), i as u8);
        }
    }
}
