//! The register-only workload shared by the `cores` and `alternate` examples.

/// Four independent dependency chains, `n` steps each; the result keeps them live.
pub fn compute(n: u64, seed: u64) -> u64 {
    let (mut a, mut b, mut c, mut d) =
        (seed | 1, seed ^ 0x9E37, seed.rotate_left(7) | 3, seed + 11);
    for _ in 0..n {
        a = a.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ (a >> 29);
        b = b.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (b >> 31);
        c = c.wrapping_mul(0xBF58_476D_1CE4_E5B9) ^ (c >> 27);
        d = d.wrapping_mul(0x94D0_49BB_1331_11EB) ^ (d >> 30);
    }
    a ^ b ^ c ^ d
}
