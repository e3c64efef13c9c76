//! One memory budget per load.
//!
//! Everything a file can make Armature allocate — vertices and indices of shapes and
//! meshes, instanced copies of meshes, nodes — is charged against one [`Budget`] before
//! it is allocated, with checked arithmetic (a count that overflows `u64` is over any
//! budget, never 0). Nested loads (a RON include, a URDF's glTF visual) charge the same
//! budget as the file that named them. The budget is an estimate of the memory the
//! load's *result* holds, not of the allocator's bookkeeping: [`Budget::NODE_BYTES`] per
//! node, and for geometry the bytes of its arrays ([`primitive_bytes`]).

use std::cell::Cell;

use armature_scenegraph::Primitive;

/// The budget was exceeded: names what was being allocated, the limit, and the option
/// that raises it.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "{what} needs {needed} bytes, but only {left} of the load's memory budget of {limit} bytes are left (raise LoadOptions::limits.max_memory_bytes to load it)"
)]
pub struct BudgetError {
    /// What was being allocated.
    pub what: String,
    /// Its size in bytes (`u64::MAX` when the count overflowed).
    pub needed: u64,
    /// What was left of the budget.
    pub left: u64,
    /// The whole budget.
    pub limit: u64,
}

/// A memory budget: a limit and what has been charged so far. Shared by reference
/// between the loaders of one load (interior mutability; a load runs on one thread).
#[derive(Debug)]
pub struct Budget {
    limit: u64,
    used: Cell<u64>,
}

impl Budget {
    /// The estimated bytes one node holds in a scene (slot, name, dense arrays, maps).
    pub const NODE_BYTES: u64 = 256;

    /// A budget of `limit` bytes, nothing used.
    pub fn new(limit: u64) -> Self {
        Budget {
            limit,
            used: Cell::new(0),
        }
    }

    /// The bytes charged so far.
    #[cfg(test)]
    pub fn used(&self) -> u64 {
        self.used.get()
    }

    /// The bytes left.
    pub fn left(&self) -> u64 {
        self.limit.saturating_sub(self.used.get())
    }

    /// Charges `bytes`; on error nothing is charged.
    pub fn charge(&self, what: impl FnOnce() -> String, bytes: u64) -> Result<(), BudgetError> {
        match self.used.get().checked_add(bytes) {
            Some(total) if total <= self.limit => {
                self.used.set(total);
                Ok(())
            }
            _ => Err(BudgetError {
                what: what(),
                needed: bytes,
                left: self.left(),
                limit: self.limit,
            }),
        }
    }

    /// Gives back `bytes` charged earlier for a transient allocation that is freed now
    /// (a parser's tables while the result is built from them).
    pub fn refund(&self, bytes: u64) {
        self.used.set(self.used.get().saturating_sub(bytes));
    }

    /// Checks that `bytes` would fit, without charging them (for transient allocations
    /// that are freed before the load ends).
    pub fn fits(&self, what: impl FnOnce() -> String, bytes: u64) -> Result<(), BudgetError> {
        if bytes <= self.left() {
            Ok(())
        } else {
            Err(BudgetError {
                what: what(),
                needed: bytes,
                left: self.left(),
                limit: self.limit,
            })
        }
    }

    /// Charges `count` items of `each` bytes (checked multiplication: an overflowing
    /// product is refused, never wrapped).
    pub fn charge_items(
        &self,
        what: impl FnOnce() -> String,
        count: u64,
        each: u64,
    ) -> Result<(), BudgetError> {
        self.charge(what, count.saturating_mul(each))
    }

    /// Charges `count` nodes.
    pub fn charge_nodes(
        &self,
        what: impl FnOnce() -> String,
        count: u64,
    ) -> Result<(), BudgetError> {
        self.charge_items(what, count, Self::NODE_BYTES)
    }

    /// Charges a copy of `p` (what cloning it allocates).
    #[cfg(feature = "mesh-files")]
    pub fn charge_primitive(
        &self,
        what: impl FnOnce() -> String,
        p: &Primitive,
    ) -> Result<(), BudgetError> {
        self.charge(what, primitive_bytes(p))
    }
}

/// The bytes a primitive's arrays hold (saturating: never wraps).
pub(crate) fn primitive_bytes(p: &Primitive) -> u64 {
    fn bytes<T>(v: &[T]) -> u64 {
        (v.len() as u64).saturating_mul(std::mem::size_of::<T>() as u64)
    }
    let mut total = bytes(&p.positions)
        .saturating_add(bytes(&p.normals))
        .saturating_add(bytes(&p.tangents))
        .saturating_add(bytes(&p.uvs))
        .saturating_add(bytes(&p.colors))
        .saturating_add(bytes(&p.joints))
        .saturating_add(bytes(&p.weights))
        .saturating_add(p.indices.as_deref().map_or(0, bytes));
    for t in &p.morph_targets {
        total = total
            .saturating_add(bytes(&t.positions))
            .saturating_add(bytes(&t.normals))
            .saturating_add(bytes(&t.tangents));
    }
    total
}
