//! Wiring mimic relations, for every loader that reads joints (RON, URDF).
//!
//! A file names a mimicked joint by its name, which may come later in the file than the
//! joint that mimics it; so a loader records each relation as a [`PendingMimic`] while it
//! spawns nodes and, once every joint is in the scene, [`wire`] points each follower's
//! [`Joint`] at its leader's node.

use std::collections::HashMap;

use armature_kinematics::{Joint, KinematicsError, Mimic};
use armature_scenegraph::{NodeId, Scene, SceneError};

/// A mimic relation read from a file, waiting for its leader joint to exist.
pub(crate) struct PendingMimic<C> {
    /// The node whose [`Joint`] follows the leader.
    pub follower: NodeId,
    /// The leader joint's name, as written in the file.
    pub leader: String,
    /// Factor applied to the leader's position.
    pub multiplier: f32,
    /// Added after the factor.
    pub offset: f32,
    /// What the loader needs to report a problem with this relation (a node path, a
    /// joint name).
    pub context: C,
}

/// Why a mimic relation could not be wired.
#[derive(Debug)]
pub(crate) enum MimicFailure {
    /// No joint has the leader's name; `known` lists the joints there are, sorted.
    UnknownLeader {
        /// The leader's name.
        leader: String,
        /// Every joint name, sorted.
        known: Vec<String>,
    },
    /// The joint refused the relation (a multi-DoF joint, a non-finite factor, itself).
    Kinematics(KinematicsError),
    /// The follower has no joint component.
    Scene(SceneError),
}

/// Sets the mimic relation of every follower, by leader name through `joints` (joint
/// name → the node carrying it). On a failure, returns the failing relation's context
/// and why; relations before it stay wired (loaders then drop the whole scene).
pub(crate) fn wire<C>(
    scene: &mut Scene,
    joints: &HashMap<String, NodeId>,
    pending: Vec<PendingMimic<C>>,
) -> Result<(), (C, MimicFailure)> {
    for p in pending {
        let Some(&leader) = joints.get(&p.leader) else {
            let mut known: Vec<String> = joints.keys().cloned().collect();
            known.sort();
            return Err((
                p.context,
                MimicFailure::UnknownLeader {
                    leader: p.leader,
                    known,
                },
            ));
        };
        let mut joint = match scene.get::<Joint>(p.follower) {
            Ok(j) => j.clone(),
            Err(e) => return Err((p.context, MimicFailure::Scene(e))),
        };
        let mimic = Mimic {
            leader,
            multiplier: p.multiplier,
            offset: p.offset,
        };
        if let Err(e) = joint.set_mimic(Some(mimic)) {
            return Err((p.context, MimicFailure::Kinematics(e)));
        }
        if let Err(e) = scene.insert(p.follower, joint) {
            return Err((p.context, MimicFailure::Scene(e)));
        }
    }
    Ok(())
}
