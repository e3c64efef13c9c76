//! The viewer's state that needs no window, so it can be tested: what each key does
//! ([`action`], and the help text listing every key), animation playback ([`Playback`]),
//! the trackball's flick spin and axis lock ([`Flick`]), and which screenshot goes where
//! ([`Screenshots`]). `view.rs` only turns winit events and a clock into calls here.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use armature_math::Axis;
use armature_math::trackball::Spin;
use glam::Quat;

/// Seconds one `,` / `.` step moves the animation.
pub const FRAME_STEP: f32 = 1.0 / 30.0;

/// How fast a flick's spin slows down: its speed falls as `e^(−SPIN_DAMPING·t)` (to a
/// fifth in one second).
pub const SPIN_DAMPING: f32 = 1.6;

/// A spin slower than this (rad/s) stops.
pub const SPIN_MIN_SPEED: f32 = 0.05;

/// The pointer's motion over the last this many seconds of a drag sets a flick's speed.
pub const FLICK_WINDOW: f64 = 0.08;

/// A release this long (seconds) after the pointer last moved is a stop, not a flick.
pub const FLICK_HOLD: f64 = 0.05;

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

/// The trackball's memory between pointer events: the held axis lock, the drag's recent
/// steps, and the spin a flick leaves behind. Times are seconds on any monotonic clock.
#[derive(Clone, Debug)]
pub struct Flick {
    lock: Option<Axis>,
    /// `(time, rotation of the step ending then)`; the first entry is the baseline (its
    /// rotation is not counted).
    steps: VecDeque<(f64, Quat)>,
    spin: Spin,
}

impl Default for Flick {
    fn default() -> Self {
        Flick {
            lock: None,
            steps: VecDeque::new(),
            spin: Spin::STOPPED,
        }
    }
}

impl Flick {
    /// The axis orbiting is locked to, if a lock key is held.
    pub fn lock(&self) -> Option<Axis> {
        self.lock
    }

    /// A lock key went down.
    pub fn hold_axis(&mut self, axis: Axis) {
        self.lock = Some(axis);
    }

    /// A lock key went up: the lock ends if it was that key's.
    pub fn release_axis(&mut self, axis: Axis) {
        if self.lock == Some(axis) {
            self.lock = None;
        }
    }

    /// The pointer went down at `now`: any spin stops, a drag starts.
    pub fn press(&mut self, now: f64) {
        self.spin = Spin::STOPPED;
        self.steps.clear();
        self.steps.push_back((now, Quat::IDENTITY));
    }

    /// The drag turned the scene by `rotation` (view space) in the step ending at `now`.
    pub fn drag(&mut self, rotation: Quat, now: f64) {
        self.steps.push_back((now, rotation));
        while self.steps.len() > 2 && self.steps[1].0 < now - FLICK_WINDOW {
            self.steps.pop_front();
        }
    }

    /// The pointer went up at `now`: a drag still moving then leaves a spin at its
    /// recent angular velocity.
    pub fn release(&mut self, now: f64) {
        self.spin = self.flick_spin(now).unwrap_or(Spin::STOPPED);
        self.steps.clear();
    }

    fn flick_spin(&self, now: f64) -> Option<Spin> {
        let (first, _) = *self.steps.front()?;
        let (last, _) = *self.steps.back()?;
        if self.steps.len() < 2 || now - last > FLICK_HOLD || last <= first {
            return None;
        }
        // Later steps act after earlier ones: total = q_n · … · q_1.
        let total = self
            .steps
            .iter()
            .skip(1)
            .fold(Quat::IDENTITY, |acc, &(_, q)| q * acc);
        let spin = Spin::from_drag(total.normalize(), (last - first) as f32, SPIN_DAMPING).ok()?;
        (!spin.is_stopped(SPIN_MIN_SPEED)).then_some(spin)
    }

    /// Stops spinning (the view was reset).
    pub fn stop(&mut self) {
        self.spin = Spin::STOPPED;
    }

    /// Whether a flick's spin is still turning the view.
    pub fn is_spinning(&self) -> bool {
        !self.spin.is_stopped(SPIN_MIN_SPEED)
    }

    /// The view-space rotation the spin turns during the next `dt` seconds, `None` when
    /// it is not spinning.
    pub fn advance(&mut self, dt: f32) -> Option<Quat> {
        if !self.is_spinning() {
            return None;
        }
        let (q, next) = self.spin.advance(dt).ok()?;
        self.spin = if next.is_stopped(SPIN_MIN_SPEED) {
            Spin::STOPPED
        } else {
            next
        };
        Some(q)
    }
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

    #[test]
    fn a_flick_spins_at_the_drag_speed_and_slows_down() {
        let mut f = Flick::default();
        f.press(0.0);
        // 0.02 rad about y every 10 ms: 2 rad/s.
        for i in 1..=20 {
            f.drag(Quat::from_rotation_y(0.02), 0.01 * i as f64);
        }
        f.release(0.2 + 0.01);
        assert!(f.is_spinning());
        let q = f.advance(0.01).unwrap();
        let (axis, angle) = q.to_axis_angle();
        assert!(axis.abs_diff_eq(Vec3::Y, 1e-4), "{axis}");
        // ∫ 2·e^(−k t) dt over 10 ms.
        let expected = 2.0 * (1.0 - (-SPIN_DAMPING * 0.01f32).exp()) / SPIN_DAMPING;
        assert!((angle - expected).abs() < 1e-4, "{angle} vs {expected}");
        // It slows down and stops by itself.
        let first = angle;
        let later = f.advance(0.01).unwrap().to_axis_angle().1;
        assert!(later < first);
        let mut steps = 0;
        while f.advance(0.1).is_some() {
            steps += 1;
            assert!(steps < 1000, "the spin never stopped");
        }
        assert!(!f.is_spinning());
        // ln(2/0.05)/1.6 ≈ 2.3 s.
        assert!((20..=30).contains(&steps), "{steps}");
    }

    #[test]
    fn a_drag_that_stopped_before_release_does_not_spin_and_a_press_stops_a_spin() {
        let mut f = Flick::default();
        f.press(0.0);
        f.drag(Quat::from_rotation_x(0.1), 0.01);
        f.release(0.01 + FLICK_HOLD + 0.01);
        assert!(!f.is_spinning());
        assert_eq!(f.advance(0.1), None);
        f.press(1.0);
        f.drag(Quat::from_rotation_x(0.1), 1.01);
        f.release(1.01);
        assert!(f.is_spinning());
        f.press(1.2);
        assert!(!f.is_spinning());
        // Only the last FLICK_WINDOW counts: a fast start then a slow end spins slowly.
        f.press(2.0);
        f.drag(Quat::from_rotation_z(1.0), 2.01);
        for i in 2..=20 {
            f.drag(Quat::from_rotation_z(0.001), 2.0 + 0.01 * i as f64);
        }
        f.release(2.2);
        let q = f.advance(0.001).unwrap();
        // 0.1 rad/s ⇒ ~1e-4 rad in 1 ms.
        assert!(q.to_axis_angle().1 < 2e-4, "{q}");
        f.stop();
        assert!(!f.is_spinning());
    }

    #[test]
    fn holding_an_axis_locks_until_that_key_is_released() {
        let mut f = Flick::default();
        assert_eq!(f.lock(), None);
        f.hold_axis(Axis::Y);
        assert_eq!(f.lock(), Some(Axis::Y));
        f.hold_axis(Axis::X);
        f.release_axis(Axis::Y);
        assert_eq!(
            f.lock(),
            Some(Axis::X),
            "releasing another key keeps the lock"
        );
        f.release_axis(Axis::X);
        assert_eq!(f.lock(), None);
        // A locked drag turns exactly about the axis, so the spin does too.
        let tb = Trackball::new(200.0, 200.0)
            .unwrap()
            .with_lock(Some(Axis::Y));
        let d = tb
            .drag(Vec2::new(100.0, 100.0), Vec2::new(130.0, 70.0))
            .unwrap();
        f.press(0.0);
        f.drag(d.rotation, 0.02);
        f.release(0.02);
        let (axis, _) = f.advance(0.01).unwrap().to_axis_angle();
        assert!(axis.abs_diff_eq(Vec3::Y, 1e-5) || axis.abs_diff_eq(-Vec3::Y, 1e-5));
    }
}
