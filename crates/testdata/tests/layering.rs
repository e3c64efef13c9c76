//! Two rules of the brief over every crate's non-test source (each crate of `crates/` and
//! the facade's `src/`), read with `syn`:
//!
//! * **no import circle across a crate's folders**: between the top-level modules of a
//!   crate (`src/foo.rs` with `src/foo/`, or `src/foo/mod.rs`), the edges are the paths a
//!   module names through `crate::…`, `super::…` or `self::…` (in `use` items and in code),
//!   an item re-exported by the crate root counting as the module that defines it; no
//!   cycle of that graph may pass through a folder (a strongly connected component of two
//!   or more modules, one of them a folder, is a circle). Files that name each other (an
//!   error enum holding a sibling's type, `Scene` holding its caches) are not folders;
//! * **no library function over 120 lines** (from `fn` to its closing brace; `#[test]`
//!   functions and `#[cfg(test)]` modules excluded).
//!
//! Each rule is tested first on a small crate written by the test, so that a checker that
//! cannot fail fails here.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use syn::spanned::Spanned;
use syn::visit::Visit;

/// The longest function the brief allows, in lines.
const MAX_FN_LINES: usize = 120;

/// One crate's module tree as the checks need it.
#[derive(Default)]
struct CrateScan {
    /// Top-level module -> (module it uses -> the first place it does, `file:line`).
    edges: BTreeMap<String, BTreeMap<String, String>>,
    /// Functions over [`MAX_FN_LINES`]: (file, line, name, lines).
    long_fns: Vec<(PathBuf, usize, String, usize)>,
    /// The top-level modules that are folders (`src/foo/` exists).
    folders: BTreeSet<String>,
}

/// Where a module's source is and what it is called.
struct Module<'a> {
    file: &'a Path,
    /// Crate-relative path (`[]` for the root).
    path: Vec<String>,
    /// The folder its `mod x;` children are found in.
    child_dir: PathBuf,
}

/// Scans the crate whose root file is `root` (`src/lib.rs` or `src/main.rs`).
fn scan_crate(root: &Path) -> CrateScan {
    let src = root.parent().unwrap().to_owned();
    let file = parse(root);
    let top: BTreeSet<String> = file
        .items
        .iter()
        .filter_map(|i| match i {
            syn::Item::Mod(m) if !is_test(&m.attrs) => Some(m.ident.to_string()),
            _ => None,
        })
        .collect();
    let reexports = root_reexports(&file, &top);
    let mut scan = CrateScan {
        folders: top
            .iter()
            .filter(|m| src.join(m).is_dir())
            .cloned()
            .collect(),
        ..CrateScan::default()
    };
    let ctx = Context {
        top: &top,
        reexports: &reexports,
    };
    let module = Module {
        file: root,
        path: Vec::new(),
        child_dir: src.clone(),
    };
    walk_items(&ctx, &module, &file.items, &mut scan);
    scan
}

/// What every module's resolution needs from the root.
struct Context<'a> {
    top: &'a BTreeSet<String>,
    /// Names the root re-exports (`pub use foo::Bar;`) -> the top-level module they come
    /// from.
    reexports: &'a BTreeMap<String, String>,
}

fn parse(file: &Path) -> syn::File {
    let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", file.display()))
}

/// `#[cfg(test)]` or `#[test]`.
fn is_test(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        a.path().is_ident("test")
            || (a.path().is_ident("cfg")
                && a.parse_args::<syn::Meta>()
                    .is_ok_and(|m| m.path().is_ident("test")))
    })
}

/// The root's `use` items naming a top-level module: each leaf name -> that module.
fn root_reexports(file: &syn::File, top: &BTreeSet<String>) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for item in &file.items {
        if let syn::Item::Use(u) = item {
            let mut paths = Vec::new();
            flatten_use(&u.tree, &mut Vec::new(), &mut paths);
            for p in paths {
                let p: Vec<&str> = p.iter().map(String::as_str).collect();
                let p = match p.first() {
                    Some(&"crate") | Some(&"self") => &p[1..],
                    _ => &p[..],
                };
                if p.len() >= 2 && top.contains(p[0]) && p[p.len() - 1] != "*" {
                    out.insert(p[p.len() - 1].to_owned(), p[0].to_owned());
                }
            }
        }
    }
    out
}

/// Every path a use tree names, its leaf last (a rename keeps the original name, a glob
/// is `*`).
fn flatten_use(tree: &syn::UseTree, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match tree {
        syn::UseTree::Path(p) => {
            prefix.push(p.ident.to_string());
            flatten_use(&p.tree, prefix, out);
            prefix.pop();
        }
        syn::UseTree::Name(n) => out.push(with(prefix, n.ident.to_string())),
        syn::UseTree::Rename(r) => out.push(with(prefix, r.ident.to_string())),
        syn::UseTree::Glob(_) => out.push(with(prefix, "*".to_owned())),
        syn::UseTree::Group(g) => {
            for t in &g.items {
                flatten_use(t, prefix, out);
            }
        }
    }
}

fn with(prefix: &[String], last: String) -> Vec<String> {
    let mut v = prefix.to_vec();
    v.push(last);
    v
}

fn walk_items(ctx: &Context<'_>, module: &Module<'_>, items: &[syn::Item], scan: &mut CrateScan) {
    // Child modules declared here: a bare first segment naming one is a relative path.
    let children: BTreeSet<String> = items
        .iter()
        .filter_map(|i| match i {
            syn::Item::Mod(m) => Some(m.ident.to_string()),
            _ => None,
        })
        .collect();
    for item in items {
        match item {
            syn::Item::Mod(m) if is_test(&m.attrs) => {}
            syn::Item::Mod(m) => walk_mod(ctx, module, m, scan),
            syn::Item::Fn(f) if is_test(&f.attrs) => {}
            syn::Item::Impl(i) if is_test(&i.attrs) => {}
            item => {
                let mut v = Refs {
                    paths: Vec::new(),
                    fns: Vec::new(),
                };
                v.visit_item(item);
                for (path, line) in v.paths {
                    record(ctx, module, &children, &path, line, scan);
                }
                for (name, start, end) in v.fns {
                    let n = end + 1 - start;
                    if n > MAX_FN_LINES {
                        scan.long_fns.push((module.file.to_owned(), start, name, n));
                    }
                }
            }
        }
    }
}

fn walk_mod(ctx: &Context<'_>, parent: &Module<'_>, m: &syn::ItemMod, scan: &mut CrateScan) {
    let name = m.ident.to_string();
    let mut path = parent.path.clone();
    path.push(name.clone());
    if let Some((_, items)) = &m.content {
        let child = Module {
            file: parent.file,
            path,
            child_dir: parent.child_dir.join(&name),
        };
        walk_items(ctx, &child, items, scan);
        return;
    }
    let flat = parent.child_dir.join(format!("{name}.rs"));
    let (file, child_dir) = if flat.is_file() {
        (flat, parent.child_dir.join(&name))
    } else {
        let nested = parent.child_dir.join(&name).join("mod.rs");
        assert!(
            nested.is_file(),
            "module {name} of {} not found",
            parent.file.display()
        );
        (nested, parent.child_dir.join(&name))
    };
    let parsed = parse(&file);
    let child = Module {
        file: &file,
        path,
        child_dir,
    };
    walk_items(ctx, &child, &parsed.items, scan);
}

/// The edge a path makes, if it leaves the module's top-level module for another one.
fn record(
    ctx: &Context<'_>,
    module: &Module<'_>,
    children: &BTreeSet<String>,
    path: &[String],
    line: usize,
    scan: &mut CrateScan,
) {
    let Some(absolute) = resolve(&module.path, children, path) else {
        return;
    };
    let Some(from) = module.path.first() else {
        return; // the root re-exports everything; it is no folder of its own
    };
    let to = match absolute.first() {
        Some(first) if ctx.top.contains(first) => first.clone(),
        Some(first) => match ctx.reexports.get(first) {
            Some(m) => m.clone(),
            None => return, // an item of the root itself, or outside the crate
        },
        None => return,
    };
    if &to != from {
        scan.edges
            .entry(from.clone())
            .or_default()
            .entry(to)
            .or_insert_with(|| format!("{}:{line}", module.file.display()));
    }
}

/// A path as the crate-relative path it names, or `None` when it leaves the crate.
fn resolve(
    current: &[String],
    children: &BTreeSet<String>,
    path: &[String],
) -> Option<Vec<String>> {
    let mut base: Vec<String> = current.to_vec();
    let mut rest = path;
    match rest.first().map(String::as_str) {
        Some("crate") => {
            base.clear();
            rest = &rest[1..];
        }
        Some("self") => rest = &rest[1..],
        Some("super") => {
            while rest.first().map(String::as_str) == Some("super") {
                base.pop()?;
                rest = &rest[1..];
            }
        }
        Some(first) if children.contains(first) => {}
        _ => return None,
    }
    base.extend(rest.iter().cloned());
    Some(base)
}

/// Collects the crate-relative paths and the functions of one item.
struct Refs {
    /// (segments, line).
    paths: Vec<(Vec<String>, usize)>,
    /// (name, first line, last line).
    fns: Vec<(String, usize, usize)>,
}

impl Refs {
    fn function(&mut self, attrs: &[syn::Attribute], sig: &syn::Signature, block: &syn::Block) {
        if is_test(attrs) {
            return;
        }
        let start = sig.fn_token.span().start().line;
        let end = block.brace_token.span.close().end().line;
        self.fns.push((sig.ident.to_string(), start, end));
    }
}

impl<'ast> Visit<'ast> for Refs {
    fn visit_item_use(&mut self, u: &'ast syn::ItemUse) {
        let mut paths = Vec::new();
        flatten_use(&u.tree, &mut Vec::new(), &mut paths);
        let line = u.span().start().line;
        self.paths.extend(paths.into_iter().map(|p| (p, line)));
    }

    fn visit_path(&mut self, p: &'ast syn::Path) {
        let segs: Vec<String> = p.segments.iter().map(|s| s.ident.to_string()).collect();
        if matches!(
            segs.first().map(String::as_str),
            Some("crate" | "super" | "self")
        ) && segs.len() > 1
        {
            self.paths.push((segs, p.span().start().line));
        }
        syn::visit::visit_path(self, p);
    }

    fn visit_item_fn(&mut self, f: &'ast syn::ItemFn) {
        self.function(&f.attrs, &f.sig, &f.block);
        if !is_test(&f.attrs) {
            syn::visit::visit_item_fn(self, f);
        }
    }

    fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
        self.function(&f.attrs, &f.sig, &f.block);
        if !is_test(&f.attrs) {
            syn::visit::visit_impl_item_fn(self, f);
        }
    }

    fn visit_trait_item_fn(&mut self, f: &'ast syn::TraitItemFn) {
        if let Some(block) = &f.default {
            self.function(&f.attrs, &f.sig, block);
        }
        syn::visit::visit_trait_item_fn(self, f);
    }

    fn visit_item_mod(&mut self, _: &'ast syn::ItemMod) {
        // Modules are walked by `walk_items`, with their own module path.
    }
}

/// The import circles: each strongly connected component of two or more modules, with
/// the edges inside it (Tarjan's algorithm).
fn circles(edges: &BTreeMap<String, BTreeMap<String, String>>) -> Vec<Vec<String>> {
    struct Tarjan<'a> {
        edges: &'a BTreeMap<String, BTreeMap<String, String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    impl<'a> Tarjan<'a> {
        fn visit(&mut self, v: &'a str) {
            let i = self.index.len();
            self.index.insert(v, i);
            self.low.insert(v, i);
            self.stack.push(v);
            self.on_stack.insert(v);
            if let Some(next) = self.edges.get(v) {
                for w in next.keys() {
                    let w = w.as_str();
                    if !self.index.contains_key(w) {
                        self.visit(w);
                        let l = self.low[v].min(self.low[w]);
                        self.low.insert(v, l);
                    } else if self.on_stack.contains(w) {
                        let l = self.low[v].min(self.index[w]);
                        self.low.insert(v, l);
                    }
                }
            }
            if self.low[v] == self.index[v] {
                let mut component = Vec::new();
                while let Some(w) = self.stack.pop() {
                    self.on_stack.remove(w);
                    component.push(w.to_owned());
                    if w == v {
                        break;
                    }
                }
                if component.len() > 1 {
                    component.sort();
                    self.out.push(component);
                }
            }
        }
    }
    let mut t = Tarjan {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !t.index.contains_key(v.as_str()) {
            t.visit(v);
        }
    }
    t.out
}

/// The circles of one scan that pass through a folder, as readable lines naming each
/// edge's first place.
fn describe_circles(name: &str, scan: &CrateScan) -> Vec<String> {
    circles(&scan.edges)
        .into_iter()
        .filter(|c| c.iter().any(|m| scan.folders.contains(m)))
        .map(|c| {
            let inside: Vec<String> = c
                .iter()
                .flat_map(|from| {
                    scan.edges[from]
                        .iter()
                        .filter(|(to, _)| c.contains(to))
                        .map(move |(to, at)| format!("{from} -> {to} ({at})"))
                })
                .collect();
            format!("{name}: {}: {}", c.join(", "), inside.join("; "))
        })
        .collect()
}

/// The crate roots of the workspace: each crate's `src/lib.rs` and `src/main.rs`.
fn crate_roots() -> Vec<(String, PathBuf)> {
    let root = armature_testdata::workspace_root();
    let mut dirs = vec![root.clone()];
    for e in std::fs::read_dir(root.join("crates")).unwrap().flatten() {
        dirs.push(e.path());
    }
    let mut out = Vec::new();
    for d in dirs {
        for f in ["src/lib.rs", "src/main.rs"] {
            let p = d.join(f);
            if p.is_file() {
                let name = d.file_name().unwrap().to_string_lossy().into_owned();
                out.push((format!("{name}/{f}"), p));
            }
        }
    }
    out.sort();
    assert!(out.len() >= 8, "found the workspace's crates: {out:?}");
    out
}

#[test]
fn no_import_circle_across_a_crates_folders() {
    let mut found = Vec::new();
    for (name, root) in crate_roots() {
        let scan = scan_crate(&root);
        found.extend(describe_circles(&name, &scan));
    }
    assert!(found.is_empty(), "import circles:\n{}", found.join("\n"));
}

#[test]
fn no_library_function_over_120_lines() {
    let root = armature_testdata::workspace_root();
    let mut found = Vec::new();
    for (_, crate_root) in crate_roots() {
        for (file, line, name, n) in scan_crate(&crate_root).long_fns {
            let rel = file
                .strip_prefix(&root)
                .unwrap_or(&file)
                .to_string_lossy()
                .into_owned();
            found.push(format!("{rel}:{line} {name} ({n} lines)"));
        }
    }
    assert!(
        found.is_empty(),
        "functions over {MAX_FN_LINES} lines:\n{}",
        found.join("\n")
    );
}

/// A crate written here: `a` uses `b` through a root re-export and `b` uses `a::x`
/// through `super::`, a circle; `c` uses `a` (no circle); test code is ignored, and one
/// function is 121 lines long.
#[test]
fn the_checks_find_a_circle_and_a_long_function() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("src");
    std::fs::create_dir_all(src.join("b")).unwrap();
    std::fs::write(
        src.join("lib.rs"),
        "pub mod a;\npub mod b;\nmod c;\npub use b::inner::Thing;\n",
    )
    .unwrap();
    let body = "    let _ = 1;\n".repeat(MAX_FN_LINES - 1);
    std::fs::write(
        src.join("a.rs"),
        format!(
            "use crate::Thing;\npub fn x() {{}}\npub fn long() {{\n{body}}}\n\
             #[cfg(test)]\nmod tests {{ use crate::c::Y; }}\n"
        ),
    )
    .unwrap();
    std::fs::write(src.join("b.rs"), "pub mod inner;\n").unwrap();
    std::fs::write(
        src.join("b/inner.rs"),
        "pub struct Thing;\npub fn f() { super::super::a::x(); }\n",
    )
    .unwrap();
    std::fs::write(
        src.join("c.rs"),
        "pub struct Y;\nfn g() { crate::a::x(); }\n",
    )
    .unwrap();
    let scan = scan_crate(&src.join("lib.rs"));
    assert_eq!(circles(&scan.edges), [vec!["a".to_owned(), "b".to_owned()]]);
    assert_eq!(scan.folders, BTreeSet::from(["b".to_owned()]));
    assert!(
        !scan.edges.get("a").unwrap().contains_key("c"),
        "test code counts not"
    );
    assert!(scan.edges["c"].contains_key("a"));
    let lines = describe_circles("demo", &scan);
    assert_eq!(lines.len(), 1);
    assert!(
        lines[0].contains("a -> b") && lines[0].contains("b -> a"),
        "{lines:?}"
    );
    assert_eq!(scan.long_fns.len(), 1, "{:?}", scan.long_fns);
    assert_eq!(
        (scan.long_fns[0].2.as_str(), scan.long_fns[0].3),
        ("long", 121)
    );
    // Files naming each other without a folder among them are no circle of folders.
    let flat = tempfile::tempdir().unwrap();
    let fsrc = flat.path().join("src");
    std::fs::create_dir_all(&fsrc).unwrap();
    std::fs::write(fsrc.join("lib.rs"), "mod error;\nmod clip;\n").unwrap();
    std::fs::write(
        fsrc.join("error.rs"),
        "use crate::clip::P;\npub struct E;\n",
    )
    .unwrap();
    std::fs::write(
        fsrc.join("clip.rs"),
        "use crate::error::E;\npub struct P;\n",
    )
    .unwrap();
    let scan = scan_crate(&fsrc.join("lib.rs"));
    assert_eq!(circles(&scan.edges).len(), 1);
    assert!(describe_circles("flat", &scan).is_empty());
}
