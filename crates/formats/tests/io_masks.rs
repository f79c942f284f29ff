//! CDnet masks and object-id masks.

use formats::FormatsError;
use formats::{
    CdnetLabel, CdnetVideo, TemporalRoi, cdnet_result_path, davis_palette, load_gray,
    merge_binary_masks, object_folders, read_cdnet_gt, read_object_ids, save_png_gray,
    save_png_rgb, write_cdnet_result, write_object_ids, write_palette_ids,
};
use imaging::Image;
use std::path::Path;

#[test]
fn cdnet_results_are_numbered_like_the_input_and_binarised() {
    let dir = tempfile::tempdir().unwrap();
    let mask = Image::from_vec(4, 1, vec![0u8, 127, 255, 3]).unwrap();
    let p = write_cdnet_result(dir.path(), 470, mask.as_ref(), false).unwrap();
    assert_eq!(p, dir.path().join("bin000470.png"));
    assert_eq!(cdnet_result_path(dir.path(), 470), p);
    assert_eq!(load_gray(&p).unwrap().as_slice(), &[0, 0, 255, 255]);
    let p = write_cdnet_result(dir.path(), 1, mask.as_ref(), true).unwrap();
    assert_eq!(load_gray(&p).unwrap().as_slice(), &[0, 127, 255, 255]);
}

#[test]
fn gt_labels() {
    for (v, l) in [
        (0, CdnetLabel::Static),
        (50, CdnetLabel::Shadow),
        (85, CdnetLabel::OutsideRoi),
        (170, CdnetLabel::Unknown),
        (255, CdnetLabel::Motion),
    ] {
        assert_eq!(CdnetLabel::from_value(v), l);
        assert_eq!(l.value(), v);
    }
    assert!(!CdnetLabel::Unknown.is_evaluated());
    assert!(CdnetLabel::Shadow.is_evaluated());
}

fn write_palette_png(path: &Path, w: u32, h: u32, indices: &[u8], palette: &[u8]) {
    let f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut enc = png::Encoder::new(f, w, h);
    enc.set_color(png::ColorType::Indexed);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_palette(palette.to_vec());
    enc.write_header()
        .unwrap()
        .write_image_data(indices)
        .unwrap();
}

#[test]
fn cdnet_video_folder() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    std::fs::write(root.join("temporalROI.txt"), "470 1700").unwrap();
    std::fs::create_dir(root.join("groundtruth")).unwrap();
    // GT as CDnet stores it: a gray palette PNG.
    let gray_pal: Vec<u8> = (0..=255u8).flat_map(|i| [i, i, i]).collect();
    write_palette_png(
        &root.join("groundtruth/gt000470.png"),
        5,
        1,
        &[0, 50, 85, 170, 255],
        &gray_pal,
    );
    let roi = image::GrayImage::from_raw(2, 1, vec![0, 255]).unwrap();
    roi.save(root.join("ROI.bmp")).unwrap();
    let v = CdnetVideo::open(root).unwrap();
    assert_eq!(
        v.temporal_roi,
        TemporalRoi {
            first: 470,
            last: 1700
        }
    );
    assert!(
        v.temporal_roi.contains(470)
            && v.temporal_roi.contains(1700)
            && !v.temporal_roi.contains(469)
    );
    assert_eq!(v.roi.as_ref().unwrap().as_slice(), &[0, 255]);
    assert_eq!(v.read_gt(470).unwrap().as_slice(), &[0, 50, 85, 170, 255]);
    assert_eq!(read_cdnet_gt(v.gt_path(470)).unwrap().width(), 5);
}

#[test]
fn temporal_roi_takes_any_white_space() {
    let r = TemporalRoi::parse(" 470\t1700\r\n", Path::new("temporalROI.txt")).unwrap();
    assert_eq!(
        r,
        TemporalRoi {
            first: 470,
            last: 1700
        }
    );
    // One frame is a valid range.
    let r = TemporalRoi::parse("5 5", Path::new("temporalROI.txt")).unwrap();
    assert!(r.contains(5) && !r.contains(4) && !r.contains(6));
}

#[test]
fn malformed_temporal_roi() {
    for text in ["470", "a b", "10 5", "1 2 3"] {
        let err = TemporalRoi::parse(text, Path::new("temporalROI.txt")).unwrap_err();
        assert!(matches!(err, FormatsError::Format { .. }), "{text}: {err}");
        assert!(err.to_string().contains("temporalROI.txt"));
    }
}

#[test]
fn davis_palette_is_the_voc_colour_map() {
    let p = davis_palette();
    assert_eq!(&p[0..3], &[0, 0, 0]);
    assert_eq!(&p[3..6], &[128, 0, 0]);
    assert_eq!(&p[6..9], &[0, 128, 0]);
    assert_eq!(&p[9..12], &[128, 128, 0]);
    assert_eq!(&p[12..15], &[0, 0, 128]);
    assert_eq!(&p[24..27], &[64, 0, 0]); // index 8
}

#[test]
fn palette_pngs_read_as_indices_not_colours() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("00000.png");
    // A palette whose colours are unrelated to the indices.
    let pal = [9u8, 9, 9, 200, 10, 10, 10, 200, 10, 1, 2, 3];
    write_palette_png(&p, 3, 2, &[0, 1, 2, 3, 2, 1], &pal);
    assert_eq!(read_object_ids(&p).unwrap().as_slice(), &[0, 1, 2, 3, 2, 1]);
}

#[test]
fn palette_ids_round_trip_with_davis_colours() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ids.png");
    let ids = Image::from_vec(3, 1, vec![0u16, 1, 2]).unwrap();
    write_palette_ids(&p, ids.as_ref()).unwrap();
    assert_eq!(read_object_ids(&p).unwrap(), ids);
    let rgb = image::open(&p).unwrap().into_rgb8();
    assert_eq!(rgb.get_pixel(1, 0).0, [128, 0, 0]);
    assert_eq!(rgb.get_pixel(2, 0).0, [0, 128, 0]);
    let too_big = Image::from_vec(1, 1, vec![256u16]).unwrap();
    assert!(matches!(
        write_palette_ids(&p, too_big.as_ref()).unwrap_err(),
        FormatsError::InvalidParameter { .. }
    ));
}

#[test]
fn gray_id_masks_8_and_16_bit() {
    let dir = tempfile::tempdir().unwrap();
    for (name, vals) in [
        ("a.png", vec![0u16, 3, 255, 7]),
        ("b.png", vec![0u16, 300, 65535, 1]),
    ] {
        let p = dir.path().join(name);
        let ids = Image::from_vec(2, 2, vals).unwrap();
        write_object_ids(&p, ids.as_ref()).unwrap();
        assert_eq!(read_object_ids(&p).unwrap(), ids);
    }
    let rgb = dir.path().join("rgb.png");
    save_png_rgb(&rgb, Image::filled(1, 1, [1u8, 2, 3]).unwrap().as_ref()).unwrap();
    assert!(matches!(
        read_object_ids(&rgb).unwrap_err(),
        FormatsError::Format { .. }
    ));
}

#[test]
fn per_object_folders_merge_into_ids() {
    let dir = tempfile::tempdir().unwrap();
    let ann = dir.path();
    for (id, vals) in [("001", [255u8, 0, 0, 0]), ("002", [0, 0, 255, 255])] {
        std::fs::create_dir(ann.join(id)).unwrap();
        save_png_gray(
            ann.join(id).join("00054.png"),
            Image::from_vec(4, 1, vals.to_vec()).unwrap().as_ref(),
        )
        .unwrap();
    }
    std::fs::create_dir(ann.join("notes")).unwrap();
    let folders = object_folders(ann).unwrap();
    assert_eq!(folders.iter().map(|f| f.0).collect::<Vec<_>>(), [1, 2]);
    let list: Vec<_> = folders
        .into_iter()
        .map(|(id, d)| (id, d.join("00054.png")))
        .collect();
    assert_eq!(merge_binary_masks(&list).unwrap().as_slice(), &[1, 0, 2, 2]);
    assert!(matches!(
        merge_binary_masks(&[]),
        Err(FormatsError::InvalidParameter { name: "masks", .. })
    ));
}

#[test]
fn roi_is_fitted_to_the_frames() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("temporalROI.txt"), "1 3\n").unwrap();
    let video = formats::CdnetVideo::open(dir.path()).unwrap();
    // No ROI.bmp: everything is inside.
    assert!(
        video
            .roi_for(3, 2)
            .unwrap()
            .as_slice()
            .iter()
            .all(|&v| v == 255)
    );
    // A 4x2 ROI (inside except column 1) for 3x3 frames: cropped in x, padded with 0 in y.
    let roi = imaging::Image::<u8>::from_fn(4, 2, |x, _| if x == 1 { 0 } else { 255 }).unwrap();
    let video = formats::CdnetVideo {
        roi: Some(roi),
        ..video
    };
    let fitted = video.roi_for(3, 3).unwrap();
    assert_eq!(fitted.as_slice(), &[255, 0, 255, 255, 0, 255, 0, 0, 0]);
}
