//! Property and macro tables, as xacro keeps them: a chain of scopes (the document's,
//! one per macro call whose parent is the *caller's* scope, and one per `ns=` include),
//! properties stored as text and evaluated lazily at first use in the scope that
//! defined them, then frozen.

use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

use super::value::Value;
use super::xml::Element;

/// A property's state.
#[derive(Clone, Debug)]
pub(crate) enum Slot {
    /// Evaluated (or a literal).
    Ready(Value),
    /// Text to evaluate at first use.
    Lazy(Rc<str>),
}

/// One property table.
#[derive(Debug, Default)]
pub(crate) struct Scope {
    pub vars: RefCell<HashMap<String, Slot>>,
    pub parent: Option<Rc<Scope>>,
    /// A namespace of an `ns=` include (`scope="parent"` skips these).
    pub is_ns: bool,
}

impl Scope {
    pub(crate) fn child(parent: &Rc<Scope>, is_ns: bool) -> Rc<Scope> {
        Rc::new(Scope {
            vars: RefCell::default(),
            parent: Some(parent.clone()),
            is_ns,
        })
    }

    /// The scope (this one or an ancestor) that holds `name`.
    pub(crate) fn holder(self: &Rc<Self>, name: &str) -> Option<Rc<Scope>> {
        let mut s = Some(self.clone());
        while let Some(scope) = s {
            if scope.vars.borrow().contains_key(name) {
                return Some(scope);
            }
            s = scope.parent.clone();
        }
        None
    }

    /// Whether `name` is defined here or in an ancestor.
    pub(crate) fn contains(self: &Rc<Self>, name: &str) -> bool {
        self.holder(name).is_some()
    }

    /// The document's (top) scope.
    pub(crate) fn top(self: &Rc<Self>) -> Rc<Scope> {
        let mut s = self.clone();
        while let Some(p) = s.parent.clone() {
            s = p;
        }
        s
    }

    /// Removes `name` from this scope and every ancestor (xacro's `remove="true"`).
    pub(crate) fn remove_everywhere(self: &Rc<Self>, name: &str) {
        let mut s = Some(self.clone());
        while let Some(scope) = s {
            scope.vars.borrow_mut().remove(name);
            s = scope.parent.clone();
        }
    }

    pub(crate) fn set(&self, name: &str, slot: Slot) {
        self.vars.borrow_mut().insert(name.to_owned(), slot);
    }
}

/// A macro definition.
#[derive(Debug)]
pub(crate) struct Macro {
    pub name: String,
    /// Parameter names as written (`*origin`, `**block`, `x`).
    pub params: Vec<String>,
    /// Parameters with a default: (forward with `^`, default text).
    pub defaults: HashMap<String, (bool, Option<String>)>,
    /// The `xacro:macro` element (its children are the body).
    pub body: Rc<Element>,
}

/// An entry of a macro table: a macro, or the macros of an `ns=` include.
#[derive(Clone, Debug)]
pub(crate) enum MacroEntry {
    Macro(Rc<Macro>),
    Ns(Rc<Macros>),
}

/// One macro table (macros defined inside a macro body are local to that call).
#[derive(Debug, Default)]
pub(crate) struct Macros {
    pub map: RefCell<HashMap<String, MacroEntry>>,
    pub parent: Option<Rc<Macros>>,
}

impl Macros {
    pub(crate) fn child(parent: &Rc<Macros>) -> Rc<Macros> {
        Rc::new(Macros {
            map: RefCell::default(),
            parent: Some(parent.clone()),
        })
    }

    pub(crate) fn get(&self, name: &str) -> Option<MacroEntry> {
        if let Some(e) = self.map.borrow().get(name) {
            return Some(e.clone());
        }
        self.parent.as_ref().and_then(|p| p.get(name))
    }
}
