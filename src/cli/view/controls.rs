//! The viewer's state that needs no window, so it can be tested: what each key does
//! ([`action`], and the help text listing every key), animation playback ([`Playback`]),
//! and which screenshot goes where ([`Screenshots`]); the trackball's flick spin and axis
//! lock are [`armature_math::flick::Flick`]. `view.rs` only turns winit events and a clock
//! into calls here.

use std::path::{Path, PathBuf};

use armature_math::Axis;
use glam::Quat;

/// Seconds one `,` / `.` step moves the animation.
pub const FRAME_STEP: f32 = 1.0 / 30.0;

/// Every key and pointer gesture of the viewer, for `armature view --help`
/// (`view::AFTER_HELP`); a macro, so that `concat!` can join it to other literals.
macro_rules! keys_help {
    () => {
        "\
Mouse and keys:
  left drag              orbit (a flick keeps it spinning, slowing down)
  right/middle drag      pan (also shift + left drag)
  wheel                  zoom
  hold X, Y or Z         lock the orbit to the view's x (horizontal), y (vertical) or
                         z (towards you) axis while dragging
  space                  pause / play the animation
  [ and ]                previous / next animation
  , and .                step the animation one frame (1/30 s) back / forward (pauses)
  Tab and shift + Tab    select the next / previous joint (robots)
  Up or +, Down or -     move the selected joint within its limits
  R                      reset the view (and stop spinning)
  N                      normals view on / off
  W                      wireframe on / off (where the GPU supports it)
  C                      URDF robots: visual / collision / both geometry (as --collision)
  P                      save a screenshot (with --screenshot shot.png: shot-1.png,
                         shot-2.png, ... one new file per press)
  Esc or Q               close (with --screenshot shot.png: saves the view to shot.png)"
    };
}
pub(crate) use keys_help;

/// A key the viewer knows, independent of the window library.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    /// A character key (letters compare case-insensitively).
    Char(char),
    /// The space bar.
    Space,
    /// Escape.
    Escape,
}

/// What a key press does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Close the window.
    Quit,
    /// Back to the first framing; stop spinning.
    ResetView,
    /// Normals view on/off.
    ToggleNormals,
    /// Wireframe on/off.
    ToggleWireframe,
    /// Pause or play the animation.
    TogglePause,
    /// The next animation.
    NextClip,
    /// The previous animation.
    PreviousClip,
    /// One frame forward.
    StepForward,
    /// One frame back.
    StepBack,
    /// Lock orbiting to a view axis while the key is held.
    LockAxis(Axis),
    /// Save the view to a new numbered screenshot file.
    Screenshot,
    /// Visual → collision → both geometry (URDF robots).
    ToggleGeometry,
}

/// The action of pressing `key`, if any.
pub fn action(key: Key) -> Option<Action> {
    Some(match key {
        Key::Escape => Action::Quit,
        Key::Space => Action::TogglePause,
        Key::Char(c) => match c.to_ascii_lowercase() {
            'q' => Action::Quit,
            'r' => Action::ResetView,
            'n' => Action::ToggleNormals,
            'w' => Action::ToggleWireframe,
            'p' => Action::Screenshot,
            'c' => Action::ToggleGeometry,
            '[' => Action::PreviousClip,
            ']' => Action::NextClip,
            ',' => Action::StepBack,
            '.' => Action::StepForward,
            'x' => Action::LockAxis(Axis::X),
            'y' => Action::LockAxis(Axis::Y),
            'z' => Action::LockAxis(Axis::Z),
            _ => return None,
        },
    })
}

/// Which clip plays and where: the clock of the viewer's animation. Clips repeat.
#[derive(Clone, Debug, PartialEq)]
pub struct Playback {
    durations: Vec<f32>,
    current: usize,
    time: f32,
    paused: bool,
}

impl Playback {
    /// Playback of clips with these durations, starting with clip `start` (clamped to
    /// the last) at time 0, playing.
    pub fn new(durations: Vec<f32>, start: usize) -> Playback {
        Playback {
            current: start.min(durations.len().saturating_sub(1)),
            durations,
            time: 0.0,
            paused: false,
        }
    }

    /// The clip playing, `None` when there are none.
    pub fn current(&self) -> Option<usize> {
        (!self.durations.is_empty()).then_some(self.current)
    }

    /// The time in the current clip, in `[0, duration)` (0 for a clip without length).
    pub fn time(&self) -> f32 {
        self.time
    }

    /// Whether the clock stands still.
    pub fn is_paused(&self) -> bool {
        self.paused
    }

    /// Whether the clock moves (there is a clip and it is not paused).
    pub fn is_playing(&self) -> bool {
        !self.paused && !self.durations.is_empty()
    }

    fn wrap(&self, t: f32) -> f32 {
        match self.durations.get(self.current) {
            Some(&d) if d > 0.0 => {
                let w = t.rem_euclid(d);
                // rem_euclid can round up to d itself for tiny negative t.
                if w >= d { 0.0 } else { w }
            }
            _ => 0.0,
        }
    }

    /// Moves the clock by `dt` seconds of wall time unless paused.
    pub fn advance(&mut self, dt: f32) {
        if self.is_playing() && dt.is_finite() {
            self.time = self.wrap(self.time + dt);
        }
    }

    /// Pauses a playing clock, plays a paused one.
    pub fn toggle_pause(&mut self) {
        self.paused = !self.paused;
    }

    /// Moves `frames` steps of [`FRAME_STEP`] (negative: back) and pauses.
    pub fn step(&mut self, frames: i32) {
        self.paused = true;
        self.time = self.wrap(self.time + frames as f32 * FRAME_STEP);
    }

    /// Switches `by` clips forwards (negative: back), wrapping around, from time 0.
    pub fn switch(&mut self, by: isize) {
        let n = self.durations.len() as isize;
        if n > 0 {
            self.current = (self.current as isize + by).rem_euclid(n) as usize;
            self.time = 0.0;
        }
    }

    /// Applies a playback action; `false` for the actions it does not handle.
    pub fn handle(&mut self, a: Action) -> bool {
        match a {
            Action::TogglePause => self.toggle_pause(),
            Action::NextClip => self.switch(1),
            Action::PreviousClip => self.switch(-1),
            Action::StepForward => self.step(1),
            Action::StepBack => self.step(-1),
            _ => return false,
        }
        true
    }
}

/// Where `view --screenshot FILE` saves: the view when the window closes (however it
/// closes: the window's close button, Esc or Q, or `--frames`) to `FILE` itself, and each
/// `P` press to a new numbered file beside it (`shot.png`: `shot-1.png`, `shot-2.png`,
/// …), skipping numbers whose file exists, so no press overwrites an earlier shot.
/// Without `--screenshot` nothing is saved and `P` says how to ask for it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Screenshots {
    base: Option<PathBuf>,
    pressed: u32,
}

impl Screenshots {
    /// Screenshots to `base` (`None`: none).
    pub fn new(base: Option<PathBuf>) -> Self {
        Screenshots { base, pressed: 0 }
    }

    /// The file the closing view is saved to.
    pub fn on_close(&self) -> Option<&Path> {
        self.base.as_deref()
    }

    /// The file a `P` press saves to: the next numbered name for which `exists` is false.
    pub fn on_press(&mut self, exists: impl Fn(&Path) -> bool) -> Option<PathBuf> {
        let base = self.base.as_deref()?;
        loop {
            self.pressed += 1;
            let p = numbered(base, self.pressed);
            if !exists(&p) || self.pressed == u32::MAX {
                return Some(p);
            }
        }
    }
}

/// `shot.png` with `-n` before its extension: `shot-n.png` (`shot-n` without one).
pub fn numbered(base: &Path, n: u32) -> PathBuf {
    let stem = base
        .file_stem()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    let name = match base.extension() {
        Some(e) => format!("{stem}-{n}.{}", e.to_string_lossy()),
        None => format!("{stem}-{n}"),
    };
    base.with_file_name(name)
}

/// The camera rotation after the scene turned by `view_rotation` (a trackball drag, in
/// view space): the camera turns the opposite way, as `OrbitController::orbit` does.
pub fn turn(camera: Quat, view_rotation: Quat) -> Quat {
    (camera * view_rotation.inverse()).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use armature_math::trackball::Trackball;
    use armature_render::OrbitController;
    use armature_scenegraph::Aabb;
    use glam::{Vec2, Vec3};

    const KEYS_HELP: &str = keys_help!();

    #[test]
    fn every_key_with_an_action_is_in_the_help_and_the_help_names_no_dead_key() {
        let keys = (' '..='~')
            .map(Key::Char)
            .chain([Key::Space, Key::Escape])
            .filter(|&k| action(k).is_some());
        let mut count = 0;
        for k in keys {
            let label = match k {
                Key::Space => "space".to_owned(),
                Key::Escape => "Esc".to_owned(),
                Key::Char(c) => c.to_ascii_uppercase().to_string(),
            };
            // Letters are listed upper case; punctuation as typed.
            let listed = KEYS_HELP.lines().any(|l| {
                let keys_column = l.trim_start().split("  ").next().unwrap_or("");
                keys_column
                    .split(' ')
                    .any(|w| w == label || w.trim_end_matches(',') == label)
            });
            assert!(listed, "{k:?} ({label}) is missing from the help");
            count += 1;
        }
        // q r n w p c [ ] , . x y z (and upper-case letters) + space + Esc.
        assert_eq!(count, 13 + 9 + 2);
        assert_eq!(action(Key::Char('P')), Some(Action::Screenshot));
        assert_eq!(action(Key::Char('C')), Some(Action::ToggleGeometry));
        assert_eq!(action(Key::Char('A')), None);
        assert_eq!(action(Key::Char('X')), Some(Action::LockAxis(Axis::X)));
    }

    #[test]
    fn screenshots_go_to_the_file_on_close_and_to_new_numbered_files_per_press() {
        let mut s = Screenshots::new(Some(PathBuf::from("out/shot.png")));
        assert_eq!(s.on_close(), Some(Path::new("out/shot.png")));
        let none = |_: &Path| false;
        assert_eq!(s.on_press(none), Some(PathBuf::from("out/shot-1.png")));
        assert_eq!(s.on_press(none), Some(PathBuf::from("out/shot-2.png")));
        // Files from an earlier run are skipped, not overwritten.
        let taken = |p: &Path| p == Path::new("out/shot-3.png") || p == Path::new("out/shot-4.png");
        assert_eq!(s.on_press(taken), Some(PathBuf::from("out/shot-5.png")));
        // Pressing does not change where the closing view goes.
        assert_eq!(s.on_close(), Some(Path::new("out/shot.png")));
        assert_eq!(numbered(Path::new("shot"), 7), PathBuf::from("shot-7"));
        assert_eq!(
            numbered(Path::new("a.b.png"), 1),
            PathBuf::from("a.b-1.png")
        );
        // Without --screenshot nothing is saved.
        let mut off = Screenshots::new(None);
        assert_eq!(off.on_close(), None);
        assert_eq!(off.on_press(none), None);
    }

    #[test]
    fn playback_wraps_pauses_steps_and_switches() {
        let mut p = Playback::new(vec![2.0, 0.5, 0.0], 0);
        assert_eq!(
            (p.current(), p.time(), p.is_playing()),
            (Some(0), 0.0, true)
        );
        p.advance(1.5);
        assert_eq!(p.time(), 1.5);
        p.advance(1.0); // 2.5 wraps to 0.5
        assert!((p.time() - 0.5).abs() < 1e-6);
        assert!(p.handle(Action::TogglePause));
        p.advance(1.0);
        assert!((p.time() - 0.5).abs() < 1e-6, "paused: the clock stands");
        p.toggle_pause();
        assert!(p.handle(Action::StepForward));
        assert!(p.is_paused(), "stepping pauses");
        assert!((p.time() - (0.5 + FRAME_STEP)).abs() < 1e-6);
        p.step(-2);
        assert!((p.time() - (0.5 - FRAME_STEP)).abs() < 1e-6);
        // Stepping back from 0 wraps to the end.
        let mut q = Playback::new(vec![2.0], 0);
        q.step(-1);
        assert!((q.time() - (2.0 - FRAME_STEP)).abs() < 1e-6);
        // Switching wraps around and restarts at 0.
        p.handle(Action::PreviousClip);
        assert_eq!((p.current(), p.time()), (Some(2), 0.0));
        p.toggle_pause();
        p.advance(0.7);
        assert_eq!(p.time(), 0.0, "a clip without length stays at 0");
        p.handle(Action::NextClip);
        assert_eq!(p.current(), Some(0));
        p.switch(4);
        assert_eq!(p.current(), Some(1));
        assert!(!p.handle(Action::ResetView));
        // No clips: nothing plays, nothing panics.
        let mut none = Playback::new(vec![], 3);
        none.advance(1.0);
        none.switch(1);
        none.step(1);
        assert_eq!(
            (none.current(), none.time(), none.is_playing()),
            (None, 0.0, false)
        );
        assert_eq!(Playback::new(vec![1.0, 1.0], 9).current(), Some(1));
    }

    #[test]
    fn turning_matches_the_orbit_controller() {
        let bounds = Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let mut c = OrbitController::framing(&bounds, 0.4, 0.2, 0.8, 300, 200);
        let start = c.rotation;
        let (from, to) = (Vec2::new(150.0, 100.0), Vec2::new(190.0, 80.0));
        c.orbit(from, to);
        let drag = Trackball::new(300.0, 200.0)
            .unwrap()
            .drag(from, to)
            .unwrap();
        assert!(turn(start, drag.rotation).abs_diff_eq(c.rotation, 1e-6));
    }
}
