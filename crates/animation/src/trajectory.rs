//! Robot joint trajectories from CSV, played as clips of joint-position channels.
//!
//! The format: a header `time,<joint name>,<joint name>,...`, then one row per sample:
//! the time in seconds (strictly increasing, need not start at 0) and one position per
//! joint (radians for revolute and continuous joints, scene units for prismatic ones).
//! Fields are separated by commas and trimmed; blank lines are skipped (but counted for
//! line numbers); a UTF-8 byte-order mark before the header (what spreadsheet exports
//! write) is skipped; there is no quoting, so joint names cannot contain commas. A name means
//! the first joint of that name in the scene
//! ([`find_joint`](armature_kinematics::find_joint)). Only 1-value joints (revolute,
//! prismatic, continuous) can be columns; mimic joints follow their leaders and are not
//! columns.
//!
//! Every problem is an error naming the 1-based line (and column, 1-based, counting the
//! time column as 1): an empty file, a header not starting with `time`, a joint name the
//! scene lacks or that repeats, a joint that is not a 1-value joint, a row with the
//! wrong number of fields, a value that is not a number or not finite, a time not after
//! the previous one, or a position outside the joint's limits
//! ([`AnimationError::OutOfLimits`]).
//!
//! A hand parser rather than the `csv` crate: the format has no quoting or escapes, and
//! every error has to name the line and column in the file's terms anyway.
//!
//! Between samples the clip interpolates linearly ([`TrajectoryInterpolation::Linear`])
//! or by a cubic Hermite spline with finite-difference (Catmull–Rom style) tangents
//! ([`TrajectoryInterpolation::Cubic`]): at sample `k` the tangent is
//! `(p_{k+1} − p_{k−1}) / (t_{k+1} − t_{k−1})`, one-sided at the ends. It passes through
//! every sample with a continuous velocity and depends only on neighbouring samples; it is
//! not C² (a natural spline would be, at the price of a global solve and more overshoot)
//! and may overshoot between samples, where the player clamps positions into the joint
//! limits.
//!
//! ```
//! use armature_animation::trajectory::{Trajectory, TrajectoryInterpolation};
//! use armature_kinematics::Joint;
//! use armature_scenegraph::{Scene, Transform};
//! use glam::Vec3;
//! let mut scene = Scene::new();
//! let link = scene.spawn(None, Transform::IDENTITY)?;
//! scene.insert(link, Joint::revolute("shoulder", Vec3::Z, -2.0, 2.0)?)?;
//! let csv = "time,shoulder\n0.0,0.0\n1.0,1.5\n";
//! let traj = Trajectory::parse(csv, &scene)?;
//! let clip = traj.to_clip("wave", TrajectoryInterpolation::Linear)?;
//! assert_eq!(clip.duration(), 1.0);
//! let bad = Trajectory::parse("time,shoulder\n0.0,0.0\n1.0,2.5\n", &scene).unwrap_err();
//! assert!(bad.to_string().starts_with("trajectory line 3, column 2"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::{HashMap, HashSet};

use armature_kinematics::Joint;
use armature_scenegraph::{NodeId, Scene};

use crate::clip::{Channel, Clip, Property};
use crate::error::{AnimationError, Result};
use crate::sampler::{Interpolation, Sampler};

/// How a trajectory's clip interpolates between samples. See the [module docs](self).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TrajectoryInterpolation {
    /// Straight lines between samples.
    #[default]
    Linear,
    /// A cubic Hermite spline with finite-difference tangents.
    Cubic,
}

/// A parsed trajectory: its joints (in column order) and samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    joints: Vec<(String, NodeId)>,
    times: Vec<f32>,
    /// Row-major: `positions[row * joints + j]`.
    positions: Vec<f32>,
}

impl Trajectory {
    /// Parses CSV `text` for the joints of `scene` (see the [module docs](self)).
    ///
    /// # Errors
    /// [`AnimationError::Trajectory`] or [`AnimationError::OutOfLimits`], naming the line.
    pub fn parse(text: &str, scene: &Scene) -> Result<Trajectory> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l))
            .filter(|(_, l)| !l.trim().is_empty());
        let (header_line, header) = lines.next().ok_or_else(|| {
            err(
                1,
                None,
                "the file is empty: the first line must be a header `time,<joint name>,...`",
            )
        })?;
        let (joints, limits) = parse_header(header_line, header, scene)?;
        let mut t = Trajectory {
            joints,
            times: Vec::new(),
            positions: Vec::new(),
        };
        for (line, row) in lines {
            t.parse_row(line, row, &limits)?;
        }
        if t.times.is_empty() {
            return Err(err(
                header_line + 1,
                None,
                "no samples after the header: add rows `time,position,...`",
            ));
        }
        Ok(t)
    }

    fn parse_row(&mut self, line: usize, row: &str, limits: &[Option<(f32, f32)>]) -> Result<()> {
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        let expected = self.joints.len() + 1;
        if fields.len() != expected {
            return Err(err(
                line,
                None,
                format!(
                    "{} fields, but the header has {expected} (time and {} joint(s))",
                    fields.len(),
                    self.joints.len()
                ),
            ));
        }
        let mut values = fields
            .iter()
            .enumerate()
            .map(|(i, f)| number(line, i + 1, f));
        let time = values.next().expect("the row has a time field")?;
        if let Some(&previous) = self.times.last()
            && time <= previous
        {
            return Err(err(
                line,
                Some(1),
                format!(
                    "time {time} is not after the previous sample's {previous}: times must increase"
                ),
            ));
        }
        let start = self.positions.len();
        for (j, value) in values.enumerate() {
            let value = match value {
                Ok(v) => v,
                Err(e) => {
                    self.positions.truncate(start);
                    return Err(e);
                }
            };
            if let Some((lower, upper)) = limits[j]
                && !(lower..=upper).contains(&value)
            {
                self.positions.truncate(start);
                return Err(AnimationError::OutOfLimits {
                    line,
                    column: j + 2,
                    joint: self.joints[j].0.clone(),
                    value,
                    lower,
                    upper,
                });
            }
            self.positions.push(value);
        }
        self.times.push(time);
        Ok(())
    }

    /// The joints, in column order: name and node.
    pub fn joints(&self) -> &[(String, NodeId)] {
        &self.joints
    }

    /// The sample times.
    pub fn times(&self) -> &[f32] {
        &self.times
    }

    /// The positions of sample `row` (one per joint), or `None` past the last.
    pub fn row(&self, row: usize) -> Option<&[f32]> {
        let n = self.joints.len();
        (row < self.times.len()).then(|| &self.positions[row * n..(row + 1) * n])
    }

    /// A clip with one joint-position channel per column.
    ///
    /// # Errors
    /// Only if the samples cannot form a sampler (not for a parsed trajectory).
    pub fn to_clip(&self, name: &str, interpolation: TrajectoryInterpolation) -> Result<Clip> {
        let mut channels = Vec::with_capacity(self.joints.len());
        for (j, &(_, node)) in self.joints.iter().enumerate() {
            let p: Vec<f32> = (0..self.times.len())
                .map(|r| self.positions[r * self.joints.len() + j])
                .collect();
            let sampler = match interpolation {
                TrajectoryInterpolation::Linear => {
                    Sampler::scalars(Interpolation::Linear, 1, self.times.clone(), p)?
                }
                TrajectoryInterpolation::Cubic => Sampler::scalars(
                    Interpolation::CubicSpline,
                    1,
                    self.times.clone(),
                    hermite_triplets(&self.times, &p),
                )?,
            };
            channels.push(Channel::new(node, Property::JointPosition, sampler)?);
        }
        Clip::new(name, channels)
    }
}

/// `(in-tangent, value, out-tangent)` per sample, with finite-difference tangents.
fn hermite_triplets(t: &[f32], p: &[f32]) -> Vec<f32> {
    let n = p.len();
    let mut out = Vec::with_capacity(3 * n);
    for k in 0..n {
        let m = if n == 1 {
            0.0
        } else {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            (p[b] - p[a]) / (t[b] - t[a])
        };
        out.extend([m, p[k], m]);
    }
    out
}

type Header = (Vec<(String, NodeId)>, Vec<Option<(f32, f32)>>);

fn parse_header(line: usize, header: &str, scene: &Scene) -> Result<Header> {
    let fields: Vec<&str> = header.split(',').map(str::trim).collect();
    if !fields[0].eq_ignore_ascii_case("time") {
        return Err(err(
            line,
            Some(1),
            format!(
                "the header starts with {}; it must be `time,<joint name>,...`",
                quote(fields[0])
            ),
        ));
    }
    if fields.len() < 2 {
        return Err(err(
            line,
            None,
            "the header names no joints: `time,<joint name>,...`",
        ));
    }
    let mut joints: Vec<(String, NodeId)> = Vec::with_capacity(fields.len() - 1);
    let mut limits = Vec::with_capacity(fields.len() - 1);
    // One pass over the scene's joints and a set of the names seen: a header of 100 000
    // columns is linear, not a scan of the joints (and of the columns) per column. The
    // first joint of a name wins, as in `find_joint`.
    let mut by_name: HashMap<&str, NodeId> = HashMap::new();
    for (id, joint) in scene.iter::<Joint>() {
        by_name.entry(joint.name()).or_insert(id);
    }
    let mut seen: HashSet<&str> = HashSet::with_capacity(fields.len() - 1);
    for (i, &name) in fields.iter().enumerate().skip(1) {
        let column = Some(i + 1);
        if !seen.insert(name) {
            return Err(err(
                line,
                column,
                format!("joint {} appears twice", quote(name)),
            ));
        }
        let node = by_name.get(name).copied().ok_or_else(|| {
            err(
                line,
                column,
                format!(
                    "the robot has no joint named {}{}",
                    quote(name),
                    known_joints(scene)
                ),
            )
        })?;
        let joint = scene.get::<Joint>(node)?;
        if joint.kind().position_len() != 1 {
            return Err(err(
                line,
                column,
                format!(
                    "joint {} is {}, with {} position values; only revolute, prismatic and continuous joints (one value) can be columns",
                    quote(name),
                    joint.kind(),
                    joint.kind().position_len()
                ),
            ));
        }
        if joint.mimic().is_some() {
            return Err(err(
                line,
                column,
                format!(
                    "joint {} mimics another joint and follows it; drop its column",
                    quote(name)
                ),
            ));
        }
        limits.push(joint.limits().map(|l| (l.lower, l.upper)));
        joints.push((name.to_owned(), node));
    }
    Ok((joints, limits))
}

/// `" (it has: a, b, …)"` listing up to 8 movable joints, for the unknown-joint error.
fn known_joints(scene: &Scene) -> String {
    let mut names: Vec<&str> = scene
        .iter::<Joint>()
        .filter(|(_, j)| j.kind().position_len() == 1 && j.mimic().is_none())
        .map(|(_, j)| j.name())
        .collect();
    if names.is_empty() {
        return " (it has no 1-value joints)".to_owned();
    }
    names.sort_unstable();
    let more = names.len().saturating_sub(8);
    names.truncate(8);
    let tail = if more > 0 {
        format!(", and {more} more")
    } else {
        String::new()
    };
    format!(" (it has: {}{tail})", names.join(", "))
}

fn number(line: usize, column: usize, field: &str) -> Result<f32> {
    let v: f32 = field.parse().map_err(|_| {
        err(
            line,
            Some(column),
            format!("{} is not a number", quote(field)),
        )
    })?;
    if !v.is_finite() {
        return Err(err(
            line,
            Some(column),
            format!("{} is not a finite number", quote(field)),
        ));
    }
    Ok(v)
}

/// A field of the file as messages quote it: as `{:?}` does, but at most 80 characters
/// of it (a 100 MB line is not echoed back whole).
fn quote(field: &str) -> String {
    const MOST: usize = 80;
    match field.char_indices().nth(MOST) {
        None => format!("{field:?}"),
        Some((cut, _)) => format!("{:?}… ({} bytes)", &field[..cut], field.len()),
    }
}

fn err(line: usize, column: Option<usize>, reason: impl Into<String>) -> AnimationError {
    AnimationError::Trajectory {
        line,
        column,
        reason: reason.into(),
    }
}

#[cfg(test)]
mod tests;
