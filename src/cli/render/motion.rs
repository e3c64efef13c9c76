//! What moves in an animated render: one of the file's clips (`--animation`) or a robot
//! trajectory from CSV (`--trajectory`), posed at clip times, and the frame times of an
//! animated image.
//!
//! Clip time runs from 0 to the clip's duration (its largest key time); before a
//! channel's first key it holds the first value, after the last key the last (glTF's
//! rule, and what `inspect --animation --time` shows). The camera that frames the scene
//! frames the whole motion ([`armature::still::motion_bounds`]), so the model moves in a
//! still frame instead of the frame following the model, and a still at `--time T` is
//! the animation's frame at `T`.

use std::path::Path;

use armature_animation::{Trajectory, TrajectoryInterpolation};
use armature_loader::{ClipPose, Loaded};
use armature_scenegraph::Scene;

use crate::cli::CliError;
use crate::cli::inspect as pose;

/// At most this many frames in one animated image.
pub const MAX_FRAMES: usize = 10_000;

/// A clip bound to the scene, ready to pose it at any time.
pub struct Motion {
    /// The clip, bound to the scene.
    pub clip: ClipPose,
    /// What is played, for messages: `animation 0 "walk"`, `trajectory wave.csv`.
    pub label: String,
}

impl Motion {
    /// The file's clip that `selector` names (a non-negative integer is an index, else
    /// the first clip of that name; `inspect --animation`'s rule).
    ///
    /// # Errors
    /// No animations, an unknown selector, or a clip the player refuses.
    pub fn from_file(loaded: &Loaded, selector: &str, looping: bool) -> Result<Motion, CliError> {
        let index = pose::choose(loaded, selector)?;
        let label = match loaded.animations[index].name() {
            "" => format!("animation {index}"),
            n => format!("animation {index} {n:?}"),
        };
        Ok(Motion {
            clip: ClipPose::new(loaded, index, looping).map_err(pose::flag_error)?,
            label,
        })
    }

    /// The trajectory in the CSV file `path` for the joints of `scene`.
    ///
    /// # Errors
    /// The file cannot be read, or a line is wrong (the message names the file and line).
    pub fn from_trajectory(
        scene: &Scene,
        path: &Path,
        interpolation: TrajectoryInterpolation,
        looping: bool,
    ) -> Result<Motion, CliError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let trajectory =
            Trajectory::parse(&text, scene).map_err(|e| format!("{}: {e}", path.display()))?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let clip = trajectory
            .to_clip(&name, interpolation)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Motion {
            clip: ClipPose::from_clip(scene, clip, looping).map_err(pose::flag_error)?,
            label: format!("trajectory {}", path.display()),
        })
    }

    /// The clip's duration in seconds.
    pub fn duration(&self) -> f32 {
        self.clip.duration()
    }
}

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
    /// The frames for `fps` frames per second over `duration` seconds.
    ///
    /// # Errors
    /// More than [`MAX_FRAMES`] frames.
    pub fn new(fps: f32, duration: f32, looping: bool) -> Result<Timeline, CliError> {
        let steps = if duration > 0.0 {
            ((f64::from(fps) * f64::from(duration)).round() as usize).max(1)
        } else {
            0
        };
        let t = Timeline {
            duration,
            steps,
            looping,
            fps,
        };
        if t.frames() > MAX_FRAMES {
            return Err(format!(
                "{} frames ({duration} s at {fps} fps) is more than {MAX_FRAMES}: lower --fps or --duration",
                t.frames()
            )
            .into());
        }
        Ok(t)
    }

    /// The number of frames (at least one).
    pub fn frames(&self) -> usize {
        if self.steps == 0 {
            1
        } else if self.looping {
            self.steps
        } else {
            self.steps + 1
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
        let once = Timeline::new(30.0, 2.0, false).unwrap();
        assert_eq!((once.steps, once.frames()), (60, 61));
        assert_eq!(once.time(0), 0.0);
        assert_eq!(once.time(30), 1.0);
        assert_eq!(once.time(60), 2.0);
        assert!((once.frame_seconds() - 1.0 / 30.0).abs() < 1e-12);
        let looped = Timeline::new(10.0, 1.25, true).unwrap();
        // 12.5 rounds to 13 intervals (round half away from zero), 13 frames.
        assert_eq!((looped.steps, looped.frames()), (13, 13));
        assert!((looped.time(12) - 1.25 * 12.0 / 13.0).abs() < 1e-6);
        // A clip without length makes exactly one frame, looping or not, shown 1/fps.
        for looping in [true, false] {
            let still = Timeline::new(30.0, 0.0, looping).unwrap();
            assert_eq!(still.frames(), 1, "looping: {looping}");
            assert_eq!(still.time(0), 0.0);
            assert!((still.frame_seconds() - 1.0 / 30.0).abs() < 1e-12);
        }
        // A length too short for one interval still makes one: 1 frame, or 2 played once.
        let short = Timeline::new(30.0, 0.01, true).unwrap();
        assert_eq!((short.steps, short.frames()), (1, 1));
        let short = Timeline::new(30.0, 0.01, false).unwrap();
        assert_eq!((short.frames(), short.time(1)), (2, 0.01));
        let e = Timeline::new(60.0, 3600.0, false).unwrap_err().to_string();
        assert!(e.contains("216001 frames") && e.contains("--fps"), "{e}");
    }
}
