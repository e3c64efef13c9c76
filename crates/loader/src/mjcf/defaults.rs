//! `<default>` classes and attribute lookup through them, as MuJoCo applies them.
//!
//! The top-level `<default>` is class `main`; a nested `<default class="x">` starts from
//! a copy of its parent's values and overrides them attribute by attribute. An element
//! uses its own `class`, else the default of its enclosing body or frame: that body's or
//! frame's `childclass`, else the class it was itself given (its `class`), else its
//! parent's, up to `main` at the world body. An attribute the element writes wins over
//! the class's.

use std::collections::HashMap;

use super::MjcfError;
use super::orientation::{ATTRIBUTES, Orientation};
use super::read::Document;
use super::xml::Element;

/// What MuJoCo's parser refuses in a default class even when no element uses it: an
/// unknown joint type, a `quat` that is not 4 finite numbers.
fn check_default_element(doc: &Document, c: &Element) -> Result<(), MjcfError> {
    if c.name == "joint"
        && let Some(t) = c.attr("type")
        && !matches!(t, "hinge" | "slide" | "ball" | "free")
    {
        return Err(doc.invalid(
            c,
            format!("unknown joint type {t:?} (hinge, slide, ball or free)"),
        ));
    }
    Attrs::own(c)
        .exact::<4>("quat")
        .map_err(|m| doc.invalid(c, m))?;
    Ok(())
}

/// One class: per element kind (`joint`, `geom`, `site`, `mesh`, `material`, …) the
/// attributes it sets.
#[derive(Clone, Debug, Default)]
pub(crate) struct Class {
    kinds: HashMap<String, Vec<(String, String)>>,
}

/// Every class by name (`main` always exists).
#[derive(Clone, Debug)]
pub(crate) struct Defaults {
    classes: HashMap<String, Class>,
}

impl Defaults {
    /// The classes of the document's top-level `<default>` sections.
    pub(crate) fn read(doc: &Document) -> Result<Defaults, MjcfError> {
        let mut d = Defaults {
            classes: HashMap::from([("main".to_owned(), Class::default())]),
        };
        for el in doc.root.children.iter().filter(|c| c.name == "default") {
            let name = el.attr("class").unwrap_or("main");
            let base = d.classes.get("main").cloned().unwrap_or_default();
            let start = if name == "main" {
                base
            } else {
                if d.classes.contains_key(name) {
                    return Err(doc.invalid(el, format!("repeated default class {name:?}")));
                }
                base
            };
            d.class(doc, el, name, start)?;
        }
        Ok(d)
    }

    fn class(
        &mut self,
        doc: &Document,
        el: &Element,
        name: &str,
        mut class: Class,
    ) -> Result<(), MjcfError> {
        for c in el.children.iter().filter(|c| c.name != "default") {
            check_default_element(doc, c)?;
            let attrs = class.kinds.entry(c.name.clone()).or_default();
            for (k, v) in &c.attrs {
                match attrs.iter_mut().find(|(key, _)| key == k) {
                    Some(slot) => slot.1 = v.clone(),
                    None => attrs.push((k.clone(), v.clone())),
                }
            }
        }
        self.classes.insert(name.to_owned(), class.clone());
        for c in el.children.iter().filter(|c| c.name == "default") {
            let Some(child) = c.attr("class") else {
                return Err(doc.invalid(c, "a nested default needs a class name"));
            };
            if self.classes.contains_key(child) {
                return Err(doc.invalid(c, format!("repeated default class {child:?}")));
            }
            self.class(doc, c, child, class.clone())?;
        }
        Ok(())
    }

    /// `true` when the class exists.
    pub(crate) fn has(&self, class: &str) -> bool {
        self.classes.contains_key(class)
    }

    /// The attributes `el` sees in class `class` (for its own kind of element).
    pub(crate) fn attrs<'a>(&'a self, el: &'a Element, class: &str) -> Attrs<'a> {
        let def = self
            .classes
            .get(class)
            .and_then(|c| c.kinds.get(&el.name))
            .map(Vec::as_slice)
            .unwrap_or(&[]);
        Attrs { el, def }
    }
}

/// An element's attributes, falling back to its class's.
#[derive(Clone, Copy)]
pub(crate) struct Attrs<'a> {
    /// The element.
    pub(crate) el: &'a Element,
    def: &'a [(String, String)],
}

impl<'a> Attrs<'a> {
    /// The element's own attributes, without a class (bodies, frames, `<freejoint>`).
    pub(crate) fn own(el: &'a Element) -> Attrs<'a> {
        Attrs { el, def: &[] }
    }

    /// The element's value, else the class's.
    pub(crate) fn get(&self, key: &str) -> Option<&'a str> {
        self.el.attr(key).or_else(|| {
            self.def
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v.as_str())
        })
    }

    /// Numbers of an attribute (`None` when absent). `Err` for something that is not a
    /// finite number.
    pub(crate) fn numbers(&self, key: &str) -> Result<Option<Vec<f64>>, String> {
        self.get(key).map(|v| parse_numbers(key, v)).transpose()
    }

    /// Exactly `N` numbers, or `Err` naming the count found.
    pub(crate) fn exact<const N: usize>(&self, key: &str) -> Result<Option<[f64; N]>, String> {
        let Some(v) = self.numbers(key)? else {
            return Ok(None);
        };
        let n = v.len();
        <[f64; N]>::try_from(v)
            .map(Some)
            .map_err(|_| format!("{key} takes {N} numbers, not {n}"))
    }

    /// Up to `N` numbers, the rest from `fill`.
    pub(crate) fn up_to<const N: usize>(
        &self,
        key: &str,
        fill: [f64; N],
    ) -> Result<[f64; N], String> {
        let Some(v) = self.numbers(key)? else {
            return Ok(fill);
        };
        if v.len() > N || v.is_empty() {
            return Err(format!("{key} takes 1 to {N} numbers, not {}", v.len()));
        }
        let mut out = fill;
        out[..v.len()].copy_from_slice(&v);
        Ok(out)
    }

    /// One number.
    pub(crate) fn number(&self, key: &str) -> Result<Option<f64>, String> {
        Ok(self.exact::<1>(key)?.map(|[v]| v))
    }

    /// The orientation written on the element (at most one form), else the class's.
    pub(crate) fn orientation(&self) -> Result<Option<Orientation>, String> {
        let own: Vec<&str> = ATTRIBUTES
            .into_iter()
            .filter(|k| self.el.attr(k).is_some())
            .collect();
        if own.len() > 1 {
            return Err(format!(
                "multiple orientation specifiers are not allowed ({})",
                own.join(", ")
            ));
        }
        let key = match own.first() {
            Some(k) => *k,
            None => match ATTRIBUTES
                .into_iter()
                .find(|k| self.def.iter().any(|(d, _)| d == k))
            {
                Some(k) => k,
                None => return Ok(None),
            },
        };
        Ok(Some(match key {
            "quat" => Orientation::Quat(self.exact::<4>(key)?.unwrap_or_default()),
            "axisangle" => Orientation::AxisAngle(self.exact::<4>(key)?.unwrap_or_default()),
            "euler" => Orientation::Euler(self.exact::<3>(key)?.unwrap_or_default()),
            "xyaxes" => Orientation::XyAxes(self.exact::<6>(key)?.unwrap_or_default()),
            _ => Orientation::ZAxis(self.exact::<3>(key)?.unwrap_or_default()),
        }))
    }
}

/// Whitespace-separated finite numbers.
pub(crate) fn parse_numbers(key: &str, v: &str) -> Result<Vec<f64>, String> {
    v.split_whitespace()
        .map(|t| match t.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(format!("{key}=\"{v}\": {t:?} is not a finite number")),
        })
        .collect()
}
