//! Helpers shared by the crate's unit tests.

use crate::Image;

/// A seeded xorshift32 noise image: every pixel an independent-looking byte,
/// the same bytes for the same `(w, h, seed)` on every platform.
pub(crate) fn noise_u8(w: usize, h: usize, seed: u32) -> Image<u8> {
    let mut s = seed.wrapping_mul(2654435761).wrapping_add(1) | 1;
    Image::from_fn(w, h, |_, _| {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        (s >> 24) as u8
    })
    .expect("test images are non-empty")
}
