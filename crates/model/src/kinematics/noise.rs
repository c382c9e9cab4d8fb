//! The Monte Carlo noise's random numbers: a counter-based generator, so each number is a pure
//! function of its key (seed, sample, step, wheel) and not of thread order or of which path
//! (CPU threads in f64, or the GPU compute pass in f32) asks for it.
//!
//! The integer hash is Jarzynski and Olano's `pcg4d` ("Hash Functions for GPU Rendering",
//! JCGT 2020): a 4-lane LCG step, then lanes mixed by wrapping 32-bit multiplies and one
//! xor-shift, twice. `shaders/monte_carlo.wgsl` has the same function, bit for bit (a test on
//! lavapipe compares the two). A normal deviate is one Box-Muller cosine branch of two uniforms
//! made from the hash's first two lanes. Pure math: imports nothing else of the crate.

/// `pcg4d`: four 32-bit words in, four well-mixed 32-bit words out (wrapping arithmetic).
pub fn pcg4d(key: [u32; 4]) -> [u32; 4] {
    let mut v = key.map(|x| x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223));
    let mix = |v: &mut [u32; 4]| {
        v[0] = v[0].wrapping_add(v[1].wrapping_mul(v[3]));
        v[1] = v[1].wrapping_add(v[2].wrapping_mul(v[0]));
        v[2] = v[2].wrapping_add(v[0].wrapping_mul(v[1]));
        v[3] = v[3].wrapping_add(v[1].wrapping_mul(v[2]));
    };
    mix(&mut v);
    for x in &mut v {
        *x ^= *x >> 16;
    }
    mix(&mut v);
    v
}

/// The key of the noise on `wheel` during step `step` (0-based, counted over the whole run) of
/// Monte Carlo sample `sample`, under `seed`. The seed goes in through [`seed_word`]: pcg4d
/// carries a key's high bits into few output bits (multiplies only move bits up), and sample,
/// step and wheel stay small, while a seed may differ in any bit.
pub fn noise_key(seed: u32, sample: u32, step: u32, wheel: u32) -> [u32; 4] {
    [sample, step, wheel, seed_word(seed)]
}

/// The seed's key word: O'Neill's PCG output permutation of one LCG step ("pcg_hash"), which
/// makes every bit of the seed reach the low bits.
pub fn seed_word(seed: u32) -> u32 {
    let state = seed.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// Two uniforms from a hash: the first in (0, 1] (so its logarithm is finite), the second in
/// [0, 1), each with 24 bits, exact in f32 as well as f64.
pub fn uniforms(h: [u32; 4]) -> (f64, f64) {
    const SCALE: f64 = 1.0 / (1u32 << 24) as f64;
    (
        f64::from((h[0] >> 8) + 1) * SCALE,
        f64::from(h[1] >> 8) * SCALE,
    )
}

/// A standard normal deviate for `key`: Box-Muller, sqrt(-2 ln u1) cos(2 pi u2).
pub fn standard_normal(key: [u32; 4]) -> f64 {
    let (u1, u2) = uniforms(pcg4d(key));
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_flipped_key_bit_flips_about_half_the_bits_the_normals_use() {
        // Avalanche over the bits a run can vary (sample < 2^17, step < 2^23, wheel < 2^4, and
        // every bit of the seed, through `seed_word`) and the 48 output bits the uniforms take
        // (the top 24 of lanes 0 and 1): an ideal hash flips 24 of them on average, and no
        // single bit's mean falls below 20 (pcg4d alone gives 15.9 for the seed's bit 31).
        let used = [17, 23, 4, 32];
        let mut worst = f64::MAX;
        let mut total = 0.0;
        let mut bits = 0.0;
        for (lane, &width) in used.iter().enumerate() {
            for bit in 0..width {
                let mut flips = 0u64;
                for i in 0..2000u32 {
                    let mut parts = [
                        i % 100_000,
                        i * 7 % 5_000_000,
                        i % 3,
                        i.wrapping_mul(2_654_435_761),
                    ];
                    let key = noise_key(parts[3], parts[0], parts[1], parts[2]);
                    parts[lane] ^= 1 << bit;
                    let k = noise_key(parts[3], parts[0], parts[1], parts[2]);
                    let (h, g) = (pcg4d(key), pcg4d(k));
                    flips += u64::from(
                        ((h[0] ^ g[0]) >> 8).count_ones() + ((h[1] ^ g[1]) >> 8).count_ones(),
                    );
                }
                let mean = flips as f64 / 2000.0;
                worst = worst.min(mean);
                total += mean;
                bits += 1.0;
            }
        }
        let mean = total / bits;
        assert!((mean - 24.0).abs() < 1.0, "mean flipped bits {mean}");
        assert!(worst > 20.0, "worst key bit {worst} (mean {mean})");
    }

    #[test]
    fn normals_have_unit_moments_and_neighbouring_keys_are_uncorrelated() {
        // 200,000 deviates: the mean's standard error is 0.0022, the variance's 0.0032,
        // the lag-one correlation's 0.0022; the bounds are five of those.
        let n = 200_000u32;
        let z: Vec<f64> = (0..n)
            .map(|i| standard_normal(noise_key(7, i / 1000, i % 1000, 1)))
            .collect();
        let mean = z.iter().sum::<f64>() / f64::from(n);
        let var = z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / f64::from(n - 1);
        let lag: f64 = z.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / f64::from(n - 1);
        assert!(mean.abs() < 0.011, "mean {mean}");
        assert!((var - 1.0).abs() < 0.016, "variance {var}");
        assert!(lag.abs() < 0.011, "lag-one correlation {lag}");
        // The two wheels of one step are independent too.
        let cross: f64 = (0..n)
            .map(|i| {
                standard_normal(noise_key(0, i, 3, 0)) * standard_normal(noise_key(0, i, 3, 1))
            })
            .sum::<f64>()
            / f64::from(n);
        assert!(cross.abs() < 0.011, "cross-wheel correlation {cross}");
        // The fourth moment of a normal is 3 (its standard error here is about 0.02).
        let m4 = z.iter().map(|x| x.powi(4)).sum::<f64>() / f64::from(n);
        assert!((m4 - 3.0).abs() < 0.1, "fourth moment {m4}");
    }

    #[test]
    fn uniforms_stay_inside_their_intervals() {
        assert_eq!(uniforms([0, 0, 0, 0]), (1.0 / 16_777_216.0, 0.0));
        let (u1, u2) = uniforms([u32::MAX; 4]);
        assert_eq!(u1, 1.0);
        assert!(u2 < 1.0);
    }
}
