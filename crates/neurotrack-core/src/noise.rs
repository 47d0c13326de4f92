//! Stateless pseudo-random numbers: a hash of `(seed, index, channel)`.
//!
//! Used where a random signal must be a pure function of time (disturbance noise, measurement
//! noise), so that results do not depend on evaluation order, thread count or RK4 stages.

/// SplitMix64 finaliser.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A uniform number in `[0, 1)` determined by `(seed, index, channel)`.
#[inline]
pub fn uniform01(seed: u64, index: u64, channel: u64) -> f64 {
    let h = mix(seed ^ mix(index.wrapping_add(0x9e37_79b9_7f4a_7c15) ^ mix(channel)));
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal number determined by `(seed, index, channel)` (Box-Muller).
#[inline]
pub fn normal(seed: u64, index: u64, channel: u64) -> f64 {
    let u1 = 1.0 - uniform01(seed, index, 2 * channel);
    let u2 = uniform01(seed, index, 2 * channel + 1);
    crate::math::sqrt(-2.0 * crate::math::ln(u1))
        * crate::math::cos(2.0 * core::f64::consts::PI * u2)
}
