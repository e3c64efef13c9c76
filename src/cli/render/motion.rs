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

use armature_animation::TrajectoryInterpolation;
use armature_animation::timeline::Timeline;
use armature_loader::{ClipPose, Loaded, trajectory};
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

    /// The trajectory in the CSV file `path` for the joints of `scene`
    /// ([`armature_loader::trajectory::load`], within the loader's default limits).
    ///
    /// # Errors
    /// The file cannot be read, or a line is wrong (the message names the file and line).
    pub fn from_trajectory(
        scene: &Scene,
        path: &Path,
        interpolation: TrajectoryInterpolation,
        looping: bool,
    ) -> Result<Motion, CliError> {
        let limits = armature_loader::Limits::default();
        let clip =
            trajectory::load(path, scene, interpolation, &limits).map_err(|e| e.to_string())?;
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

/// [`Timeline::new`], refused over [`MAX_FRAMES`] frames.
pub fn timeline(fps: f32, duration: f32, looping: bool) -> Result<Timeline, CliError> {
    let t = Timeline::new(fps, duration, looping);
    if t.frames() > MAX_FRAMES {
        return Err(format!(
            "{} frames ({duration} s at {fps} fps) is more than {MAX_FRAMES}: lower --fps or --duration",
            t.frames()
        )
        .into());
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn more_frames_than_an_image_may_hold_are_refused() {
        assert_eq!(timeline(30.0, 2.0, false).unwrap().frames(), 61);
        let e = timeline(60.0, 3600.0, false).unwrap_err().to_string();
        assert!(e.contains("216001 frames") && e.contains("--fps"), "{e}");
    }
}
