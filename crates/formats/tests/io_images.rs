//! Image files: PNG round trips, gray conversion, and the error kinds of bad input.

use formats::FormatsError;
use formats::{
    image_dims, load_gray, load_rgb, load_rgb_into, save_png_gray, save_png_gray16, save_png_rgb,
};
use imaging::{Image, ImagingError, Rect};

fn rgb_test_image(w: usize, h: usize) -> Image<[u8; 3]> {
    Image::from_fn(w, h, |x, y| {
        [(x * 37) as u8, (y * 91) as u8, (x * y + 5) as u8]
    })
    .unwrap()
}

#[test]
fn rgb_png_round_trip_and_reuse() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.png");
    let img = rgb_test_image(7, 5);
    save_png_rgb(&p, img.as_ref()).unwrap();
    assert_eq!(load_rgb(&p).unwrap(), img);
    assert_eq!(image_dims(&p).unwrap(), (7, 5));
    let mut dst = Image::new(1, 1).unwrap();
    load_rgb_into(&p, &mut dst).unwrap();
    assert_eq!(dst, img);
}

#[test]
fn saving_a_view_writes_only_the_view() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("v.png");
    let img = Image::<u8>::from_fn(9, 6, |x, y| (10 * x + y) as u8).unwrap();
    let view = img.view(Rect::new(2, 1, 4, 3)).unwrap();
    save_png_gray(&p, view).unwrap();
    let back = load_gray(&p).unwrap();
    assert_eq!(back, view.to_image());
}

#[test]
fn gray16_png_keeps_16_bits() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("g16.png");
    let img = Image::<u16>::from_fn(3, 2, |x, y| (x as u16) * 20000 + y as u16 * 7).unwrap();
    save_png_gray16(&p, img.as_ref()).unwrap();
    let back = image::open(&p).unwrap().into_luma16();
    assert_eq!(back.as_raw(), img.as_slice());
}

#[test]
fn colour_to_gray_uses_bt601_like_opencv() {
    // cv2.cvtColor(np.uint8([[[255,0,0],[0,255,0],[0,0,255],[10,20,30]]]), COLOR_RGB2GRAY)
    // gives [76, 150, 29, 18] (OpenCV 5.1.0).
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.png");
    let img = Image::from_vec(
        4,
        1,
        vec![[255, 0, 0], [0, 255, 0], [0, 0, 255], [10, 20, 30]],
    )
    .unwrap();
    save_png_rgb(&p, img.as_ref()).unwrap();
    assert_eq!(load_gray(&p).unwrap().as_slice(), &[76, 150, 29, 18]);
}

#[test]
fn missing_file_is_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let err = load_rgb(dir.path().join("nope.png")).unwrap_err();
    assert!(matches!(err, FormatsError::Io { .. }), "{err}");
}

#[test]
fn corrupt_and_truncated_pngs_are_decode_errors() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.png");
    save_png_rgb(&good, rgb_test_image(16, 16).as_ref()).unwrap();
    let bytes = std::fs::read(&good).unwrap();

    let truncated = dir.path().join("trunc.png");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let err = load_rgb(&truncated).unwrap_err();
    assert!(matches!(err, FormatsError::Decode { .. }), "{err}");

    let garbage = dir.path().join("garbage.png");
    let mut g = bytes[..8].to_vec(); // PNG signature, then noise
    g.extend((0..200u32).map(|i| (i * 7919 % 251) as u8));
    std::fs::write(&garbage, &g).unwrap();
    let err = load_gray(&garbage).unwrap_err();
    assert!(matches!(err, FormatsError::Decode { .. }), "{err}");
}

#[test]
fn zero_size_image_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("empty.pgm");
    std::fs::write(&p, b"P5\n0 0\n255\n").unwrap();
    let err = load_gray(&p).unwrap_err();
    assert!(
        matches!(
            err,
            FormatsError::Imaging(ImagingError::ZeroSize { .. }) | FormatsError::Decode { .. }
        ),
        "{err}"
    );
}

#[test]
fn writing_into_a_missing_folder_fails_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("missing").join("x.png");
    let err = save_png_gray(&p, Image::<u8>::new(2, 2).unwrap().as_ref()).unwrap_err();
    assert!(matches!(err, FormatsError::Io { .. }), "{err}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
