//! The document processor: one pass over the tree in document order, as ROS xacro 2.x's
//! `eval_all` makes it. An element's attributes are evaluated before its children;
//! `xacro:property`, `xacro:macro`, `xacro:arg` are recorded and removed; macro calls,
//! includes, `xacro:if`/`xacro:unless` and `xacro:insert_block` are replaced by what they
//! expand to; `xacro:element`/`xacro:attribute` build elements and attributes.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::rc::Rc;

use super::XacroError;
use super::scope::{Macro, MacroEntry, Macros, Scope, Slot};
use super::value::{Value, parse_py_float, parse_py_int};
use super::xml::{self, Element, Node};
use crate::options::LoadOptions;
use crate::trust::{Budget, PackageSearch};

/// Deepest macro nesting (ROS xacro fails at about 247 levels, on Python's stack).
pub(crate) const MAX_MACRO_DEPTH: usize = 1000;
/// Most files one expansion may include (or load with `load_yaml`).
pub(crate) const MAX_INCLUDES: usize = 4096;
/// Deepest nesting of includes (a file may include itself while a condition stops it).
pub(crate) const MAX_INCLUDE_DEPTH: usize = 100;
/// Most elements and text nodes one expansion may produce.
pub(crate) const MAX_NODES: u64 = 1 << 20;
/// Longest string one value may be, in bytes.
pub(crate) const MAX_TEXT: usize = 16 << 20;
/// Deepest chain of lazy properties resolving each other.
const MAX_LAZY_DEPTH: usize = 1000;
/// What one expanded node is charged against the load's memory budget.
const NODE_COST: u64 = 128;

pub(crate) type Fail = Box<XacroError>;
pub(crate) type R<T> = Result<T, Fail>;

/// Where `$(env)` and `$(optenv)` read variables.
pub(crate) type EnvFn<'a> = &'a dyn Fn(&str) -> Option<String>;

/// A macro found by name, with the macro and property tables of its namespace.
type Resolved = (Rc<Macros>, Rc<Scope>, Rc<Macro>);

/// One expansion's state.
pub(crate) struct Processor<'a> {
    pub opts: &'a LoadOptions,
    pub env: EnvFn<'a>,
    /// `substitution_args_context['arg']`: the command line's, then declared defaults.
    pub args: BTreeMap<String, String>,
    /// Every file read, by index (elements store the index).
    pub files: Vec<PathBuf>,
    /// The file being read now is last: relative includes and `load_yaml` resolve
    /// against it (in a macro body: the calling file, as xacro does).
    pub filestack: Vec<PathBuf>,
    /// Canonical paths of the includes being expanded (cycle detection).
    include_stack: Vec<PathBuf>,
    /// Macros being expanded: name and the call's location.
    pub macro_stack: Vec<(String, u32, u32)>,
    /// Lazy properties being resolved: (scope, name).
    pub resolving: Vec<(usize, String)>,
    /// Local names of list comprehensions.
    pub locals: Vec<(String, Value)>,
    /// The element being processed: (file index, line).
    pub loc: (u32, u32),
    pub warnings: Vec<String>,
    pub budget: Budget,
    nodes: u64,
    includes: usize,
    packages: PackageSearch,
    /// The trust root (canonical) and the trusted folders (canonical).
    root: PathBuf,
    trusted: Vec<PathBuf>,
}

impl<'a> Processor<'a> {
    pub(crate) fn new(top: &Path, opts: &'a LoadOptions, env: EnvFn<'a>) -> Self {
        let root = opts
            .root
            .clone()
            .unwrap_or_else(|| crate::trust::urdf_root_for_file(top));
        let root = root.canonicalize().unwrap_or(root);
        let packages =
            PackageSearch::from_env(opts.package_paths.clone(), !opts.ignore_ros_package_path);
        let trusted = packages
            .folders()
            .into_iter()
            .map(|d| d.canonicalize().unwrap_or(d))
            .collect();
        Processor {
            opts,
            env,
            args: opts.xacro_args.clone(),
            files: Vec::new(),
            filestack: Vec::new(),
            include_stack: Vec::new(),
            macro_stack: Vec::new(),
            resolving: Vec::new(),
            locals: Vec::new(),
            loc: (0, 0),
            warnings: Vec::new(),
            budget: Budget::new(opts.limits.max_memory_bytes),
            nodes: 0,
            includes: 0,
            packages,
            root,
            trusted,
        }
    }

    /// An error at the element being processed, naming the macro being expanded.
    pub(crate) fn fail(&self, message: impl Into<String>) -> Fail {
        let mut message = message.into();
        if let Some((name, file, line)) = self.macro_stack.last() {
            let at = self
                .files
                .get(*file as usize)
                .map_or_else(String::new, |f| {
                    format!(", called at {}:{line}", f.display())
                });
            message = format!("{message} (in macro {name:?}{at})");
        }
        Box::new(XacroError {
            file: self
                .files
                .get(self.loc.0 as usize)
                .cloned()
                .unwrap_or_default(),
            line: self.loc.1,
            message,
        })
    }

    pub(crate) fn warn(&mut self, message: impl Into<String>) {
        let m = message.into();
        let file = self
            .files
            .get(self.loc.0 as usize)
            .map_or_else(String::new, |f| format!("{}:{}: ", f.display(), self.loc.1));
        self.warnings.push(format!("{file}{m}"));
    }

    fn count_nodes(&mut self, n: u64) -> R<()> {
        self.nodes = self.nodes.saturating_add(n);
        if self.nodes > MAX_NODES {
            return Err(self.fail(format!(
                "the expansion grows beyond {MAX_NODES} elements (a macro or include blow-up?)"
            )));
        }
        self.budget
            .charge(|| "the xacro expansion".into(), n.saturating_mul(NODE_COST))
            .map_err(|e| self.fail(e.to_string()))
    }

    /// Checks and charges a string of `len` bytes about to be made.
    pub(crate) fn charge_text(&self, len: usize) -> R<()> {
        if len > MAX_TEXT {
            return Err(self.fail(format!(
                "a value grows to {len} bytes, over the limit of {MAX_TEXT} bytes"
            )));
        }
        self.budget
            .fits(|| "a xacro value".into(), len as u64)
            .map_err(|e| self.fail(e.to_string()))
    }

    /// Expands the file at `path` and returns the document as xacro prints it.
    pub(crate) fn run(&mut self, path: &Path) -> R<String> {
        let text = self.read_file(path, path, "the xacro file")?;
        let id = self.add_file(path);
        self.filestack.push(path.to_owned());
        if let Ok(c) = path.canonicalize() {
            self.include_stack.push(c);
        }
        let mut doc = self.parse_file(&text, id)?;
        let macros = Rc::new(Macros::default());
        let symbols = Rc::new(Scope::default());
        if let Some(ns) = doc.root.attr("xacro:targetNamespace").map(str::to_owned) {
            doc.root.remove_attr("xacro:targetNamespace");
            doc.root.set_attr("xmlns", ns);
        }
        self.loc = (id, doc.root.line);
        self.eval_all(&mut doc.root, &macros, &symbols)?;
        let name = path.display().to_string();
        let banner = [
            format!(" {} ", "=".repeat(83)),
            format!(" |    This document was autogenerated by xacro from {name:<30} | "),
            format!(
                " |    EDITING THIS FILE BY HAND IS NOT RECOMMENDED  {:<30} | ",
                ""
            ),
            format!(" {} ", "=".repeat(83)),
        ];
        Ok(xml::write_document(&doc, &banner))
    }

    fn add_file(&mut self, path: &Path) -> u32 {
        self.files.push(path.to_owned());
        (self.files.len() - 1) as u32
    }

    fn parse_file(&mut self, text: &str, id: u32) -> R<xml::Document> {
        xml::parse(text, id, self.opts.limits.max_xml_depth).map_err(|e| {
            self.loc = (id, e.line);
            let mut f = self.fail(e.message);
            f.line = e.line;
            f
        })
    }

    /// Whether a canonical path lies inside the root or a trusted folder.
    fn trusted_path(&self, canonical: &Path) -> bool {
        self.opts.allow_outside_root
            || canonical.starts_with(&self.root)
            || self.trusted.iter().any(|t| canonical.starts_with(t))
    }

    /// Reads a file an include or `load_yaml` names, under the trust policy. `written`
    /// is the name as the file wrote it.
    pub(crate) fn read_file(&mut self, path: &Path, written: &Path, what: &str) -> R<String> {
        self.includes += 1;
        if self.includes > MAX_INCLUDES {
            return Err(self.fail(format!(
                "more than {MAX_INCLUDES} files included (an include blow-up?)"
            )));
        }
        let canonical = path
            .canonicalize()
            .map_err(|_| self.fail(format!("No such file or directory: {}", path.display())))?;
        if !self.trusted_path(&canonical) {
            return Err(self.fail(format!(
                "refused {:?}: it resolves to {}, outside the root folder {} and the package folders (name its package with --package NAME=DIR, or pass --allow-outside-root (LoadOptions::allow_outside_root) to allow it)",
                written.display().to_string(),
                canonical.display(),
                self.root.display()
            )));
        }
        let bytes = crate::trust::read_limited(&canonical, self.opts.limits.max_file_bytes, what)
            .map_err(|e| self.fail(e.to_string()))?;
        self.budget
            .charge(|| format!("{what} {}", path.display()), bytes.len() as u64)
            .map_err(|e| self.fail(e.to_string()))?;
        let text = String::from_utf8(bytes)
            .map_err(|_| self.fail(format!("{} is not UTF-8 text", path.display())))?;
        Ok(text
            .strip_prefix('\u{feff}')
            .map(str::to_owned)
            .unwrap_or(text))
    }

    /// `abs_filename_spec`: a relative name joined to the current file's folder.
    pub(crate) fn abs_filename(&self, spec: &str) -> PathBuf {
        let p = Path::new(spec);
        if p.is_absolute() {
            return p.to_owned();
        }
        let base = self
            .filestack
            .last()
            .map(|f| crate::paths::base_folder(f).to_owned())
            .unwrap_or_default();
        base.join(p)
    }

    /// `$(find NAME)`: the package folder, absolute, without a trailing slash.
    pub(crate) fn find_package(&mut self, name: &str) -> R<String> {
        let found = self.packages.find(name).or_else(|| {
            let root = &self.root;
            let root_is = root.file_name().is_some_and(|f| f == name)
                || crate::trust::package::package_xml_name(root).as_deref() == Some(name);
            if root_is {
                Some(root.clone())
            } else if root.join(name).join("package.xml").is_file() {
                Some(root.join(name))
            } else {
                None
            }
        });
        let Some(dir) = found else {
            return Err(self.fail(format!(
                "$(find {name}): package {name:?} not found (name its folder with --package {name}=DIR, or add the folder that holds it to ROS_PACKAGE_PATH)"
            )));
        };
        let abs = std::path::absolute(&dir).unwrap_or(dir);
        let abs = crate::trust::normalize(&abs).unwrap_or(abs);
        let canonical = abs.canonicalize().unwrap_or_else(|_| abs.clone());
        if !self.trusted.contains(&canonical) {
            self.trusted.push(canonical);
        }
        let s = abs.display().to_string();
        Ok(s.trim_end_matches('/').to_owned())
    }

    // ---- properties ----------------------------------------------------------------

    /// The value of property `name` as seen from `scope` (evaluating it if it is still
    /// lazy), or `None` when no scope defines it.
    pub(crate) fn lookup(&mut self, scope: &Rc<Scope>, name: &str) -> R<Option<Value>> {
        let Some(holder) = scope.holder(name) else {
            return Ok(None);
        };
        let slot = holder.vars.borrow().get(name).cloned();
        match slot {
            None => Ok(None),
            Some(Slot::Ready(v)) => Ok(Some(v)),
            Some(Slot::Lazy(text)) => {
                let key = (Rc::as_ptr(&holder) as usize, name.to_owned());
                if let Some(i) = self.resolving.iter().position(|k| *k == key) {
                    let mut chain: Vec<&str> = self.resolving[i..]
                        .iter()
                        .map(|(_, n)| n.as_str())
                        .collect();
                    chain.push(name);
                    return Err(self.fail(format!(
                        "circular variable definition: {} (consider disabling lazy evaluation via lazy_eval=\"false\")",
                        chain.join(" -> ")
                    )));
                }
                if self.resolving.len() >= MAX_LAZY_DEPTH {
                    return Err(self.fail(format!(
                        "property {name:?}: more than {MAX_LAZY_DEPTH} properties depend on each other in a chain"
                    )));
                }
                self.resolving.push(key);
                let v = self.eval_text(&text, &holder);
                self.resolving.pop();
                let v = eval_literal(v?);
                holder.set(name, Slot::Ready(v.clone()));
                Ok(Some(v))
            }
        }
    }

    // ---- the tree ------------------------------------------------------------------

    /// `eval_all`: evaluates `el`'s attributes, then processes its children.
    pub(crate) fn eval_all(
        &mut self,
        el: &mut Element,
        macros: &Rc<Macros>,
        symbols: &Rc<Scope>,
    ) -> R<()> {
        self.loc = (el.file, el.line);
        let attrs = std::mem::take(&mut el.attrs);
        for (k, v) in attrs {
            if k.starts_with("xacro:") || k == "xmlns:xacro" {
                continue;
            }
            let r = self.eval_str(&v, symbols)?;
            el.attrs.push((k, r));
        }
        let children = std::mem::take(&mut el.children);
        let mut out = Vec::with_capacity(children.len());
        let mut eval_comments = false;
        let here = self.loc;
        for child in children {
            match child {
                Node::Element(c) => {
                    eval_comments = false;
                    self.eval_child(c, &mut el.attrs, &mut out, macros, symbols)?;
                    self.loc = here;
                }
                Node::Text(t) => {
                    let v = self.eval_str(&t, symbols)?;
                    if !v.trim().is_empty() {
                        eval_comments = false;
                    }
                    self.count_nodes(1)?;
                    out.push(Node::Text(v));
                }
                Node::Comment(c) => {
                    if c.contains("xacro:eval-comments") {
                        eval_comments = !c.contains("xacro:eval-comments:off");
                    } else if eval_comments {
                        let v = self.eval_str(&c, symbols)?;
                        out.push(Node::Comment(v));
                    } else {
                        out.push(Node::Comment(c));
                    }
                }
                Node::CData(c) => out.push(Node::CData(c)),
            }
        }
        el.children = out;
        Ok(())
    }

    /// `str(eval_text(text))`.
    pub(crate) fn eval_str(&mut self, text: &str, symbols: &Rc<Scope>) -> R<String> {
        if !text.contains('$') {
            return Ok(text.to_owned());
        }
        let s = self.eval_text(text, symbols)?.to_py_str();
        self.charge_text(s.len())?;
        Ok(s)
    }

    fn required<'e>(&self, c: &'e Element, name: &str) -> R<&'e str> {
        c.attr(name)
            .ok_or_else(|| self.fail(format!("{}: missing attribute '{name}'", c.name)))
    }

    fn eval_child(
        &mut self,
        mut c: Element,
        parent_attrs: &mut Vec<(String, String)>,
        out: &mut Vec<Node>,
        macros: &Rc<Macros>,
        symbols: &Rc<Scope>,
    ) -> R<()> {
        loop {
            self.loc = (c.file, c.line);
            self.count_nodes(1)?;
            match c.name.as_str() {
                "xacro:insert_block" => {
                    let name = self.required(&c, "name")?.to_owned();
                    let multi = format!("**{name}");
                    let single = format!("*{name}");
                    let (key, content_only) = if symbols.contains(&multi) {
                        (multi, true)
                    } else if symbols.contains(&single) {
                        (single, false)
                    } else {
                        return Err(self.fail(format!("Undefined block \"{name}\"")));
                    };
                    let Some(Value::Block(block)) = self.lookup(symbols, &key)? else {
                        return Err(self.fail(format!("\"{name}\" is not a block")));
                    };
                    self.count_nodes(block.size())?;
                    let mut b = (*block).clone();
                    self.eval_all(&mut b, macros, symbols)?;
                    if content_only {
                        out.extend(b.children);
                    } else {
                        out.push(Node::Element(b));
                    }
                }
                "xacro:include" => self.include(&c, parent_attrs, out, macros, symbols)?,
                "xacro:property" => {
                    remove_previous_comments(out);
                    self.grab_property(c, symbols)?;
                }
                "xacro:macro" => {
                    remove_previous_comments(out);
                    self.grab_macro(c, macros)?;
                }
                "xacro:arg" => {
                    let name = self.required(&c, "name")?.to_owned();
                    let default = self.required(&c, "default")?.to_owned();
                    if !self.args.contains_key(&name) {
                        let v = self.eval_str(&default, symbols)?;
                        self.args.insert(name, v);
                    }
                    remove_previous_comments(out);
                }
                "xacro:element" => {
                    let raw = self.required(&c, "xacro:name")?.to_owned();
                    let name = self.eval_str(&raw, symbols)?;
                    if name.is_empty() {
                        return Err(self.fail("xacro:element: empty name"));
                    }
                    c.remove_attr("xacro:name");
                    c.name = name;
                    continue;
                }
                "xacro:attribute" => {
                    let name = self.required(&c, "name")?.to_owned();
                    let value = self.required(&c, "value")?.to_owned();
                    let name = self.eval_str(&name, symbols)?;
                    let value = self.eval_str(&value, symbols)?;
                    if name.is_empty() {
                        return Err(self.fail("xacro:attribute: empty name"));
                    }
                    match parent_attrs.iter_mut().find(|(k, _)| *k == name) {
                        Some(slot) => slot.1 = value,
                        None => parent_attrs.push((name, value)),
                    }
                }
                "xacro:if" | "xacro:unless" => {
                    remove_previous_comments(out);
                    let cond = self.required(&c, "value")?.to_owned();
                    let v = self.eval_text(&cond, symbols)?;
                    let mut keep = self.boolean(&v, &cond)?;
                    if c.name == "xacro:unless" {
                        keep = !keep;
                    }
                    if keep {
                        self.eval_all(&mut c, macros, symbols)?;
                        out.extend(c.children);
                    }
                }
                n if n.starts_with("xacro:") => {
                    self.macro_call(c, parent_attrs, out, macros, symbols)?;
                }
                _ => {
                    self.eval_all(&mut c, macros, symbols)?;
                    out.push(Node::Element(c));
                }
            }
            return Ok(());
        }
    }

    /// `get_boolean_value`: `true`/`false`/`True`/`False`, integer text, or a typed
    /// value's truth.
    pub(crate) fn boolean(&self, v: &Value, condition: &str) -> R<bool> {
        match v {
            Value::Str(s) => match &**s {
                "true" | "True" => Ok(true),
                "false" | "False" => Ok(false),
                other => parse_py_int(other).map(|i| i != 0).ok_or_else(|| {
                    self.fail(format!(
                        "Xacro conditional \"{condition}\" evaluated to \"{other}\", which is not a boolean expression."
                    ))
                }),
            },
            other => Ok(other.truthy()),
        }
    }

    fn include(
        &mut self,
        c: &Element,
        parent_attrs: &mut Vec<(String, String)>,
        out: &mut Vec<Node>,
        macros: &Rc<Macros>,
        symbols: &Rc<Scope>,
    ) -> R<()> {
        let spec = self.required(c, "filename")?.to_owned();
        let (ns_macros, ns_symbols) = match c.attr("ns") {
            Some(ns) => {
                let ns = self.eval_str(ns, symbols)?;
                let m = Rc::new(Macros::default());
                macros
                    .map
                    .borrow_mut()
                    .insert(ns.clone(), MacroEntry::Ns(m.clone()));
                let s = Scope::child(symbols, true);
                symbols.set(&ns, Slot::Ready(Value::Ns(s.clone())));
                (m, s)
            }
            None => (macros.clone(), symbols.clone()),
        };
        let optional = match c.attr("optional") {
            Some(o) => self.boolean(&Value::str(o), o)?,
            None => false,
        };
        let name = self.eval_str(&spec, symbols)?;
        let path = self.abs_filename(&name);
        let files = if name.contains(['*', '?', '[']) {
            self.glob(&path)?
        } else {
            vec![path]
        };
        let mut included = Vec::new();
        for file in files {
            let at = self.loc;
            if !file.exists() && optional {
                continue;
            }
            let canonical = file.canonicalize().unwrap_or_else(|_| file.clone());
            if self.include_stack.len() >= MAX_INCLUDE_DEPTH {
                // A file may include itself while a condition stops it; nesting this
                // deep is a cycle.
                let again = self.include_stack.contains(&canonical);
                let mut chain: Vec<String> = self
                    .include_stack
                    .iter()
                    .rev()
                    .take(3)
                    .map(|p| {
                        p.file_name()
                            .map_or_else(String::new, |f| f.to_string_lossy().into_owned())
                    })
                    .collect();
                chain.reverse();
                return Err(self.fail(format!(
                    "includes nested more than {MAX_INCLUDE_DEPTH} levels deep{} (… {} -> {})",
                    if again { ": an include cycle" } else { "" },
                    chain.join(" -> "),
                    name
                )));
            }
            let text = self.read_file(&file, Path::new(&name), "the included file")?;
            let id = self.add_file(&file);
            let doc = self.parse_file(&text, id)?;
            self.filestack.push(file.clone());
            self.include_stack.push(canonical);
            let mut root = doc.root;
            self.eval_all(&mut root, &ns_macros, &ns_symbols)?;
            self.include_stack.pop();
            self.filestack.pop();
            self.loc = at;
            self.import_namespaces(parent_attrs, &root.attrs);
            included.push(root.children);
        }
        remove_previous_comments(out);
        for children in included {
            out.extend(children);
        }
        Ok(())
    }

    fn glob(&self, pattern: &Path) -> R<Vec<PathBuf>> {
        let (Some(dir), Some(name)) = (pattern.parent(), pattern.file_name()) else {
            return Ok(Vec::new());
        };
        let dir_s = dir.to_string_lossy();
        if dir_s.contains(['*', '?', '[']) {
            return Err(self.fail(format!(
                "include pattern {}: wildcards are supported in the file name only",
                pattern.display()
            )));
        }
        let name = name.to_string_lossy();
        let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
            .map(|rd| {
                rd.filter_map(Result::ok)
                    .filter(|e| wildcard(&name, &e.file_name().to_string_lossy()))
                    .map(|e| dir.join(e.file_name()))
                    .collect()
            })
            .unwrap_or_default();
        found.sort();
        Ok(found)
    }

    fn import_namespaces(
        &mut self,
        parent: &mut Vec<(String, String)>,
        attrs: &[(String, String)],
    ) {
        for (k, v) in attrs {
            if !k.starts_with("xmlns:") {
                continue;
            }
            match parent.iter().find(|(pk, _)| pk == k) {
                Some((_, old)) if old != v => {
                    let msg =
                        format!("inconsistent namespace redefinitions for {k}: old {old}, new {v}");
                    self.warn(msg);
                }
                Some(_) => {}
                None => parent.push((k.clone(), v.clone())),
            }
        }
    }

    fn grab_macro(&mut self, c: Element, macros: &Rc<Macros>) -> R<()> {
        let mut name = self.required(&c, "name")?.to_owned();
        let params = c.attr("params").unwrap_or("").to_owned();
        if name == "call" {
            return Err(self.fail("Invalid use of macro name 'call'"));
        }
        if name.contains('.') {
            return Err(self.fail(format!(
                "macro names must not contain '.' (reserved for namespaces): {name}"
            )));
        }
        if let Some(n) = name.strip_prefix("xacro:") {
            self.warn(format!(
                "macro names must not contain prefix 'xacro:': {name}"
            ));
            name = n.to_owned();
        }
        let mut list = Vec::new();
        let mut defaults = HashMap::new();
        let mut rest = params.as_str().to_owned();
        while !rest.trim().is_empty() {
            let (param, default, r) = parse_macro_arg(&rest);
            if let Some(d) = default {
                defaults.insert(param.clone(), d);
            }
            list.push(param);
            rest = r;
        }
        let m = Macro {
            name: name.clone(),
            params: list,
            defaults,
            body: Rc::new(c),
        };
        macros
            .map
            .borrow_mut()
            .insert(name, MacroEntry::Macro(Rc::new(m)));
        Ok(())
    }

    fn grab_property(&mut self, c: Element, symbols: &Rc<Scope>) -> R<()> {
        let raw_name = self.required(&c, "name")?.to_owned();
        let value = c.attr("value").map(str::to_owned);
        let default = c.attr("default").map(str::to_owned);
        let remove = c.attr("remove").map(str::to_owned);
        let scope = c.attr("scope").map(str::to_owned);
        let lazy_attr = c.attr("lazy_eval").map(str::to_owned);
        let name = match self.eval_text(&raw_name, symbols)? {
            Value::Str(s) if super::expr::is_identifier(&s) => s.to_string(),
            other => {
                return Err(self.fail(format!(
                    "Property names must be valid python identifiers: {}",
                    other.to_py_str()
                )));
            }
        };
        if name.starts_with("__") {
            return Err(self.fail(format!(
                "Property names must not start with double underscore: {name}"
            )));
        }
        let remove_text = remove.clone().unwrap_or_else(|| "false".into());
        let rv = self.eval_text(&remove_text, symbols)?;
        let remove = self.boolean(&rv, &remove_text)?;
        if usize::from(value.is_some()) + usize::from(default.is_some()) + usize::from(remove) > 1 {
            return Err(self.fail(format!(
                "Property attributes default, value, and remove are mutually exclusive: {name}"
            )));
        }
        let defined = symbols.contains(&name) || super::eval::is_global(&name);
        if remove && defined {
            symbols.remove_everywhere(&name);
            return Ok(());
        }
        let mut value = value;
        if let Some(d) = default {
            if scope.is_some() {
                self.warn(format!(
                    "{name}: default property value can only be defined on local scope"
                ));
            }
            if defined {
                return Ok(());
            }
            value = Some(d);
        }
        let (key, value) = match value {
            Some(v) => (name, Value::str(&v)),
            None => (format!("**{name}"), Value::Block(Rc::new(c))),
        };
        let lazy_text = lazy_attr.clone().unwrap_or_else(|| "true".into());
        let lv = self.eval_text(&lazy_text, symbols)?;
        let mut lazy = self.boolean(&lv, &lazy_text)?;
        let target = match scope.as_deref() {
            Some("global") => {
                lazy = false;
                symbols.top()
            }
            Some("parent") => {
                let Some(mut t) = symbols.parent.clone() else {
                    self.warn(format!("{key}: no parent scope at global scope"));
                    return Ok(());
                };
                lazy = false;
                if !symbols.is_ns {
                    while t.is_ns {
                        match t.parent.clone() {
                            Some(p) => t = p,
                            None => break,
                        }
                    }
                }
                t
            }
            _ => symbols.clone(),
        };
        let value = match value {
            Value::Str(s) if !lazy => self.eval_text(&s, symbols)?,
            v => v,
        };
        if super::eval::is_global(&key) {
            self.warn(format!("redefining global symbol: {key}"));
        }
        let v = eval_literal(value);
        let slot = match v {
            Value::Str(s) if lazy => Slot::Lazy(s),
            v => Slot::Ready(v),
        };
        target.set(&key, slot);
        Ok(())
    }

    fn resolve_macro(
        &mut self,
        full: &str,
        macros: &Rc<Macros>,
        symbols: &Rc<Scope>,
    ) -> R<Option<Resolved>> {
        if let Some(MacroEntry::Macro(m)) = macros.get(full) {
            return Ok(Some((macros.clone(), symbols.clone(), m)));
        }
        let mut parts: Vec<&str> = full.split('.').collect();
        let name = parts.pop().unwrap_or("");
        if parts.is_empty() {
            return Ok(None);
        }
        let mut ms = macros.clone();
        let mut ss = symbols.clone();
        for ns in parts {
            let Some(MacroEntry::Ns(m)) = ms.get(ns) else {
                return Ok(None);
            };
            let Some(Value::Ns(s)) = self.lookup(&ss, ns)? else {
                return Ok(None);
            };
            ms = m;
            ss = s;
        }
        Ok(match ms.get(name) {
            Some(MacroEntry::Macro(m)) => Some((ms, ss, m)),
            _ => None,
        })
    }

    fn macro_call(
        &mut self,
        mut c: Element,
        parent_attrs: &mut Vec<(String, String)>,
        out: &mut Vec<Node>,
        macros: &Rc<Macros>,
        symbols: &Rc<Scope>,
    ) -> R<()> {
        if c.name == "xacro:call" {
            let raw = self.required(&c, "macro")?.to_owned();
            let name = self.eval_str(&raw, symbols)?;
            c.remove_attr("macro");
            c.name = format!("xacro:{name}");
        }
        let full = c.name["xacro:".len()..].to_owned();
        let Some((m_macros, m_symbols, m)) = self.resolve_macro(&full, macros, symbols)? else {
            return Err(self.fail(format!("unknown macro name: {}", c.name)));
        };
        if self.macro_stack.len() >= MAX_MACRO_DEPTH {
            let names: Vec<&str> = self
                .macro_stack
                .iter()
                .rev()
                .take(4)
                .map(|(n, _, _)| n.as_str())
                .collect();
            return Err(self.fail(format!(
                "macros nested more than {MAX_MACRO_DEPTH} levels deep: {:?} calls itself without end ({} …)",
                m.name,
                names.join(" <- ")
            )));
        }
        self.macro_stack.push((m.name.clone(), c.file, c.line));
        let scoped_symbols = Scope::child(&m_symbols, false);
        let scoped_macros = Macros::child(&m_macros);
        let mut params = m.params.clone();
        for (k, v) in std::mem::take(&mut c.attrs) {
            let Some(i) = params.iter().position(|p| *p == k) else {
                return Err(self.fail(format!("Invalid parameter \"{k}\"")));
            };
            params.remove(i);
            let val = self.eval_text(&v, &m_symbols)?;
            scoped_symbols.set(&k, Slot::Ready(eval_literal(val)));
        }
        self.eval_all(&mut c, &m_macros, &m_symbols)?;
        let mut blocks = c.children.into_iter().filter_map(|n| match n {
            Node::Element(e) => Some(e),
            _ => None,
        });
        for p in params.clone() {
            if p.starts_with('*') {
                let Some(b) = blocks.next() else {
                    return Err(self.fail("Not enough blocks"));
                };
                params.retain(|q| *q != p);
                scoped_symbols.set(&p, Slot::Ready(Value::Block(Rc::new(b))));
            }
        }
        if let Some(b) = blocks.next() {
            return Err(self.fail(format!("Unused block \"{}\"", b.name)));
        }
        for p in params.clone() {
            if p.starts_with('*') {
                continue;
            }
            let Some((forward, default)) = m.defaults.get(&p).cloned() else {
                continue;
            };
            let v = if forward {
                match self.lookup(&m_symbols, &p)? {
                    Some(v) => v,
                    None => match &default {
                        Some(d) => self.eval_text(d, &m_symbols)?,
                        None => {
                            return Err(self.fail(format!("Undefined property to forward: {p}")));
                        }
                    },
                }
            } else {
                self.eval_text(default.as_deref().unwrap_or(""), &m_symbols)?
            };
            scoped_symbols.set(&p, Slot::Ready(eval_literal(v)));
            params.retain(|q| *q != p);
        }
        if !params.is_empty() {
            return Err(self.fail(format!("Undefined parameters [{}]", params.join(","))));
        }
        self.count_nodes(m.body.size())?;
        let mut body = (*m.body).clone();
        self.eval_all(&mut body, &scoped_macros, &scoped_symbols)?;
        remove_previous_comments(out);
        self.import_namespaces(parent_attrs, &body.attrs);
        out.extend(body.children);
        self.macro_stack.pop();
        Ok(())
    }
}

/// `Table._eval_literal`: a property's or parameter's text as a typed value: `'quoted'`
/// loses its quotes, integer and float text become numbers, `true`/`false` booleans
/// (text with `_` stays text).
pub(crate) fn eval_literal(v: Value) -> Value {
    let Value::Str(s) = &v else {
        return v;
    };
    if s.len() >= 2 && s.starts_with('\'') && s.ends_with('\'') {
        return Value::str(&s[1..s.len() - 1]);
    }
    if s.contains('_') {
        return v;
    }
    if let Some(i) = parse_py_int(s) {
        return Value::Int(i);
    }
    if let Some(f) = parse_py_float(s) {
        return Value::Float(f);
    }
    match &**s {
        "true" | "True" => Value::Bool(true),
        "false" | "False" => Value::Bool(false),
        _ => v,
    }
}

/// `remove_previous_comments`: the comments right before a xacro element go with it.
fn remove_previous_comments(out: &mut Vec<Node>) {
    let mut i = out.len();
    loop {
        if i > 0
            && matches!(&out[i - 1], Node::Text(t) if t.trim().is_empty() && t.matches('\n').count() <= 1)
        {
            i -= 1;
        }
        if i > 0 && matches!(out[i - 1], Node::Comment(_)) {
            out.remove(i - 1);
            i -= 1;
        } else {
            return;
        }
    }
}

/// `parse_macro_arg`: the first parameter of a `params` string: its name, its default
/// (forwarded with `^`, default text) if it has one, and the rest of the string.
pub(crate) fn parse_macro_arg(s: &str) -> (String, Option<(bool, Option<String>)>, String) {
    if let Some(r) = parse_with_default(s) {
        return r;
    }
    let t = s.trim_start();
    let end = t.find(char::is_whitespace).unwrap_or(t.len());
    (t[..end].to_owned(), None, t[end..].trim_start().to_owned())
}

type MacroArg = (String, Option<(bool, Option<String>)>, String);

/// The regular expression `^\s*([^\s:=]+?)\s*:?=\s*(\^\|?)?(DEFAULT)(?:\s+|$)(.*)`.
fn parse_with_default(s: &str) -> Option<MacroArg> {
    let t = s.trim_start();
    let name_end = t.find(|c: char| c.is_whitespace() || c == ':' || c == '=')?;
    if name_end == 0 {
        return None;
    }
    let name = &t[..name_end];
    let mut r = t[name_end..].trim_start();
    r = r.strip_prefix(':').unwrap_or(r);
    r = r.strip_prefix('=')?;
    r = r.trim_start();
    let mut forward = false;
    if let Some(x) = r.strip_prefix('^') {
        forward = true;
        r = x.strip_prefix('|').unwrap_or(x);
    }
    let ends_ok = |rest: &str| rest.is_empty() || rest.starts_with(char::is_whitespace);
    let mut candidates: Vec<usize> = Vec::new();
    // `\$\{.*?\}` and `\$\(.*?\)`: every closing position, shortest first.
    for (open, close) in [("${", '}'), ("$(", ')')] {
        if r.starts_with(open) {
            candidates.extend(r.match_indices(close).map(|(i, _)| i + 1));
        }
    }
    // `(?:'.*?'|".*?"|[^\s'"]+)+`, greedy, with its shorter prefixes.
    let b = r.as_bytes();
    let mut i = 0;
    let mut ends = Vec::new();
    while i < b.len() {
        let c = b[i];
        if c == b'\'' || c == b'"' {
            match r[i + 1..].find(c as char) {
                Some(j) => i += j + 2,
                None => break,
            }
        } else if c.is_ascii_whitespace() {
            break;
        } else {
            while i < b.len() && !b[i].is_ascii_whitespace() && b[i] != b'\'' && b[i] != b'"' {
                i += 1;
            }
        }
        ends.push(i);
    }
    candidates.extend(ends.into_iter().rev());
    candidates.push(0);
    for end in candidates {
        if end <= r.len() && r.is_char_boundary(end) && ends_ok(&r[end..]) {
            let default = &r[..end];
            let rest = r[end..].trim_start().to_owned();
            let default = (!default.is_empty()).then(|| default.to_owned());
            return Some((name.to_owned(), Some((forward, default)), rest));
        }
    }
    None
}

/// Shell-style wildcard match (`*`, `?`; `[` matched literally).
fn wildcard(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    let (mut pi, mut ni, mut star, mut mark) = (0, 0, None, 0);
    while ni < n.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == n[ni]) {
            pi += 1;
            ni += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some(pi);
            mark = ni;
            pi += 1;
        } else if let Some(s) = star {
            pi = s + 1;
            mark += 1;
            ni = mark;
        } else {
            return false;
        }
    }
    while pi < p.len() && p[pi] == '*' {
        pi += 1;
    }
    pi == p.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn macro_params_parse_as_xacro_does() {
        let all = |s: &str| {
            let mut out = Vec::new();
            let mut rest = s.to_owned();
            while !rest.trim().is_empty() {
                let (p, d, r) = parse_macro_arg(&rest);
                out.push((p, d));
                rest = r;
            }
            out
        };
        let d = |f: bool, s: Option<&str>| Some((f, s.map(str::to_owned)));
        assert_eq!(
            all("a b:=1 c:=^ d:=^|x e:='a b' f:=${1 + 2} *origin **blk g=\"q\""),
            vec![
                ("a".into(), None),
                ("b".into(), d(false, Some("1"))),
                ("c".into(), d(true, None)),
                ("d".into(), d(true, Some("x"))),
                ("e".into(), d(false, Some("'a b'"))),
                ("f".into(), d(false, Some("${1 + 2}"))),
                ("*origin".into(), None),
                ("**blk".into(), None),
                ("g".into(), d(false, Some("\"q\""))),
            ]
        );
        assert_eq!(all("x:=")[0], ("x".into(), d(false, None)));
        assert_eq!(all("  p  :=  2  ")[0], ("p".into(), d(false, Some("2"))));
    }

    #[test]
    fn literals_become_typed_values() {
        assert!(matches!(eval_literal(Value::str("1")), Value::Int(1)));
        assert!(matches!(eval_literal(Value::str("1.5")), Value::Float(f) if f == 1.5));
        assert!(matches!(
            eval_literal(Value::str("true")),
            Value::Bool(true)
        ));
        assert!(matches!(eval_literal(Value::str("1_0")), Value::Str(s) if &*s == "1_0"));
        assert!(matches!(eval_literal(Value::str("'a'")), Value::Str(s) if &*s == "a"));
        assert!(matches!(eval_literal(Value::str("abc")), Value::Str(s) if &*s == "abc"));
    }

    #[test]
    fn wildcards() {
        assert!(wildcard("*.xacro", "a.xacro"));
        assert!(wildcard("a?c", "abc"));
        assert!(!wildcard("*.xacro", "a.urdf"));
    }
}
