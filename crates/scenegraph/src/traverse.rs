//! The reference algorithm: a depth-first traversal over a matrix stack.
//!
//! On the way down each node multiplies its local matrix onto the top of the stack
//! (`push(top · local)`, OpenGL's `glPushMatrix; glMultMatrix`), the visitor sees the
//! node with its world matrix, and on the way back up the matrix is popped
//! (`glPopMatrix`), so siblings start again from their parent's matrix. That is what
//! makes the two-armed robot right: the right arm is rotated relative to the base, not
//! relative to the left arm.

use glam::Affine3A;

use crate::id::NodeKey;
use crate::{NodeId, Scene};

/// What the traversal does after [`Visitor::enter`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Walk {
    /// Descend into the node's children.
    Continue,
    /// Do not visit the node's children (its `leave` is still called).
    SkipChildren,
    /// End the traversal now.
    Stop,
}

/// Receives the events of [`Scene::traverse_with`].
pub trait Visitor {
    /// Called on the way down, with the node's world matrix (the new top of the stack)
    /// and its depth (0 for roots).
    fn enter(&mut self, node: NodeId, world: &Affine3A, depth: usize) -> Walk;
    /// Called on the way back up, after all children, before the matrix is popped.
    fn leave(&mut self, node: NodeId, world: &Affine3A, depth: usize) {
        let _ = (node, world, depth);
    }
}

enum Step {
    Enter(NodeKey),
    Leave(NodeKey),
}

impl Scene {
    /// Visits every node depth-first (roots in order, children in order) with its world
    /// matrix computed on a matrix stack. Uses the current locals (no [`Scene::update`]
    /// needed) and an explicit stack, so any depth works.
    ///
    /// ```
    /// # use armature_scenegraph::{Scene, Transform};
    /// # use glam::Vec3;
    /// let mut scene = Scene::new();
    /// let a = scene.spawn(None, Transform::from_translation(Vec3::X))?;
    /// scene.spawn(Some(a), Transform::from_translation(Vec3::Y))?;
    /// let mut seen = Vec::new();
    /// scene.traverse(|_, world, depth| seen.push((depth, Vec3::from(world.translation))));
    /// assert_eq!(seen, [(0, Vec3::X), (1, Vec3::new(1.0, 1.0, 0.0))]);
    /// # Ok::<(), armature_scenegraph::SceneError>(())
    /// ```
    pub fn traverse(&self, mut f: impl FnMut(NodeId, &Affine3A, usize)) {
        struct F<G>(G);
        impl<G: FnMut(NodeId, &Affine3A, usize)> Visitor for F<G> {
            fn enter(&mut self, node: NodeId, world: &Affine3A, depth: usize) -> Walk {
                (self.0)(node, world, depth);
                Walk::Continue
            }
        }
        self.traverse_with(&mut F(&mut f));
    }

    /// Visits every node with enter and leave events, see [`Visitor`].
    pub fn traverse_with(&self, visitor: &mut impl Visitor) {
        let mut matrices: Vec<Affine3A> = vec![Affine3A::IDENTITY];
        let mut steps: Vec<Step> = self.roots.iter().rev().map(|&k| Step::Enter(k)).collect();
        while let Some(step) = steps.pop() {
            match step {
                Step::Enter(k) => {
                    let node = &self.nodes[k];
                    let top = *matrices.last().expect("the stack keeps its base entry");
                    let world = top * self.local_of_key(k).to_affine();
                    matrices.push(world);
                    let depth = matrices.len() - 2;
                    match visitor.enter(self.id(k), &world, depth) {
                        Walk::Stop => return,
                        Walk::SkipChildren => steps.push(Step::Leave(k)),
                        Walk::Continue => {
                            steps.push(Step::Leave(k));
                            steps.extend(node.children.iter().rev().map(|&c| Step::Enter(c)));
                        }
                    }
                }
                Step::Leave(k) => {
                    let depth = matrices.len() - 2;
                    let world = matrices.pop().expect("entered nodes are on the stack");
                    visitor.leave(self.id(k), &world, depth);
                }
            }
        }
    }
}
