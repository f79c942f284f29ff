//! Pixel types: what an [`Image`](crate::Image) can hold.
//!
//! A pixel is a plain-old-data value (`bytemuck::Pod`), so a row of
//! `[u8; 3]` can be reinterpreted as a row of `u8` channels without copying
//! ([`channels`]) and kernels can run over channel slices the compiler vectorises.

/// A pixel: `CHANNELS` values of type `Channel`, plain old data.
pub trait Pixel:
    bytemuck::Pod + Default + PartialEq + Send + Sync + std::fmt::Debug + 'static
{
    /// The scalar type of one channel.
    type Channel: bytemuck::Pod + Default + PartialEq + Send + Sync + std::fmt::Debug + 'static;
    /// Number of channels.
    const CHANNELS: usize;
}

macro_rules! scalar_pixel {
    ($($t:ty),*) => {$(
        impl Pixel for $t {
            type Channel = $t;
            const CHANNELS: usize = 1;
        }
        impl<const N: usize> Pixel for [$t; N]
        where
            [$t; N]: bytemuck::Pod + Default,
        {
            type Channel = $t;
            const CHANNELS: usize = N;
        }
    )*};
}
scalar_pixel!(u8, u16, i16, u32, i32, f32, f64);

/// 8-bit RGB pixel.
pub type Rgb8 = [u8; 3];
/// 8-bit RGBA pixel.
pub type Rgba8 = [u8; 4];
/// Float RGB pixel (0..255 scale unless stated).
pub type RgbF32 = [f32; 3];
/// A flow vector `(u, v)` in pixels.
pub type FlowVec = [f32; 2];

/// A row of pixels seen as a row of channels (`[u8; 3]` x n -> `u8` x 3n).
#[inline]
pub fn channels<P: Pixel>(row: &[P]) -> &[P::Channel] {
    bytemuck::cast_slice(row)
}

/// A mutable row of pixels seen as a row of channels.
#[inline]
pub fn channels_mut<P: Pixel>(row: &mut [P]) -> &mut [P::Channel] {
    bytemuck::cast_slice_mut(row)
}
