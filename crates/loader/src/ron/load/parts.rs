//! RON `File(path:)` and `Parts([...])` meshes: mesh files (through the trust policy, the
//! size limits and the budget) and built-in shapes, placed and baked into one mesh; the
//! node keeps [`MeshParts`] so that the writer writes them back the same way.

use armature_scenegraph::{Mesh, MeshId, NodeId};
use glam::{Affine3A, Mat4};

use super::Builder;
use crate::LoadError;
use crate::meshes::{MeshParts, PartGeometry, PartSource};
use crate::ron::error::RonError;
use crate::ron::format::{MaterialDef, MeshDef};

/// One part as written: its mesh, placement matrix and material.
type PartRef<'a> = (&'a MeshDef, Option<&'a Vec<f32>>, Option<&'a MaterialDef>);

impl Builder<'_> {
    /// The mesh of a `File` or `Parts` definition on node `node` (its path `path`).
    pub(super) fn parts_mesh(
        &mut self,
        node: NodeId,
        def: &MeshDef,
        path: &str,
    ) -> Result<MeshId, RonError> {
        let parts: Vec<PartRef<'_>> = match def {
            MeshDef::Parts(p) => p
                .iter()
                .map(|p| (&p.mesh, p.matrix.as_ref(), p.material.as_ref()))
                .collect(),
            other => vec![(other, None, None)],
        };
        let mut primitives = Vec::new();
        let mut sources = Vec::with_capacity(parts.len());
        for (i, (mesh, matrix, material)) in parts.into_iter().enumerate() {
            let what = format!("{path} (part {i})");
            let placement = match matrix {
                None => Affine3A::IDENTITY,
                Some(m) if m.len() == 16 && m.iter().all(|v| v.is_finite()) => {
                    Affine3A::from_mat4(Mat4::from_cols_slice(m))
                }
                Some(_) => {
                    return Err(self.invalid(&what, "a part's matrix must be 16 finite numbers"));
                }
            };
            let material = material.map(|m| self.material(m, &what)).transpose()?;
            let geometry = match mesh {
                MeshDef::File { path: file } => {
                    let full = self.checked_path(file, &what)?;
                    let read = crate::meshes::parts::read_file(&full, self.session)
                        .map_err(|e| self.mesh_file_error(&what, file, e))?;
                    for w in read.warnings {
                        self.warnings.push(format!("{}: {w}", full.display()));
                    }
                    for part in read.parts {
                        let mut p = part.primitive;
                        p.material = match part.material {
                            Some(m) => Some(self.scene.assets.materials.insert(m)),
                            None => material,
                        };
                        p.bake(placement * part.placement);
                        primitives.push(p);
                    }
                    PartGeometry::File {
                        path: full,
                        written: Some(file.clone()),
                    }
                }
                MeshDef::Parts(_) => {
                    return Err(self.invalid(&what, "a part cannot itself be Parts"));
                }
                shape_def => {
                    let Some(shape) = super::shape_of(shape_def) else {
                        return Err(
                            self.invalid(&what, "a part's mesh must be a built-in shape or a File")
                        );
                    };
                    shape.validate().map_err(|source| RonError::Shape {
                        file: self.file.clone(),
                        node: what.clone(),
                        source,
                    })?;
                    self.session
                        .budget
                        .charge(|| format!("a {}", shape.kind_name()), shape.byte_size())
                        .map_err(|e| self.budget_error(&what, e))?;
                    let mut p = shape.primitive().map_err(|source| RonError::Shape {
                        file: self.file.clone(),
                        node: what.clone(),
                        source,
                    })?;
                    p.material = material;
                    p.bake(placement);
                    primitives.push(p);
                    PartGeometry::Shape(shape)
                }
            };
            sources.push(PartSource {
                placement,
                geometry,
                material,
            });
        }
        let id = self.scene.assets.meshes.insert(Mesh {
            name: self.scene.name(node).ok().flatten().map(str::to_owned),
            primitives,
            weights: Vec::new(),
        });
        self.insert(node, MeshParts(sources), path)?;
        Ok(id)
    }

    fn mesh_file_error(&self, node: &str, file: &str, e: LoadError) -> RonError {
        match e {
            LoadError::Budget(b) => self.budget_error(node, b),
            e => self.invalid(node, format!("cannot load mesh file {file:?}: {e}")),
        }
    }
}
