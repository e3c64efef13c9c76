//! The [`Joint`] component: how a link moves relative to its parent.

use glam::{Affine3A, Quat, Vec3};

use super::KinematicsError;
use armature_scenegraph::{NodeId, Transform};

/// The kind of a joint: URDF's six, and MuJoCo's ball joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// No motion: the link is rigidly attached (position length 0).
    Fixed,
    /// Rotation about the axis by `q` radians, within limits (length 1).
    Revolute,
    /// Rotation about the axis by `q` radians without limits (length 1).
    Continuous,
    /// Translation along the axis by `q` (length 1), within limits.
    Prismatic,
    /// Free motion: `[x, y, z, qx, qy, qz, qw]`, a translation then a rotation given as a
    /// unit quaternion (length 7, 6 degrees of freedom).
    Floating,
    /// Motion in the plane perpendicular to the axis: `[x, y, θ]`, a translation in the
    /// plane then a rotation by θ about the axis (length 3). For the axis `+Z` the plane's
    /// x and y are the joint frame's; for another axis `n` they are the images of x and y
    /// under the shortest rotation taking `+Z` to `n`.
    Planar,
    /// A spherical joint (MuJoCo's `ball`): a rotation given as a unit quaternion
    /// `[qx, qy, qz, qw]` (length 4, 3 degrees of freedom), about the joint's
    /// [anchor](Joint::anchor).
    Ball,
}

impl JointKind {
    /// Every kind, in declaration order.
    pub const ALL: [JointKind; 7] = [
        JointKind::Fixed,
        JointKind::Revolute,
        JointKind::Continuous,
        JointKind::Prismatic,
        JointKind::Floating,
        JointKind::Planar,
        JointKind::Ball,
    ];

    /// How many numbers a position of this kind has (0, 1, 3, 4 or 7).
    pub const fn position_len(self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic => 1,
            JointKind::Planar => 3,
            JointKind::Ball => 4,
            JointKind::Floating => 7,
        }
    }

    /// Degrees of freedom (the size of a velocity): like [`Self::position_len`] except
    /// that a floating joint has 6 and a ball joint 3.
    pub const fn dof(self) -> usize {
        match self {
            JointKind::Floating => 6,
            JointKind::Ball => 3,
            k => k.position_len(),
        }
    }

    /// Where the unit quaternion `[qx, qy, qz, qw]` starts in a position of this kind
    /// (floating: 3, ball: 0), `None` for the kinds without one.
    pub const fn quaternion_start(self) -> Option<usize> {
        match self {
            JointKind::Floating => Some(3),
            JointKind::Ball => Some(0),
            _ => None,
        }
    }

    /// `false` only for [`JointKind::Fixed`].
    pub const fn is_movable(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }

    /// `true` for the kinds that can have position limits (revolute and prismatic).
    pub const fn can_have_limits(self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Prismatic)
    }

    /// `true` for the kinds whose joint axis matters (revolute, continuous, prismatic,
    /// planar).
    pub const fn uses_axis(self) -> bool {
        !matches!(
            self,
            JointKind::Fixed | JointKind::Floating | JointKind::Ball
        )
    }

    /// The name: URDF's `"fixed"`, `"revolute"`, `"continuous"`, `"prismatic"`,
    /// `"floating"`, `"planar"`, and `"ball"`.
    pub const fn name(self) -> &'static str {
        match self {
            JointKind::Fixed => "fixed",
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Floating => "floating",
            JointKind::Planar => "planar",
            JointKind::Ball => "ball",
        }
    }

    /// The kind of a name (see [`Self::name`]).
    pub fn from_name(name: &str) -> Option<JointKind> {
        JointKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

impl std::fmt::Display for JointKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Position limits of a revolute or prismatic joint (radians or scene units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// The smallest allowed position.
    pub lower: f32,
    /// The largest allowed position.
    pub upper: f32,
}

impl Limits {
    /// `true` when `lower ≤ q ≤ upper`.
    pub fn contains(&self, q: f32) -> bool {
        self.lower <= q && q <= self.upper
    }

    /// `q` clamped into the limits.
    pub fn clamp(&self, q: f32) -> f32 {
        q.clamp(self.lower, self.upper)
    }
}

/// A mimic relation: the joint's position is `multiplier · q_leader + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mimic {
    /// The node carrying the leader joint.
    pub leader: NodeId,
    /// Factor applied to the leader's position (URDF default 1).
    pub multiplier: f32,
    /// Added after the factor (URDF default 0).
    pub offset: f32,
}

/// Component: the joint that connects a node (a robot link) to its parent.
///
/// The node's local transform is `origin · pivot(motion(q))`: the origin places the joint
/// frame in the parent's frame, and the motion moves the link in the joint frame (a
/// rotation about or a translation along the unit axis, a planar, ball or free motion).
/// `pivot(M) = T(anchor) · M · T(−anchor)` makes rotations turn about the
/// [anchor](Joint::anchor), a point of the joint frame (MuJoCo's joint `pos`; zero, so
/// no change, for URDF, whose joint frame is the link frame). The local is
/// written from the joint by [`set_joint_position`](super::set_joint_position),
/// [`apply_joints`](super::apply_joints) or [`Robot::apply`](super::Robot::apply), before
/// propagation.
///
/// A node may carry several joints (MuJoCo's bodies with two or three hinges): the
/// component is the node's first joint and holds the others, in order, as its
/// [stacked](Joint::stacked) joints. Each stacked joint has its own origin (relative to
/// the frame the previous joints moved), anchor, axis, limits and position, and the
/// node's local is the product `L₀ · L₁ · …` of their locals `Lₖ = originₖ ·
/// pivot(motionₖ(qₖ))`. A joint is named in the scene by a [`JointId`](super::JointId):
/// its node and its place among the node's joints (0 for the component itself).
///
/// Positions have three setters: [`Joint::set_position`] rejects values outside the
/// limits with a typed error, [`Joint::set_position_clamped`] clamps them into the limits
/// and [`Joint::set_position_unchecked`] stores them as given (for simulation code that
/// handles limits itself).
///
/// ```
/// use armature_kinematics::{Joint, JointKind};
/// use glam::Vec3;
/// let mut elbow = Joint::revolute("elbow", Vec3::X, -1.0, 2.0)?;
/// elbow.set_position(&[0.5])?;
/// assert!(elbow.set_position(&[3.0]).is_err());
/// elbow.set_position_clamped(&[3.0])?;
/// assert_eq!(elbow.position(), &[2.0]);
/// assert_eq!(elbow.kind(), JointKind::Revolute);
/// # Ok::<(), armature_kinematics::KinematicsError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    name: String,
    kind: JointKind,
    axis: Vec3,
    origin: Transform,
    anchor: Vec3,
    position: [f32; 7],
    limits: Option<Limits>,
    velocity_limit: Option<f32>,
    effort_limit: Option<f32>,
    mimic: Option<Mimic>,
    /// The node's further joints, applied after this one in order (see
    /// [`Joint::with_stacked`]); empty for URDF.
    stacked: Vec<Joint>,
}

const ZERO_POSITION: [f32; 7] = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
const BALL_ZERO: [f32; 7] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];

impl Joint {
    /// A joint of any kind with the given axis (normalised; ignored by fixed and floating
    /// joints, the plane normal of a planar joint), identity origin, zero position and no
    /// limits.
    pub fn new(
        name: impl Into<String>,
        kind: JointKind,
        axis: Vec3,
    ) -> Result<Joint, KinematicsError> {
        let name = name.into();
        let axis = if kind.uses_axis() {
            let n = axis
                .try_normalize()
                .ok_or_else(|| KinematicsError::BadAxis {
                    joint: name.clone(),
                    axis: axis.to_array(),
                })?;
            // Axes that are already unit (to f32 rounding) are kept as given, so that
            // normalising is idempotent and saved axes read back bit for bit.
            if (axis.length_squared() - 1.0).abs() <= 4.0 * f32::EPSILON {
                axis
            } else {
                n
            }
        } else {
            Vec3::X
        };
        let mut position = [0.0; 7];
        match kind {
            JointKind::Floating => position = ZERO_POSITION,
            JointKind::Ball => position = BALL_ZERO,
            _ => {}
        }
        Ok(Joint {
            name,
            kind,
            axis,
            origin: Transform::IDENTITY,
            anchor: Vec3::ZERO,
            position,
            limits: None,
            velocity_limit: None,
            effort_limit: None,
            mimic: None,
            stacked: Vec::new(),
        })
    }

    /// A fixed joint.
    pub fn fixed(name: impl Into<String>) -> Joint {
        Joint::new(name, JointKind::Fixed, Vec3::X).expect("fixed joints have no axis to check")
    }

    /// A revolute joint about `axis` limited to `[lower, upper]` radians.
    pub fn revolute(
        name: impl Into<String>,
        axis: Vec3,
        lower: f32,
        upper: f32,
    ) -> Result<Joint, KinematicsError> {
        Joint::new(name, JointKind::Revolute, axis)?.with_limits(lower, upper)
    }

    /// An unlimited revolute joint about `axis`.
    pub fn continuous(name: impl Into<String>, axis: Vec3) -> Result<Joint, KinematicsError> {
        Joint::new(name, JointKind::Continuous, axis)
    }

    /// A prismatic joint along `axis` limited to `[lower, upper]`.
    pub fn prismatic(
        name: impl Into<String>,
        axis: Vec3,
        lower: f32,
        upper: f32,
    ) -> Result<Joint, KinematicsError> {
        Joint::new(name, JointKind::Prismatic, axis)?.with_limits(lower, upper)
    }

    /// A free 6-DoF joint.
    pub fn floating(name: impl Into<String>) -> Joint {
        Joint::new(name, JointKind::Floating, Vec3::X)
            .expect("floating joints have no axis to check")
    }

    /// A planar joint moving in the plane perpendicular to `normal`.
    pub fn planar(name: impl Into<String>, normal: Vec3) -> Result<Joint, KinematicsError> {
        Joint::new(name, JointKind::Planar, normal)
    }

    /// A ball (spherical) joint, turning about its anchor (see [`Joint::with_anchor`]).
    pub fn ball(name: impl Into<String>) -> Joint {
        Joint::new(name, JointKind::Ball, Vec3::X).expect("ball joints have no axis to check")
    }

    /// Sets the anchor: the point of the joint frame that rotations turn about (see
    /// [`Joint::set_anchor`]).
    pub fn with_anchor(mut self, anchor: Vec3) -> Result<Joint, KinematicsError> {
        self.set_anchor(anchor)?;
        Ok(self)
    }

    /// The anchor: the point of the joint frame (in its coordinates) that the joint's
    /// rotation turns about; zero (the joint frame's origin) unless set. A translation
    /// does not depend on it.
    pub fn anchor(&self) -> Vec3 {
        self.anchor
    }

    /// Sets the anchor (finite). The node's local becomes
    /// `origin · T(anchor) · motion(q) · T(−anchor)`: a hinge about an axis through the
    /// anchor, a ball about the anchor (MuJoCo's joint `pos`).
    pub fn set_anchor(&mut self, anchor: Vec3) -> Result<(), KinematicsError> {
        if !anchor.is_finite() {
            return Err(KinematicsError::BadAnchor {
                joint: self.name.clone(),
                anchor: anchor.to_array(),
            });
        }
        self.anchor = anchor;
        Ok(())
    }

    /// Sets the origin: the joint frame in the parent's frame (validated).
    pub fn with_origin(mut self, origin: impl Into<Transform>) -> Result<Joint, KinematicsError> {
        self.set_origin(origin)?;
        Ok(self)
    }

    /// Sets position limits (revolute and prismatic joints only, `lower ≤ upper`, not NaN;
    /// infinite values are allowed and mean "no limit on that side"). A current position
    /// outside the new limits is kept (it is not silently moved).
    pub fn with_limits(mut self, lower: f32, upper: f32) -> Result<Joint, KinematicsError> {
        self.set_limits(Some(Limits { lower, upper }))?;
        Ok(self)
    }

    /// Sets the velocity limit (stored for simulation and export; not used by FK/IK).
    pub fn with_velocity_limit(mut self, v: f32) -> Joint {
        self.velocity_limit = Some(v);
        self
    }

    /// Sets the effort limit (stored for simulation and export).
    pub fn with_effort_limit(mut self, e: f32) -> Joint {
        self.effort_limit = Some(e);
        self
    }

    /// Makes the joint follow `leader`: `q = multiplier · q_leader + offset`. Only 1-DoF
    /// joints can mimic.
    pub fn with_mimic(
        mut self,
        leader: NodeId,
        multiplier: f32,
        offset: f32,
    ) -> Result<Joint, KinematicsError> {
        self.set_mimic(Some(Mimic {
            leader,
            multiplier,
            offset,
        }))?;
        Ok(self)
    }

    /// The joint's name (URDF joint names are distinct from link names).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Renames the joint.
    pub fn set_name(&mut self, name: impl Into<String>) {
        self.name = name.into();
    }

    /// The kind.
    pub fn kind(&self) -> JointKind {
        self.kind
    }

    /// The unit axis in the joint frame (`+X` for fixed and floating joints).
    pub fn axis(&self) -> Vec3 {
        self.axis
    }

    /// The origin: the joint frame in the parent link's frame.
    pub fn origin(&self) -> Transform {
        self.origin
    }

    /// Sets the origin (validated: finite, unit quaternion).
    pub fn set_origin(&mut self, origin: impl Into<Transform>) -> Result<(), KinematicsError> {
        self.origin = origin.into().validated()?;
        Ok(())
    }

    /// The position limits, if any.
    pub fn limits(&self) -> Option<Limits> {
        self.limits
    }

    /// Sets or removes the limits (see [`Self::with_limits`]).
    pub fn set_limits(&mut self, limits: Option<Limits>) -> Result<(), KinematicsError> {
        if let Some(Limits { lower, upper }) = limits {
            let bad = |reason| KinematicsError::BadLimits {
                joint: self.name.clone(),
                lower,
                upper,
                reason,
            };
            if !self.kind.can_have_limits() {
                return Err(bad(
                    "only revolute and prismatic joints have position limits",
                ));
            }
            if lower.is_nan() || upper.is_nan() {
                return Err(bad("a limit is NaN"));
            }
            if lower > upper {
                return Err(bad("the lower limit is above the upper one"));
            }
        }
        self.limits = limits;
        Ok(())
    }

    /// The velocity limit, if stored.
    pub fn velocity_limit(&self) -> Option<f32> {
        self.velocity_limit
    }

    /// Sets or clears the velocity limit.
    pub fn set_velocity_limit(&mut self, v: Option<f32>) {
        self.velocity_limit = v;
    }

    /// The effort limit, if stored.
    pub fn effort_limit(&self) -> Option<f32> {
        self.effort_limit
    }

    /// Sets or clears the effort limit.
    pub fn set_effort_limit(&mut self, e: Option<f32>) {
        self.effort_limit = e;
    }

    /// The mimic relation, if the joint follows another one.
    pub fn mimic(&self) -> Option<Mimic> {
        self.mimic
    }

    /// Sets or removes the mimic relation (1-DoF joints only, finite factors).
    pub fn set_mimic(&mut self, mimic: Option<Mimic>) -> Result<(), KinematicsError> {
        if let Some(m) = mimic {
            let bad = |reason: &str| KinematicsError::BadMimic {
                joint: self.name.clone(),
                reason: reason.to_owned(),
            };
            if !self.stacked.is_empty() {
                return Err(bad("a node carrying several joints cannot mimic"));
            }
            if self.kind.position_len() != 1 {
                return Err(bad(
                    "only revolute, continuous and prismatic joints can mimic another joint",
                ));
            }
            if !m.multiplier.is_finite() || !m.offset.is_finite() {
                return Err(bad("the multiplier and offset must be finite"));
            }
        }
        self.mimic = mimic;
        Ok(())
    }

    /// The current position (as many values as [`JointKind::position_len`]).
    pub fn position(&self) -> &[f32] {
        &self.position[..self.kind.position_len()]
    }

    /// The position of a 1-DoF joint (0 for the others).
    pub fn value(&self) -> f32 {
        if self.kind.position_len() == 1 {
            self.position[0]
        } else {
            0.0
        }
    }

    /// The zero ("neutral") position of the kind: zeros, and the identity quaternion for
    /// a floating or ball joint.
    pub fn neutral_position(kind: JointKind) -> &'static [f32] {
        match kind {
            JointKind::Floating => &ZERO_POSITION,
            JointKind::Ball => &BALL_ZERO[..4],
            k => &[0.0; 7][..k.position_len()],
        }
    }

    fn check_len(&self, q: &[f32]) -> Result<(), KinematicsError> {
        let expected = self.kind.position_len();
        if q.len() != expected {
            return Err(KinematicsError::PositionLength {
                joint: self.name.clone(),
                kind: self.kind.name(),
                expected,
                got: q.len(),
            });
        }
        Ok(())
    }

    /// Validates finiteness and normalises a floating joint's quaternion.
    fn cleaned(&self, q: &[f32]) -> Result<[f32; 7], KinematicsError> {
        self.check_len(q)?;
        let bad = |reason| KinematicsError::BadPosition {
            joint: self.name.clone(),
            values: q.to_vec(),
            reason,
        };
        if q.iter().any(|v| !v.is_finite()) {
            return Err(bad("NaN or infinite value"));
        }
        let mut out = [0.0; 7];
        out[..q.len()].copy_from_slice(q);
        if let Some(s) = self.kind.quaternion_start() {
            let quat = Quat::from_xyzw(q[s], q[s + 1], q[s + 2], q[s + 3]);
            let len = quat.length();
            if len.is_nan() || len <= 1e-6 {
                return Err(bad("the quaternion [qx, qy, qz, qw] has zero length"));
            }
            // A quaternion already unit (to f32 rounding) is kept as given: normalising
            // is idempotent, so a saved position reads back bit for bit (dividing by a
            // length of 1 ± 1 ulp again and again drifts).
            if !is_unit(quat) {
                out[s..s + 4].copy_from_slice(&(quat / len).to_array());
            }
        }
        Ok(out)
    }

    /// Sets the position, rejecting wrong lengths, NaN, zero quaternions and values
    /// outside the limits ([`KinematicsError::OutOfLimits`]). A floating joint's
    /// quaternion is normalised.
    pub fn set_position(&mut self, q: &[f32]) -> Result<(), KinematicsError> {
        self.position = self.checked_position(q)?;
        Ok(())
    }

    /// The position [`Joint::set_position`] would store for `q`, or its error; changes
    /// nothing.
    pub(crate) fn checked_position(&self, q: &[f32]) -> Result<[f32; 7], KinematicsError> {
        let p = self.cleaned(q)?;
        if let Some(l) = self.limits
            && !l.contains(p[0])
        {
            return Err(KinematicsError::OutOfLimits {
                joint: self.name.clone(),
                value: p[0],
                lower: l.lower,
                upper: l.upper,
            });
        }
        Ok(p)
    }

    /// The position [`Joint::checked_position`] returns for `q`, bit for bit, or `None`
    /// where it returns an error: the bulk setters' fast path, which builds no message (a
    /// 1-DoF joint costs a length, a finiteness and a limits test).
    #[inline]
    pub(crate) fn try_position(&self, q: &[f32]) -> Option<[f32; 7]> {
        if let [v] = *q
            && self.kind.position_len() == 1
        {
            let ok = v.is_finite() && self.limits.is_none_or(|l| l.contains(v));
            let mut p = [0.0; 7];
            p[0] = v;
            return ok.then_some(p);
        }
        self.checked_position(q).ok()
    }

    /// Stores a position made by [`Joint::checked_position`] (or a mimic value).
    pub(crate) fn store_position(&mut self, p: [f32; 7]) {
        self.position = p;
    }

    /// The local transform at position `p` instead of the current one.
    pub(crate) fn local_transform_at(&self, p: &[f32; 7]) -> Transform {
        let own = compose(
            self.origin,
            self.kind,
            self.axis,
            self.anchor,
            &p[..self.kind.position_len()],
        );
        if self.stacked.is_empty() {
            own
        } else {
            self.then_stacked(own)
        }
    }

    /// `own · L₁ · L₂ · …`: the stacked joints' locals composed onto the first's.
    #[cold]
    fn then_stacked(&self, own: Transform) -> Transform {
        self.stacked.iter().fold(own, |acc, j| {
            let l = j.local_transform();
            match (acc, l) {
                (
                    Transform::Trs {
                        translation: t0,
                        rotation: r0,
                        scale: s0,
                    },
                    Transform::Trs {
                        translation: t1,
                        rotation: r1,
                        scale: s1,
                    },
                ) if s0.x == s0.y && s0.y == s0.z && s1 == Vec3::ONE => Transform::Trs {
                    translation: t0 + r0 * (s0 * t1),
                    rotation: (r0 * r1).normalize(),
                    scale: s0,
                },
                _ => Transform::Matrix(acc.to_affine() * l.to_affine()),
            }
        })
    }

    /// Appends a joint to the node's joints: `next` moves the node after this joint (and
    /// the joints stacked before it), in the frame they moved it to, through its own
    /// origin, anchor and motion (see the type's docs). Mimic relations stay between
    /// whole nodes: neither this joint nor `next` may mimic, and `next` may not carry
    /// stacked joints of its own.
    ///
    /// ```
    /// use armature_kinematics::Joint;
    /// use glam::Vec3;
    /// // A hip: a hinge about x, then one about z, both about the point (0, 0, 0.1).
    /// let hip = Joint::revolute("hip_x", Vec3::X, -1.0, 1.0)?
    ///     .with_anchor(Vec3::new(0.0, 0.0, 0.1))?
    ///     .with_stacked(Joint::continuous("hip_z", Vec3::Z)?.with_anchor(Vec3::new(0.0, 0.0, 0.1))?)?;
    /// assert_eq!(hip.joint_count(), 2);
    /// assert_eq!(hip.joint(1).unwrap().name(), "hip_z");
    /// # Ok::<(), armature_kinematics::KinematicsError>(())
    /// ```
    ///
    /// # Errors
    /// [`KinematicsError::BadStack`] for a fixed or mimic `next`, one with stacked joints, or
    /// a mimic joint `self`.
    pub fn with_stacked(mut self, next: Joint) -> Result<Joint, KinematicsError> {
        let bad = |reason: &'static str| KinematicsError::BadStack {
            joint: next.name.clone(),
            reason,
        };
        if !next.kind.is_movable() {
            return Err(bad("a fixed joint adds nothing to a node's joints"));
        }
        if next.mimic.is_some() || self.mimic.is_some() {
            return Err(bad("mimic joints cannot share a node with other joints"));
        }
        if !next.stacked.is_empty() {
            return Err(bad("it carries stacked joints of its own"));
        }
        if !self.kind.is_movable() {
            return Err(bad("the node's first joint is fixed"));
        }
        self.stacked.push(next);
        Ok(self)
    }

    /// The joints stacked after this one on its node, in order (empty for URDF).
    pub fn stacked(&self) -> &[Joint] {
        &self.stacked
    }

    /// How many joints the node carries: 1 and the stacked ones.
    pub fn joint_count(&self) -> usize {
        1 + self.stacked.len()
    }

    /// The node's joint `index`: 0 this one, `k` its k-th stacked joint.
    pub fn joint(&self, index: usize) -> Option<&Joint> {
        match index {
            0 => Some(self),
            k => self.stacked.get(k - 1),
        }
    }

    /// This joint and its stacked ones, in order.
    pub fn joints(&self) -> impl DoubleEndedIterator<Item = &Joint> + '_ {
        std::iter::once(self).chain(self.stacked.iter())
    }

    /// The node's joint `index` mutably, for [`Joint::set_position`] and its siblings
    /// (the stacked joints keep their place; a stacked joint cannot become a mimic one).
    pub(crate) fn joint_mut(&mut self, index: usize) -> Option<&mut Joint> {
        match index {
            0 => Some(self),
            k => self.stacked.get_mut(k - 1),
        }
    }

    /// Sets the position of the node's joint `index` (0: this one), checked as
    /// [`Joint::set_position`] does. The node's local is not written: use
    /// [`set_joints`](super::set_joints) for that.
    ///
    /// # Errors
    /// [`KinematicsError::NoStackedJoint`] for an index past [`Joint::joint_count`]; the
    /// errors of [`Joint::set_position`].
    pub fn set_position_of(&mut self, index: usize, q: &[f32]) -> Result<(), KinematicsError> {
        self.stacked_err(index)?;
        self.joint_mut(index)
            .ok_or(KinematicsError::UnknownJoint(String::new()))?
            .set_position(q)
    }

    /// Like [`Joint::set_position_of`] without the limits (see
    /// [`Joint::set_position_unchecked`]).
    ///
    /// # Errors
    /// As [`Joint::set_position_unchecked`], and an index past [`Joint::joint_count`].
    pub fn set_position_of_unchecked(
        &mut self,
        index: usize,
        q: &[f32],
    ) -> Result<(), KinematicsError> {
        self.stacked_err(index)?;
        self.joint_mut(index)
            .ok_or(KinematicsError::UnknownJoint(String::new()))?
            .set_position_unchecked(q)
    }

    /// [`KinematicsError::NoStackedJoint`] for an index past [`Joint::joint_count`].
    pub(crate) fn stacked_err(&self, index: usize) -> Result<(), KinematicsError> {
        if index < self.joint_count() {
            Ok(())
        } else {
            Err(KinematicsError::NoStackedJoint {
                first: self.name.clone(),
                index,
                count: self.joint_count(),
            })
        }
    }

    /// Sets the position, clamping it into the limits. Returns `true` when it had to
    /// clamp. Wrong lengths, NaN and zero quaternions are still errors.
    pub fn set_position_clamped(&mut self, q: &[f32]) -> Result<bool, KinematicsError> {
        let mut p = self.cleaned(q)?;
        let mut clamped = false;
        if let Some(l) = self.limits {
            let c = l.clamp(p[0]);
            clamped = c != p[0];
            p[0] = c;
        }
        self.position = p;
        Ok(clamped)
    }

    /// Sets the position without looking at the limits or the values (only the length is
    /// checked). NaN values are caught later, when the local transform is written to a
    /// scene.
    pub fn set_position_unchecked(&mut self, q: &[f32]) -> Result<(), KinematicsError> {
        self.check_len(q)?;
        self.position[..q.len()].copy_from_slice(q);
        Ok(())
    }

    /// The motion at the current position, in the joint frame, about the anchor:
    /// `T(anchor) · motion(q) · T(−anchor)`.
    pub fn motion(&self) -> Affine3A {
        pivot(motion(self.kind, self.axis, self.position()), self.anchor)
    }

    /// The node's local transform for the current position: `origin · T(anchor) ·
    /// motion(q) · T(−anchor)`, then the [stacked](Joint::stacked) joints' locals. Stays TRS when the origin is TRS with a uniform scale
    /// (the usual case), else a matrix.
    pub fn local_transform(&self) -> Transform {
        let own = compose(
            self.origin,
            self.kind,
            self.axis,
            self.anchor,
            self.position(),
        );
        if self.stacked.is_empty() {
            own
        } else {
            self.then_stacked(own)
        }
    }
}

/// The unit vectors spanning a planar joint's plane (x and y of the joint frame for the
/// normal `+Z`).
pub fn plane_basis(normal: Vec3) -> (Vec3, Vec3) {
    let r = Quat::from_rotation_arc(Vec3::Z, normal);
    (r * Vec3::X, r * Vec3::Y)
}

/// The rigid motion of a joint of `kind` about/along the unit `axis` at position `q`
/// (`q` must have the kind's length; missing values count as zero).
pub fn motion(kind: JointKind, axis: Vec3, q: &[f32]) -> Affine3A {
    let v = |i: usize| q.get(i).copied().unwrap_or(0.0);
    match kind {
        JointKind::Fixed => Affine3A::IDENTITY,
        JointKind::Revolute | JointKind::Continuous => Affine3A::from_axis_angle(axis, v(0)),
        JointKind::Prismatic => Affine3A::from_translation(axis * v(0)),
        JointKind::Floating => {
            let rot = unit_quat(v(3), v(4), v(5), v(6));
            Affine3A::from_rotation_translation(rot, Vec3::new(v(0), v(1), v(2)))
        }
        JointKind::Planar => {
            let (u, w) = plane_basis(axis);
            let t = u * v(0) + w * v(1);
            Affine3A::from_rotation_translation(Quat::from_axis_angle(axis, v(2)), t)
        }
        JointKind::Ball => Affine3A::from_quat(unit_quat(v(0), v(1), v(2), v(3))),
    }
}

/// `T(anchor) · m · T(−anchor)`: the motion `m` about the point `anchor` (`m` itself for
/// a zero anchor).
pub fn pivot(m: Affine3A, anchor: Vec3) -> Affine3A {
    if anchor == Vec3::ZERO {
        return m;
    }
    let a = glam::Vec3A::from(anchor);
    Affine3A {
        matrix3: m.matrix3,
        translation: m.translation + a - m.matrix3 * a,
    }
}

/// Whether `q` has length 1 to f32 rounding (as the axes of [`Joint::new`] are judged).
fn is_unit(q: Quat) -> bool {
    (q.length_squared() - 1.0).abs() <= 4.0 * f32::EPSILON
}

/// The normalised quaternion (as it is when already unit), or the identity for a zero or
/// non-finite one.
fn unit_quat(x: f32, y: f32, z: f32, w: f32) -> Quat {
    let q = Quat::from_xyzw(x, y, z, w);
    if is_unit(q) {
        return q;
    }
    let len = q.length();
    if len > 1e-12 && len.is_finite() {
        q / len
    } else {
        Quat::IDENTITY
    }
}

fn motion_trs(kind: JointKind, axis: Vec3, q: &[f32]) -> (Vec3, Quat) {
    let v = |i: usize| q.get(i).copied().unwrap_or(0.0);
    match kind {
        JointKind::Fixed => (Vec3::ZERO, Quat::IDENTITY),
        JointKind::Revolute | JointKind::Continuous => {
            (Vec3::ZERO, Quat::from_axis_angle(axis, v(0)))
        }
        JointKind::Prismatic => (axis * v(0), Quat::IDENTITY),
        JointKind::Floating => (
            Vec3::new(v(0), v(1), v(2)),
            unit_quat(v(3), v(4), v(5), v(6)),
        ),
        JointKind::Planar => {
            let (u, w) = plane_basis(axis);
            (u * v(0) + w * v(1), Quat::from_axis_angle(axis, v(2)))
        }
        JointKind::Ball => (Vec3::ZERO, unit_quat(v(0), v(1), v(2), v(3))),
    }
}

/// `origin · T(anchor) · motion(q) · T(−anchor)` as a transform: TRS when the origin is
/// TRS with a uniform scale, a matrix otherwise.
pub(crate) fn compose(
    origin: Transform,
    kind: JointKind,
    axis: Vec3,
    anchor: Vec3,
    q: &[f32],
) -> Transform {
    match origin {
        Transform::Trs {
            translation,
            rotation,
            scale,
        } if scale.x == scale.y && scale.y == scale.z => {
            if kind == JointKind::Fixed {
                return origin;
            }
            let (mut t, r) = motion_trs(kind, axis, q);
            // A rotation about the joint frame's origin leaves the origin's translation.
            let translation = match kind {
                _ if anchor != Vec3::ZERO => {
                    // T(a) · T(t) R · T(−a) = T(t + a − R a) R
                    t += anchor - r * anchor;
                    translation + rotation * (scale * t)
                }
                JointKind::Revolute | JointKind::Continuous | JointKind::Ball => translation,
                _ => translation + rotation * (scale * t),
            };
            Transform::Trs {
                translation,
                rotation: (rotation * r).normalize(),
                scale,
            }
        }
        _ => Transform::Matrix(origin.to_affine() * pivot(motion(kind, axis, q), anchor)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_2;

    #[test]
    fn position_lengths_and_setters() {
        let mut j = Joint::prismatic("p", Vec3::new(0.0, 0.0, 2.0), 0.0, 0.5).unwrap();
        assert_eq!(j.axis(), Vec3::Z);
        assert!(
            matches!(j.set_position(&[0.6]), Err(KinematicsError::OutOfLimits { value, .. }) if value == 0.6)
        );
        assert_eq!(
            j.position(),
            &[0.0],
            "a rejected set leaves the joint as it was"
        );
        assert!(matches!(
            j.set_position(&[0.1, 0.2]),
            Err(KinematicsError::PositionLength {
                expected: 1,
                got: 2,
                ..
            })
        ));
        assert!(matches!(
            j.set_position(&[f32::NAN]),
            Err(KinematicsError::BadPosition { .. })
        ));
        assert!(j.set_position_clamped(&[-1.0]).unwrap());
        assert_eq!(j.value(), 0.0);
        j.set_position_unchecked(&[7.0]).unwrap();
        assert_eq!(j.value(), 7.0);
        assert!(j.set_position_unchecked(&[]).is_err());

        let mut f = Joint::floating("f");
        assert_eq!(f.position(), &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        f.set_position(&[1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 2.0])
            .unwrap();
        assert_eq!(f.position()[6], 1.0, "quaternion normalised");
        assert!(f.set_position(&[0.0; 7]).is_err(), "zero quaternion");
        let mut c = Joint::continuous("c", Vec3::Y).unwrap();
        c.set_position(&[100.0]).unwrap();
        assert_eq!(Joint::planar("pl", Vec3::Z).unwrap().position().len(), 3);
    }

    #[test]
    fn bad_construction_is_rejected() {
        assert!(matches!(
            Joint::continuous("c", Vec3::ZERO),
            Err(KinematicsError::BadAxis { .. })
        ));
        assert!(Joint::continuous("c", Vec3::NAN).is_err());
        assert!(matches!(
            Joint::revolute("r", Vec3::X, 1.0, -1.0),
            Err(KinematicsError::BadLimits { .. })
        ));
        assert!(Joint::revolute("r", Vec3::X, f32::NAN, 1.0).is_err());
        assert!(
            Joint::continuous("c", Vec3::X)
                .unwrap()
                .with_limits(-1.0, 1.0)
                .is_err()
        );
        let leader = {
            let mut s = armature_scenegraph::Scene::new();
            s.spawn(None, Transform::IDENTITY).unwrap()
        };
        assert!(Joint::floating("f").with_mimic(leader, 1.0, 0.0).is_err());
        assert!(
            Joint::continuous("c", Vec3::X)
                .unwrap()
                .with_mimic(leader, f32::NAN, 0.0)
                .is_err()
        );
        assert!(
            Joint::fixed("x")
                .with_origin(Transform::from_translation(Vec3::NAN))
                .is_err()
        );
        assert_eq!(JointKind::from_name("planar"), Some(JointKind::Planar));
        assert_eq!(JointKind::from_name("ball"), Some(JointKind::Ball));
        assert_eq!(JointKind::from_name("spherical"), None);
        assert!(matches!(
            Joint::ball("b").with_anchor(Vec3::new(0.0, f32::INFINITY, 0.0)),
            Err(KinematicsError::BadAnchor { .. })
        ));
    }

    #[test]
    fn motions_by_hand() {
        let p = motion(JointKind::Revolute, Vec3::Z, &[FRAC_PI_2]).transform_point3(Vec3::X);
        assert!(p.abs_diff_eq(Vec3::Y, 1e-6));
        let p = motion(JointKind::Prismatic, Vec3::Y, &[2.0]).transform_point3(Vec3::X);
        assert_eq!(p, Vec3::new(1.0, 2.0, 0.0));
        // Planar about z: translate (1, 2) then rotate by 90°.
        let m = motion(JointKind::Planar, Vec3::Z, &[1.0, 2.0, FRAC_PI_2]);
        assert!(
            m.transform_point3(Vec3::X)
                .abs_diff_eq(Vec3::new(1.0, 3.0, 0.0), 1e-6)
        );
        // Floating: translation then rotation.
        let q = Quat::from_rotation_x(FRAC_PI_2);
        let m = motion(
            JointKind::Floating,
            Vec3::X,
            &[1.0, 0.0, 0.0, q.x, q.y, q.z, q.w],
        );
        assert!(
            m.transform_point3(Vec3::Y)
                .abs_diff_eq(Vec3::new(1.0, 0.0, 1.0), 1e-6)
        );
    }

    #[test]
    fn local_is_origin_times_motion_and_stays_trs() {
        let origin = Transform::from_trs(
            Vec3::new(0.0, 10.0, 0.0),
            Quat::from_rotation_z(0.3),
            Vec3::splat(2.0),
        );
        for kind in JointKind::ALL {
            let mut j = Joint::new("j", kind, Vec3::new(1.0, 2.0, 2.0))
                .unwrap()
                .with_origin(origin)
                .unwrap();
            let q: Vec<f32> = (0..kind.position_len())
                .map(|i| 0.1 + 0.2 * i as f32)
                .collect();
            j.set_position_unchecked(&q).unwrap();
            let local = j.local_transform();
            assert!(!local.is_matrix(), "{kind}");
            let expected = origin.to_affine() * j.motion();
            assert!(local.to_affine().abs_diff_eq(expected, 1e-5), "{kind}");
        }
        let sheared = Transform::from_scale(Vec3::new(1.0, 2.0, 3.0));
        let j = Joint::continuous("c", Vec3::X)
            .unwrap()
            .with_origin(sheared)
            .unwrap();
        assert!(j.local_transform().is_matrix());
    }

    #[test]
    fn anchored_motions_turn_about_the_anchor() {
        // A hinge about z through (1, 0, 0): the joint frame's origin goes to (1, −1, 0)
        // at 90°; the anchor itself stays.
        let mut j = Joint::continuous("h", Vec3::Z)
            .unwrap()
            .with_anchor(Vec3::X)
            .unwrap();
        j.set_position(&[FRAC_PI_2]).unwrap();
        let m = j.motion();
        assert!(
            m.transform_point3(Vec3::ZERO)
                .abs_diff_eq(Vec3::new(1.0, -1.0, 0.0), 1e-6)
        );
        assert!(m.transform_point3(Vec3::X).abs_diff_eq(Vec3::X, 1e-6));
        // A ball ([qx, qy, qz, qw]) about (0, 0, 1): 90° about x takes the origin to
        // (0, 1, 1); an unnormalised quaternion is normalised by `set_position`.
        let mut b = Joint::ball("b").with_anchor(Vec3::Z).unwrap();
        assert_eq!(b.position(), &[0.0, 0.0, 0.0, 1.0]);
        assert_eq!(b.position(), Joint::neutral_position(JointKind::Ball));
        b.set_position(&[2.0, 0.0, 0.0, 2.0]).unwrap();
        let r = std::f32::consts::FRAC_1_SQRT_2;
        assert!((b.position()[0] - r).abs() < 1e-6 && (b.position()[3] - r).abs() < 1e-6);
        assert!(
            b.motion()
                .transform_point3(Vec3::ZERO)
                .abs_diff_eq(Vec3::new(0.0, 1.0, 1.0), 1e-6)
        );
        assert!(b.set_position(&[0.0; 4]).is_err(), "zero quaternion");
        assert!(b.set_position(&[0.0; 3]).is_err(), "a ball takes 4 numbers");
        // A translation ignores the anchor.
        let mut p = Joint::prismatic("p", Vec3::Y, -1.0, 1.0)
            .unwrap()
            .with_anchor(Vec3::new(3.0, 4.0, 5.0))
            .unwrap();
        p.set_position(&[0.5]).unwrap();
        assert_eq!(
            p.motion().transform_point3(Vec3::ZERO),
            Vec3::new(0.0, 0.5, 0.0)
        );
    }

    #[test]
    fn anchored_locals_stay_trs_and_equal_origin_times_pivoted_motion() {
        let origin = Transform::from_trs(
            Vec3::new(0.5, -1.0, 2.0),
            Quat::from_rotation_y(0.7),
            Vec3::splat(1.5),
        );
        let anchor = Vec3::new(0.3, -0.2, 0.9);
        for kind in JointKind::ALL {
            let mut j = Joint::new("j", kind, Vec3::new(1.0, 2.0, 2.0))
                .unwrap()
                .with_origin(origin)
                .unwrap()
                .with_anchor(anchor)
                .unwrap();
            let q: Vec<f32> = (0..kind.position_len())
                .map(|i| 0.1 + 0.2 * i as f32)
                .collect();
            j.set_position(&q).unwrap();
            let local = j.local_transform();
            assert!(!local.is_matrix(), "{kind}");
            let pivoted = Affine3A::from_translation(anchor)
                * motion(kind, j.axis(), j.position())
                * Affine3A::from_translation(-anchor);
            let expected = origin.to_affine() * pivoted;
            assert!(local.to_affine().abs_diff_eq(expected, 1e-5), "{kind}");
            let matrix = compose(
                Transform::Matrix(origin.to_affine()),
                kind,
                j.axis(),
                anchor,
                j.position(),
            );
            assert!(
                matrix.to_affine().abs_diff_eq(expected, 1e-5),
                "{kind} (matrix)"
            );
        }
    }
}
