//! Counter-based randomness: hashes of (seed, index, dimension) instead of a
//! stateful generator, so that any design point is computed from its index
//! alone (a shard starts anywhere, nothing is stored).
//!
//! - [`mix`]: a SplitMix64 finalizer chained over its three inputs;
//! - [`uniform`]: 53 bits of a hash as a float in the open interval (0, 1);
//! - [`permute`]: Kensler's hash-based permutation of `0..l` ("Correlated
//!   Multi-Jittered Sampling", Pixar technical memo 13-01, 2013);
//! - [`owen_scramble`]: Burley's nested uniform scramble ("Practical
//!   hash-based Owen scrambling", JCGT 9(4), 2020): the Laine–Karras
//!   permutation between two bit reversals.

/// The golden-ratio increment of SplitMix64.
const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// Domain tags, XORed into the seed so that the streams of different uses
/// (LHS permutations, LHS jitter, Sobol' scrambles, Morris) are unrelated.
pub(super) const TAG_LHS_PERM: u64 = 0x4c48_5350_4552_4d31;
/// LHS jitter within a stratum.
pub(super) const TAG_LHS_JITTER: u64 = 0x4c48_534a_4954_5431;
/// Sobol' per-dimension scramble seeds.
pub(super) const TAG_SOBOL: u64 = 0x534f_424f_4c53_4331;
/// Morris starts and directions.
pub(super) const TAG_MORRIS: u64 = 0x4d4f_5252_4953_5831;
/// Morris orders of the dimensions.
pub(super) const TAG_MORRIS_ORDER: u64 = 0x4d4f_5252_4f52_4431;

/// SplitMix64's output function (Stafford's variant 13): a bijection of
/// `u64` with full avalanche.
#[inline]
fn finalize(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A 64-bit hash of `(seed, a, b)`: the SplitMix64 finalizer applied at each
/// of three nested combinations, so that for fixed other inputs it is a
/// bijection of each input.
#[inline]
pub(super) fn mix(seed: u64, a: u64, b: u64) -> u64 {
    let h = finalize(b.wrapping_add(GOLDEN));
    let h = finalize((a ^ h).wrapping_add(GOLDEN));
    finalize((seed ^ h).wrapping_add(GOLDEN))
}

/// The top 53 bits of `h` as a uniform in the open interval (0, 1):
/// `((h >> 11) + 0.5) · 2⁻⁵³`, never 0 or 1.
#[inline]
pub(super) fn uniform(h: u64) -> f64 {
    ((h >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// Kensler's permutation: the image of `i` under a pseudo-random
/// permutation of `0..l` chosen by `p` (cycle walking over the enclosing
/// power of two). `1 <= l <= 2³²`, `i < l`.
pub(super) fn permute(i: u32, l: u64, p: u32) -> u32 {
    debug_assert!((1..=1u64 << 32).contains(&l) && u64::from(i) < l);
    let mut w = (l - 1) as u32;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    let mut i = i;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | p >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if u64::from(i) < l {
            break;
        }
    }
    ((u64::from(i) + u64::from(p)) % l) as u32
}

/// The Laine–Karras permutation with Burley's constants: each output bit
/// depends only on the same and lower input bits.
#[inline(always)]
pub(super) fn laine_karras(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// Burley's Owen scramble of a 32-bit fraction: each output bit is the
/// input bit flipped by a hash of the higher bits (a nested uniform
/// scramble), so a (t, m, s)-net stays one.
#[inline]
pub(super) fn owen_scramble(x: u32, seed: u32) -> u32 {
    laine_karras(x.reverse_bits(), seed).reverse_bits()
}
