//! Posing a loaded file with one of its clips at a time: the one function every caller
//! (inspect, render, view, the Python package, tests) poses with.
//!
//! A pose is made by the animation crate's [`Player`]: one layer of the clip at weight 1,
//! sought to the time. Before the clip's first keys each channel holds its first value
//! and after its last keys its last value (glTF's rule, [`LoopMode::Once`]), so a
//! negative time shows the first keys; with `looping` ([`LoopMode::Repeat`]) the time
//! wraps. The player writes node transforms, joint positions and morph weights
//! ([`MorphWeights`](armature_scenegraph::MorphWeights)); skin joints outside the loaded
//! scene are posed with the same clip through their own parent chain in the file
//! ([`Loaded::pose_unloaded_joints`]); then the scene is propagated, so world matrices,
//! skins' joint matrices and bounds are those of the pose.
//!
//! ```
//! use armature_loader::{load_bytes, LoadOptions};
//!
//! let gltf = br#"{
//!   "asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"name": "n"}],
//!   "buffers": [{"byteLength": 32,
//!     "uri": "data:application/octet-stream;base64,AAAAAAAAgD8AAAAAAAAAAAAAAAAAAAAAAAAgQQAAAAA="}],
//!   "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 8},
//!                   {"buffer": 0, "byteOffset": 8, "byteLength": 24}],
//!   "accessors": [
//!     {"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
//!     {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"}],
//!   "animations": [{"name": "slide", "samplers": [{"input": 0, "output": 1}],
//!     "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}]
//! }"#;
//! let mut loaded = load_bytes(gltf, &LoadOptions::default())?;
//! let clip = loaded.find_animation("slide")?;
//! let info = loaded.pose(clip, 0.5)?;
//! assert_eq!((info.index, info.duration), (0, 1.0));
//! let n = loaded.nodes.node(0).unwrap();
//! assert_eq!(loaded.scene.world(n)?.translation.y, 5.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::sync::Arc;

use armature_animation::{AnimationError, Clip, LayerId, LoopMode, Player};
use armature_scenegraph::Scene;

use crate::Loaded;
use crate::skin::{Skin, UnloadedRig};

/// Why a clip could not be chosen or a pose made. Nothing is changed when one is returned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PoseError {
    /// The file has no animations.
    #[error("the file has no animations")]
    NoAnimations,
    /// An animation index past the end.
    #[error("animation {index}: out of range; the file has {}: {available}", animations(*count))]
    NoSuchIndex {
        /// The index asked for.
        index: usize,
        /// How many animations the file has.
        count: usize,
        /// The animations, `0 "walk", 1, …`.
        available: String,
    },
    /// No animation has the name asked for.
    #[error("animation {name:?}: no animation has that name; the file has {}: {available}", animations(*count))]
    NoSuchName {
        /// The name asked for.
        name: String,
        /// How many animations the file has.
        count: usize,
        /// The animations, `0 "walk", 1, …`.
        available: String,
    },
    /// A time that is NaN or infinite (or past `f32`'s range).
    #[error("time {0}: expected a finite number of seconds")]
    NonFiniteTime(f64),
    /// The player refused the clip or the scene (a node removed since loading).
    #[error(transparent)]
    Animation(#[from] AnimationError),
}

/// The clip a scene was posed with, as [`Loaded::pose`] returns it.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseInfo {
    /// The clip's index among [`Loaded::animations`].
    pub index: usize,
    /// Its name (`None` when unnamed).
    pub name: Option<String>,
    /// The time asked for, in seconds, as given (the clip is sampled at its `f32`).
    pub time: f64,
    /// The clip's duration (its largest key time).
    pub duration: f32,
}

/// `1 animation`, `2 animations`.
fn animations(count: usize) -> String {
    match count {
        1 => "1 animation".to_owned(),
        n => format!("{n} animations"),
    }
}

/// `0 "walk", 1, 2 "run"`: the clips by index and name, for messages.
fn available(clips: &[Clip]) -> String {
    let names: Vec<String> = clips
        .iter()
        .enumerate()
        .map(|(i, c)| match c.name() {
            "" => i.to_string(),
            n => format!("{i} {n:?}"),
        })
        .collect();
    names.join(", ")
}

impl Loaded {
    /// The animation `selector` names: a non-negative integer is an index of
    /// [`Loaded::animations`], anything else the name of the first clip so named.
    ///
    /// # Errors
    /// No animations, an index past the end or an unknown name; the message lists the
    /// clips the file has.
    pub fn find_animation(&self, selector: &str) -> Result<usize, PoseError> {
        let clips = &self.animations;
        if clips.is_empty() {
            return Err(PoseError::NoAnimations);
        }
        if let Ok(index) = selector.trim().parse::<usize>() {
            return self.check_animation(index);
        }
        clips
            .iter()
            .position(|c| !c.name().is_empty() && c.name() == selector)
            .ok_or_else(|| PoseError::NoSuchName {
                name: selector.to_owned(),
                count: clips.len(),
                available: available(clips),
            })
    }

    /// `index` when it is one of [`Loaded::animations`].
    ///
    /// # Errors
    /// No animations, or an index past the end.
    pub fn check_animation(&self, index: usize) -> Result<usize, PoseError> {
        match self.animations.len() {
            0 => Err(PoseError::NoAnimations),
            n if index < n => Ok(index),
            count => Err(PoseError::NoSuchIndex {
                index,
                count,
                available: available(&self.animations),
            }),
        }
    }

    /// Poses the scene with animation `animation` at `time` seconds (see the
    /// [module docs](crate::pose)): node transforms, joint positions, morph weights, skin
    /// joints outside the scene, then propagation. To pose many times, keep a
    /// [`ClipPose`] instead (it binds the clip once).
    ///
    /// # Errors
    /// An animation index past the end, a time that is not finite, or a clip the player
    /// refuses; the scene is unchanged then.
    pub fn pose(&mut self, animation: usize, time: f64) -> Result<PoseInfo, PoseError> {
        let sampled = time as f32;
        if !time.is_finite() || !sampled.is_finite() {
            return Err(PoseError::NonFiniteTime(time));
        }
        let mut clip = ClipPose::new(self, animation, false)?;
        clip.pose(self, sampled)?;
        Ok(clip.info(time))
    }
}

/// A clip bound to a loaded scene, ready to pose it at any time (the player is made
/// once): what an animated render or a viewer poses every frame with.
pub struct ClipPose {
    player: Player,
    layer: LayerId,
    /// The file's animation index (`None`: a clip from elsewhere, e.g. a trajectory).
    animation: Option<usize>,
    name: Option<String>,
    duration: f32,
    rig: Option<Arc<UnloadedRig>>,
}

impl std::fmt::Debug for ClipPose {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClipPose")
            .field("animation", &self.animation)
            .field("name", &self.name)
            .field("duration", &self.duration)
            .finish_non_exhaustive()
    }
}

impl ClipPose {
    /// Animation `animation` of `loaded`, played once (times before 0 hold the first
    /// keys, after the duration the last) or, with `looping`, repeating.
    ///
    /// # Errors
    /// An index past the end, or a clip the player refuses.
    pub fn new(loaded: &Loaded, animation: usize, looping: bool) -> Result<Self, PoseError> {
        let index = loaded.check_animation(animation)?;
        let mut pose = Self::from_clip(&loaded.scene, loaded.animations[index].clone(), looping)?;
        pose.animation = Some(index);
        pose.rig = loaded.unloaded_rig.clone();
        Ok(pose)
    }

    /// Any clip bound to `scene`'s nodes (a robot trajectory's clip, a clip built by
    /// hand); it poses no skin joints outside the scene.
    ///
    /// # Errors
    /// A clip the player refuses (a target not in `scene`).
    pub fn from_clip(scene: &Scene, clip: Clip, looping: bool) -> Result<Self, PoseError> {
        let duration = clip.duration();
        let name = (!clip.name().is_empty()).then(|| clip.name().to_owned());
        let mut player = Player::new(scene, vec![clip])?;
        let layer = player.add_layer(0)?;
        let mode = if looping {
            LoopMode::Repeat
        } else {
            LoopMode::Once
        };
        player.set_loop_mode(layer, mode)?;
        player.pause(layer)?;
        Ok(ClipPose {
            player,
            layer,
            animation: None,
            name,
            duration,
            rig: None,
        })
    }

    /// The clip's duration in seconds (its largest key time).
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// The file's animation index, `None` for a clip from elsewhere.
    pub fn animation(&self) -> Option<usize> {
        self.animation
    }

    /// What [`Loaded::pose`] returns for a pose at `time`.
    pub fn info(&self, time: f64) -> PoseInfo {
        PoseInfo {
            index: self.animation.unwrap_or(0),
            name: self.name.clone(),
            time,
            duration: self.duration,
        }
    }

    /// Poses `loaded` at clip time `time` and propagates it.
    ///
    /// # Errors
    /// A time that is not finite, or an animated node removed since binding.
    pub fn pose(&mut self, loaded: &mut Loaded, time: f32) -> Result<(), PoseError> {
        self.pose_parts(&mut loaded.scene, &mut loaded.skins, time)
    }

    /// [`ClipPose::pose`] for a scene and its skins held apart from their [`Loaded`]
    /// (the skins' joints outside the scene follow the clip; pass `&mut []` for none).
    ///
    /// # Errors
    /// As [`ClipPose::pose`].
    pub fn pose_parts(
        &mut self,
        scene: &mut Scene,
        skins: &mut [Skin],
        time: f32,
    ) -> Result<(), PoseError> {
        if !time.is_finite() {
            return Err(PoseError::NonFiniteTime(time.into()));
        }
        self.player.seek(self.layer, time)?;
        self.player.evaluate();
        self.player.apply(scene)?;
        if let Some(rig) = &self.rig {
            // The clip time after the loop mode (a looping clip's time wraps).
            let clip_time = self.player.layer(self.layer)?.time(self.duration);
            for skin in skins {
                skin.pose_unloaded_joints(scene, rig, self.animation, clip_time);
            }
        }
        scene.update();
        Ok(())
    }

    /// Puts what the clip animates back to its rest pose (the values when the clip was
    /// bound; the file's rest pose for skin joints outside the scene) and propagates:
    /// for switching from one clip to another that animates other nodes.
    ///
    /// # Errors
    /// An animated node removed since binding.
    pub fn rest_parts(&mut self, scene: &mut Scene, skins: &mut [Skin]) -> Result<(), PoseError> {
        self.player.set_weight(self.layer, 0.0)?;
        self.player.evaluate();
        let applied = self.player.apply(scene);
        self.player.set_weight(self.layer, 1.0)?;
        applied?;
        if let Some(rig) = &self.rig {
            for skin in skins {
                skin.pose_unloaded_joints(scene, rig, None, 0.0);
            }
        }
        scene.update();
        Ok(())
    }
}

/// Every clip of a loaded file bound once ([`ClipPose`], played once), one of them shown
/// at a time: a viewer's switchable animations. Showing another clip first puts what the
/// previous one animated back at rest, so a clip never leaves its pose on nodes the next
/// one does not animate.
#[derive(Debug)]
pub struct ClipSet {
    clips: Vec<ClipPose>,
    /// The file's skins, whose joints outside the loaded scene the clips pose.
    skins: Vec<Skin>,
    /// The clip posed last.
    last: Option<usize>,
    /// The clips as [`PoseError::NoSuchIndex`] lists them.
    available: String,
}

impl ClipSet {
    /// Every clip of `loaded` (none for a file without animations).
    ///
    /// # Errors
    /// A clip the player refuses.
    pub fn new(loaded: &Loaded) -> Result<ClipSet, PoseError> {
        let clips = (0..loaded.animations.len())
            .map(|i| ClipPose::new(loaded, i, false))
            .collect::<Result<_, _>>()?;
        Ok(ClipSet {
            clips,
            skins: loaded.skins.clone(),
            last: None,
            available: available(&loaded.animations),
        })
    }

    /// How many clips there are.
    pub fn len(&self) -> usize {
        self.clips.len()
    }

    /// `true` without clips.
    pub fn is_empty(&self) -> bool {
        self.clips.is_empty()
    }

    /// Each clip's duration in seconds, in the file's order.
    pub fn durations(&self) -> Vec<f32> {
        self.clips.iter().map(ClipPose::duration).collect()
    }

    /// How a person names clip `i`: `animation 1 "Walk"`, or `animation 1` when unnamed.
    pub fn label(&self, i: usize) -> String {
        match self.clips.get(i).and_then(|c| c.name.as_deref()) {
            Some(name) => format!("animation {i} {name:?}"),
            None => format!("animation {i}"),
        }
    }

    /// Poses `scene` with clip `clip` at `time` and propagates it, after putting the
    /// clip shown before back at rest when it was another one.
    ///
    /// # Errors
    /// [`PoseError::NoSuchIndex`] for a clip past the end; as [`ClipPose::pose_parts`].
    pub fn pose(&mut self, scene: &mut Scene, clip: usize, time: f32) -> Result<(), PoseError> {
        if clip >= self.clips.len() {
            return Err(PoseError::NoSuchIndex {
                index: clip,
                count: self.clips.len(),
                available: self.available.clone(),
            });
        }
        if let Some(last) = self.last.filter(|&l| l != clip) {
            self.clips[last].rest_parts(scene, &mut self.skins)?;
        }
        self.last = Some(clip);
        self.clips[clip].pose_parts(scene, &mut self.skins, time)
    }
}

#[cfg(test)]
mod clip_set_tests {
    use armature_scenegraph::Transform;
    use glam::Vec3;

    use super::*;
    use crate::{Channel, Format, Interpolation, Property, Sampler, SourceMap};

    /// A hand at (0, 1, 0) and two clips moving it over 1 s: "up" by (0, 2, 0), an
    /// unnamed one by (3, 0, 0).
    fn two_clips() -> (Loaded, armature_scenegraph::NodeId, Vec3) {
        let mut scene = Scene::new();
        let rest = Vec3::Y;
        let hand = scene
            .spawn(None, Transform::from_translation(rest))
            .unwrap();
        let clip = |name: &str, to: Vec3| {
            let s =
                Sampler::vec3(Interpolation::Linear, vec![0.0, 1.0], &[rest, rest + to]).unwrap();
            Clip::new(
                name,
                vec![Channel::new(hand, Property::Translation, s).unwrap()],
            )
            .unwrap()
        };
        let mut loaded = Loaded::new(scene, Format::Ron, SourceMap::default());
        loaded.animations = vec![
            clip("up", Vec3::new(0.0, 2.0, 0.0)),
            clip("", Vec3::X * 3.0),
        ];
        (loaded, hand, rest)
    }

    #[test]
    fn shows_one_clip_at_a_time_and_rests_the_one_before() {
        let (mut loaded, hand, rest) = two_clips();
        let mut set = ClipSet::new(&loaded).unwrap();
        assert_eq!((set.len(), set.durations()), (2, vec![1.0, 1.0]));
        assert_eq!(
            (set.label(0), set.label(1)),
            ("animation 0 \"up\"".to_owned(), "animation 1".to_owned())
        );
        let at = |l: &Loaded| l.scene.local(hand).unwrap().translation();
        set.pose(&mut loaded.scene, 1, 0.5).unwrap();
        assert!(at(&loaded).abs_diff_eq(rest + Vec3::new(1.5, 0.0, 0.0), 1e-6));
        // "up" at 0.25 s: the other clip's x offset is gone, not kept.
        set.pose(&mut loaded.scene, 0, 0.25).unwrap();
        assert!(at(&loaded).abs_diff_eq(rest + Vec3::new(0.0, 0.5, 0.0), 1e-6));
        assert!(
            loaded
                .scene
                .world(hand)
                .unwrap()
                .translation
                .abs_diff_eq((rest + Vec3::new(0.0, 0.5, 0.0)).into(), 1e-6)
        );
        let e = set.pose(&mut loaded.scene, 2, 0.0).unwrap_err();
        assert!(
            matches!(
                e,
                PoseError::NoSuchIndex {
                    index: 2,
                    count: 2,
                    ..
                }
            ),
            "{e}"
        );
        assert!(matches!(
            set.pose(&mut loaded.scene, 0, f32::NAN),
            Err(PoseError::NonFiniteTime(_))
        ));
        loaded.animations.clear();
        assert!(ClipSet::new(&loaded).unwrap().is_empty());
    }
}
