//! Inverse kinematics for a serial chain: damped least squares (Levenberg–Marquardt) on
//! the geometric Jacobian, and cyclic coordinate descent as a simple alternative.
//!
//! A [`Chain`] is the path from a base link down to a tip link of a [`Robot`]. Its
//! variables are the degrees of freedom of the independent joints that move the tip: a
//! revolute or prismatic joint on the path has one, a planar joint three, a floating
//! joint six (three translations, three rotations about the joint frame's axes), and a
//! mimic joint on the path adds its column, times its multiplier, to its leader's.
//!
//! [`Robot::solve_ik`] iterates `Δ = Jᵀ (J Jᵀ + λ² I)⁻¹ e` (rows of the orientation error
//! weighted by [`IkOptions::orientation_weight`]) with an adaptive damping λ: a step that
//! lowers the error is taken and λ halved, one that does not is undone and λ
//! quadrupled. Positions are clamped into the joint limits after every step, and a
//! variable sitting at a limit that the error pushes further out is left out of the next
//! step, so the others compensate. The solve stops when the error is within the
//! tolerances (converged), when no step can lower it any more (a local minimum, e.g. an
//! unreachable target) or after [`IkOptions::max_iterations`]. With
//! [`IkOptions::restarts`] a solve that ends in a local minimum starts again from
//! pseudo-random positions within the limits and keeps the best result.

use glam::{Affine3A, Quat, Vec3, Vec3A};

use super::KinematicsError;
use super::joint::{JointKind, Limits, plane_basis};
use super::robot::{Motion, Robot, fk};

/// A serial chain from a base link to a tip link of one [`Robot`].
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    base: usize,
    tip: usize,
    /// Links from just below the base down to the tip.
    path: Vec<usize>,
    /// The variables: (joint index, degree of freedom), column order.
    vars: Vec<(usize, usize)>,
    /// For each movable joint on the path (a link's stacked joints one by one): (link,
    /// joint index, first column, multiplier).
    contrib: Vec<(usize, usize, usize, f32)>,
    /// The robot's link count when the chain was made (a guard against mixing robots).
    link_count: usize,
}

impl Chain {
    /// The base link.
    pub fn base(&self) -> usize {
        self.base
    }

    /// The tip link.
    pub fn tip(&self) -> usize {
        self.tip
    }

    /// The links on the path, from just below the base down to the tip.
    pub fn links(&self) -> &[usize] {
        &self.path
    }

    /// The Jacobian's columns: (index into [`Robot::joints`], degree of freedom of that
    /// joint).
    pub fn variables(&self) -> &[(usize, usize)] {
        &self.vars
    }
}

/// The geometric Jacobian of a chain's tip: 6 rows (linear velocity of the tip origin,
/// then angular velocity, both in world space) by one column per chain variable.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Jacobian {
    columns: Vec<[f32; 6]>,
}

impl Jacobian {
    /// The number of columns (chain variables).
    pub fn cols(&self) -> usize {
        self.columns.len()
    }

    /// Entry `(row, col)`, rows 0–2 linear, 3–5 angular.
    pub fn get(&self, row: usize, col: usize) -> f32 {
        self.columns
            .get(col)
            .map_or(0.0, |c| c.get(row).copied().unwrap_or(0.0))
    }

    /// One column: `[vx, vy, vz, ωx, ωy, ωz]`.
    pub fn column(&self, col: usize) -> [f32; 6] {
        self.columns.get(col).copied().unwrap_or([0.0; 6])
    }

    /// The linear part of a column.
    pub fn linear(&self, col: usize) -> Vec3 {
        let c = self.column(col);
        Vec3::new(c[0], c[1], c[2])
    }

    /// The angular part of a column.
    pub fn angular(&self, col: usize) -> Vec3 {
        let c = self.column(col);
        Vec3::new(c[3], c[4], c[5])
    }
}

/// What the tip should reach, in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IkTarget {
    /// The tip's origin at this point, any orientation.
    Position(Vec3),
    /// The tip's origin at `position` with its frame rotated by `rotation`.
    Pose {
        /// Target position.
        position: Vec3,
        /// Target orientation (unit quaternion).
        rotation: Quat,
    },
}

impl IkTarget {
    /// A full-pose target from a rigid transform (its scale is ignored).
    pub fn from_affine(m: Affine3A) -> IkTarget {
        let (_, rotation, position) = m.to_scale_rotation_translation();
        IkTarget::Pose { position, rotation }
    }

    fn validate(&self) -> Result<(), KinematicsError> {
        let ok = match self {
            IkTarget::Position(p) => p.is_finite(),
            IkTarget::Pose { position, rotation } => {
                position.is_finite() && rotation.is_finite() && rotation.length() > 1e-6
            }
        };
        if ok {
            Ok(())
        } else {
            Err(KinematicsError::BadTarget)
        }
    }
}

/// Settings of the IK solvers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkOptions {
    /// Most iterations (each one FK pass plus a small solve).
    pub max_iterations: u32,
    /// Converged when the tip is this close to the target (scene units).
    pub position_tolerance: f32,
    /// Converged when the orientation error is below this (radians; pose targets).
    pub orientation_tolerance: f32,
    /// Initial damping λ (adapted during the solve).
    pub damping: f32,
    /// Weight of the orientation rows against the position rows (scene units per
    /// radian: about the arm's reach balances the two).
    pub orientation_weight: f32,
    /// The largest change of any one variable in one iteration (radians or scene
    /// units); a longer step is scaled down. Keeps the solver from leaping across the
    /// workspace near singular configurations (a stretched arm).
    pub max_step: f32,
    /// When a solve ends without converging (a local minimum, often against a joint
    /// limit), start again this many times from pseudo-random positions of the chain's
    /// joints within their limits (deterministic: the same call gives the same result),
    /// keeping the best. 0 (default) solves once from the current positions.
    pub restarts: u32,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            max_iterations: 200,
            position_tolerance: 1e-5,
            orientation_tolerance: 1e-4,
            damping: 1e-2,
            orientation_weight: 1.0,
            max_step: 0.5,
            restarts: 0,
        }
    }
}

impl IkOptions {
    /// Checks every field: `damping`, the tolerances and `orientation_weight` finite and
    /// at least 0, `max_step` finite and above 0. Both solvers call it first: a NaN
    /// damping or a zero `max_step` would never move the chain and report "not
    /// converged".
    ///
    /// # Errors
    /// [`KinematicsError::BadIkOption`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), KinematicsError> {
        let at_least_zero = "a finite number >= 0";
        let checks = [
            ("damping", self.damping, self.damping >= 0.0, at_least_zero),
            (
                "position_tolerance",
                self.position_tolerance,
                self.position_tolerance >= 0.0,
                at_least_zero,
            ),
            (
                "orientation_tolerance",
                self.orientation_tolerance,
                self.orientation_tolerance >= 0.0,
                at_least_zero,
            ),
            (
                "orientation_weight",
                self.orientation_weight,
                self.orientation_weight >= 0.0,
                at_least_zero,
            ),
            (
                "max_step",
                self.max_step,
                self.max_step > 0.0,
                "a finite number > 0 (radians or scene units per iteration)",
            ),
        ];
        for (option, value, in_range, expected) in checks {
            if !(value.is_finite() && in_range) {
                return Err(KinematicsError::BadIkOption {
                    option,
                    value,
                    expected,
                });
            }
        }
        Ok(())
    }
}

/// The outcome of an IK solve. The robot keeps the best positions found either way.
/// `iterations` counts every iteration, restarts included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkResult {
    /// The target was reached within the tolerances.
    pub converged: bool,
    /// Iterations run.
    pub iterations: u32,
    /// Remaining distance from the tip to the target position.
    pub position_error: f32,
    /// Remaining orientation error in radians (0 for position targets).
    pub orientation_error: f32,
}

const LAMBDA_MIN: f64 = 1e-9;
const LAMBDA_MAX: f64 = 1e6;

impl Robot {
    /// The serial chain from link `base` down to link `tip`.
    pub fn chain(&self, base: usize, tip: usize) -> Result<Chain, KinematicsError> {
        let n = self.links.len();
        for l in [base, tip] {
            if l >= n {
                return Err(KinematicsError::UnknownLink(format!("#{l}")));
            }
        }
        let mut path = Vec::new();
        let mut l = tip;
        while l != base {
            path.push(l);
            match self.links[l].parent {
                Some(p) => l = p,
                None => {
                    let name = |i: usize| {
                        self.links[i]
                            .name
                            .clone()
                            .unwrap_or_else(|| format!("#{i}"))
                    };
                    return Err(KinematicsError::NotAChain {
                        base: name(base),
                        tip: name(tip),
                    });
                }
            }
        }
        path.reverse();
        let mut vars: Vec<(usize, usize)> = Vec::new();
        let mut contrib = Vec::new();
        for &link in &path {
            let Some(start) = self.links[link].joint else {
                continue;
            };
            let on_link = self.joints[start..].iter().take_while(|j| j.link == link);
            for (ji, j) in (start..).zip(on_link) {
                let (leader, mult) = match j.mimic {
                    Some(m) => (m.leader, m.multiplier),
                    None => (ji, 1.0),
                };
                let first = match vars.iter().position(|&(v, _)| v == leader) {
                    Some(c) => c,
                    None => {
                        let c = vars.len();
                        vars.extend((0..self.joints[leader].kind.dof()).map(|d| (leader, d)));
                        c
                    }
                };
                contrib.push((link, ji, first, mult));
            }
        }
        Ok(Chain {
            base,
            tip,
            path,
            vars,
            contrib,
            link_count: n,
        })
    }

    /// The chain between two links given by name.
    pub fn chain_by_name(&self, base: &str, tip: &str) -> Result<Chain, KinematicsError> {
        let find = |n: &str| {
            self.link(n)
                .ok_or_else(|| KinematicsError::UnknownLink(format!("{n:?}")))
        };
        self.chain(find(base)?, find(tip)?)
    }

    fn check_chain(&self, chain: &Chain) -> Result<(), KinematicsError> {
        if chain.link_count != self.links.len() {
            return Err(KinematicsError::UnknownLink(
                "of the chain: it was made for a different robot".to_owned(),
            ));
        }
        Ok(())
    }

    /// The geometric Jacobian of the chain's tip at the current positions.
    pub fn jacobian(&self, chain: &Chain) -> Result<Jacobian, KinematicsError> {
        self.check_chain(chain)?;
        let mut poses = vec![Affine3A::IDENTITY; self.model.len()];
        fk(&self.model, self.base, &self.q, &mut poses);
        let mut j = Jacobian::default();
        self.jacobian_into(chain, &poses, &mut j);
        Ok(j)
    }

    fn jacobian_into(&self, chain: &Chain, poses: &[Affine3A], out: &mut Jacobian) {
        out.columns.clear();
        out.columns.resize(chain.vars.len(), [0.0; 6]);
        let tip = poses[chain.tip].translation;
        let mut add = |col: usize, lin: Vec3A, ang: Vec3A, mult: f32| {
            let c = &mut out.columns[col];
            for k in 0..3 {
                c[k] += mult * lin[k];
                c[k + 3] += mult * ang[k];
            }
        };
        for &(link, ji, first, mult) in &chain.contrib {
            let stage = self.joints[ji].index;
            let (before, pose) = self.stage_frames(link, stage, poses);
            let m = self.model[link].stage(stage);
            let frame = || before * m.origin;
            // Rotations turn about the anchor, which the joint's motion leaves in place.
            let pivot = if m.anchor == Vec3A::ZERO {
                pose.translation
            } else {
                pose.transform_point3a(m.anchor)
            };
            match m.motion {
                Motion::Fixed => {}
                Motion::Revolute => {
                    let a = (pose.matrix3 * m.axis).normalize_or_zero();
                    add(first, a.cross(tip - pivot), a, mult);
                }
                Motion::Prismatic => {
                    let a = (pose.matrix3 * m.axis).normalize_or_zero();
                    add(first, a, Vec3A::ZERO, mult);
                }
                Motion::Planar => {
                    let f = frame();
                    let (u, v) = plane_basis(m.axis.into());
                    add(first, f.matrix3 * Vec3A::from(u), Vec3A::ZERO, 1.0);
                    add(first + 1, f.matrix3 * Vec3A::from(v), Vec3A::ZERO, 1.0);
                    let n = (f.matrix3 * m.axis).normalize_or_zero();
                    add(first + 2, n.cross(tip - pivot), n, 1.0);
                }
                Motion::Floating => {
                    let f = frame();
                    for k in 0..3 {
                        let e = f.matrix3.col(k);
                        add(first + k, e, Vec3A::ZERO, 1.0);
                        let a = e.normalize_or_zero();
                        add(first + 3 + k, a.cross(tip - pivot), a, 1.0);
                    }
                }
                Motion::Ball => {
                    let f = frame();
                    for k in 0..3 {
                        let a = f.matrix3.col(k).normalize_or_zero();
                        add(first + k, a.cross(tip - pivot), a, 1.0);
                    }
                }
            }
        }
    }

    /// Moves the chain's tip to `target` by damped least squares (see the module docs).
    /// Errors only for bad input (a NaN target, a chain of another robot); an
    /// unreachable target is `Ok` with `converged: false` and the remaining error, the
    /// robot left at the closest positions found.
    pub fn solve_ik(
        &mut self,
        chain: &Chain,
        target: IkTarget,
        options: &IkOptions,
    ) -> Result<IkResult, KinematicsError> {
        self.check_chain(chain)?;
        target.validate()?;
        options.validate()?;
        let mut best = self.solve_once(chain, target, options);
        if best.converged || options.restarts == 0 {
            return Ok(best);
        }
        let cost = |r: &IkResult| {
            let o = r.orientation_error * options.orientation_weight;
            r.position_error * r.position_error + o * o
        };
        let mut best_q = self.q.clone();
        let mut iterations = best.iterations;
        let mut rng =
            0x9E37_79B9_7F4A_7C15u64 ^ ((self.q.len() as u64) << 32) ^ chain.vars.len() as u64;
        let mut uniform = move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 40) as f32 / (1u64 << 24) as f32
        };
        for _ in 0..options.restarts {
            self.q.copy_from_slice(&best_q);
            for &(ji, dof) in &chain.vars {
                let j = &self.joints[ji];
                let Some(qi) = j.q_index else { continue };
                let range = match (j.kind, j.limits) {
                    (_, Some(l)) if l.lower.is_finite() && l.upper.is_finite() => {
                        Some((l.lower, l.upper))
                    }
                    (JointKind::Revolute | JointKind::Continuous, _) => {
                        Some((-std::f32::consts::PI, std::f32::consts::PI))
                    }
                    (JointKind::Planar, _) if dof == 2 => {
                        Some((-std::f32::consts::PI, std::f32::consts::PI))
                    }
                    _ => None,
                };
                if let Some((lo, hi)) = range {
                    self.q[qi + dof] = lo + (hi - lo) * uniform();
                }
            }
            let r = self.solve_once(chain, target, options);
            iterations += r.iterations;
            if (r.converged && !best.converged) || cost(&r) < cost(&best) {
                best = r;
                best_q.copy_from_slice(&self.q);
            }
            if best.converged {
                break;
            }
        }
        self.q.copy_from_slice(&best_q);
        fk(&self.model, self.base, &self.q, &mut self.poses);
        best.iterations = iterations;
        Ok(best)
    }

    /// One damped-least-squares solve from the current positions.
    fn solve_once(&mut self, chain: &Chain, target: IkTarget, options: &IkOptions) -> IkResult {
        let full = matches!(target, IkTarget::Pose { .. });
        let rows = if full { 6 } else { 3 };
        let w = options.orientation_weight;
        let nv = chain.vars.len();
        let mut poses = vec![Affine3A::IDENTITY; self.model.len()];
        let mut jac = Jacobian::default();
        let mut trial_q = self.q.clone();

        let error = |poses: &[Affine3A]| -> ([f32; 6], f32, f32) {
            let tip = poses[chain.tip];
            let (tp, tr) = match target {
                IkTarget::Position(p) => (p, None),
                IkTarget::Pose { position, rotation } => (position, Some(rotation.normalize())),
            };
            let ep = tp - Vec3::from(tip.translation);
            let mut e = [ep.x, ep.y, ep.z, 0.0, 0.0, 0.0];
            let mut eo_norm = 0.0;
            if let Some(tr) = tr {
                let (_, r, _) = tip.to_scale_rotation_translation();
                let mut d = tr * r.inverse();
                if d.w < 0.0 {
                    d = -d;
                }
                let eo = d.normalize().to_scaled_axis();
                eo_norm = eo.length();
                e[3..].copy_from_slice(&(eo * w).to_array());
            }
            (e, ep.length(), eo_norm)
        };
        let cost = |e: &[f32; 6]| e.iter().map(|&x| (x as f64) * (x as f64)).sum::<f64>();
        let done = |pe: f32, oe: f32| {
            pe <= options.position_tolerance && (!full || oe <= options.orientation_tolerance)
        };

        fk(&self.model, self.base, &self.q, &mut poses);
        let (mut e, mut pe, mut oe) = error(&poses);
        let mut c = cost(&e);
        let mut lambda = (options.damping as f64).max(LAMBDA_MIN);
        let mut iterations = 0;
        while !done(pe, oe) && iterations < options.max_iterations {
            iterations += 1;
            self.jacobian_into(chain, &poses, &mut jac);
            // Leave out variables pinned at a limit that the error pushes further out.
            let mut active = vec![true; nv];
            for (col, &(ji, dof)) in chain.vars.iter().enumerate() {
                if let (Some(l), Some(qi)) = (self.joints[ji].limits, self.joints[ji].q_index) {
                    let g: f32 = (0..rows)
                        .map(|r| jac.columns[col][r] * e[r] * if r >= 3 { w } else { 1.0 })
                        .sum();
                    let v = self.q[qi + dof];
                    if (v >= l.upper && g > 0.0) || (v <= l.lower && g < 0.0) {
                        active[col] = false;
                    }
                }
            }
            let mut improved = false;
            while lambda <= LAMBDA_MAX {
                let mut step = dls_step(&jac, &active, &e, rows, w, lambda);
                let longest = step.iter().fold(0.0f64, |m, d| m.max(d.abs()));
                let limit = options.max_step.max(1e-6) as f64;
                if longest > limit {
                    step.iter_mut().for_each(|d| *d *= limit / longest);
                }
                trial_q.copy_from_slice(&self.q);
                self.apply_step(chain, &step, &mut trial_q);
                fk(&self.model, self.base, &trial_q, &mut poses);
                let (e2, pe2, oe2) = error(&poses);
                let c2 = cost(&e2);
                if c2 < c {
                    std::mem::swap(&mut self.q, &mut trial_q);
                    (e, pe, oe, c) = (e2, pe2, oe2, c2);
                    lambda = (lambda * 0.5).max(LAMBDA_MIN);
                    improved = true;
                    break;
                }
                lambda *= 4.0;
            }
            if !improved {
                break;
            }
        }
        fk(&self.model, self.base, &self.q, &mut self.poses);
        IkResult {
            converged: done(pe, oe),
            iterations,
            position_error: pe,
            orientation_error: oe,
        }
    }

    /// Adds a step in chain-variable space to the positions `q`, clamped into limits.
    fn apply_step(&self, chain: &Chain, step: &[f64], q: &mut [f32]) {
        let mut col = 0;
        while col < chain.vars.len() {
            let (ji, _) = chain.vars[col];
            let j = &self.joints[ji];
            let qi = j.q_index.expect("chain variables are independent joints");
            let n = j.kind.dof();
            match j.kind {
                JointKind::Floating => {
                    for k in 0..3 {
                        q[qi + k] += step[col + k] as f32;
                    }
                    let d = Vec3::new(
                        step[col + 3] as f32,
                        step[col + 4] as f32,
                        step[col + 5] as f32,
                    );
                    let r = Quat::from_xyzw(q[qi + 3], q[qi + 4], q[qi + 5], q[qi + 6]).normalize();
                    let r = (Quat::from_scaled_axis(d) * r).normalize();
                    q[qi + 3..qi + 7].copy_from_slice(&r.to_array());
                }
                JointKind::Ball => {
                    let d = Vec3::new(step[col] as f32, step[col + 1] as f32, step[col + 2] as f32);
                    let r = Quat::from_xyzw(q[qi], q[qi + 1], q[qi + 2], q[qi + 3]).normalize();
                    let r = (Quat::from_scaled_axis(d) * r).normalize();
                    q[qi..qi + 4].copy_from_slice(&r.to_array());
                }
                _ => {
                    for k in 0..n {
                        q[qi + k] += step[col + k] as f32;
                    }
                    if let Some(Limits { lower, upper }) = j.limits {
                        q[qi] = q[qi].clamp(lower, upper);
                    }
                }
            }
            col += n;
        }
    }

    /// Cyclic coordinate descent toward a target point: each 1-DoF joint of the chain, from
    /// the tip up, in turn rotates (or slides) to bring the tip as close to the target as
    /// it can alone, within its limits. Simple and robust far from the target, slower to
    /// converge precisely than [`Robot::solve_ik`]. Mimic, planar and floating joints stay
    /// where they are.
    pub fn solve_ccd(
        &mut self,
        chain: &Chain,
        target: Vec3,
        options: &IkOptions,
    ) -> Result<IkResult, KinematicsError> {
        self.check_chain(chain)?;
        IkTarget::Position(target).validate()?;
        options.validate()?;
        let mut poses = vec![Affine3A::IDENTITY; self.model.len()];
        let t = Vec3A::from(target);
        let mut iterations = 0;
        fk(&self.model, self.base, &self.q, &mut poses);
        let mut err = (t - poses[chain.tip].translation).length();
        while err > options.position_tolerance && iterations < options.max_iterations {
            iterations += 1;
            let before = err;
            // From the tip up, a joint's move carries only the links below it, which are
            // done for this sweep: the joints still to move keep their poses, and the tip
            // moves rigidly with each joint. So the tip is updated in place and one FK pass
            // per sweep is enough (linear in the chain, not quadratic).
            let mut tip = poses[chain.tip].translation;
            for &(link, ji, _, _) in chain.contrib.iter().rev() {
                let j = &self.joints[ji];
                let (Some(qi), None) = (j.q_index, j.mimic) else {
                    continue;
                };
                let (_, pose) = self.stage_frames(link, j.index, &poses);
                let m = self.model[link].stage(j.index);
                let a = (pose.matrix3 * m.axis).normalize_or_zero();
                let pivot = if m.anchor == Vec3A::ZERO {
                    pose.translation
                } else {
                    pose.transform_point3a(m.anchor)
                };
                let delta = match m.motion {
                    Motion::Revolute => {
                        let from = tip - pivot;
                        let to = t - pivot;
                        let (f, g) = (from - a * a.dot(from), to - a * a.dot(to));
                        if f.length_squared() < 1e-12 || g.length_squared() < 1e-12 {
                            continue;
                        }
                        a.dot(f.cross(g)).atan2(f.dot(g))
                    }
                    Motion::Prismatic => a.dot(t - tip),
                    _ => continue,
                };
                let old = self.q[qi];
                let mut v = old + delta;
                if let Some(l) = j.limits {
                    v = l.clamp(v);
                }
                self.q[qi] = v;
                let moved = v - old;
                tip = match m.motion {
                    Motion::Revolute => {
                        let turn = glam::Quat::from_axis_angle(Vec3::from(a), moved);
                        pivot + turn * (tip - pivot)
                    }
                    _ => tip + a * moved,
                };
            }
            fk(&self.model, self.base, &self.q, &mut poses);
            err = (t - poses[chain.tip].translation).length();
            if err >= before - 1e-9 {
                break;
            }
        }
        fk(&self.model, self.base, &self.q, &mut self.poses);
        Ok(IkResult {
            converged: err <= options.position_tolerance,
            iterations,
            position_error: err,
            orientation_error: 0.0,
        })
    }
}

/// `Δ = Jᵀ (J Jᵀ + λ² I)⁻¹ e` over the active columns, with orientation rows weighted.
#[allow(clippy::needless_range_loop)] // index notation mirrors the formulas
fn dls_step(
    jac: &Jacobian,
    active: &[bool],
    e: &[f32; 6],
    rows: usize,
    w: f32,
    lambda: f64,
) -> Vec<f64> {
    let weight = |r: usize| if r >= 3 { w as f64 } else { 1.0 };
    let jw = |r: usize, c: usize| jac.columns[c][r] as f64 * weight(r);
    let mut a = [[0.0f64; 6]; 6];
    for r in 0..rows {
        for s in 0..rows {
            let mut sum = 0.0;
            for c in 0..jac.columns.len() {
                if active[c] {
                    sum += jw(r, c) * jw(s, c);
                }
            }
            a[r][s] = sum;
        }
        a[r][r] += lambda * lambda;
    }
    let mut y = [0.0f64; 6];
    for r in 0..rows {
        y[r] = e[r] as f64;
    }
    solve_spd(&mut a, &mut y, rows);
    (0..jac.columns.len())
        .map(|c| {
            if active[c] {
                (0..rows).map(|r| jw(r, c) * y[r]).sum()
            } else {
                0.0
            }
        })
        .collect()
}

/// Solves `A x = b` in place for a symmetric positive definite `A` (Cholesky). `A` is
/// damped (λ² > 0 on the diagonal), so it is always positive definite.
#[allow(clippy::needless_range_loop)] // index notation mirrors the formulas
fn solve_spd(a: &mut [[f64; 6]; 6], b: &mut [f64; 6], n: usize) {
    for j in 0..n {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        let d = d.max(1e-300).sqrt();
        a[j][j] = d;
        for i in j + 1..n {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s / a[i][i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k][i] * b[k];
        }
        b[i] = s / a[i][i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_known_system() {
        let mut a = [[0.0; 6]; 6];
        a[0][0] = 4.0;
        a[0][1] = 2.0;
        a[1][0] = 2.0;
        a[1][1] = 3.0;
        let mut b = [2.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        solve_spd(&mut a, &mut b, 2);
        // [4 2; 2 3] x = [2 1] → x = [0.5, 0]
        assert!((b[0] - 0.5).abs() < 1e-12 && b[1].abs() < 1e-12, "{b:?}");
    }
}
