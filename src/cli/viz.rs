//! Annotated outputs shared by the commands: an animated GIF written frame
//! by frame, and side-by-side panels.

use anyhow::{Context, Result};
use imaging::{Image, ImageRef, Rgb8};
use std::path::Path;

/// An animated GIF written frame by frame on a thread of its own (colour
/// quantisation by NeuQuant, the `gif` crate's `from_rgb_speed`, is the slow
/// part and overlaps the caller's work), through a [`formats::AtomicFile`]:
/// it appears under its name only when [`GifStream::finish`] commits it; a
/// failed or dropped stream leaves no file. At most [`GIF_QUEUE`] frames
/// wait in memory.
pub struct GifStream {
    tx: Option<std::sync::mpsc::SyncSender<Vec<u8>>>,
    worker: Option<std::thread::JoinHandle<Result<usize>>>,
    abort: std::sync::Arc<std::sync::atomic::AtomicBool>,
    dims: (u16, u16),
}

/// Frames queued for the GIF thread at most.
pub const GIF_QUEUE: usize = 4;

impl std::fmt::Debug for GifStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GifStream")
            .field("dims", &self.dims)
            .finish()
    }
}

impl GifStream {
    /// Starts `path` for `width x height` frames shown `delay_cs` hundredths
    /// of a second each, looping forever.
    pub fn create(path: &Path, width: usize, height: usize, delay_cs: u16) -> Result<Self> {
        let dims = (
            u16::try_from(width).context("GIF width over 65535")?,
            u16::try_from(height).context("GIF height over 65535")?,
        );
        let file = formats::AtomicFile::create(path)?;
        let mut enc = gif::Encoder::new(file, dims.0, dims.1, &[]).context("GIF header")?;
        enc.set_repeat(gif::Repeat::Infinite)
            .context("GIF header")?;
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<u8>>(GIF_QUEUE);
        let abort = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let stop = abort.clone();
        let worker = std::thread::spawn(move || -> Result<usize> {
            let mut frames = 0;
            for bytes in rx {
                let mut f = gif::Frame::from_rgb_speed(dims.0, dims.1, &bytes, 20);
                f.delay = delay_cs;
                enc.write_frame(&f).context("writing a GIF frame")?;
                frames += 1;
            }
            if stop.load(std::sync::atomic::Ordering::SeqCst) {
                // Dropped unfinished: the temporary file is removed.
                anyhow::bail!("GIF abandoned");
            }
            let file = enc.into_inner().context("finishing the GIF")?;
            file.commit()?;
            Ok(frames)
        });
        Ok(GifStream {
            tx: Some(tx),
            worker: Some(worker),
            abort,
            dims,
        })
    }

    /// Appends one frame (the size given to [`GifStream::create`]).
    pub fn push(&mut self, img: &Image<Rgb8>) -> Result<()> {
        anyhow::ensure!(
            img.dims() == (self.dims.0 as usize, self.dims.1 as usize),
            "GIF frame of {:?}, expected {:?}",
            img.dims(),
            self.dims
        );
        let bytes: &[u8] = imaging::pixel::channels(img.as_slice());
        let sent = self.tx.as_ref().map(|tx| tx.send(bytes.to_vec()));
        if !matches!(sent, Some(Ok(()))) {
            // The worker stopped: its error says why.
            return Err(self
                .join()
                .err()
                .unwrap_or_else(|| anyhow::anyhow!("GIF writer stopped")));
        }
        Ok(())
    }

    fn join(&mut self) -> Result<usize> {
        self.tx = None;
        match self.worker.take() {
            Some(w) => w
                .join()
                .map_err(|_| anyhow::anyhow!("the GIF thread panicked"))?,
            None => anyhow::bail!("GIF already finished"),
        }
    }

    /// Writes the trailer and renames the file into place; returns the
    /// number of frames.
    pub fn finish(mut self) -> Result<usize> {
        self.join()
    }
}

impl Drop for GifStream {
    fn drop(&mut self) {
        if self.worker.is_some() {
            self.abort.store(true, std::sync::atomic::Ordering::SeqCst);
            let _ = self.join();
        }
    }
}

/// Copies `parts` side by side (equal heights) into `out`, resized to fit.
pub fn side_by_side(parts: &[ImageRef<'_, Rgb8>], out: &mut Image<Rgb8>) -> Result<()> {
    let h = parts.first().map_or(1, |p| p.height());
    let w: usize = parts.iter().map(|p| p.width()).sum();
    out.ensure_size(w.max(1), h)?;
    let mut x0 = 0;
    for p in parts {
        anyhow::ensure!(p.height() == h, "panels of different heights");
        for y in 0..h {
            out.row_mut(y)[x0..x0 + p.width()].copy_from_slice(p.row(y));
        }
        x0 += p.width();
    }
    Ok(())
}

/// Frame delay of the `--viz` animations, in hundredths of a second (12.5 fps).
pub const VIZ_DELAY_CS: u16 = 8;

/// The `--viz DIR` output every sequence command shares: each annotated
/// frame as `DIR/NNNNNN.png` (numbered like its input frame, each file
/// written atomically) and all of them as one looping animation
/// `DIR/<command>.gif`, which appears only when [`VizOut::finish`] is reached
/// (a failed run leaves the PNGs written so far and no GIF).
#[derive(Debug)]
pub struct VizOut {
    dir: std::path::PathBuf,
    gif: GifStream,
}

impl VizOut {
    /// Creates `dir` (and parents) and starts `dir/<command>.gif` for
    /// `width x height` frames.
    pub fn create(dir: &Path, command: &str, width: usize, height: usize) -> Result<Self> {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let gif = GifStream::create(
            &dir.join(format!("{command}.gif")),
            width,
            height,
            VIZ_DELAY_CS,
        )?;
        Ok(VizOut {
            dir: dir.to_path_buf(),
            gif,
        })
    }

    /// Writes `img` as `DIR/<number:06>.png` and appends it to the GIF.
    pub fn frame(&mut self, number: u64, img: &Image<Rgb8>) -> Result<()> {
        self.frame_named(&format!("{number:06}"), img)
    }

    /// As [`VizOut::frame`] with the PNG named `DIR/<stem>.png`.
    pub fn frame_named(&mut self, stem: &str, img: &Image<Rgb8>) -> Result<()> {
        formats::save_png_rgb(self.dir.join(format!("{stem}.png")), img.as_ref())?;
        self.gif.push(img)
    }

    /// Commits the GIF; returns the number of frames in it.
    pub fn finish(self) -> Result<usize> {
        self.gif.finish()
    }
}

/// White legend text on black, as on every `--viz` frame.
const INK: Rgb8 = [255, 255, 255];
/// The legend's background.
const PAPER: Rgb8 = [0, 0, 0];

/// Draws a legend in the top-left corner of `img`: a `title` line (e.g. the
/// method and frame number), then one line per item with a colour swatch.
/// Text is the 8x8 bitmap font of [`imaging::draw::draw_text`].
pub fn legend(mut img: imaging::ImageMut<'_, Rgb8>, title: &str, items: &[(&str, Rgb8)]) {
    use imaging::draw::{draw_text, fill_rect};
    draw_text(img.rb(), (2, 2), title, INK, 1, Some(PAPER));
    for (i, (label, colour)) in items.iter().enumerate() {
        let y = 2 + 10 * (i + 1);
        draw_text(img.rb(), (2, y as i64), "  ", INK, 1, Some(PAPER));
        if y + 8 <= img.height() && img.width() >= 10 {
            fill_rect(img.rb(), imaging::Rect::new(3, y + 1, 6, 6), *colour);
        }
        draw_text(img.rb(), (18, y as i64), label, INK, 1, Some(PAPER));
    }
}

/// Colour of foreground pixels in the `--viz` frames of `pursuit detect`.
pub const FOREGROUND: Rgb8 = [255, 40, 40];
/// Colour of shadow pixels (label 127) in them.
pub const SHADOW: Rgb8 = [60, 120, 255];
/// Colour of blob boxes in them.
pub const BLOB: Rgb8 = [255, 220, 0];

/// Annotates `frame` in place for `pursuit detect --viz`: foreground (255)
/// and shadow (127) pixels blended over it, each blob's box and id, and a
/// legend with the method and frame number.
pub fn draw_detection(
    frame: &mut Image<Rgb8>,
    mask: ImageRef<'_, u8>,
    blobs: &[detection::postprocess::Blob],
    title: &str,
    number: u64,
) -> Result<()> {
    use imaging::draw::{draw_rect, draw_text};
    anyhow::ensure!(mask.dims() == frame.dims(), "mask and frame sizes differ");
    let blend = |d: &mut Rgb8, c: Rgb8| {
        for k in 0..3 {
            d[k] = ((d[k] as u16 + c[k] as u16) / 2) as u8;
        }
    };
    for y in 0..frame.height() {
        for (d, &m) in frame.row_mut(y).iter_mut().zip(mask.row(y)) {
            match m {
                255 => blend(d, FOREGROUND),
                127 => blend(d, SHADOW),
                _ => {}
            }
        }
    }
    for b in blobs {
        draw_rect(frame.as_mut(), b.bbox, BLOB, 1);
        let at = (b.bbox.x as i64, b.bbox.y as i64 - 9);
        draw_text(frame.as_mut(), at, &b.id.to_string(), BLOB, 1, Some(PAPER));
    }
    legend(
        frame.as_mut(),
        &format!("{title}  frame {number}"),
        &[
            ("foreground", FOREGROUND),
            ("shadow", SHADOW),
            ("blob + id", BLOB),
        ],
    );
    Ok(())
}

/// Annotates `frame` for `pursuit flow --input --viz`: an arrow every
/// `step` pixels (the flow at that pixel, scaled so the longest arrow of the
/// frame spans `step` pixels when the motion is small) over the frame, and
/// the Middlebury colour coding of the whole field beside it in `out`
/// (`2w x h`), with a legend giving the arrow scale and the colour range.
pub fn draw_flow(
    frame: ImageRef<'_, Rgb8>,
    flow: ImageRef<'_, imaging::FlowVec>,
    colour: &mut Image<Rgb8>,
    out: &mut Image<Rgb8>,
    title: &str,
) -> Result<()> {
    use imaging::draw::draw_arrow;
    use imaging::flow_color::{flow_to_color_into, max_flow_magnitude};
    let (w, h) = frame.dims();
    anyhow::ensure!(flow.dims() == (w, h), "flow and frame sizes differ");
    let max = max_flow_magnitude(flow);
    colour.ensure_size(w, h)?;
    flow_to_color_into(flow, None, colour.as_mut())?;
    side_by_side(&[frame, colour.as_ref()], out)?;
    let step = 16usize;
    let scale = if max > 0.0 && max < step as f32 {
        step as f32 / max
    } else {
        1.0
    };
    let arrow: Rgb8 = [0, 255, 0];
    let mut y = step / 2;
    while y < h {
        let row = flow.row(y);
        let mut x = step / 2;
        while x < w {
            let v = row[x];
            let (fx, fy) = (v[0] * scale, v[1] * scale);
            // Unknown vectors (over `max`, the largest known one) get no arrow.
            if v[0].hypot(v[1]) <= max && fx.hypot(fy) >= 1.0 {
                let to = (
                    (x as f32 + fx).round() as i64,
                    (y as f32 + fy).round() as i64,
                );
                draw_arrow(out.as_mut(), (x as i64, y as i64), to, arrow, 1, 0.3);
            }
            x += step;
        }
        y += step;
    }
    legend(
        out.as_mut(),
        &format!("{title}  max {max:.2} px/frame"),
        &[(&format!("arrow x{scale:.1}"), arrow)],
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viz_out_writes_numbered_pngs_and_a_gif_of_every_frame() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path().join("viz");
        let mut v = VizOut::create(&d, "detect", 16, 12).unwrap();
        let mut img = Image::filled(16, 12, [10u8, 20, 30]).unwrap();
        legend(img.as_mut(), "t", &[("fg", [255, 0, 0])]);
        v.frame(7, &img).unwrap();
        v.frame(8, &img).unwrap();
        assert!(!d.join("detect.gif").exists(), "GIF before finish");
        assert_eq!(v.finish().unwrap(), 2);
        let png = formats::load_rgb(d.join("000007.png")).unwrap();
        assert_eq!(png.as_slice(), img.as_slice());
        assert!(d.join("000008.png").exists());
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::RGBA);
        let mut dec = opts
            .read_info(std::fs::File::open(d.join("detect.gif")).unwrap())
            .unwrap();
        let mut n = 0;
        while dec.read_next_frame().unwrap().is_some() {
            n += 1;
        }
        assert_eq!(n, 2);
    }

    #[test]
    fn legend_draws_the_swatch_colour_and_text() {
        let mut img = Image::filled(80, 30, [10u8, 20, 30]).unwrap();
        legend(img.as_mut(), "frame 1", &[("fg", [255, 0, 0])]);
        assert_eq!(img.as_ref().row(15)[5], [255, 0, 0], "swatch");
        // The title's text row holds ink and paper, not the old colour only.
        let title = img.as_ref().row(5);
        assert!(title[2..50].contains(&[255, 255, 255]));
        assert!(title[2..50].contains(&[0, 0, 0]));
    }
}
