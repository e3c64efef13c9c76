//! [`Timeline`]: the frame times at which an animated image samples a clip.
//!
//! ```
//! use armature_animation::timeline::Timeline;
//!
//! // A 2 s clip at 30 fps played once: 61 frames, the last one on the final pose.
//! let t = Timeline::new(30.0, 2.0, false);
//! assert_eq!((t.frames(), t.time(30), t.time(60)), (61, 1.0, 2.0));
//! ```

/// The frame times of an animated image: `round(fps · duration)` frames when it repeats,
/// one more (ending on the last pose) when played once, at least one; a clip of no length
/// is one frame either way (its only pose, shown for `1/fps`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timeline {
    /// Seconds of animation shown.
    pub duration: f32,
    /// Intervals between frames: `max(1, round(fps · duration))`, and 0 when `duration`
    /// is 0 (a single frame).
    pub steps: usize,
    /// Whether the image repeats: then the last interval leads back to the first frame,
    /// so there are `steps` frames; played once it ends on the pose at `duration`, one
    /// frame more.
    pub looping: bool,
    /// Frames per second (how long a single frame of a clip without length is shown).
    fps: f32,
}

impl Timeline {
    /// The frames for `fps` frames per second over `duration` seconds (a count past
    /// `usize::MAX` saturates: check [`Timeline::frames`] against what you can hold).
    pub fn new(fps: f32, duration: f32, looping: bool) -> Timeline {
        let steps = if duration > 0.0 {
            ((f64::from(fps) * f64::from(duration)).round() as usize).max(1)
        } else {
            0
        };
        Timeline {
            duration,
            steps,
            looping,
            fps,
        }
    }

    /// The number of frames (at least one).
    pub fn frames(&self) -> usize {
        if self.steps == 0 {
            1
        } else if self.looping {
            self.steps
        } else {
            self.steps.saturating_add(1)
        }
    }

    /// Seconds between frames (`1/fps` for the single frame of a clip without length).
    pub fn frame_seconds(&self) -> f64 {
        if self.steps == 0 {
            1.0 / f64::from(self.fps)
        } else {
            f64::from(self.duration) / self.steps as f64
        }
    }

    /// The clip time of frame `i`.
    pub fn time(&self, i: usize) -> f32 {
        if i == self.steps {
            self.duration
        } else {
            (f64::from(self.duration) * i as f64 / self.steps as f64) as f32
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_counts_and_times() {
        let once = Timeline::new(30.0, 2.0, false);
        assert_eq!((once.steps, once.frames()), (60, 61));
        assert_eq!(once.time(0), 0.0);
        assert_eq!(once.time(30), 1.0);
        assert_eq!(once.time(60), 2.0);
        assert!((once.frame_seconds() - 1.0 / 30.0).abs() < 1e-12);
        let looped = Timeline::new(10.0, 1.25, true);
        // 12.5 rounds to 13 intervals (round half away from zero), 13 frames.
        assert_eq!((looped.steps, looped.frames()), (13, 13));
        assert!((looped.time(12) - 1.25 * 12.0 / 13.0).abs() < 1e-6);
        // A clip without length makes exactly one frame, looping or not, shown 1/fps.
        for looping in [true, false] {
            let still = Timeline::new(30.0, 0.0, looping);
            assert_eq!(still.frames(), 1, "looping: {looping}");
            assert_eq!(still.time(0), 0.0);
            assert!((still.frame_seconds() - 1.0 / 30.0).abs() < 1e-12);
        }
        // A length too short for one interval still makes one: 1 frame, or 2 played once.
        let short = Timeline::new(30.0, 0.01, true);
        assert_eq!((short.steps, short.frames()), (1, 1));
        let short = Timeline::new(30.0, 0.01, false);
        assert_eq!((short.frames(), short.time(1)), (2, 0.01));
        assert_eq!(Timeline::new(60.0, 3600.0, false).frames(), 216_001);
        assert_eq!(Timeline::new(1e30, 1e30, false).frames(), usize::MAX);
    }
}
