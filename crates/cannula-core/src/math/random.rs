//! Counter-based pseudo-random numbers: the value for (seed, index) is a pure function, so any
//! row of a study can be regenerated alone and shards of a study are independent of how many
//! there are. SplitMix64's finaliser (Steele, Lea and Flood, *Fast splittable pseudorandom number
//! generators*, OOPSLA 2014) on a Weyl sequence: a fixed, documented stream that no dependency
//! update can change.

const GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The `k`-th 64-bit value of the stream `seed`.
pub fn bits(seed: u64, k: u64) -> u64 {
    mix(mix(seed).wrapping_add(k.wrapping_add(1).wrapping_mul(GAMMA)))
}

/// The `k`-th value of the stream `seed`, uniform in [0, 1) (53 bits).
pub fn unit(seed: u64, k: u64) -> f64 {
    (bits(seed, k) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mean, variance and neighbour correlation of 10⁵ draws match U(0, 1) (1/2, 1/12, 0)
    /// within 5 standard errors; distinct seeds give distinct streams.
    #[test]
    fn uniform_and_independent() {
        let n = 100_000u64;
        let x: Vec<f64> = (0..n).map(|k| unit(7, k)).collect();
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        let corr = x.windows(2).map(|w| (w[0] - 0.5) * (w[1] - 0.5)).sum::<f64>() / (n as f64 * var);
        let se = (1.0 / n as f64).sqrt();
        assert!((mean - 0.5).abs() < 5.0 * se * (1.0f64 / 12.0).sqrt(), "mean {mean}");
        assert!((var - 1.0 / 12.0).abs() < 5.0 * se * 0.075, "variance {var}");
        assert!(corr.abs() < 5.0 * se, "lag-1 correlation {corr}");
        assert!(x.iter().all(|v| (0.0..1.0).contains(v)));
        assert_ne!(bits(7, 0), bits(8, 0));
    }
}
