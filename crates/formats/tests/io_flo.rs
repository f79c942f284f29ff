//! Middlebury `.flo` and KITTI flow PNGs.

use formats::FormatsError;
use formats::{FLOW_UNKNOWN, read_flo, read_kitti_flow, write_flo, write_kitti_flow};
use imaging::flow_field::{UNKNOWN_FLOW_THRESH, is_unknown};
use imaging::{FlowField, Image};
use proptest::prelude::*;

fn flo_bytes(w: i32, h: i32, vals: &[f32]) -> Vec<u8> {
    let mut b = b"PIEH".to_vec();
    b.extend_from_slice(&w.to_le_bytes());
    b.extend_from_slice(&h.to_le_bytes());
    for v in vals {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b
}

#[test]
fn reads_a_hand_made_file_row_major_interleaved() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.flo");
    // 3x2: pixel (x, y) holds (x + 10 y, -x).
    let vals = [
        0.0, 0.0, 1.0, -1.0, 2.0, -2.0, 10.0, 0.0, 11.0, -1.0, 1e10, 1e10,
    ];
    std::fs::write(&p, flo_bytes(3, 2, &vals)).unwrap();
    let f = read_flo(&p).unwrap();
    assert_eq!(f.dims(), (3, 2));
    assert_eq!(f.get(2, 0), [2.0, -2.0]);
    assert_eq!(f.get(1, 1), [11.0, -1.0]);
    assert!(is_unknown(f.get(2, 1)));
    assert!(!is_unknown(f.get(0, 0)));
}

#[test]
fn magic_is_the_float_202021_25() {
    assert_eq!(202021.25f32.to_le_bytes(), *b"PIEH");
}

#[test]
fn bad_files_are_format_errors() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("wrong magic", {
            let mut b = flo_bytes(1, 1, &[0.0, 0.0]);
            b[0] = b'X';
            b
        }),
        ("truncated body", flo_bytes(2, 2, &[0.0; 7])),
        ("trailing data", flo_bytes(1, 1, &[0.0; 3])),
        ("short header", b"PIEH\x01\x00".to_vec()),
        ("zero width", flo_bytes(0, 5, &[])),
        ("negative height", flo_bytes(4, -1, &[])),
        ("absurd size", flo_bytes(i32::MAX, i32::MAX, &[0.0; 2])),
    ];
    for (what, bytes) in cases {
        let p = dir.path().join("bad.flo");
        std::fs::write(&p, bytes).unwrap();
        let err = read_flo(&p).unwrap_err();
        assert!(matches!(err, FormatsError::Format { .. }), "{what}: {err}");
    }
    let err = read_flo(dir.path().join("missing.flo")).unwrap_err();
    assert!(matches!(err, FormatsError::Io { .. }));
}

#[test]
fn written_file_has_the_documented_layout() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("w.flo");
    let f: FlowField = Image::from_vec(2, 1, vec![[1.5, -2.0], [FLOW_UNKNOWN, 0.25]]).unwrap();
    write_flo(&p, f.as_ref()).unwrap();
    assert_eq!(
        std::fs::read(&p).unwrap(),
        flo_bytes(2, 1, &[1.5, -2.0, 1e10, 0.25])
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn flo_round_trip_is_identity(w in 1usize..9, h in 1usize..9, seed in any::<u64>(),
                                  vals in proptest::collection::vec(-1e6f32..1e6, 128)) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("r.flo");
        let f = Image::from_fn(w, h, |x, y| {
            let i = (x + y * w + seed as usize) % 64;
            [vals[2 * i], vals[2 * i + 1]]
        }).unwrap();
        write_flo(&p, f.as_ref()).unwrap();
        let back = read_flo(&p).unwrap();
        prop_assert_eq!(back, f);
    }
}

#[test]
fn kitti_png_decodes_as_the_devkit_says() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("000000_10.png");
    // Written independently with the image crate: 2x1 16-bit RGB.
    let raw: Vec<u16> = vec![32768 + 128, 32768 - 32, 1, 40000, 1234, 0];
    let buf = image::ImageBuffer::<image::Rgb<u16>, _>::from_raw(2, 1, raw).unwrap();
    buf.save(&p).unwrap();
    let f = read_kitti_flow(&p).unwrap();
    assert_eq!(f.get(0, 0), [2.0, -0.5]);
    assert!(is_unknown(f.get(1, 0)));
    assert_eq!(f.get(1, 0), [FLOW_UNKNOWN, FLOW_UNKNOWN]);
}

#[test]
fn kitti_round_trip_at_1_64_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("k.png");
    let f: FlowField = Image::from_fn(5, 3, |x, y| {
        if x == 4 {
            [FLOW_UNKNOWN, FLOW_UNKNOWN]
        } else {
            [x as f32 * 3.3 - 5.0, y as f32 * -0.77]
        }
    })
    .unwrap();
    write_kitti_flow(&p, f.as_ref()).unwrap();
    let back = read_kitti_flow(&p).unwrap();
    for (a, b) in f.as_slice().iter().zip(back.as_slice()) {
        assert_eq!(is_unknown(*a), is_unknown(*b));
        if !is_unknown(*a) {
            assert!((a[0] - b[0]).abs() <= 1.0 / 128.0 && (a[1] - b[1]).abs() <= 1.0 / 128.0);
        }
    }
}

/// The KITTI writer marks a pixel valid exactly when the shared predicate
/// calls it known: Middlebury's threshold is `> 1e9`, so 1e9 itself is
/// written as a (saturated) valid vector and the next float up as invalid.
#[test]
fn kitti_writer_uses_the_middlebury_threshold() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("edge.png");
    let above = f32::from_bits(UNKNOWN_FLOW_THRESH.to_bits() + 1);
    let f: FlowField = Image::from_vec(
        3,
        1,
        vec![
            [UNKNOWN_FLOW_THRESH, 0.0],
            [0.0, -above],
            [-UNKNOWN_FLOW_THRESH, 1.0],
        ],
    )
    .unwrap();
    write_kitti_flow(&p, f.as_ref()).unwrap();
    let back = read_kitti_flow(&p).unwrap();
    // Valid, saturated at (65535 - 2^15) / 64 = 511.98 px.
    assert_eq!(back.get(0, 0), [(65535.0 - 32768.0) / 64.0, 0.0]);
    assert!(is_unknown(back.get(1, 0)));
    assert_eq!(back.get(2, 0), [-512.0, 1.0]);
}

#[test]
fn kitti_reader_rejects_8_bit_pngs() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("k8.png");
    formats::save_png_rgb(&p, Image::filled(2, 2, [1u8, 2, 3]).unwrap().as_ref()).unwrap();
    assert!(matches!(
        read_kitti_flow(&p).unwrap_err(),
        FormatsError::Format { .. }
    ));
}
