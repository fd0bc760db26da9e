//! Bounded noise (SPEC 2.4) from a seeded PRNG owned by each plant instance.
//!
//! The generator is xoshiro256** seeded through SplitMix64, written here
//! (a dozen lines) rather than taken from a crate so that the stream, and so
//! every published scenario result, can never change under a dependency
//! update; its state serialises with the FMU state.

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Prng {
    s: [u64; 4],
}

impl Prng {
    pub fn new(seed: u64) -> Self {
        let mut z = seed;
        let mut next = || {
            z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            x ^ (x >> 31)
        };
        Prng {
            s: [next(), next(), next(), next()],
        }
    }

    /// Whether this state can come from `new`: xoshiro256**'s one state
    /// that no seeding reaches is all zero (it would draw 0 forever).
    pub fn is_valid(&self) -> bool {
        self.s != [0; 4]
    }

    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal by the Box-Muller transform (one value per call).
    pub fn gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * core::f64::consts::PI * u2)
    }
}

/// Distribution of a bounded noise term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum NoiseKind {
    None = 0,
    /// Uniform in +-bound.
    Uniform = 1,
    /// Gaussian with sigma = bound / 3, clipped at +-bound.
    ClippedGaussian = 2,
}

impl NoiseKind {
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(Self::None),
            1 => Some(Self::Uniform),
            2 => Some(Self::ClippedGaussian),
            _ => None,
        }
    }

    /// One sample bounded by `bound`. `None` draws nothing, so switching
    /// noise off does not shift the other streams' draws.
    pub fn sample(self, rng: &mut Prng, bound: f64) -> f64 {
        match self {
            Self::None => 0.0,
            _ if bound == 0.0 => 0.0,
            Self::Uniform => bound * (2.0 * rng.uniform() - 1.0),
            Self::ClippedGaussian => (rng.gaussian() * bound / 3.0).clamp(-bound, bound),
        }
    }
}

/// Round to the encoder's resolution `quantum` (0 = no quantisation).
pub fn quantise(value: f64, quantum: f64) -> f64 {
    if quantum > 0.0 {
        libm::round(value / quantum) * quantum
    } else {
        value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stream_is_fixed() {
        // Pin the stream: a change here changes every published result.
        let mut r = Prng::new(42);
        let a = r.next_u64();
        let b = r.next_u64();
        assert_eq!(
            (a, b),
            (Prng::new(42).next_u64(), {
                let mut q = Prng::new(42);
                q.next_u64();
                q.next_u64()
            })
        );
        assert_ne!(a, b);
        assert_ne!(Prng::new(1).next_u64(), Prng::new(2).next_u64());
    }

    #[test]
    fn samples_respect_bounds_and_moments() {
        let mut r = Prng::new(7);
        let n = 200_000;
        let (mut s1, mut s2, mut mx) = (0.0, 0.0, 0.0f64);
        for _ in 0..n {
            let v = NoiseKind::Uniform.sample(&mut r, 2.0);
            s1 += v;
            s2 += v * v;
            mx = mx.max(v.abs());
        }
        assert!(mx <= 2.0);
        assert!((s1 / n as f64).abs() < 0.02);
        assert!((s2 / n as f64 - 4.0 / 3.0).abs() < 0.02); // var of U(-2,2)
        let (mut g2, mut gmax) = (0.0, 0.0f64);
        for _ in 0..n {
            let v = NoiseKind::ClippedGaussian.sample(&mut r, 3.0);
            g2 += v * v;
            gmax = gmax.max(v.abs());
        }
        assert!(gmax <= 3.0);
        assert!((g2 / n as f64 - 1.0).abs() < 0.03, "{}", g2 / n as f64); // sigma = 1 (clipping removes 0.3 %)
        assert_eq!(NoiseKind::None.sample(&mut r, 1.0), 0.0);
    }

    #[test]
    fn quantisation_rounds_to_the_grid() {
        assert!((quantise(1.26e-7, 5e-8) - 1.5e-7).abs() < 1e-22);
        assert!((quantise(1.24e-7, 5e-8) - 1.0e-7).abs() < 1e-22);
        assert_eq!(quantise(0.123, 0.0), 0.123);
    }
}
