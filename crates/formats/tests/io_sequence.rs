//! Frame sequences: folders, printf patterns, Y4M, ffmpeg dispatch, and their errors.

use formats::FormatsError;
use std::io::Write;
use std::path::Path;

use formats::{
    FfmpegOptions, FfmpegSource, FileListSource, FramePattern, FrameSource, PatternSource,
    Y4mChroma, Y4mFileWriter, Y4mReader, Y4mSource, Y4mWriteOptions, YuvRange, open_sequence,
    save_png_gray, save_png_rgb,
};
use imaging::{Image, ImagingError, Rgb8};

fn frame(w: usize, h: usize, k: u8) -> Image<Rgb8> {
    Image::from_fn(w, h, |x, y| [k, (x * 13) as u8, (y * 29) as u8 ^ k]).unwrap()
}

fn collect(src: &mut dyn FrameSource) -> formats::Result<Vec<(u64, String, Image<Rgb8>)>> {
    let mut out = vec![];
    let mut f = Image::new(1, 1)?;
    while let Some(m) = src.next_into(&mut f)? {
        assert_eq!(m.index, out.len());
        out.push((m.number_or_index(), m.name, f.clone()));
    }
    Ok(out)
}

#[test]
fn folder_is_sorted_by_name_and_skips_non_images() {
    let dir = tempfile::tempdir().unwrap();
    for k in [3u8, 1, 2] {
        save_png_rgb(
            dir.path().join(format!("in{:06}.png", 468 + k as u64)),
            frame(5, 4, k).as_ref(),
        )
        .unwrap();
    }
    std::fs::write(dir.path().join("notes.txt"), "x").unwrap();
    std::fs::create_dir(dir.path().join("sub.png")).unwrap();
    let mut src = open_sequence(dir.path()).unwrap();
    assert_eq!((src.dims(), src.len_hint()), ((5, 4), Some(3)));
    let frames = collect(&mut src).unwrap();
    let numbers: Vec<u64> = frames.iter().map(|f| f.0).collect();
    assert_eq!(numbers, [469, 470, 471]);
    assert_eq!(frames[1].1, "in000470.png");
    for (i, f) in frames.iter().enumerate() {
        assert_eq!(f.2, frame(5, 4, i as u8 + 1));
    }
}

#[test]
fn gray_frames_from_a_folder() {
    let dir = tempfile::tempdir().unwrap();
    let g = Image::<u8>::from_fn(3, 2, |x, y| (x * 50 + y) as u8).unwrap();
    save_png_gray(dir.path().join("a.png"), g.as_ref()).unwrap();
    let mut src = FileListSource::folder(dir.path()).unwrap();
    let (mut gray, mut scratch) = (Image::new(1, 1).unwrap(), Image::new(1, 1).unwrap());
    let meta = src
        .next_gray_into(&mut gray, &mut scratch)
        .unwrap()
        .unwrap();
    assert_eq!(meta.number, None);
    assert_eq!(gray, g);
    assert!(
        src.next_gray_into(&mut gray, &mut scratch)
            .unwrap()
            .is_none()
    );
}

#[test]
fn frame_changing_size_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    save_png_rgb(dir.path().join("f1.png"), frame(6, 4, 0).as_ref()).unwrap();
    save_png_rgb(dir.path().join("f2.png"), frame(6, 5, 0).as_ref()).unwrap();
    let mut src = open_sequence(dir.path()).unwrap();
    let err = collect(&mut src).unwrap_err();
    match err {
        FormatsError::Imaging(ImagingError::FrameSizeChanged {
            index,
            expected,
            actual,
        }) => {
            assert_eq!((index, expected, actual), (1, (6, 4), (6, 5)));
        }
        other => panic!("{other}"),
    }
}

#[test]
fn empty_folder_is_an_empty_sequence() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("readme.txt"), "no frames").unwrap();
    let err = open_sequence(dir.path()).err().unwrap();
    assert!(matches!(err, FormatsError::EmptySequence { .. }), "{err}");
}

#[test]
fn missing_path_is_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let err = open_sequence(dir.path().join("nothing")).err().unwrap();
    assert!(matches!(err, FormatsError::Io { .. }), "{err}");
}

fn write_pattern_frames(
    dir: &Path,
    fmt: impl Fn(u64) -> String,
    indices: impl Iterator<Item = u64>,
) {
    for i in indices {
        save_png_rgb(dir.join(fmt(i)), frame(4, 3, i as u8).as_ref()).unwrap();
    }
}

#[test]
fn pattern_detects_zero_based_start() {
    let dir = tempfile::tempdir().unwrap();
    write_pattern_frames(dir.path(), |i| format!("{i:04}.png"), 0..4);
    let pat = format!("{}/%04d.png", dir.path().display());
    let mut src = open_sequence(&pat).unwrap();
    assert_eq!(src.len_hint(), Some(4));
    let nums: Vec<u64> = collect(&mut src).unwrap().iter().map(|f| f.0).collect();
    assert_eq!(nums, [0, 1, 2, 3]);
}

#[test]
fn pattern_detects_one_based_start_and_stops_at_first_gap() {
    let dir = tempfile::tempdir().unwrap();
    // 1, 2, 3 then a gap at 4, then 5 which must not be read.
    write_pattern_frames(
        dir.path(),
        |i| format!("in{i:06}.png"),
        [1, 2, 3, 5].into_iter(),
    );
    let pat = format!("{}/in%06d.png", dir.path().display());
    let mut src = PatternSource::open(&pat).unwrap();
    assert_eq!(src.next_number(), 1);
    let frames = collect(&mut src).unwrap();
    let nums: Vec<u64> = frames.iter().map(|f| f.0).collect();
    assert_eq!(nums, [1, 2, 3]);
    assert_eq!(frames[0].2, frame(4, 3, 1));
    assert_eq!(frames[2].1, "in000003.png");
}

#[test]
fn pattern_finds_a_later_start_and_unpadded_numbers() {
    let dir = tempfile::tempdir().unwrap();
    write_pattern_frames(dir.path(), |i| format!("f{i}.png"), 54..57);
    let p = FramePattern::parse(&format!("{}/f%d.png", dir.path().display())).unwrap();
    assert_eq!(p.first_index(), Some(54));
}

#[test]
fn pattern_without_files_is_an_empty_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let err = open_sequence(format!("{}/%05d.jpg", dir.path().display()))
        .err()
        .unwrap();
    assert!(matches!(err, FormatsError::EmptySequence { .. }), "{err}");
}

#[test]
fn ffmpeg_missing_from_path_is_tool_missing() {
    let dir = tempfile::tempdir().unwrap();
    let video = dir.path().join("clip.mp4");
    std::fs::write(&video, b"not really a video").unwrap();
    let opts = FfmpegOptions::with_search_path(dir.path().join("empty-bin"));
    let err = FfmpegSource::open_with(&video, &opts).unwrap_err();
    assert!(
        matches!(err, FormatsError::ToolMissing { tool: "ffmpeg", .. }),
        "{err}"
    );
    assert!(err.to_string().contains("ffmpeg"));
}

// ---------- Y4M ----------

fn y4m_bytes(header: &str, frames: &[&[u8]]) -> Vec<u8> {
    let mut v = format!("{header}\n").into_bytes();
    for f in frames {
        v.extend_from_slice(b"FRAME\n");
        v.extend_from_slice(f);
    }
    v
}

fn decode_all(bytes: &[u8]) -> formats::Result<Vec<Image<Rgb8>>> {
    let mut r = Y4mReader::new(bytes, "mem.y4m")?;
    Ok(collect(&mut r)?.into_iter().map(|f| f.2).collect())
}

#[test]
fn y4m_limited_range_decodes_to_hand_values() {
    // 2x2 C420: Y = 16 (black), 235 (white), 126, 126; neutral chroma.
    let planes = [16u8, 235, 126, 126, 128, 128];
    let out = decode_all(&y4m_bytes(
        "YUV4MPEG2 W2 H2 F25:1 It A0:0 C420paldv",
        &[&planes],
    ))
    .unwrap();
    assert_eq!(out.len(), 1);
    // 1.164383 * (126 - 16) = 128.08 -> 128.
    let g: Vec<u8> = out[0].as_slice().iter().map(|p| p[0]).collect();
    assert_eq!(g, [0, 255, 128, 128]);
    assert!(
        out[0]
            .as_slice()
            .iter()
            .all(|p| p[0] == p[1] && p[1] == p[2])
    );
}

#[test]
fn y4m_full_range_chroma_matches_bt601() {
    // 1x1 C444 full range: Y=100, Cb=150, Cr=90.
    // R = 100 + 1.402*(-38) = 46.72 -> 47; G = 100 - 0.344136*22 - 0.714136*(-38) = 119.57 -> 120;
    // B = 100 + 1.772*22 = 138.98 -> 139.
    let out = decode_all(&y4m_bytes(
        "YUV4MPEG2 W1 H1 C444 XCOLORRANGE=FULL",
        &[&[100, 150, 90]],
    ))
    .unwrap();
    assert_eq!(out[0].get(0, 0), [47, 120, 139]);
}

#[test]
fn y4m_mono_and_422_layouts() {
    let out = decode_all(&y4m_bytes(
        "YUV4MPEG2 W3 H1 Cmono XCOLORRANGE=FULL",
        &[&[1, 2, 3], &[4, 5, 6]],
    ))
    .unwrap();
    assert_eq!(out.len(), 2);
    assert_eq!(out[1].as_slice(), &[[4, 4, 4], [5, 5, 5], [6, 6, 6]]);
    // 3x1 C422: chroma 2x1; Cr = 228 on the second chroma sample only affects pixel 2.
    let planes = [50u8, 50, 50, 128, 128, 128, 228];
    let out = decode_all(&y4m_bytes(
        "YUV4MPEG2 W3 H1 C422 XCOLORRANGE=FULL",
        &[&planes],
    ))
    .unwrap();
    assert_eq!(out[0].get(0, 0), [50, 50, 50]);
    assert_eq!(out[0].get(1, 0), [50, 50, 50]);
    // R = 50 + 1.402 * 100 = 190.2 -> 190; G = 50 - 71.41 -> 0; B = 50.
    assert_eq!(out[0].get(2, 0), [190, 0, 50]);
}

#[test]
fn y4m_bad_input_is_format_error() {
    for bytes in [
        b"YUV4MPEG3 W2 H2\n".to_vec(),
        b"YUV4MPEG2 W2\n".to_vec(),
        b"YUV4MPEG2 W2 H2 C420p10\n".to_vec(),
        y4m_bytes("YUV4MPEG2 W2 H2 C444", &[&[1, 2, 3]]), // truncated frame
        b"YUV4MPEG2 W1 H1 C444\nFRAMX\n123".to_vec(),
    ] {
        let err = decode_all(&bytes).unwrap_err();
        assert!(matches!(err, FormatsError::Format { .. }), "{err}");
    }
}

#[test]
fn y4m_file_round_trip_444_and_420() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (7, 5); // odd sizes exercise the partial 2x2 chroma blocks
    let frames: Vec<Image<Rgb8>> = (0..3).map(|k| frame(w, h, 40 * k + 20)).collect();
    for (chroma, range, name) in [
        (Y4mChroma::C444, YuvRange::Full, "full444.y4m"),
        (Y4mChroma::C444, YuvRange::Limited, "lim444.y4m"),
        (Y4mChroma::C420, YuvRange::Full, "full420.y4m"),
    ] {
        let path = dir.path().join(name);
        let mut wr =
            Y4mFileWriter::create(&path, w, h, Y4mWriteOptions::new(chroma, range)).unwrap();
        for f in &frames {
            wr.write_frame(f.as_ref()).unwrap();
        }
        assert!(!path.exists(), "visible before finish");
        wr.finish().unwrap();
        let mut src = open_sequence(&path).unwrap();
        assert_eq!((src.dims(), src.len_hint()), ((w, h), Some(3)));
        let back = collect(&mut src).unwrap();
        assert_eq!(back.len(), 3);
        for (a, b) in frames.iter().zip(&back) {
            let max_diff = a
                .as_slice()
                .iter()
                .zip(b.2.as_slice())
                .flat_map(|(p, q)| (0..3).map(move |c| p[c].abs_diff(q[c])))
                .max()
                .unwrap();
            let tol = match (chroma, range) {
                (Y4mChroma::C444, YuvRange::Full) => 2,
                (Y4mChroma::C444, _) => 3,
                _ => 200, // 4:2:0 loses chroma detail; checked on flat frames below
            };
            assert!(max_diff <= tol, "{name}: max diff {max_diff}");
        }
    }
    // 4:2:0 is near-lossless on frames without chroma detail.
    let flat = Image::filled(5, 3, [30u8, 160, 220]).unwrap();
    let path = dir.path().join("flat.y4m");
    let mut wr = Y4mFileWriter::create(&path, 5, 3, Y4mWriteOptions::default()).unwrap();
    wr.write_frame(flat.as_ref()).unwrap();
    wr.finish().unwrap();
    let mut src = Y4mSource::open(&path).unwrap();
    assert_eq!(src.header().chroma, Y4mChroma::C420);
    let mut back = Image::new(1, 1).unwrap();
    src.next_into(&mut back).unwrap().unwrap();
    assert!(back.as_slice().iter().all(|p| {
        p.iter()
            .zip([30u8, 160, 220])
            .all(|(&a, b)| a.abs_diff(b) <= 3)
    }));
}

#[test]
fn y4m_writer_dropped_without_finish_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.y4m");
    {
        let mut wr = Y4mFileWriter::create(&path, 2, 2, Y4mWriteOptions::default()).unwrap();
        wr.write_frame(frame(2, 2, 1).as_ref()).unwrap();
        let err = wr.write_frame(frame(3, 2, 1).as_ref()).unwrap_err();
        assert!(matches!(
            err,
            FormatsError::Imaging(ImagingError::SizeMismatch { .. })
        ));
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn y4m_header_written_is_standard() {
    let mut w = formats::Y4mWriter::new(Vec::new(), 4, 2, Y4mWriteOptions::default()).unwrap();
    w.write_frame(frame(4, 2, 0).as_ref()).unwrap();
    let bytes = w.into_inner().unwrap();
    let header_end = bytes.iter().position(|&b| b == b'\n').unwrap();
    assert_eq!(
        &bytes[..header_end],
        b"YUV4MPEG2 W4 H2 F30:1 Ip A1:1 C420jpeg XCOLORRANGE=LIMITED"
    );
    // header + "FRAME\n" + 8 luma + 2 * 2x1 chroma
    assert_eq!(bytes.len(), header_end + 1 + 6 + 8 + 4);
    let mut sink = Vec::new();
    sink.write_all(&bytes).unwrap();
    assert_eq!(decode_all(&sink).unwrap().len(), 1);
}
