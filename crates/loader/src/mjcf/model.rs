//! The compiled model: bodies in MuJoCo's order with their poses relative to the parent
//! body (enclosing `<frame>`s composed in), joints in qpos order, geoms and sites with
//! their poses in their body's frame, mesh and material assets, keyframes.

use std::collections::HashMap;

use glam::{DQuat, DVec3};

use super::MjcfError;
use super::defaults::{Attrs, Defaults};
use super::orientation::{self, Angles, EPS};
use super::read::Document;
use super::xml::Element;

/// A rigid pose in double precision: `x ↦ pos + quat·x`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Pose {
    pub(crate) pos: DVec3,
    pub(crate) quat: DQuat,
}

impl Pose {
    pub(crate) const IDENTITY: Pose = Pose {
        pos: DVec3::ZERO,
        quat: DQuat::IDENTITY,
    };

    /// `self · child` (`mjuu_frameaccumChild`).
    pub(crate) fn then(&self, child: &Pose) -> Pose {
        Pose {
            pos: self.pos + self.quat * child.pos,
            quat: self.quat * child.quat,
        }
    }

    /// The inverse pose.
    pub(crate) fn inverse(&self) -> Pose {
        let q = self.quat.conjugate();
        Pose {
            pos: -(q * self.pos),
            quat: q,
        }
    }
}

/// A MuJoCo joint type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointType {
    /// A rotation about an axis through the anchor (1 qpos value, radians).
    Hinge,
    /// A translation along an axis (1 value, metres).
    Slide,
    /// A rotation about the anchor (4 values, a quaternion `w x y z`).
    Ball,
    /// The body's world pose (7 values, `x y z w qx qy qz`).
    Free,
}

impl JointType {
    /// How many qpos values the joint has.
    pub const fn nq(self) -> usize {
        match self {
            JointType::Hinge | JointType::Slide => 1,
            JointType::Ball => 4,
            JointType::Free => 7,
        }
    }

    /// MuJoCo's name: `hinge`, `slide`, `ball`, `free`.
    pub const fn name(self) -> &'static str {
        match self {
            JointType::Hinge => "hinge",
            JointType::Slide => "slide",
            JointType::Ball => "ball",
            JointType::Free => "free",
        }
    }
}

/// One joint of an MJCF model, as compiled.
#[derive(Clone, Debug, PartialEq)]
pub struct MjcfJoint {
    /// The joint's name (`None` when the file gives none).
    pub name: Option<String>,
    /// Its type.
    pub kind: JointType,
    /// The index of its body in [`MjcfModel::bodies`](super::MjcfModel::bodies).
    pub body: usize,
    /// Where its values start in qpos.
    pub qpos_adr: usize,
    /// The anchor in the body frame (enclosing frames composed in).
    pub pos: [f64; 3],
    /// The unit axis in the body frame (`0 0 1` for ball and free joints).
    pub axis: [f64; 3],
    /// The range in radians (hinge, ball) or metres (slide), when limited.
    pub range: Option<[f64; 2]>,
    /// Its qpos0 values (`ref` for hinge and slide, the identity for a ball, the body's
    /// world pose for a free joint).
    pub qpos0: Vec<f64>,
}

/// One body of an MJCF model.
#[derive(Clone, Debug, PartialEq)]
pub struct MjcfBody {
    /// The body's name (`world` for body 0; `body<i>` for an unnamed one).
    pub name: String,
    /// The parent body's index (`None` for the world).
    pub parent: Option<usize>,
    /// The joints of the body, as indices into [`MjcfModel::joints`](super::MjcfModel::joints) (consecutive, in
    /// document order).
    pub joints: std::ops::Range<usize>,
    pub(crate) pose: Pose,
}

/// A keyframe (`<key>`), its qpos completed from qpos0.
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframe {
    /// Its name, if it has one.
    pub name: Option<String>,
    /// nq numbers.
    pub qpos: Vec<f64>,
}

/// The kind of geometry a geom or site draws.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum GeomKind {
    Plane,
    Hfield,
    Sphere,
    Capsule,
    Ellipsoid,
    Cylinder,
    Box,
    Mesh(String),
    Sdf,
}

/// A geom (or a site), in its body's frame.
#[derive(Clone, Debug)]
pub(crate) struct GeomDef {
    pub(crate) name: Option<String>,
    pub(crate) body: usize,
    pub(crate) pose: Pose,
    pub(crate) kind: GeomKind,
    pub(crate) size: [f64; 3],
    pub(crate) rgba: [f32; 4],
    /// `rgba` was written (on the element or its class), so it wins over the material.
    pub(crate) rgba_set: bool,
    pub(crate) material: Option<String>,
    pub(crate) group: i32,
    /// The mesh named by a geom whose type is not mesh (MuJoCo fits a shape to it).
    pub(crate) fitted_mesh: Option<String>,
    pub(crate) line: usize,
    pub(crate) file: usize,
}

/// A `<mesh>` asset.
#[derive(Clone, Debug)]
pub(crate) struct MeshAsset {
    pub(crate) file: Option<String>,
    pub(crate) scale: [f64; 3],
    pub(crate) refpos: [f64; 3],
    pub(crate) refquat: [f64; 4],
    pub(crate) inline: bool,
    pub(crate) line: usize,
    pub(crate) file_index: usize,
    pub(crate) element: String,
}

/// Everything of the model but the scene: what [`MjcfModel`](super::MjcfModel) keeps
/// and the scene builder reads.
#[derive(Clone, Debug)]
pub(crate) struct Compiled {
    pub(crate) name: Option<String>,
    pub(crate) bodies: Vec<MjcfBody>,
    pub(crate) joints: Vec<MjcfJoint>,
    pub(crate) geoms: Vec<GeomDef>,
    pub(crate) sites: Vec<GeomDef>,
    pub(crate) qpos0: Vec<f64>,
    pub(crate) keyframes: Vec<Keyframe>,
    pub(crate) meshes: HashMap<String, MeshAsset>,
    pub(crate) materials: HashMap<String, [f32; 4]>,
    /// `meshdir` (else `assetdir`) of the compiler.
    pub(crate) meshdir: Option<String>,
    pub(crate) warnings: Vec<String>,
}

const DEFAULT_RGBA: [f32; 4] = [0.5, 0.5, 0.5, 1.0];

struct Build<'d> {
    doc: &'d Document,
    defaults: &'d Defaults,
    angles: Angles,
    autolimits: bool,
    bodies: Vec<MjcfBody>,
    /// Each body's joints, in document order.
    body_joints: Vec<Vec<MjcfJoint>>,
    geoms: Vec<GeomDef>,
    sites: Vec<GeomDef>,
    warnings: Vec<String>,
}

/// Compiles the document.
pub(crate) fn compile(doc: &Document) -> Result<Compiled, MjcfError> {
    let defaults = Defaults::read(doc)?;
    let mut angles = Angles::default();
    let mut autolimits = true;
    let mut meshdir = None;
    let mut assetdir = None;
    for c in doc.root.children.iter().filter(|c| c.name == "compiler") {
        if let Some(a) = c.attr("angle") {
            angles.degree = match a {
                "degree" => true,
                "radian" => false,
                other => {
                    return Err(doc.invalid(
                        c,
                        format!("angle is \"degree\" or \"radian\", not {other:?}"),
                    ));
                }
            };
        }
        if let Some(s) = c.attr("eulerseq") {
            angles.eulerseq = orientation::parse_eulerseq(s).map_err(|m| doc.invalid(c, m))?;
        }
        if let Some(a) = c.attr("autolimits") {
            autolimits = bool_attr(a)
                .ok_or_else(|| doc.invalid(c, format!("autolimits is true or false, not {a:?}")))?;
        }
        if let Some(d) = c.attr("meshdir") {
            meshdir = Some(d.to_owned());
        }
        if let Some(d) = c.attr("assetdir") {
            assetdir = Some(d.to_owned());
        }
    }
    let mut b = Build {
        doc,
        defaults: &defaults,
        angles,
        autolimits,
        bodies: vec![MjcfBody {
            name: "world".into(),
            parent: None,
            joints: 0..0,
            pose: Pose::IDENTITY,
        }],
        body_joints: vec![Vec::new()],
        geoms: Vec::new(),
        sites: Vec::new(),
        warnings: Vec::new(),
    };
    for w in doc.root.children.iter().filter(|c| c.name == "worldbody") {
        if !w.attrs.is_empty() {
            return Err(doc.invalid(w, "the world body cannot have attributes"));
        }
        b.children(w, 0, Pose::IDENTITY, "main")?;
    }
    for c in &doc.root.children {
        if matches!(c.name.as_str(), "composite" | "replicate" | "attach") {
            b.warnings
                .push(format!("<{}> is not supported; skipped", c.name));
        }
    }
    // Joints in qpos order: bodies in order, each body's joints in document order.
    let mut joints = Vec::new();
    let mut qpos0 = Vec::new();
    let world = world_poses(&b.bodies);
    for (i, list) in std::mem::take(&mut b.body_joints).into_iter().enumerate() {
        let start = joints.len();
        for mut j in list {
            j.qpos_adr = qpos0.len();
            if j.kind == JointType::Free {
                let p = world[i];
                j.qpos0 = vec![
                    p.pos.x, p.pos.y, p.pos.z, p.quat.w, p.quat.x, p.quat.y, p.quat.z,
                ];
            }
            qpos0.extend_from_slice(&j.qpos0);
            joints.push(j);
        }
        b.bodies[i].joints = start..joints.len();
    }
    let (meshes, materials) = assets(doc, &defaults)?;
    let mut keyframes = keyframes(doc, &qpos0)?;
    // The compiler normalises keyframe quaternions (ball and free joints).
    for k in &mut keyframes {
        for j in &joints {
            let start = match j.kind {
                JointType::Ball => j.qpos_adr,
                JointType::Free => j.qpos_adr + 3,
                _ => continue,
            };
            let q = &mut k.qpos[start..start + 4];
            let n2: f64 = q.iter().map(|x| x * x).sum();
            if n2 >= EPS {
                let n = n2.sqrt();
                q.iter_mut().for_each(|x| *x /= n);
            }
        }
    }
    Ok(Compiled {
        name: doc.root.attr("model").map(str::to_owned),
        bodies: b.bodies,
        joints,
        geoms: b.geoms,
        sites: b.sites,
        qpos0,
        keyframes,
        meshes,
        materials,
        meshdir: meshdir.or(assetdir),
        warnings: b.warnings,
    })
}

/// The bodies' world poses at qpos0 (no joint motion).
pub(crate) fn world_poses(bodies: &[MjcfBody]) -> Vec<Pose> {
    let mut out: Vec<Pose> = Vec::with_capacity(bodies.len());
    for b in bodies {
        let w = match b.parent {
            Some(p) => out[p].then(&b.pose),
            None => Pose::IDENTITY,
        };
        out.push(w);
    }
    out
}

fn bool_attr(v: &str) -> Option<bool> {
    match v {
        "true" => Some(true),
        "false" => Some(false),
        _ => None,
    }
}

impl Build<'_> {
    fn invalid(&self, el: &Element, m: impl Into<String>) -> MjcfError {
        self.doc.invalid(el, m)
    }

    /// The class an element uses: its own `class` (which must exist), else `def`.
    fn class_of<'e>(&self, el: &'e Element, def: &'e str) -> Result<&'e str, MjcfError> {
        match el.attr("class") {
            Some(c) if !self.defaults.has(c) => {
                Err(self.invalid(el, format!("unknown default class {c:?}")))
            }
            Some(c) => Ok(c),
            None => Ok(def),
        }
    }

    /// The default for an element's children: its `childclass` (which must exist), else
    /// `def`.
    fn childclass<'e>(&self, el: &'e Element, def: &'e str) -> Result<&'e str, MjcfError> {
        match el.attr("childclass") {
            Some(c) if !self.defaults.has(c) => {
                Err(self.invalid(el, format!("unknown default childclass {c:?}")))
            }
            Some(c) => Ok(c),
            None => Ok(def),
        }
    }

    /// The pose an element writes (`pos` and one orientation form).
    fn pose(&self, a: &Attrs<'_>) -> Result<Pose, MjcfError> {
        let pos = a
            .exact::<3>("pos")
            .map_err(|m| self.invalid(a.el, m))?
            .unwrap_or_default();
        let quat = match a.orientation().map_err(|m| self.invalid(a.el, m))? {
            Some(o) => orientation::resolve(o, &self.angles).map_err(|m| self.invalid(a.el, m))?,
            None => DQuat::IDENTITY,
        };
        Ok(Pose {
            pos: DVec3::from(pos),
            quat,
        })
    }

    /// The children of a body (or of a frame inside it, whose pose in the body is
    /// `frame`), with `def` the default class in effect.
    fn children(
        &mut self,
        el: &Element,
        body: usize,
        frame: Pose,
        def: &str,
    ) -> Result<(), MjcfError> {
        for c in &el.children {
            let cdef = self.class_of(c, def)?;
            match c.name.as_str() {
                "joint" | "freejoint" => {
                    if body == 0 {
                        return Err(self.invalid(c, "the world body cannot have joints"));
                    }
                    let j = self.joint(c, body, &frame, cdef)?;
                    self.body_joints[body].push(j);
                }
                "geom" => {
                    let g = self.geom(c, body, &frame, cdef, false)?;
                    self.geoms.push(g);
                }
                "site" => {
                    let g = self.geom(c, body, &frame, cdef, true)?;
                    self.sites.push(g);
                }
                "frame" => {
                    let fdef = self.childclass(c, cdef)?;
                    // Frames take no defaults of their own.
                    let a = Attrs::own(c);
                    let local = self.pose(&a)?;
                    let mut f = frame.then(&local);
                    f.quat = f.quat.normalize();
                    self.children(c, body, f, fdef)?;
                }
                "body" => {
                    let bdef = self.childclass(c, cdef)?;
                    let a = Attrs::own(c);
                    let local = self.pose(&a)?;
                    let id = self.bodies.len();
                    let name = c
                        .attr("name")
                        .map_or_else(|| format!("body{id}"), str::to_owned);
                    self.bodies.push(MjcfBody {
                        name,
                        parent: Some(body),
                        joints: 0..0,
                        pose: frame.then(&local),
                    });
                    self.body_joints.push(Vec::new());
                    self.children(c, id, Pose::IDENTITY, bdef)?;
                    self.check_joints(c, id)?;
                }
                "composite" | "flexcomp" | "replicate" | "attach" | "skin" => {
                    self.warnings.push(format!(
                        "{}:{}: <{}> is not supported; skipped",
                        self.doc.files[c.file], c.line, c.name
                    ));
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// MuJoCo's checks of a body's joints: a free joint alone, no rotation after a ball,
    /// at most 6 degrees of freedom.
    fn check_joints(&self, el: &Element, body: usize) -> Result<(), MjcfError> {
        let joints = &self.body_joints[body];
        if joints.len() > 1 && joints.iter().any(|j| j.kind == JointType::Free) {
            return Err(self.invalid(el, "a free joint must be the only joint of its body"));
        }
        let mut ball = false;
        let mut dofs = 0;
        for j in joints {
            if ball && matches!(j.kind, JointType::Ball | JointType::Hinge) {
                return Err(self.invalid(el, "ball followed by rotation in body"));
            }
            ball |= j.kind == JointType::Ball;
            dofs += match j.kind {
                JointType::Free => 6,
                JointType::Ball => 3,
                _ => 1,
            };
        }
        if dofs > 6 {
            return Err(self.invalid(el, "more than 6 degrees of freedom in body"));
        }
        Ok(())
    }

    fn joint(
        &self,
        el: &Element,
        body: usize,
        frame: &Pose,
        class: &str,
    ) -> Result<MjcfJoint, MjcfError> {
        let free = el.name == "freejoint";
        // A <freejoint> takes no defaults.
        let a = if free {
            Attrs::own(el)
        } else {
            self.defaults.attrs(el, class)
        };
        let err = |m: String| self.invalid(el, m);
        let kind = if free {
            JointType::Free
        } else {
            match a.get("type").unwrap_or("hinge") {
                "hinge" => JointType::Hinge,
                "slide" => JointType::Slide,
                "ball" => JointType::Ball,
                "free" => JointType::Free,
                other => {
                    return Err(err(format!(
                        "unknown joint type {other:?} (hinge, slide, ball or free)"
                    )));
                }
            }
        };
        let mut pos = DVec3::from(a.exact::<3>("pos").map_err(err)?.unwrap_or_default());
        let mut axis = DVec3::from(
            a.exact::<3>("axis")
                .map_err(err)?
                .unwrap_or([0.0, 0.0, 1.0]),
        );
        let reference = a.number("ref").map_err(err)?.unwrap_or(0.0);
        let range = a.exact::<2>("range").map_err(err)?.unwrap_or([0.0, 0.0]);
        let limited = match a.get("limited").unwrap_or("auto") {
            "auto" => None,
            v => Some(
                bool_attr(v)
                    .ok_or_else(|| err(format!("limited is true, false or auto, not {v:?}")))?,
            ),
        };
        match kind {
            JointType::Free | JointType::Ball => axis = DVec3::Z,
            _ => axis = frame.quat * axis,
        }
        if kind == JointType::Free {
            pos = DVec3::ZERO;
        } else {
            pos = frame.pos + frame.quat * pos;
        }
        let mut axis_v = axis.to_array();
        let n2: f64 = axis_v.iter().map(|x| x * x).sum();
        if n2 < EPS {
            return Err(err("axis too small in joint".into()));
        }
        let n = n2.sqrt();
        if (n - 1.0).abs() > EPS {
            axis_v = axis_v.map(|x| x / n);
        }
        let has_range = !(range[0] == 0.0 && range[1] == 0.0);
        let limited = match (kind, limited) {
            (JointType::Free, Some(true)) if !free => {
                return Err(err("limits should not be defined in free joint".into()));
            }
            (JointType::Free, _) => false,
            (_, Some(l)) => l,
            (_, None) if self.autolimits => has_range,
            (_, None) if has_range => {
                return Err(err(
                    "the joint has a range but no limited attribute: set limited, or <compiler autolimits=\"true\">"
                        .into(),
                ));
            }
            (_, None) => false,
        };
        let range = if limited {
            if range[0] >= range[1] && kind != JointType::Ball {
                return Err(err(
                    "range[0] should be smaller than range[1] in joint".into()
                ));
            }
            if range[0] != 0.0 && kind == JointType::Ball {
                return Err(err("range[0] should be 0 in ball joint".into()));
            }
            if matches!(kind, JointType::Hinge | JointType::Ball) {
                Some(range.map(|r| self.angles.radians(r)))
            } else {
                Some(range)
            }
        } else {
            None
        };
        let qpos0 = match kind {
            JointType::Hinge => vec![self.angles.radians(reference)],
            JointType::Slide => vec![reference],
            JointType::Ball => vec![1.0, 0.0, 0.0, 0.0],
            JointType::Free => Vec::new(), // the body's world pose, filled in later
        };
        Ok(MjcfJoint {
            name: a.el.attr("name").map(str::to_owned),
            kind,
            body,
            qpos_adr: 0,
            pos: pos.to_array(),
            axis: axis_v,
            range,
            qpos0,
        })
    }

    fn geom(
        &self,
        el: &Element,
        body: usize,
        frame: &Pose,
        class: &str,
        site: bool,
    ) -> Result<GeomDef, MjcfError> {
        let a = self.defaults.attrs(el, class);
        let err = |m: String| self.invalid(el, m);
        let mesh = a.get("mesh").map(str::to_owned);
        let kind = match a.get("type").unwrap_or("sphere") {
            "plane" if !site => GeomKind::Plane,
            "hfield" if !site => GeomKind::Hfield,
            "sphere" => GeomKind::Sphere,
            "capsule" => GeomKind::Capsule,
            "ellipsoid" => GeomKind::Ellipsoid,
            "cylinder" => GeomKind::Cylinder,
            "box" => GeomKind::Box,
            "mesh" if !site => GeomKind::Mesh(
                mesh.clone()
                    .ok_or_else(|| err("a mesh geom needs a mesh attribute".into()))?,
            ),
            "sdf" if !site => GeomKind::Sdf,
            other => {
                return Err(err(format!("unknown {} type {other:?}", el.name)));
            }
        };
        let fill = if site { [0.005; 3] } else { [0.0; 3] };
        let mut size = a.up_to::<3>("size", fill).map_err(err)?;
        let rgba64 = a.exact::<4>("rgba").map_err(err)?;
        let rgba_set = rgba64.is_some_and(|c| c.map(|v| v as f32) != DEFAULT_RGBA);
        let rgba = rgba64.map_or(DEFAULT_RGBA, |c| c.map(|v| v as f32));
        let group = match a.number("group").map_err(err)? {
            Some(g) if g.fract() == 0.0 && g.abs() < 1e9 => g as i32,
            Some(g) => return Err(err(format!("group is an integer, not {g}"))),
            None => 0,
        };
        let mut pose = self.pose(&a)?;
        if let Some(ft) = a.exact::<6>("fromto").map_err(err)? {
            if !matches!(
                kind,
                GeomKind::Capsule | GeomKind::Cylinder | GeomKind::Ellipsoid | GeomKind::Box
            ) {
                return Err(err(
                    "fromto requires capsule, cylinder, box or ellipsoid".into()
                ));
            }
            if pose.pos != DVec3::ZERO {
                return Err(err("both pos and fromto defined".into()));
            }
            let v = [ft[0] - ft[3], ft[1] - ft[4], ft[2] - ft[5]];
            let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            size[1] = len / 2.0;
            if size[1] < EPS || len * len < EPS {
                return Err(err("fromto points too close".into()));
            }
            if matches!(kind, GeomKind::Ellipsoid | GeomKind::Box) {
                size[2] = size[1];
                size[1] = size[0];
            }
            pose.pos = DVec3::new(
                (ft[0] + ft[3]) / 2.0,
                (ft[1] + ft[4]) / 2.0,
                (ft[2] + ft[5]) / 2.0,
            );
            pose.quat = orientation::z2quat([v[0] / len, v[1] / len, v[2] / len]);
        }
        let fitted_mesh = match (&kind, &mesh) {
            (GeomKind::Mesh(_), _) | (_, None) => None,
            (_, Some(m)) if !site => Some(m.clone()),
            _ => None,
        };
        Ok(GeomDef {
            name: el.attr("name").map(str::to_owned),
            body,
            pose: frame.then(&pose),
            kind,
            size,
            rgba,
            rgba_set,
            material: a.get("material").map(str::to_owned),
            group,
            fitted_mesh,
            line: el.line,
            file: el.file,
        })
    }
}

/// Mesh assets and material colours, by name.
type Assets = (HashMap<String, MeshAsset>, HashMap<String, [f32; 4]>);

/// The `<mesh>` and `<material>` assets (with their classes' defaults).
fn assets(doc: &Document, defaults: &Defaults) -> Result<Assets, MjcfError> {
    let mut meshes = HashMap::new();
    let mut materials = HashMap::new();
    for section in doc.root.children.iter().filter(|c| c.name == "asset") {
        for el in &section.children {
            let class = match el.attr("class") {
                Some(c) if !defaults.has(c) => {
                    return Err(doc.invalid(el, format!("unknown default class {c:?}")));
                }
                Some(c) => c,
                None => "main",
            };
            let a = defaults.attrs(el, class);
            let err = |m: String| doc.invalid(el, m);
            match el.name.as_str() {
                "mesh" => {
                    let file = a.el.attr("file").map(str::to_owned);
                    let name = match (el.attr("name"), &file) {
                        (Some(n), _) => n.to_owned(),
                        (None, Some(f)) => {
                            let base = f.rsplit(['/', '\\']).next().unwrap_or(f);
                            base.rsplit_once('.')
                                .map_or(base, |(stem, _)| stem)
                                .to_owned()
                        }
                        (None, None) => {
                            return Err(err("a mesh needs a name or a file".into()));
                        }
                    };
                    let refquat = a
                        .exact::<4>("refquat")
                        .map_err(err)?
                        .unwrap_or([1.0, 0.0, 0.0, 0.0]);
                    if refquat == [0.0; 4] {
                        return Err(err("zero quaternion is not allowed".into()));
                    }
                    let asset = MeshAsset {
                        file,
                        scale: a.exact::<3>("scale").map_err(err)?.unwrap_or([1.0; 3]),
                        refpos: a.exact::<3>("refpos").map_err(err)?.unwrap_or_default(),
                        refquat,
                        inline: el.attr("vertex").is_some(),
                        line: el.line,
                        file_index: el.file,
                        element: super::read::describe(el),
                    };
                    if meshes.insert(name.clone(), asset).is_some() {
                        return Err(err(format!("repeated mesh name {name:?}")));
                    }
                }
                "material" => {
                    let Some(name) = el.attr("name") else {
                        return Err(err("a material needs a name".into()));
                    };
                    let rgba = a
                        .exact::<4>("rgba")
                        .map_err(err)?
                        .map_or([1.0; 4], |c| c.map(|v| v as f32));
                    materials.insert(name.to_owned(), rgba);
                }
                _ => {}
            }
        }
    }
    Ok((meshes, materials))
}

/// The `<key>`s of every `<keyframe>` section, completed from qpos0.
fn keyframes(doc: &Document, qpos0: &[f64]) -> Result<Vec<Keyframe>, MjcfError> {
    let mut out = Vec::new();
    for section in doc.root.children.iter().filter(|c| c.name == "keyframe") {
        for el in section.children.iter().filter(|c| c.name == "key") {
            let mut qpos = qpos0.to_vec();
            if let Some(v) = el.attr("qpos") {
                let v =
                    super::defaults::parse_numbers("qpos", v).map_err(|m| doc.invalid(el, m))?;
                if v.len() > qpos0.len() {
                    return Err(doc.invalid(
                        el,
                        format!(
                            "qpos has {} numbers, more than the model's nq = {}",
                            v.len(),
                            qpos0.len()
                        ),
                    ));
                }
                qpos[..v.len()].copy_from_slice(&v);
            }
            out.push(Keyframe {
                name: el.attr("name").map(str::to_owned),
                qpos,
            });
        }
    }
    Ok(out)
}
