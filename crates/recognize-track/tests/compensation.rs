//! Motion compensation of eq 7's memory, the flow hold and the
//! object-versus-background presence support: what each must do, on
//! hand-made scenes with a known flow.

use flow::FlowError;
use flow::dense::DenseFlow;
use imaging::{FlowVec, Image, ImageMut, ImageRef, Rgb8};
use recognize_track::{
    Acceptance, Eq7, MotionModel, Planes, Predictive, PredictiveParams, PresenceParams,
    RecognizeTrack, StaticRecogniser,
};

/// A known backward flow: every pixel came from `(x + u, y + v)`.
#[derive(Debug)]
struct Constant([f32; 2]);
impl DenseFlow for Constant {
    fn name(&self) -> &'static str {
        "constant"
    }
    fn compute_into(
        &mut self,
        _prev: ImageRef<'_, u8>,
        _next: ImageRef<'_, u8>,
        _init: Option<ImageRef<'_, FlowVec>>,
        mut flow: ImageMut<'_, FlowVec>,
    ) -> Result<(), FlowError> {
        for y in 0..flow.height() {
            flow.row_mut(y).fill(self.0);
        }
        Ok(())
    }
}

/// Red pixels are "some object" with probability `obj` per object (split
/// evenly, the recogniser cannot tell which), the rest background.
#[derive(Debug)]
struct Unsure {
    objects: usize,
    obj: f32,
}
impl StaticRecogniser for Unsure {
    fn classes(&self) -> usize {
        self.objects + 1
    }
    fn recognise_into(
        &mut self,
        f: ImageRef<'_, Rgb8>,
        q: &mut Planes<f32>,
    ) -> recognize_track::Result<()> {
        let w = f.width();
        let n = self.objects;
        for y in 0..f.height() {
            for (x, px) in f.row(y).iter().enumerate() {
                let red = px[0] > 128;
                for c in 0..n {
                    q.plane_mut(c)[y * w + x] = if red { self.obj } else { 0.0 };
                }
                q.plane_mut(n)[y * w + x] = if red { 1.0 - n as f32 * self.obj } else { 1.0 };
            }
        }
        Ok(())
    }
}

const W: usize = 64;
const H: usize = 40;

/// Two red 12x12 squares at `x0` and `x0 + 30`, ids 1 and 2.
fn scene(x0: usize) -> (Image<Rgb8>, Image<u16>) {
    let id = |x: usize, y: usize| -> u16 {
        if !(14..26).contains(&y) {
            0
        } else if (x0..x0 + 12).contains(&x) {
            1
        } else if (x0 + 30..x0 + 42).contains(&x) {
            2
        } else {
            0
        }
    };
    let ids = Image::from_fn(W, H, id).unwrap();
    let img = ids.map(|v| if v != 0 { [220, 30, 30] } else { [30, 40, 200] });
    (img, ids)
}

fn tracker(flow: [f32; 2], obj: f32, hold: bool, compensate: bool) -> RecognizeTrack {
    tracker_n(2, flow, obj, hold, compensate)
}

/// `objects` ids `1..=objects` (those past 2 are not in the scene).
fn tracker_n(
    objects: usize,
    flow: [f32; 2],
    obj: f32,
    hold: bool,
    compensate: bool,
) -> RecognizeTrack {
    let d = Predictive::new(PredictiveParams {
        motion: MotionModel::DenseFlow,
        eps: 2.0,
        delta: 0.0,
        accept: Acceptance::Theta(0.6),
        ..PredictiveParams::default()
    })
    .unwrap();
    let mut rt = RecognizeTrack::new(
        Box::new(Unsure { objects, obj }),
        Box::new(Eq7::new(0.5).unwrap()),
        Box::new(d),
        (1..=objects as u16).collect(),
    )
    .unwrap()
    .with_flow(Box::new(Constant(flow)));
    if compensate {
        rt = rt.with_motion_compensation();
    }
    if hold {
        rt = rt.with_flow_hold(0.5);
    }
    rt
}

fn area(out: &Image<u16>, id: u16) -> usize {
    out.as_slice().iter().filter(|&&v| v == id).count()
}

#[test]
fn held_track_keeps_pixels_the_recogniser_cannot_attribute() {
    // Still scene; the recogniser says "object" (0.3 + 0.3 against 0.4)
    // but not which: without the hold the memory decays under theta and
    // the band erodes frame by frame; with it both squares stay whole.
    let (f0, m0) = scene(10);
    let mut held = tracker([0.0, 0.0], 0.3, true, true);
    let mut plain = tracker([0.0, 0.0], 0.3, false, true);
    held.init(f0.as_ref(), m0.as_ref()).unwrap();
    plain.init(f0.as_ref(), m0.as_ref()).unwrap();
    for _ in 0..6 {
        let h = held.step(f0.as_ref()).unwrap();
        assert_eq!((area(h, 1), area(h, 2)), (144, 144));
        assert_eq!(h, &m0);
        plain.step(f0.as_ref()).unwrap();
    }
    let p = plain.ids_image();
    assert!(area(p, 1) < 144 && area(p, 2) < 144, "no hold: erodes");
}

#[test]
fn hold_does_not_keep_what_the_recogniser_calls_background() {
    // The squares move right by 3 px a frame; the flow says 3 px, so the
    // held tracks follow them and do not keep the uncovered background
    // (Q_bg = 1 there).
    let mut rt = tracker([-3.0, 0.0], 0.3, true, true);
    let (f0, m0) = scene(4);
    rt.init(f0.as_ref(), m0.as_ref()).unwrap();
    for t in 1..5 {
        let (f, m) = scene(4 + 3 * t);
        let out = rt.step(f.as_ref()).unwrap();
        assert_eq!(out, &m, "frame {t}");
    }
}

#[test]
fn compensated_memory_follows_the_motion() {
    // The object moves 3 px a frame. Compensated, the memory p^{t-1} is
    // carried to where the object is now: p on the object's new pixels is
    // that of a tracked pixel (over 1/2), on the uncovered ones back to the
    // background's. Uncompensated, the newly covered front has no memory.
    let mut comp = tracker([-3.0, 0.0], 0.4, false, true);
    let mut raw = tracker([-3.0, 0.0], 0.4, false, false);
    let (f0, m0) = scene(4);
    comp.init(f0.as_ref(), m0.as_ref()).unwrap();
    raw.init(f0.as_ref(), m0.as_ref()).unwrap();
    let (f1, _) = scene(7);
    comp.step(f1.as_ref()).unwrap();
    raw.step(f1.as_ref()).unwrap();
    // Front column of object 1 at frame 1: x = 7 + 11 = 18 (was background).
    let (pc, pr) = (
        comp.probabilities().get(0, 18, 20),
        raw.probabilities().get(0, 18, 20),
    );
    assert!(pc > 0.5, "compensated front {pc}");
    assert!(pr < 0.5, "uncompensated front {pr}");
    // Uncovered rear, x = 5: background again.
    assert!(comp.probabilities().get(0, 5, 20) < 0.1);
}

#[test]
fn any_object_support_keeps_a_track_of_an_unattributable_object() {
    // Four look-alike objects (two of them not in view yet) split the
    // object evidence 0.6 to Q_c = 0.15 each: under the own-class support
    // level 0.2, over it as object-versus-background evidence.
    let run = |any: bool| {
        let (f0, m0) = scene(10);
        let rt = tracker_n(4, [0.0, 0.0], 0.15, true, true);
        let mut rt = rt.with_presence(PresenceParams {
            support_any_object: any,
            ..PresenceParams::default()
        });
        rt.init(f0.as_ref(), m0.as_ref()).unwrap();
        let out = rt.step(f0.as_ref()).unwrap().clone();
        (area(&out, 1), area(&out, 2))
    };
    assert_eq!(run(true), (144, 144));
    assert_eq!(run(false), (0, 0), "own-class support drops both");
}
