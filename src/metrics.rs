//! Image error metrics for the shading-frequency study: RMSE, maximum absolute error, PSNR
//! (linear and sRGB) and the fraction of pixels off by more than 1/255, over the pixels both
//! images cover; silhouette (coverage) mismatch is counted separately.
//!
//! Values are display-referred: each channel is clamped to [0, 1] first, as it would be
//! written. "sRGB" metrics compare the encoded values; the 1/255 test is on the 8-bit sRGB
//! codes a viewer would see.

use glam::Vec3;
use serde::Serialize;

use crate::output::{linear_to_srgb, linear_to_srgb8, Image};

/// Errors of one image against a reference.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ErrorStats {
    /// Pixels compared (covered in both).
    pub pixels: u64,
    /// Root-mean-square error over channels, linear.
    pub rmse: f64,
    /// Largest absolute channel error, linear.
    pub max_abs: f64,
    /// 10·log10(1 / MSE), linear (∞ for identical images).
    pub psnr_linear: f64,
    /// The same on sRGB-encoded values.
    pub psnr_srgb: f64,
    /// Fraction of compared pixels whose 8-bit sRGB code differs by more than 1 in a channel.
    pub frac_over_1_255: f64,
    /// Pixels covered in exactly one of the two images.
    pub coverage_mismatch: u64,
}

fn psnr(mse: f64) -> f64 {
    if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (1.0 / mse).log10()
    }
}

/// Compares `img` with `reference` where `cov_img` and `cov_ref` both say covered
/// (`None` = every pixel covered).
pub fn compare(
    img: &Image,
    reference: &Image,
    cov_img: Option<&[bool]>,
    cov_ref: Option<&[bool]>,
) -> ErrorStats {
    assert_eq!((img.width, img.height), (reference.width, reference.height));
    let mut s = ErrorStats::default();
    let (mut se, mut se_srgb) = (0.0f64, 0.0f64);
    let mut over = 0u64;
    for i in 0..img.pixels.len() {
        let a = cov_img.is_none_or(|c| c[i]);
        let b = cov_ref.is_none_or(|c| c[i]);
        if a != b {
            s.coverage_mismatch += 1;
        }
        if !(a && b) {
            continue;
        }
        s.pixels += 1;
        let (p, q) = (clamp01(img.pixels[i]), clamp01(reference.pixels[i]));
        let mut off = false;
        for k in 0..3 {
            let d = (p[k] - q[k]) as f64;
            se += d * d;
            s.max_abs = s.max_abs.max(d.abs());
            let ds = (linear_to_srgb(p[k]) - linear_to_srgb(q[k])) as f64;
            se_srgb += ds * ds;
            off |= linear_to_srgb8(p[k]).abs_diff(linear_to_srgb8(q[k])) > 1;
        }
        over += off as u64;
    }
    let n = (s.pixels * 3).max(1) as f64;
    s.rmse = (se / n).sqrt();
    s.psnr_linear = psnr(se / n);
    s.psnr_srgb = psnr(se_srgb / n);
    s.frac_over_1_255 = over as f64 / s.pixels.max(1) as f64;
    s
}

/// Errors of float (scene-referred) values, unclamped: for EXR and HDR images.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FloatErrorStats {
    /// Pixels compared.
    pub pixels: u64,
    /// Root-mean-square error over channels.
    pub rmse: f64,
    /// Largest absolute channel error.
    pub max_abs: f64,
    /// RMSE divided by the reference's mean channel value.
    pub relative_rmse: f64,
    /// 10·log10(peak² / MSE), peak = the reference's largest channel value.
    pub psnr_peak: f64,
}

/// Compares the values of `img` and `reference` as they are (no clamp, no encode).
pub fn compare_float(img: &Image, reference: &Image) -> FloatErrorStats {
    assert_eq!((img.width, img.height), (reference.width, reference.height));
    let (mut se, mut sum, mut peak, mut max_abs) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (p, q) in img.pixels.iter().zip(&reference.pixels) {
        for k in 0..3 {
            let d = p[k] as f64 - q[k] as f64;
            se += d * d;
            max_abs = max_abs.max(d.abs());
            sum += q[k] as f64;
            peak = peak.max(q[k] as f64);
        }
    }
    let n = (img.pixels.len() * 3).max(1) as f64;
    let mse = se / n;
    FloatErrorStats {
        pixels: img.pixels.len() as u64,
        rmse: mse.sqrt(),
        max_abs,
        relative_rmse: if sum > 0.0 {
            mse.sqrt() / (sum / n)
        } else {
            f64::NAN
        },
        psnr_peak: if mse == 0.0 {
            f64::INFINITY
        } else {
            10.0 * (peak * peak / mse).log10()
        },
    }
}

fn clamp01(c: Vec3) -> Vec3 {
    c.clamp(Vec3::ZERO, Vec3::ONE)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(v: &[f32]) -> Image {
        Image {
            width: v.len() as u32,
            height: 1,
            pixels: v.iter().map(|&x| Vec3::splat(x)).collect(),
        }
    }

    #[test]
    fn known_errors() {
        // Errors 0.1 and 0.3 on two pixels (all channels): MSE = (0.01 + 0.09)/2 = 0.05.
        let s = compare(&img(&[0.2, 0.5]), &img(&[0.1, 0.8]), None, None);
        assert!((s.rmse - 0.05f64.sqrt()).abs() < 1e-6);
        assert!((s.max_abs - 0.3).abs() < 1e-6);
        assert!((s.psnr_linear - 10.0 * (1.0 / 0.05f64).log10()).abs() < 1e-4);
        assert_eq!(s.frac_over_1_255, 1.0);
        let same = compare(&img(&[0.2]), &img(&[0.2]), None, None);
        assert!(same.psnr_linear.is_infinite() && same.rmse == 0.0);
        let c = compare(
            &img(&[0.2, 0.5]),
            &img(&[0.2, 0.8]),
            Some(&[true, false]),
            Some(&[true, true]),
        );
        assert_eq!((c.pixels, c.coverage_mismatch), (1, 1));
        assert_eq!(c.rmse, 0.0);
    }

    #[test]
    fn float_errors_are_unclamped() {
        // Values 3 and 5 against 4 and 4: errors 1 and 1, MSE 1, mean 4, peak 4.
        let s = compare_float(&img(&[3.0, 5.0]), &img(&[4.0, 4.0]));
        assert_eq!((s.rmse, s.max_abs, s.relative_rmse), (1.0, 1.0, 0.25));
        assert!((s.psnr_peak - 10.0 * 16f64.log10()).abs() < 1e-12);
        // Clamped, both would read 1 everywhere.
        assert_eq!(
            compare(&img(&[3.0, 5.0]), &img(&[4.0, 4.0]), None, None).rmse,
            0.0
        );
    }
}
