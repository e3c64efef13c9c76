//! Image files: the format of a path ([`Format`], by its extension), still images
//! ([`write_still`]), animated GIF and APNG written frame by frame ([`AnimationWriter`],
//! with [`Playback`]'s timing), and a file that only appears complete ([`PendingFile`]).
//!
//! Every image is encoded into a temporary file in the output's own folder
//! ([`PendingFile`]) and renamed onto the output once it is whole, so a failure at any
//! point (a GPU error, a full disk, an interrupted run) leaves no file behind and an
//! existing output untouched. `armature render` and `armature view` write through this
//! module; a host writes the images of a [`HeadlessRenderer`](crate::HeadlessRenderer) the
//! same way:
//!
//! ```
//! use armature_render::image::{Rgba, RgbaImage};
//! use armature_render::output::{AnimationWriter, Format, PendingFile, Playback};
//!
//! let dir = tempfile::tempdir()?;
//! let path = dir.path().join("spin.gif");
//! let format = Format::from_path(&path)?;
//! let mut file = PendingFile::create(&path)?;
//! let playback = Playback { frames: 2, frame_seconds: 0.5, looping: true };
//! {
//!     let mut out = file.writer();
//!     let mut gif = AnimationWriter::new(&mut out, &path, format, (4, 4), playback)?;
//!     gif.push(RgbaImage::from_pixel(4, 4, Rgba([255, 0, 0, 255])))?;
//!     gif.push(RgbaImage::from_pixel(4, 4, Rgba([0, 0, 255, 255])))?;
//!     gif.finish()?;
//! }
//! file.commit()?;
//! assert!(path.exists());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use image::codecs::gif::{GifEncoder, Repeat};
use image::codecs::jpeg::JpegEncoder;
use image::codecs::png::PngEncoder;
use image::{Delay, ExtendedColorType, Frame, ImageEncoder, RgbaImage};

/// Why an image file cannot be written; every message names the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// The path's extension names no format that can be written.
    #[error(
        "cannot write {}: {reason}; use .png, .jpg/.jpeg or .gif (animations: .gif or .png)",
        path.display()
    )]
    UnknownFormat {
        /// The output.
        path: PathBuf,
        /// `unknown image format .bmp`, or that the name has no extension.
        reason: String,
    },
    /// The output's folder does not exist.
    #[error("cannot write {}: the folder {} does not exist", path.display(), folder.display())]
    NoFolder {
        /// The output.
        path: PathBuf,
        /// Its folder.
        folder: PathBuf,
    },
    /// An animation was asked of a format without animations (JPEG).
    #[error("cannot write {}: JPEG holds no animation; use .gif or .png (APNG)", path.display())]
    NotAnimated {
        /// The output.
        path: PathBuf,
    },
    /// The encoder or the file system failed.
    #[error("cannot write {}: {reason}", path.display())]
    Write {
        /// The output.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
}

/// JPEG quality (1–100) of still `.jpg` images.
const JPEG_QUALITY: u8 = 90;

/// GIF colour quantisation speed (1 = best and slowest … 30): 10 is the `gif` crate's
/// recommended balance; frames are quantised one by one as they are drawn.
const GIF_SPEED: i32 = 10;

/// An output image format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.png`: a still PNG, or an animated PNG (APNG) for an animation.
    Png,
    /// `.jpg` / `.jpeg`: a still image without alpha.
    Jpeg,
    /// `.gif`: an animated GIF (a still is a one-frame GIF).
    Gif,
}

impl Format {
    /// The format named by `path`'s extension (case-insensitive).
    ///
    /// # Errors
    /// Any other extension, or none: one line naming the formats that can be written.
    pub fn from_path(path: &Path) -> Result<Format, OutputError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("jpg" | "jpeg") => Ok(Format::Jpeg),
            Some("gif") => Ok(Format::Gif),
            other => Err(OutputError::UnknownFormat {
                path: path.to_owned(),
                reason: match other {
                    Some(e) => format!("unknown image format .{e}"),
                    None => "the name has no extension to choose the image format".to_owned(),
                },
            }),
        }
    }

    /// Whether the format can hold an animation.
    pub fn animates(self) -> bool {
        self != Format::Jpeg
    }
}

/// A file being written under a temporary name next to its final path.
pub struct PendingFile {
    temp: tempfile::NamedTempFile,
    path: PathBuf,
}

impl PendingFile {
    /// Creates the temporary file in `path`'s folder, so that a missing or read-only
    /// folder is reported before any work is done, and the final rename stays on one
    /// file system.
    ///
    /// # Errors
    /// The folder is missing or not writable.
    pub fn create(path: &Path) -> Result<PendingFile, OutputError> {
        let folder = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if !folder.is_dir() {
            return Err(OutputError::NoFolder {
                path: path.to_owned(),
                folder: folder.to_owned(),
            });
        }
        let mut builder = tempfile::Builder::new();
        builder.prefix(".armature-render-").suffix(".partial");
        // Temporary files are private (0600); the image gets what a plain create gives
        // (0666 less the umask), as `image.save` did.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let temp = builder
            .tempfile_in(folder)
            .map_err(|e| encode_error(path, e))?;
        Ok(PendingFile {
            temp,
            path: path.to_owned(),
        })
    }

    /// A buffered writer into the temporary file.
    pub fn writer(&mut self) -> BufWriter<&mut File> {
        BufWriter::new(self.temp.as_file_mut())
    }

    /// Renames the finished file onto its final path (replacing what was there).
    ///
    /// # Errors
    /// The rename failed; the temporary file is removed.
    pub fn commit(self) -> Result<(), OutputError> {
        let path = self.path;
        self.temp
            .persist(&path)
            .map_err(|e| encode_error(&path, e.error))?;
        Ok(())
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// An encoding error as one line naming the output.
fn encode_error(path: &Path, e: impl std::fmt::Display) -> OutputError {
    OutputError::Write {
        path: path.to_owned(),
        reason: e.to_string(),
    }
}

/// Encodes one still image. JPEG drops the alpha channel; GIF writes one opaque frame.
///
/// # Errors
/// The encoder or the file failed.
pub fn write_still(
    file: &mut PendingFile,
    format: Format,
    img: &RgbaImage,
) -> Result<(), OutputError> {
    let path = file.path().to_owned();
    let mut w = file.writer();
    let (width, height) = img.dimensions();
    let result = match format {
        Format::Png => PngEncoder::new(&mut w).write_image(
            img.as_raw(),
            width,
            height,
            ExtendedColorType::Rgba8,
        ),
        Format::Jpeg => {
            let rgb = image::DynamicImage::ImageRgba8(img.clone()).to_rgb8();
            JpegEncoder::new_with_quality(&mut w, JPEG_QUALITY).write_image(
                rgb.as_raw(),
                width,
                height,
                ExtendedColorType::Rgb8,
            )
        }
        Format::Gif => GifEncoder::new_with_speed(&mut w, GIF_SPEED)
            .encode_frame(Frame::new(opaque(img.clone()))),
    };
    result.map_err(|e| encode_error(&path, e))?;
    w.flush().map_err(|e| encode_error(&path, e))
}

/// A window shows an image opaque whatever its alpha; GIF has only on/off transparency,
/// which would punch holes at anti-aliased edges.
fn opaque(mut img: RgbaImage) -> RgbaImage {
    for p in img.pixels_mut() {
        p.0[3] = 255;
    }
    img
}

/// How an animation is played back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Playback {
    /// Frames in the file.
    pub frames: u32,
    /// Seconds each frame is shown.
    pub frame_seconds: f64,
    /// Repeat forever (else play once).
    pub looping: bool,
}

impl Playback {
    /// The APNG frame delay as a fraction of a second: `1/fps` when that is a whole frame
    /// rate, else milliseconds.
    fn apng_delay(&self) -> (u16, u16) {
        let fps = 1.0 / self.frame_seconds;
        if (fps - fps.round()).abs() < 1e-6 && (1.0..=65535.0).contains(&fps.round()) {
            (1, fps.round() as u16)
        } else {
            (
                (self.frame_seconds * 1000.0).round().clamp(1.0, 65535.0) as u16,
                1000,
            )
        }
    }
}

/// GIF frame delays, in the whole centiseconds GIF holds, whose running sum follows the
/// animation's clock: frame `k` ends at `round(100·(k+1)·frame_seconds)` cs, so at 30 fps
/// the delays run 3, 4, 3, 3, 4, 3, … and the 121 frames of a 4 s clip last 4.03 s (the
/// same 3 cs each, 1/30 s rounded down, played them in 3.63 s). Each delay is at least
/// 1 cs (viewers treat 0 as "as fast as you like" or as 10 cs), so above 100 fps the
/// image runs long.
#[derive(Clone, Copy, Debug, PartialEq)]
struct GifClock {
    /// Centiseconds a frame lasts, unrounded.
    frame_cs: f64,
    /// Frames given a delay so far.
    frames: u64,
    /// The sum of their delays, in centiseconds.
    shown: u64,
}

impl GifClock {
    fn new(frame_seconds: f64) -> GifClock {
        GifClock {
            frame_cs: frame_seconds * 100.0,
            frames: 0,
            shown: 0,
        }
    }

    /// The next frame's delay in centiseconds (1 to 65535).
    fn next_delay(&mut self) -> u16 {
        self.frames += 1;
        // A float-to-integer cast saturates (and reads NaN as 0).
        let end = (self.frame_cs * self.frames as f64).round() as u64;
        let delay = end.saturating_sub(self.shown).clamp(1, u64::from(u16::MAX));
        self.shown += delay;
        delay as u16
    }
}

enum Encoder<'a> {
    Gif(GifEncoder<&'a mut dyn Write>),
    Apng(png::Writer<&'a mut dyn Write>),
}

/// An animated GIF or APNG being written frame by frame (nothing is kept in memory but
/// the frame being encoded).
pub struct AnimationWriter<'a> {
    encoder: Encoder<'a>,
    gif_clock: GifClock,
    path: PathBuf,
}

impl<'a> AnimationWriter<'a> {
    /// Starts an animation of `width` × `height` frames written to `w` (a
    /// [`PendingFile::writer`], flushed by the caller after [`AnimationWriter::finish`]);
    /// `path` is for messages.
    ///
    /// # Errors
    /// A format that cannot animate (JPEG), or the encoder refused the header.
    pub fn new(
        w: &'a mut dyn Write,
        path: &Path,
        format: Format,
        (width, height): (u32, u32),
        playback: Playback,
    ) -> Result<AnimationWriter<'a>, OutputError> {
        let path = path.to_owned();
        let encoder = match format {
            Format::Gif => {
                let mut e = GifEncoder::new_with_speed(w, GIF_SPEED);
                if playback.looping {
                    e.set_repeat(Repeat::Infinite)
                        .map_err(|e| encode_error(&path, e))?;
                }
                Encoder::Gif(e)
            }
            Format::Png => {
                let mut e = png::Encoder::new(w, width, height);
                e.set_color(png::ColorType::Rgba);
                e.set_depth(png::BitDepth::Eight);
                let plays = if playback.looping { 0 } else { 1 };
                e.set_animated(playback.frames, plays)
                    .map_err(|e| encode_error(&path, e))?;
                let (num, den) = playback.apng_delay();
                e.set_frame_delay(num, den)
                    .map_err(|e| encode_error(&path, e))?;
                Encoder::Apng(e.write_header().map_err(|e| encode_error(&path, e))?)
            }
            Format::Jpeg => {
                return Err(OutputError::NotAnimated { path });
            }
        };
        Ok(AnimationWriter {
            encoder,
            gif_clock: GifClock::new(playback.frame_seconds),
            path,
        })
    }

    /// Appends a frame.
    ///
    /// # Errors
    /// The encoder or the file failed.
    pub fn push(&mut self, img: RgbaImage) -> Result<(), OutputError> {
        let result = match &mut self.encoder {
            Encoder::Gif(e) => {
                let cs = u32::from(self.gif_clock.next_delay());
                let delay = Delay::from_numer_denom_ms(cs * 10, 1);
                e.encode_frame(Frame::from_parts(opaque(img), 0, 0, delay))
                    .map_err(|e| e.to_string())
            }
            Encoder::Apng(e) => e.write_image_data(img.as_raw()).map_err(|e| e.to_string()),
        };
        result.map_err(|e| encode_error(&self.path, e))
    }

    /// Writes the trailer (the caller then flushes the writer).
    ///
    /// # Errors
    /// Fewer frames than announced (APNG), or the file failed.
    pub fn finish(self) -> Result<(), OutputError> {
        match self.encoder {
            // The GIF encoder writes its one-byte trailer when dropped.
            Encoder::Gif(e) => {
                drop(e);
                Ok(())
            }
            Encoder::Apng(e) => e.finish().map_err(|e| encode_error(&self.path, e)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_come_from_the_extension() {
        assert_eq!(
            Format::from_path(Path::new("a/b.PNG")).unwrap(),
            Format::Png
        );
        assert_eq!(
            Format::from_path(Path::new("b.jpeg")).unwrap(),
            Format::Jpeg
        );
        assert_eq!(Format::from_path(Path::new("b.jpg")).unwrap(), Format::Jpeg);
        assert_eq!(Format::from_path(Path::new("b.gif")).unwrap(), Format::Gif);
        let e = Format::from_path(Path::new("b.bmp"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown image format .bmp"), "{e}");
        let e = Format::from_path(Path::new("render"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("no extension"), "{e}");
        assert!(!Format::Jpeg.animates() && Format::Gif.animates() && Format::Png.animates());
        let playback = Playback {
            frames: 1,
            frame_seconds: 0.1,
            looping: false,
        };
        let mut sink = Vec::new();
        let e = AnimationWriter::new(
            &mut sink,
            Path::new("a.jpg"),
            Format::Jpeg,
            (2, 2),
            playback,
        )
        .err()
        .unwrap();
        assert!(matches!(e, OutputError::NotAnimated { .. }), "{e}");
        assert_eq!(
            e.to_string(),
            "cannot write a.jpg: JPEG holds no animation; use .gif or .png (APNG)"
        );
    }

    #[test]
    fn an_apng_reads_back_frame_by_frame() {
        let mut bytes = Vec::new();
        let playback = Playback {
            frames: 3,
            frame_seconds: 0.5,
            looping: true,
        };
        let path = Path::new("x.png");
        let mut w = AnimationWriter::new(&mut bytes, path, Format::Png, (2, 1), playback).unwrap();
        for c in [10u8, 20, 30] {
            w.push(RgbaImage::from_pixel(2, 1, image::Rgba([c, 0, 0, 255])))
                .unwrap();
        }
        w.finish().unwrap();
        let decoder = image::codecs::png::PngDecoder::new(std::io::Cursor::new(bytes)).unwrap();
        assert!(decoder.is_apng().unwrap());
        use image::AnimationDecoder as _;
        let frames: Vec<_> = decoder
            .apng()
            .unwrap()
            .into_frames()
            .map(|f| f.unwrap())
            .collect();
        assert_eq!(frames.len(), 3);
        for (f, c) in frames.iter().zip([10u8, 20, 30]) {
            assert_eq!(f.buffer().get_pixel(1, 0).0, [c, 0, 0, 255]);
            assert_eq!(f.delay().numer_denom_ms(), (500, 1));
        }
    }

    #[test]
    fn apng_delays_are_exact_for_whole_frame_rates() {
        let p = |s: f64| Playback {
            frames: 2,
            frame_seconds: s,
            looping: false,
        };
        assert_eq!(p(1.0 / 30.0).apng_delay(), (1, 30));
        assert_eq!(p(0.5).apng_delay(), (1, 2));
        assert_eq!(p(0.4).apng_delay(), (400, 1000));
        assert_eq!(p(1.0 / 12.5).apng_delay(), (80, 1000));
    }

    /// Writes a GIF of `frames` tiny frames `frame_seconds` apart and reads its delays
    /// back (centiseconds).
    fn written_gif_delays(frames: u32, frame_seconds: f64) -> Vec<u32> {
        let mut bytes = Vec::new();
        let playback = Playback {
            frames,
            frame_seconds,
            looping: true,
        };
        let path = Path::new("x.gif");
        let mut w = AnimationWriter::new(&mut bytes, path, Format::Gif, (2, 2), playback).unwrap();
        for i in 0..frames {
            let c = (i % 256) as u8;
            w.push(RgbaImage::from_pixel(2, 2, image::Rgba([c, 0, 0, 255])))
                .unwrap();
        }
        w.finish().unwrap();
        let decoder = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(bytes)).unwrap();
        use image::AnimationDecoder as _;
        decoder
            .into_frames()
            .map(|f| {
                let (ms, den) = f.unwrap().delay().numer_denom_ms();
                assert_eq!((den, ms % 10), (1, 0), "whole centiseconds");
                ms / 10
            })
            .collect()
    }

    #[test]
    fn gif_delays_add_up_to_the_animations_length() {
        // A 4 s clip at 30 fps played once: 121 frames, 4.03 s (not 121 × 3 cs = 3.63 s).
        let delays = written_gif_delays(121, 1.0 / 30.0);
        assert_eq!(delays.len(), 121);
        assert_eq!(delays[..6], [3, 4, 3, 3, 4, 3]);
        for (frames, fps) in [
            (121u32, 30.0f64),
            (60, 24.0),
            (50, 12.5),
            (97, 60.0),
            (7, 3.0),
        ] {
            let delays = written_gif_delays(frames, 1.0 / fps);
            let sum: u32 = delays.iter().sum();
            let want = (100.0 * f64::from(frames) / fps).round() as u32;
            assert!(
                sum.abs_diff(want) <= 1,
                "{frames} at {fps} fps: {sum} cs, not {want}"
            );
            assert!(delays.iter().all(|&d| d > 0), "{delays:?}");
        }
        // Faster than GIF can show (or a still of no length): 1 cs each, never 0.
        assert!(written_gif_delays(5, 1.0 / 240.0).iter().all(|&d| d == 1));
        assert_eq!(written_gif_delays(1, 0.0), [1]);
        let mut slow = GifClock::new(1000.0);
        assert_eq!(slow.next_delay(), u16::MAX);
    }

    #[test]
    fn a_pending_file_appears_only_when_committed() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("x.png");
        let img = RgbaImage::from_pixel(3, 2, image::Rgba([10, 20, 30, 255]));
        {
            let mut f = PendingFile::create(&out).unwrap();
            write_still(&mut f, Format::Png, &img).unwrap();
            // Dropped without commit: nothing is left.
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        let mut f = PendingFile::create(&out).unwrap();
        write_still(&mut f, Format::Png, &img).unwrap();
        f.commit().unwrap();
        assert_eq!(image::open(&out).unwrap().to_rgba8(), img);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let missing = dir.path().join("nope").join("x.png");
        let e = PendingFile::create(&missing).err().unwrap().to_string();
        assert!(e.contains("does not exist"), "{e}");
    }

    #[test]
    fn jpeg_drops_alpha() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("x.jpg");
        let img = RgbaImage::from_pixel(8, 8, image::Rgba([200, 100, 50, 128]));
        let mut f = PendingFile::create(&out).unwrap();
        write_still(&mut f, Format::Jpeg, &img).unwrap();
        f.commit().unwrap();
        let back = image::open(&out).unwrap();
        assert_eq!(back.color(), image::ColorType::Rgb8);
        let p = back.to_rgb8().get_pixel(4, 4).0;
        for (got, want) in p.iter().zip([200u8, 100, 50]) {
            assert!(got.abs_diff(want) <= 3, "{p:?}");
        }
    }
}
