//! Small geometric types shared by every layer: integer regions ([`Rect`]),
//! float boxes ([`BoxF`]) and points ([`Point2`]).

use crate::error::{ImagingError, Result};

/// An integer, non-negative region of interest: top-left `(x, y)`, `width x height`.
///
/// # Example
/// ```
/// use imaging::Rect;
/// let r = Rect::new(2, 3, 4, 5);
/// assert_eq!((r.right(), r.bottom()), (6, 8));
/// assert_eq!(r.area(), 20);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Rect {
    /// Left column.
    pub x: usize,
    /// Top row.
    pub y: usize,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
}

impl Rect {
    /// A rectangle from its top-left corner and size.
    pub const fn new(x: usize, y: usize, width: usize, height: usize) -> Self {
        Rect {
            x,
            y,
            width,
            height,
        }
    }
    /// One past the last column.
    pub const fn right(&self) -> usize {
        self.x + self.width
    }
    /// One past the last row.
    pub const fn bottom(&self) -> usize {
        self.y + self.height
    }
    /// Pixel count.
    pub const fn area(&self) -> usize {
        self.width * self.height
    }
    /// Whether `(x, y)` lies inside.
    pub const fn contains(&self, x: usize, y: usize) -> bool {
        x >= self.x && y >= self.y && x < self.x + self.width && y < self.y + self.height
    }
    /// Intersection with another rectangle, `None` if they do not overlap.
    pub fn intersect(&self, other: &Rect) -> Option<Rect> {
        let x0 = self.x.max(other.x);
        let y0 = self.y.max(other.y);
        let x1 = self.right().min(other.right());
        let y1 = self.bottom().min(other.bottom());
        (x1 > x0 && y1 > y0).then(|| Rect::new(x0, y0, x1 - x0, y1 - y0))
    }
    /// Checks that the rectangle is non-empty and inside a `width x height`
    /// image, returning its top-left corner.
    ///
    /// # Errors
    /// [`ImagingError::ZeroSize`] or [`ImagingError::RoiOutOfBounds`].
    pub fn check_inside(&self, width: usize, height: usize) -> Result<(usize, usize)> {
        if self.width == 0 || self.height == 0 {
            return Err(ImagingError::ZeroSize {
                width: self.width,
                height: self.height,
            });
        }
        let fits = self.x.checked_add(self.width).is_some_and(|r| r <= width)
            && self.y.checked_add(self.height).is_some_and(|b| b <= height);
        if !fits {
            return Err(ImagingError::RoiOutOfBounds {
                x: self.x as i64,
                y: self.y as i64,
                width: self.width as i64,
                height: self.height as i64,
                image_width: width,
                image_height: height,
            });
        }
        Ok((self.x, self.y))
    }
}

/// A float box: top-left `(x, y)`, size `w x h`, in pixels with 0-based
/// coordinates (OTB's 1-based coordinates are converted at the file boundary).
///
/// # Example
/// ```
/// use imaging::BoxF;
/// let a = BoxF::new(0.0, 0.0, 10.0, 10.0);
/// let b = BoxF::new(5.0, 0.0, 10.0, 10.0);
/// assert!((a.iou(&b) - 50.0 / 150.0).abs() < 1e-6);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BoxF {
    /// Left edge.
    pub x: f32,
    /// Top edge.
    pub y: f32,
    /// Width.
    pub w: f32,
    /// Height.
    pub h: f32,
}

impl BoxF {
    /// A box from its top-left corner and size.
    pub const fn new(x: f32, y: f32, w: f32, h: f32) -> Self {
        BoxF { x, y, w, h }
    }
    /// A box of size `w x h` centred on `(cx, cy)`.
    pub fn from_center(cx: f32, cy: f32, w: f32, h: f32) -> Self {
        BoxF::new(cx - w / 2.0, cy - h / 2.0, w, h)
    }
    /// Centre point.
    pub fn center(&self) -> (f32, f32) {
        (self.x + self.w / 2.0, self.y + self.h / 2.0)
    }
    /// Area (0 for degenerate boxes).
    pub fn area(&self) -> f32 {
        self.w.max(0.0) * self.h.max(0.0)
    }
    /// Intersection over union; 0 when either box is empty.
    pub fn iou(&self, other: &BoxF) -> f32 {
        let ix = (self.x + self.w).min(other.x + other.w) - self.x.max(other.x);
        let iy = (self.y + self.h).min(other.y + other.h) - self.y.max(other.y);
        let inter = ix.max(0.0) * iy.max(0.0);
        let union = self.area() + other.area() - inter;
        if union > 0.0 { inter / union } else { 0.0 }
    }
    /// The integer rectangle covering the box, clipped to a `width x height`
    /// image; `None` when nothing of it is inside.
    pub fn to_rect_clipped(&self, width: usize, height: usize) -> Option<Rect> {
        let x0 = self.x.floor().max(0.0);
        let y0 = self.y.floor().max(0.0);
        let x1 = (self.x + self.w).ceil().min(width as f32);
        let y1 = (self.y + self.h).ceil().min(height as f32);
        (x1 > x0 && y1 > y0).then(|| {
            Rect::new(
                x0 as usize,
                y0 as usize,
                (x1 - x0) as usize,
                (y1 - y0) as usize,
            )
        })
    }
}

impl From<Rect> for BoxF {
    fn from(r: Rect) -> Self {
        BoxF::new(r.x as f32, r.y as f32, r.width as f32, r.height as f32)
    }
}

/// A point in image coordinates (x right, y down, pixel centres at integers).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Point2 {
    /// Column.
    pub x: f32,
    /// Row.
    pub y: f32,
}

impl Point2 {
    /// A point.
    pub const fn new(x: f32, y: f32) -> Self {
        Point2 { x, y }
    }
    /// Euclidean distance to another point.
    pub fn distance(&self, other: &Point2) -> f32 {
        (self.x - other.x).hypot(self.y - other.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iou_of_disjoint_and_identical_boxes() {
        let a = BoxF::new(0.0, 0.0, 4.0, 4.0);
        assert_eq!(a.iou(&BoxF::new(10.0, 10.0, 2.0, 2.0)), 0.0);
        assert_eq!(a.iou(&a), 1.0);
        assert_eq!(a.iou(&BoxF::new(0.0, 0.0, 0.0, 0.0)), 0.0);
    }

    #[test]
    fn rect_intersection() {
        let a = Rect::new(0, 0, 5, 5);
        assert_eq!(
            a.intersect(&Rect::new(3, 4, 5, 5)),
            Some(Rect::new(3, 4, 2, 1))
        );
        assert_eq!(a.intersect(&Rect::new(5, 0, 1, 1)), None);
    }

    #[test]
    fn clipping_boxes_to_the_image() {
        let b = BoxF::new(-2.5, 3.2, 5.0, 100.0);
        assert_eq!(b.to_rect_clipped(10, 20), Some(Rect::new(0, 3, 3, 17)));
        assert_eq!(BoxF::new(20.0, 0.0, 1.0, 1.0).to_rect_clipped(10, 10), None);
    }
}
