//! The per-frame loop of the framework (thesis figure 2): static
//! recognition, dynamic recognition, tracking decision, and (ours, from
//! the thesis's future work) presence control and an optional backward
//! dense flow for the flow motion model.

use crate::decision::{DecisionInput, TrackingDecision};
use crate::dynamic::DynamicRecognition;
use crate::error::{RecognizeTrackError, Result};
use crate::planes::Planes;
use crate::presence::{PresenceControl, PresenceParams};
use crate::recogniser::StaticRecogniser;
use flow::dense::DenseFlow;
use imaging::color::rgb_to_gray_into;
use imaging::{FlowVec, Image, ImageRef, Rgb8};
use std::time::{Duration, Instant};

/// A dense-flow method, shown by name.
struct FlowBox(Box<dyn DenseFlow + Send>);

impl std::fmt::Debug for FlowBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "DenseFlow({})", self.0.name())
    }
}

/// Time spent per module since construction.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ModuleTimes {
    /// Static recognition.
    pub static_recognition: Duration,
    /// Dynamic recognition (with the motion-compensation warps when on).
    pub dynamic_recognition: Duration,
    /// Backward flow (flow motion model only).
    pub flow: Duration,
    /// Tracking decision.
    pub decision: Duration,
    /// Presence control and the id image.
    pub presence: Duration,
    /// Downscaling frames to the work resolution and the id image back
    /// ([`RecognizeTrack::with_work_factor`]; zero at factor 1).
    pub resample: Duration,
    /// Frames stepped.
    pub frames: usize,
}

/// The framework for `N` objects.
///
/// # Example
/// ```
/// use imaging::Image;
/// use recognize_track::{Eq7, Predictive, PredictiveParams, RecognizeTrack, SpotParams, SpotRecogniser, mlp::TrainParams};
/// let frame = |x0: usize| Image::<[u8; 3]>::from_fn(48, 32, |x, y| {
///     if (x0..x0 + 12).contains(&x) && (10..22).contains(&y) { [230, 40, 40] } else { [40, 60, 190] }
/// }).unwrap();
/// let f0 = frame(5);
/// let ids = f0.map(|p| if p[0] > 128 { 7u16 } else { 0 });
/// let sp = SpotParams { min_train_size: 1, reclassify: None, ..SpotParams::default() };
/// let tp = TrainParams { hidden: 8, epochs: 300, learning_rate: 0.05, validation: 0.0, ..TrainParams::default() };
/// let (rec, _) = SpotRecogniser::train(&[(f0.as_ref(), ids.as_ref())], &[7], sp, &tp)?;
/// let mut rt = RecognizeTrack::new(
///     Box::new(rec), Box::new(Eq7::new(0.5)?), Box::new(Predictive::new(PredictiveParams::default())?), vec![7])?;
/// rt.init(f0.as_ref(), ids.as_ref())?;
/// for t in 1..4 {
///     let out = rt.step(frame(5 + t).as_ref())?;
///     assert_eq!(out.get(10 + t, 15), 7);
///     assert_eq!(out.get(2, 15), 0);
/// }
/// # Ok::<(), recognize_track::RecognizeTrackError>(())
/// ```
#[derive(Debug)]
pub struct RecognizeTrack {
    recogniser: Box<dyn StaticRecogniser>,
    dynamic: Box<dyn DynamicRecognition>,
    decision: Box<dyn TrackingDecision>,
    flow: Option<FlowBox>,
    compensate: bool,
    hold: Option<f32>,
    presence_params: Option<PresenceParams>,
    presence: Option<PresenceControl>,
    ids: Vec<u16>,
    q: Planes<f32>,
    p: Planes<f32>,
    p_warp: Planes<f32>,
    t_warp: Planes<u8>,
    t: Planes<u8>,
    t1: Planes<u8>,
    t2: Planes<u8>,
    labels: Planes<u8>,
    gray: Image<u8>,
    gray_prev: Image<u8>,
    flow_field: Image<FlowVec>,
    /// `P + u(P)` of the backward flow (motion compensation).
    positions: Image<[f32; 2]>,
    out: Image<u16>,
    /// Work-resolution factor ([`crate::work`]); 1 = the input size.
    work_factor: usize,
    /// The input size (what `init` was given), for the size checks.
    input_dims: (usize, usize),
    /// The downscaled frame (taken out while a step runs on it).
    work_frame: Option<Image<Rgb8>>,
    /// The id image at the input size when `work_factor > 1`.
    out_full: Image<u16>,
    started: bool,
    times: ModuleTimes,
}

impl RecognizeTrack {
    /// The framework with the three modules for the objects `ids` (object
    /// `k` = class `k` of the recogniser; background last).
    ///
    /// # Errors
    /// [`RecognizeTrackError::NoObjects`] for no ids;
    /// [`RecognizeTrackError::ClassCount`] when the recogniser does not
    /// give `ids.len() + 1` classes; [`RecognizeTrackError::InvalidParameter`]
    /// for a repeated id or id 0.
    pub fn new(
        recogniser: Box<dyn StaticRecogniser>,
        dynamic: Box<dyn DynamicRecognition>,
        decision: Box<dyn TrackingDecision>,
        ids: Vec<u16>,
    ) -> Result<Self> {
        if ids.is_empty() {
            return Err(RecognizeTrackError::NoObjects);
        }
        if recogniser.classes() != ids.len() + 1 {
            return Err(RecognizeTrackError::ClassCount {
                expected: ids.len() + 1,
                got: recogniser.classes(),
            });
        }
        let mut sorted = ids.clone();
        sorted.sort_unstable();
        sorted.dedup();
        if sorted.len() != ids.len() || sorted[0] == 0 {
            return Err(crate::error::param(
                "ids",
                "object ids must be distinct and non-zero",
            ));
        }
        let n = ids.len();
        Ok(RecognizeTrack {
            recogniser,
            dynamic,
            decision,
            flow: None,
            compensate: false,
            hold: None,
            presence_params: None,
            presence: None,
            ids,
            q: Planes::new(1, 1, n + 1)?,
            p: Planes::new(1, 1, n + 1)?,
            p_warp: Planes::new(1, 1, n + 1)?,
            t_warp: Planes::new(1, 1, n)?,
            t: Planes::new(1, 1, n)?,
            t1: Planes::new(1, 1, n)?,
            t2: Planes::new(1, 1, n)?,
            labels: Planes::new(1, 1, n)?,
            gray: Image::new(1, 1)?,
            gray_prev: Image::new(1, 1)?,
            flow_field: Image::new(1, 1)?,
            positions: Image::new(1, 1)?,
            out: Image::new(1, 1)?,
            work_factor: 1,
            input_dims: (0, 0),
            work_frame: None,
            out_full: Image::new(1, 1)?,
            started: false,
            times: ModuleTimes::default(),
        })
    }

    /// Uses `flow` for the backward flow the decision may ask for.
    pub fn with_flow(mut self, flow: Box<dyn DenseFlow + Send>) -> Self {
        self.flow = Some(FlowBox(flow));
        self
    }

    /// Motion-compensates the memory of the dynamic recognition: before
    /// each update, `p^{t-1}` and `T^{t-1}` are carried along the backward
    /// flow ([`crate::compensate`]), so eq 7 mixes this frame's static
    /// recognition with the memory of the same object point. Needs a flow
    /// method ([`RecognizeTrack::with_flow`]); the decision sees the
    /// uncompensated `T^{t-1}` (its motion model does the mapping).
    pub fn with_motion_compensation(mut self) -> Self {
        self.compensate = true;
        self
    }

    /// Holds the flow-propagated track where static recognition is unsure
    /// (with [`RecognizeTrack::with_motion_compensation`]): a pixel the
    /// decision labels uncertain and rejects for object `c` stays in `T_c`
    /// when the compensated `T_c^{t-1}` holds it and the static background
    /// probability `Q_bg` there is under `level`, that is when static
    /// recognition does not say "background", only that it cannot tell
    /// which object (objects of one appearance) or how sure (a weak
    /// recogniser). Without motion compensation this does nothing.
    pub fn with_flow_hold(mut self, level: f32) -> Self {
        self.hold = Some(level);
        self
    }

    /// Runs every module on frames downscaled by the integer `factor`
    /// ([`crate::work`]: bilinear frames, sampled masks) and gives the id
    /// images at the input size (nearest neighbour). [`RecognizeTrack::tracks`],
    /// [`RecognizeTrack::probabilities`], [`RecognizeTrack::labels`] and
    /// the static probabilities stay at the work size. The recogniser must
    /// have been trained on frames downscaled the same way
    /// ([`crate::Variant::build`] does this).
    ///
    /// # Errors
    /// [`RecognizeTrackError::InvalidParameter`] for a factor of 0.
    pub fn with_work_factor(mut self, factor: usize) -> Result<Self> {
        if factor == 0 {
            return Err(crate::error::param("work factor", "must be at least 1"));
        }
        self.work_factor = factor;
        Ok(self)
    }

    /// The work-resolution factor (1: the input size).
    pub fn work_factor(&self) -> usize {
        self.work_factor
    }

    /// Turns presence control on.
    pub fn with_presence(mut self, params: PresenceParams) -> Self {
        self.presence_params = Some(params);
        self
    }

    /// The object ids.
    pub fn ids(&self) -> &[u16] {
        &self.ids
    }
    /// Time per module so far.
    pub fn times(&self) -> ModuleTimes {
        self.times
    }
    /// This frame's tracking images.
    pub fn tracks(&self) -> &Planes<u8> {
        &self.t1
    }
    /// This frame's probabilities `p^t`.
    pub fn probabilities(&self) -> &Planes<f32> {
        &self.p
    }
    /// This frame's static recognition `Q^t`.
    pub fn static_probabilities(&self) -> &Planes<f32> {
        &self.q
    }
    /// This frame's figure-18 labels per object.
    pub fn labels(&self) -> &Planes<u8> {
        &self.labels
    }
    /// Presence records, when presence control is on.
    pub fn presence(&self) -> Option<&PresenceControl> {
        self.presence.as_ref()
    }

    fn size_buffers(&mut self, w: usize, h: usize) -> Result<()> {
        let n = self.ids.len();
        self.q.ensure(w, h, n + 1)?;
        self.p.ensure(w, h, n + 1)?;
        self.p_warp.ensure(w, h, n + 1)?;
        self.t_warp.ensure(w, h, n)?;
        for t in [&mut self.t, &mut self.t1, &mut self.t2, &mut self.labels] {
            t.ensure(w, h, n)?;
        }
        self.gray.ensure_size(w, h)?;
        self.gray_prev.ensure_size(w, h)?;
        self.flow_field.ensure_size(w, h)?;
        self.out.ensure_size(w, h)?;
        Ok(())
    }

    /// Starts on `frame` with the initial object-id mask (`T^0`, and `p^0`
    /// one-hot from it). Every id must occur in the mask unless presence
    /// control is on (then an absent object waits to enter).
    ///
    /// # Errors
    /// [`RecognizeTrackError::SizeMismatch`] when `mask` differs in size
    /// from `frame`; [`RecognizeTrackError::ObjectAbsent`] for an id
    /// without pixels (presence control off).
    pub fn init(&mut self, frame: ImageRef<'_, Rgb8>, mask: ImageRef<'_, u16>) -> Result<()> {
        if mask.dims() != frame.dims() {
            return Err(RecognizeTrackError::SizeMismatch {
                what: "initial mask",
                expected: frame.dims(),
                actual: mask.dims(),
            });
        }
        if self.work_factor == 1 {
            self.input_dims = frame.dims();
            return self.init_work(frame, mask);
        }
        let f = self.work_factor;
        let small = self.take_work_frame(frame)?;
        let mut small_mask = Image::new(1, 1)?;
        crate::work::downscale_ids_into(mask, f, &mut small_mask)?;
        let r = self.init_work(small.as_ref(), small_mask.as_ref());
        self.work_frame = Some(small);
        r?;
        self.finish_input(frame.dims())
    }

    /// Downscales `frame` into the work buffer, taken out of `self`.
    fn take_work_frame(&mut self, frame: ImageRef<'_, Rgb8>) -> Result<Image<Rgb8>> {
        let mut small = match self.work_frame.take() {
            Some(s) => s,
            None => Image::new(1, 1)?,
        };
        crate::work::downscale_frame_into(frame, self.work_factor, &mut small)?;
        Ok(small)
    }

    /// After a work-size init: the input size and its id image.
    fn finish_input(&mut self, dims: (usize, usize)) -> Result<()> {
        self.input_dims = dims;
        self.out_full.ensure_size(dims.0, dims.1)?;
        crate::work::upscale_ids_into(self.out.as_ref(), self.out_full.as_mut());
        Ok(())
    }

    fn init_work(&mut self, frame: ImageRef<'_, Rgb8>, mask: ImageRef<'_, u16>) -> Result<()> {
        let (w, h) = frame.dims();
        self.size_buffers(w, h)?;
        let n = self.ids.len();
        for (c, &id) in self.ids.iter().enumerate() {
            let plane = self.t1.plane_mut(c);
            let mut any = false;
            for y in 0..h {
                for (o, &m) in plane[y * w..(y + 1) * w].iter_mut().zip(mask.row(y)) {
                    *o = u8::from(m == id);
                    any |= m == id;
                }
            }
            if !any && self.presence_params.is_none() {
                return Err(RecognizeTrackError::ObjectAbsent { id });
            }
        }
        self.finish_init(frame, n)
    }

    /// Starts on `frame` from static recognition (automatic
    /// initialisation): each object's `T^0` is the largest connected
    /// component of the pixels its class wins with `Q >= 1/2`, if it has at
    /// least `min_area` pixels; presence control (if on) lets the others
    /// enter later.
    ///
    /// # Errors
    /// Recogniser errors; [`RecognizeTrackError::ObjectAbsent`] for an
    /// object with no component when presence control is off.
    pub fn init_auto(&mut self, frame: ImageRef<'_, Rgb8>, min_area: usize) -> Result<()> {
        if self.work_factor == 1 {
            self.input_dims = frame.dims();
            return self.init_auto_work(frame, min_area);
        }
        let small = self.take_work_frame(frame)?;
        let r = self.init_auto_work(small.as_ref(), min_area);
        self.work_frame = Some(small);
        r?;
        self.finish_input(frame.dims())
    }

    fn init_auto_work(&mut self, frame: ImageRef<'_, Rgb8>, min_area: usize) -> Result<()> {
        let (w, h) = frame.dims();
        self.size_buffers(w, h)?;
        self.recogniser.recognise_into(frame, &mut self.q)?;
        let n = self.ids.len();
        self.t1.fill(0);
        let params = PresenceParams {
            min_area,
            ..self.presence_params.unwrap_or_default()
        };
        // Re-acquisition of never-seen objects is exactly the post-processing wanted.
        let mut pc = PresenceControl::new(params, &self.t1)?;
        pc.update(&self.q, &mut self.t1)?;
        if self.presence_params.is_none() {
            for c in 0..n {
                if !self.t1.plane(c).contains(&1) {
                    return Err(RecognizeTrackError::ObjectAbsent { id: self.ids[c] });
                }
            }
        }
        self.finish_init(frame, n)
    }

    fn finish_init(&mut self, frame: ImageRef<'_, Rgb8>, n: usize) -> Result<()> {
        self.t2.copy_from(&self.t1)?;
        self.t.copy_from(&self.t1)?;
        let area = self.p.area();
        // p^0: one-hot from T^0.
        for i in 0..area {
            let mut any = false;
            for c in 0..n {
                let v = self.t1.as_slice()[c * area + i];
                self.p.as_mut_slice()[c * area + i] = f32::from(v);
                any |= v != 0;
            }
            self.p.as_mut_slice()[n * area + i] = if any { 0.0 } else { 1.0 };
        }
        self.presence = match self.presence_params {
            Some(pp) => Some(PresenceControl::new(pp, &self.t1)?),
            None => None,
        };
        rgb_to_gray_into(frame, self.gray_prev.as_mut())?;
        self.write_ids();
        self.started = true;
        Ok(())
    }

    /// The id image of the current tracks: each pixel gets the object whose
    /// `T` is 1 there (the most probable one if several), 0 elsewhere.
    fn write_ids(&mut self) {
        let n = self.ids.len();
        let area = self.out.as_slice().len();
        let ts = self.t1.as_slice();
        let ps = self.p.as_slice();
        for (i, o) in self.out.as_mut_slice().iter_mut().enumerate() {
            let mut best = 0u16;
            let mut bp = f32::NEG_INFINITY;
            for c in 0..n {
                if ts[c * area + i] != 0 && ps[c * area + i] > bp {
                    bp = ps[c * area + i];
                    best = self.ids[c];
                }
            }
            *o = best;
        }
    }

    /// See [`RecognizeTrack::with_flow_hold`].
    fn apply_hold(&mut self, level: f32) {
        let n = self.ids.len();
        let area = self.q.area();
        let qb = &self.q.as_slice()[n * area..];
        let tw = self.t_warp.as_slice();
        let ts = self.t.as_mut_slice();
        let ls = self.labels.as_mut_slice();
        for c in 0..n {
            let r = c * area..(c + 1) * area;
            for (((o, l), &w), &b) in ts[r.clone()]
                .iter_mut()
                .zip(&mut ls[r.clone()])
                .zip(&tw[r])
                .zip(qb)
            {
                if *l == crate::decision::label::UNCERTAIN_REJECTED && w != 0 && b < level {
                    *o = 1;
                    *l = crate::decision::label::UNCERTAIN_ACCEPTED;
                }
            }
        }
    }

    /// The current id image (at the input size).
    pub fn ids_image(&self) -> &Image<u16> {
        if self.work_factor == 1 {
            &self.out
        } else {
            &self.out_full
        }
    }

    /// One frame: `Q = r(I)`, `p = f(p, Q, T^{t-1})`, `T = d(p, T^{t-1},
    /// T^{t-2})`, presence control; returns the object-id image. No
    /// allocation in steady state.
    ///
    /// # Errors
    /// [`RecognizeTrackError::InvalidParameter`] before [`RecognizeTrack::init`];
    /// [`RecognizeTrackError::SizeMismatch`] for a frame of another size;
    /// module errors.
    pub fn step(&mut self, frame: ImageRef<'_, Rgb8>) -> Result<&Image<u16>> {
        if !self.started {
            return Err(crate::error::param("step", "call init or init_auto first"));
        }
        if frame.dims() != self.input_dims {
            return Err(RecognizeTrackError::SizeMismatch {
                what: "frame",
                expected: self.input_dims,
                actual: frame.dims(),
            });
        }
        if self.work_factor == 1 {
            self.step_work(frame)?;
            return Ok(&self.out);
        }
        let t = Instant::now();
        let small = self.take_work_frame(frame)?;
        self.times.resample += t.elapsed();
        let r = self.step_work(small.as_ref());
        self.work_frame = Some(small);
        r?;
        let t = Instant::now();
        crate::work::upscale_ids_into(self.out.as_ref(), self.out_full.as_mut());
        self.times.resample += t.elapsed();
        Ok(&self.out_full)
    }

    /// [`RecognizeTrack::step`] on a frame of the work size.
    fn step_work(&mut self, frame: ImageRef<'_, Rgb8>) -> Result<()> {
        let t0 = Instant::now();
        self.recogniser.recognise_into(frame, &mut self.q)?;
        let t1 = Instant::now();
        if self.decision.needs_flow() || self.compensate {
            let f = self.flow.as_mut().ok_or_else(|| {
                crate::error::param(
                    "flow",
                    "the decision or motion compensation needs dense flow: give one with with_flow",
                )
            })?;
            rgb_to_gray_into(frame, self.gray.as_mut())?;
            f.0.compute_into(
                self.gray.as_ref(),
                self.gray_prev.as_ref(),
                None,
                self.flow_field.as_mut(),
            )?;
            std::mem::swap(&mut self.gray, &mut self.gray_prev);
        }
        let t2 = Instant::now();
        if self.compensate {
            // Where each pixel's memory comes from, built once for both warps.
            flow::field::flow_positions_into(self.flow_field.as_ref(), &mut self.positions)?;
            let at = self.positions.as_ref();
            crate::compensate::warp_probabilities(&self.p, at, &mut self.p_warp)?;
            crate::compensate::warp_tracks(&self.t1, at, &mut self.t_warp)?;
            std::mem::swap(&mut self.p, &mut self.p_warp);
            self.dynamic.update(&self.q, &self.t_warp, &mut self.p)?;
        } else {
            self.dynamic.update(&self.q, &self.t1, &mut self.p)?;
        }
        let flow_back = if self.decision.needs_flow() {
            Some(self.flow_field.as_ref())
        } else {
            None
        };
        let t3 = Instant::now();
        let input = DecisionInput {
            p: &self.p,
            t_prev: &self.t1,
            t_prev2: &self.t2,
            flow_back,
        };
        self.decision
            .decide(&input, &mut self.t, &mut self.labels)?;
        if let (true, Some(level)) = (self.compensate, self.hold) {
            self.apply_hold(level);
        }
        let t4 = Instant::now();
        if let Some(pc) = self.presence.as_mut() {
            let re = pc.update(&self.q, &mut self.t)?;
            for c in 0..self.ids.len().min(64) {
                if re & (1 << c) != 0 {
                    self.decision.reset_object(c);
                    // Zero motion after re-acquisition: T^{t-1} = T^t.
                    let n = self.t.area();
                    let src = &self.t.as_slice()[c * n..(c + 1) * n];
                    self.t1.plane_mut(c).copy_from_slice(src);
                }
            }
        }
        // Shift: T^{t-2} <- T^{t-1} <- T^t.
        std::mem::swap(&mut self.t2, &mut self.t1);
        std::mem::swap(&mut self.t1, &mut self.t);
        self.write_ids();
        let t5 = Instant::now();
        let tm = &mut self.times;
        tm.static_recognition += t1 - t0;
        tm.flow += t2 - t1;
        tm.dynamic_recognition += t3 - t2;
        tm.decision += t4 - t3;
        tm.presence += t5 - t4;
        tm.frames += 1;
        Ok(())
    }
}
