//! A readable tree dump of a scene (`format!("{scene}")`).

use std::fmt;

use crate::{Scene, Transform, Walk};

fn fmt_transform(t: &Transform, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    match t {
        Transform::Trs {
            translation,
            rotation,
            scale,
        } => {
            let mut parts = Vec::new();
            if *translation != glam::Vec3::ZERO {
                parts.push(format!(
                    "t=({:.4}, {:.4}, {:.4})",
                    translation.x, translation.y, translation.z
                ));
            }
            if *rotation != glam::Quat::IDENTITY {
                let (axis, angle) = rotation.to_axis_angle();
                parts.push(format!(
                    "r={:.3}° about ({:.4}, {:.4}, {:.4})",
                    angle.to_degrees(),
                    axis.x,
                    axis.y,
                    axis.z
                ));
            }
            if *scale != glam::Vec3::ONE {
                parts.push(format!(
                    "s=({:.4}, {:.4}, {:.4})",
                    scale.x, scale.y, scale.z
                ));
            }
            if parts.is_empty() {
                write!(f, "identity")
            } else {
                write!(f, "{}", parts.join(" "))
            }
        }
        Transform::Matrix(m) => {
            let c = m.to_cols_array();
            write!(f, "matrix[")?;
            for (i, v) in c.iter().enumerate() {
                if i > 0 {
                    f.write_str(if i % 3 == 0 { " | " } else { " " })?;
                }
                write!(f, "{v:.4}")?;
            }
            write!(f, "]")
        }
    }
}

impl fmt::Display for Transform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt_transform(self, f)
    }
}

/// Indentation stops growing at this depth.
const MAX_INDENT: usize = 32;

/// Prints one line per node, indented by depth: name (or `<unnamed>`), id, local
/// transform, and the short names of its components.
impl fmt::Display for Scene {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut result = Ok(());
        let mut visitor = |node, _world: &glam::Affine3A, depth: usize| -> Walk {
            let n = &self.nodes[crate::NodeId::key_of(node)];
            let r = (|| {
                // Deep trees: indentation stops growing, the depth is printed instead.
                if depth > MAX_INDENT {
                    write!(f, "{:w$}[depth {depth}] ", "", w = MAX_INDENT * 2)?;
                } else {
                    write!(f, "{:w$}", "", w = depth * 2)?;
                }
                write!(
                    f,
                    "{} {node}: {}",
                    n.name.as_deref().unwrap_or("<unnamed>"),
                    self.local_of_key(crate::NodeId::key_of(node))
                )?;
                let comps = self.components.names_of(crate::NodeId::key_of(node));
                if !comps.is_empty() {
                    let short: Vec<&str> = comps
                        .iter()
                        .map(|c| c.rsplit("::").next().unwrap_or(c))
                        .collect();
                    write!(f, " [{}]", short.join(", "))?;
                }
                writeln!(f)
            })();
            if r.is_err() {
                result = r;
                Walk::Stop
            } else {
                Walk::Continue
            }
        };
        struct V<'v, G>(&'v mut G);
        impl<G: FnMut(crate::NodeId, &glam::Affine3A, usize) -> Walk> crate::Visitor for V<'_, G> {
            fn enter(&mut self, node: crate::NodeId, world: &glam::Affine3A, depth: usize) -> Walk {
                (self.0)(node, world, depth)
            }
        }
        self.traverse_with(&mut V(&mut visitor));
        result
    }
}
