//! Evaluation: `eval_text` (text with `${…}`, `$(…)` and `$$` escapes) and the
//! interpreter of parsed expressions, with the names xacro's Python evaluation offers:
//! the properties in scope, `list dict map len str float int True False min max round`,
//! `sorted` and `range` (deprecated: a warning), every `math` name (also as `math.x`),
//! `python.<builtin>`, and `xacro.load_yaml/arg/warning/error/message/fatal/tokenize/…`.

use std::rc::Rc;

use super::expr::{self, CmpOp, Expr};
use super::process::{Processor, R};
use super::scope::Scope;
use super::value::{Dict, Value, parse_py_float, parse_py_int, py_eq};

mod builtins;
mod math;
mod methods;
mod ops;

/// Where names of an expression come from.
#[derive(Clone, Copy)]
pub(crate) enum Env<'s> {
    /// `${…}`: the properties of this scope, then xacro's global symbols.
    Scope(&'s Rc<Scope>),
    /// `$(eval …)`: the substitution args (typed), `arg()`, `env()`, `optenv()`,
    /// `find()`, `math`'s names and a few builtins.
    Args,
    /// YAML unit tags (`!degrees 90`): xacro's global symbols only.
    Globals,
}

const MATH_CONSTS: &[(&str, f64)] = &[
    ("pi", std::f64::consts::PI),
    ("e", std::f64::consts::E),
    ("tau", std::f64::consts::TAU),
    ("inf", f64::INFINITY),
    ("nan", f64::NAN),
];

const MATH_FUNCS: &[&str] = &[
    "math.acos",
    "math.acosh",
    "math.asin",
    "math.asinh",
    "math.atan",
    "math.atan2",
    "math.atanh",
    "math.ceil",
    "math.copysign",
    "math.cos",
    "math.cosh",
    "math.degrees",
    "math.erf",
    "math.erfc",
    "math.exp",
    "math.expm1",
    "math.fabs",
    "math.factorial",
    "math.floor",
    "math.fmod",
    "math.gamma",
    "math.gcd",
    "math.hypot",
    "math.isclose",
    "math.isfinite",
    "math.isinf",
    "math.isnan",
    "math.ldexp",
    "math.log",
    "math.log10",
    "math.log1p",
    "math.log2",
    "math.pow",
    "math.radians",
    "math.remainder",
    "math.sin",
    "math.sinh",
    "math.sqrt",
    "math.tan",
    "math.tanh",
    "math.trunc",
    "math.dist",
    "math.prod",
    "math.fsum",
    "math.lgamma",
    "math.modf",
    "math.frexp",
    "math.cbrt",
    "math.exp2",
    "math.lcm",
    "math.comb",
    "math.perm",
    "math.isqrt",
];

const GLOBAL_FUNCS: &[&str] = &[
    "list", "dict", "map", "len", "str", "float", "int", "min", "max", "round",
];

const PYTHON_FUNCS: &[&str] = &[
    "python.list",
    "python.dict",
    "python.map",
    "python.len",
    "python.str",
    "python.float",
    "python.int",
    "python.min",
    "python.max",
    "python.round",
    "python.abs",
    "python.all",
    "python.any",
    "python.divmod",
    "python.enumerate",
    "python.filter",
    "python.ord",
    "python.repr",
    "python.reversed",
    "python.set",
    "python.sum",
    "python.tuple",
    "python.zip",
    "python.sorted",
    "python.range",
    "python.bool",
    "python.chr",
    "python.isinstance",
    "python.type",
    "python.hash",
    "python.frozenset",
];

const XACRO_FUNCS: &[&str] = &[
    "xacro.load_yaml",
    "xacro.abs_filename",
    "xacro.dotify",
    "xacro.arg",
    "xacro.message",
    "xacro.warning",
    "xacro.error",
    "xacro.print_location",
    "xacro.fatal",
    "xacro.tokenize",
];

const EVAL_FUNCS: &[&str] = &[
    "eval.arg",
    "eval.env",
    "eval.optenv",
    "eval.find",
    "eval.dirname",
];

fn find_static(list: &'static [&'static str], name: &str) -> Option<&'static str> {
    list.iter().copied().find(|f| *f == name)
}

/// A name of xacro's global symbols (`True`, `len`, `pi`, `math`, …).
pub(crate) fn is_global(name: &str) -> bool {
    global(name).is_some()
}

fn global(name: &str) -> Option<Value> {
    match name {
        "True" => return Some(Value::Bool(true)),
        "False" => return Some(Value::Bool(false)),
        "math" => return Some(Value::Module("math")),
        "python" => return Some(Value::Module("python")),
        "xacro" => return Some(Value::Module("xacro")),
        "sorted" => return Some(Value::Func("sorted")),
        "range" => return Some(Value::Func("range")),
        "load_yaml" => return Some(Value::Func("load_yaml")),
        "abs_filename" => return Some(Value::Func("abs_filename")),
        "dotify" => return Some(Value::Func("dotify")),
        _ => {}
    }
    if let Some(f) = find_static(GLOBAL_FUNCS, name) {
        return Some(Value::Func(f));
    }
    module_attr("math", name)
}

fn module_attr(module: &str, name: &str) -> Option<Value> {
    if module == "math"
        && let Some((_, v)) = MATH_CONSTS.iter().find(|(n, _)| *n == name)
    {
        return Some(Value::Float(*v));
    }
    let list = match module {
        "math" => MATH_FUNCS,
        "python" => {
            if name == "True" || name == "False" {
                return Some(Value::Bool(name == "True"));
            }
            PYTHON_FUNCS
        }
        "xacro" => XACRO_FUNCS,
        _ => return None,
    };
    find_static(list, &format!("{module}.{name}")).map(Value::Func)
}

impl Processor<'_> {
    /// `eval_text`: a lone `${…}` keeps its type; anything else is the concatenation of
    /// the pieces' `str()`.
    pub(crate) fn eval_text(&mut self, text: &str, symbols: &Rc<Scope>) -> R<Value> {
        let mut pieces: Vec<Value> = Vec::new();
        let mut rest = text;
        while !rest.is_empty() {
            let b = rest.as_bytes();
            if b[0] == b'$' {
                // `$$+` followed by `{` or `(`: one `$` less, not evaluated.
                let dollars = b.iter().take_while(|c| **c == b'$').count();
                if dollars >= 2 && matches!(b.get(dollars), Some(b'{' | b'(')) {
                    pieces.push(Value::str(&rest[1..=dollars]));
                    rest = &rest[dollars + 1..];
                    continue;
                }
                if b.get(1) == Some(&b'{') {
                    let Some(end) = rest.find('}') else {
                        return Err(self.fail(format!("invalid expression: {rest}")));
                    };
                    let inner = &rest[2..end];
                    pieces.push(self.handle_expr(inner, symbols)?);
                    rest = &rest[end + 1..];
                    continue;
                }
                if b.get(1) == Some(&b'(') {
                    let Some(end) = rest.find(')') else {
                        return Err(self.fail(format!("invalid expression: {rest}")));
                    };
                    let inner = &rest[2..end];
                    let inner = self.eval_text(inner, symbols)?.to_py_str();
                    pieces.push(Value::str(&self.substitute(&format!("$({inner})"))?));
                    rest = &rest[end + 1..];
                    continue;
                }
                // `\$[^{($]+` or a lone `$` at the end.
                let len = 1 + rest[1..].find(['{', '(', '$']).unwrap_or(rest.len() - 1);
                if len == 1 && rest.len() > 1 {
                    return Err(self.fail(format!("invalid expression: {rest}")));
                }
                pieces.push(Value::str(&rest[..len]));
                rest = &rest[len..];
            } else {
                let len = rest.find('$').unwrap_or(rest.len());
                pieces.push(Value::str(&rest[..len]));
                rest = &rest[len..];
            }
        }
        if pieces.len() == 1 {
            return Ok(pieces.pop().unwrap_or(Value::str("")));
        }
        let mut out = String::new();
        for p in &pieces {
            match p {
                Value::Str(s) => out.push_str(s),
                other => out.push_str(&other.to_py_str()),
            }
            self.charge_text(out.len())?;
        }
        Ok(Value::str(&out))
    }

    fn handle_expr(&mut self, inner: &str, symbols: &Rc<Scope>) -> R<Value> {
        let src = self.eval_text(inner, symbols)?.to_py_str();
        self.eval_source(&src, Env::Scope(symbols))
            .map_err(|mut e| {
                e.message = format!("{} (when evaluating expression '{inner}')", e.message);
                e
            })
    }

    /// Parses and evaluates expression text.
    pub(crate) fn eval_source(&mut self, src: &str, env: Env<'_>) -> R<Value> {
        let src = src.trim();
        let bad = expr::dunder_names(src);
        if !bad.is_empty() {
            return Err(self.fail(format!("Use of invalid name(s): {}", bad.join(", "))));
        }
        let e = expr::parse(src).map_err(|m| self.fail(m))?;
        self.eval(&e, env)
    }

    fn name(&mut self, n: &str, env: Env<'_>) -> R<Value> {
        if let Some((_, v)) = self.locals.iter().rev().find(|(k, _)| k == n) {
            return Ok(v.clone());
        }
        match env {
            Env::Scope(s) => {
                if let Some(v) = self.lookup(s, n)? {
                    return Ok(v);
                }
                if let Some(v) = global(n) {
                    return Ok(v);
                }
            }
            Env::Globals => {
                if let Some(v) = global(n) {
                    return Ok(v);
                }
            }
            Env::Args => {
                match n {
                    "true" | "True" => return Ok(Value::Bool(true)),
                    "false" | "False" => return Ok(Value::Bool(false)),
                    "arg" | "env" | "optenv" | "find" | "dirname" => {
                        return Ok(Value::Func(
                            find_static(EVAL_FUNCS, &format!("eval.{n}")).unwrap_or("eval.arg"),
                        ));
                    }
                    "list" | "dict" | "map" | "str" | "float" | "int" => {
                        return Ok(Value::Func(find_static(GLOBAL_FUNCS, n).unwrap_or("str")));
                    }
                    _ => {}
                }
                if let Some(v) = module_attr("math", n) {
                    return Ok(v);
                }
                if let Some(a) = self.args.get(n) {
                    return Ok(convert_auto(a));
                }
            }
        }
        Err(self.fail(format!("name '{n}' is not defined")))
    }

    /// Evaluates an expression.
    pub(crate) fn eval(&mut self, e: &Expr, env: Env<'_>) -> R<Value> {
        Ok(match e {
            Expr::Const(v) => v.clone(),
            Expr::Name(n) => self.name(n, env)?,
            Expr::List(items) => Value::List(Rc::new(self.eval_each(items, env)?)),
            Expr::Tuple(items) => Value::Tuple(Rc::new(self.eval_each(items, env)?)),
            Expr::Dict(items) => {
                let mut d = Dict::default();
                for (k, v) in items {
                    let k = self.eval(k, env)?;
                    let v = self.eval(v, env)?;
                    dict_insert(&mut d, k, v);
                }
                Value::Dict(Rc::new(d))
            }
            Expr::Attr(target, name) => {
                let t = self.eval(target, env)?;
                self.attr(t, name)?
            }
            Expr::Index(target, index) => {
                let t = self.eval(target, env)?;
                let i = self.eval(index, env)?;
                self.index(&t, &i)?
            }
            Expr::Slice(target, parts) => self.eval_slice(target, parts, env)?,
            Expr::Call(f, args, kwargs) => {
                let f = self.eval(f, env)?;
                let a = self.eval_each(args, env)?;
                let mut kw = Vec::with_capacity(kwargs.len());
                for (k, x) in kwargs {
                    kw.push((k.clone(), self.eval(x, env)?));
                }
                self.call(&f, a, kw, env)?
            }
            Expr::Neg(x) => {
                let v = self.eval(x, env)?;
                self.negate(v)?
            }
            Expr::Pos(x) => match self.eval(x, env)? {
                v @ (Value::Float(_) | Value::Int(_)) => v,
                Value::Bool(b) => Value::Int(i64::from(b)),
                v => {
                    return Err(
                        self.fail(format!("bad operand type for unary +: '{}'", v.type_name()))
                    );
                }
            },
            Expr::Not(x) => Value::Bool(!self.eval(x, env)?.truthy()),
            Expr::And(a, b) => {
                let a = self.eval(a, env)?;
                if a.truthy() { self.eval(b, env)? } else { a }
            }
            Expr::Or(a, b) => {
                let a = self.eval(a, env)?;
                if a.truthy() { a } else { self.eval(b, env)? }
            }
            Expr::IfElse(c, a, b) => {
                if self.eval(c, env)?.truthy() {
                    self.eval(a, env)?
                } else {
                    self.eval(b, env)?
                }
            }
            Expr::Bin(op, a, b) => {
                let a = self.eval(a, env)?;
                let b = self.eval(b, env)?;
                self.binary(*op, &a, &b)?
            }
            Expr::Compare(first, rest) => {
                let mut left = self.eval(first, env)?;
                for (op, right) in rest {
                    let right = self.eval(right, env)?;
                    if !self.compare(*op, &left, &right)? {
                        return Ok(Value::Bool(false));
                    }
                    left = right;
                }
                Value::Bool(true)
            }
            Expr::ListComp {
                elt,
                names,
                iter,
                cond,
            } => self.list_comp(elt, names, iter, cond.as_deref(), env)?,
        })
    }

    /// Each expression's value, in order.
    fn eval_each(&mut self, items: &[Expr], env: Env<'_>) -> R<Vec<Value>> {
        let mut v = Vec::with_capacity(items.len());
        for i in items {
            v.push(self.eval(i, env)?);
        }
        Ok(v)
    }

    /// `target[start:stop:step]`, each bound an int or `None`.
    fn eval_slice(
        &mut self,
        target: &Expr,
        parts: &[Option<Box<Expr>>; 3],
        env: Env<'_>,
    ) -> R<Value> {
        let t = self.eval(target, env)?;
        let mut bounds = [None, None, None];
        for (k, p) in parts.iter().enumerate() {
            if let Some(p) = p {
                match self.eval(p, env)? {
                    Value::None => {}
                    v => {
                        bounds[k] =
                            Some(v.as_int().ok_or_else(|| {
                                self.fail("slice indices must be integers or None")
                            })?)
                    }
                }
            }
        }
        self.slice(&t, bounds)
    }

    /// Unary `-`.
    fn negate(&self, v: Value) -> R<Value> {
        Ok(match v {
            Value::Float(f) => Value::Float(-f),
            v => match v.as_int() {
                Some(i) => Value::Int(
                    i.checked_neg()
                        .ok_or_else(|| self.fail("integer overflow"))?,
                ),
                None => {
                    return Err(
                        self.fail(format!("bad operand type for unary -: '{}'", v.type_name()))
                    );
                }
            },
        })
    }

    /// `[elt for names in iter if cond]`: the names are bound as locals for each item.
    fn list_comp(
        &mut self,
        elt: &Expr,
        names: &[String],
        iter: &Expr,
        cond: Option<&Expr>,
        env: Env<'_>,
    ) -> R<Value> {
        let items = self.eval(iter, env)?;
        let items = self.iterate(&items)?;
        let mut out = Vec::new();
        for item in items {
            let mark = self.locals.len();
            if names.len() == 1 {
                self.locals.push((names[0].clone(), item));
            } else {
                let parts = self.iterate(&item)?;
                if parts.len() != names.len() {
                    return Err(self.fail(format!(
                        "cannot unpack {} values into {} names",
                        parts.len(),
                        names.len()
                    )));
                }
                for (n, v) in names.iter().zip(parts) {
                    self.locals.push((n.clone(), v));
                }
            }
            let keep = match cond {
                Some(c) => self.eval(c, env).map(|v| v.truthy()),
                None => Ok(true),
            };
            let r = match keep {
                Ok(true) => self.eval(elt, env).map(Some),
                Ok(false) => Ok(None),
                Err(e) => Err(e),
            };
            self.locals.truncate(mark);
            if let Some(v) = r? {
                out.push(v);
            }
        }
        Ok(Value::List(Rc::new(out)))
    }

    fn attr(&mut self, t: Value, name: &str) -> R<Value> {
        match &t {
            Value::Module(m) => module_attr(m, name)
                .ok_or_else(|| self.fail(format!("module '{m}' has no attribute '{name}'"))),
            Value::Ns(scope) => {
                let scope = scope.clone();
                self.lookup(&scope, name)?
                    .ok_or_else(|| self.fail(format!("name '{name}' is not defined")))
            }
            Value::Dict(d) => {
                if d.dotted
                    && let Some(v) = d.get(&Value::str(name))
                {
                    return Ok(v.clone());
                }
                if matches!(name, "get" | "keys" | "values" | "items") {
                    return Ok(Value::Method(Rc::new((t.clone(), name.to_owned()))));
                }
                if d.dotted {
                    return Err(self.fail(format!("The yaml dictionary has no key '{name}'")));
                }
                Err(self.fail(format!("'dict' object has no attribute '{name}'")))
            }
            Value::Str(_)
                if matches!(
                    name,
                    "split"
                        | "rsplit"
                        | "strip"
                        | "lstrip"
                        | "rstrip"
                        | "lower"
                        | "upper"
                        | "replace"
                        | "startswith"
                        | "endswith"
                        | "join"
                        | "find"
                        | "count"
                        | "format"
                        | "capitalize"
                        | "title"
                        | "isdigit"
                        | "isalpha"
                        | "zfill"
                        | "index"
                        | "splitlines"
                ) =>
            {
                Ok(Value::Method(Rc::new((t.clone(), name.to_owned()))))
            }
            Value::List(_) | Value::Tuple(_) if matches!(name, "index" | "count") => {
                Ok(Value::Method(Rc::new((t.clone(), name.to_owned()))))
            }
            Value::Float(f) if name == "real" => Ok(Value::Float(*f)),
            Value::Float(f) if name == "is_integer" => {
                Ok(Value::Bool(f.fract() == 0.0 && f.is_finite()))
            }
            _ => Err(self.fail(format!(
                "'{}' object has no attribute '{name}'",
                t.type_name()
            ))),
        }
    }

    fn index(&mut self, t: &Value, i: &Value) -> R<Value> {
        match t {
            Value::List(items) | Value::Tuple(items) => {
                let k = i.as_int().ok_or_else(|| {
                    self.fail(format!(
                        "{} indices must be integers, not {}",
                        t.type_name(),
                        i.type_name()
                    ))
                })?;
                let n = items.len() as i64;
                let k = if k < 0 { k + n } else { k };
                if k < 0 || k >= n {
                    return Err(self.fail(format!("{} index out of range", t.type_name())));
                }
                Ok(items[k as usize].clone())
            }
            Value::Str(s) => {
                let k = i
                    .as_int()
                    .ok_or_else(|| self.fail("string indices must be integers"))?;
                let chars: Vec<char> = s.chars().collect();
                let n = chars.len() as i64;
                let k = if k < 0 { k + n } else { k };
                if k < 0 || k >= n {
                    return Err(self.fail("string index out of range"));
                }
                Ok(Value::str(&chars[k as usize].to_string()))
            }
            Value::Dict(d) => match d.get(i) {
                Some(v) => Ok(v.clone()),
                None if d.dotted => Err(self.fail(format!(
                    "The yaml dictionary has no key '{}'",
                    i.to_py_str()
                ))),
                None => {
                    let mut k = String::new();
                    i.write_repr(&mut k);
                    Err(self.fail(format!("KeyError: {k}")))
                }
            },
            Value::Ns(scope) => {
                let name = i.to_py_str();
                let scope = scope.clone();
                self.lookup(&scope, &name)?
                    .ok_or_else(|| self.fail(format!("name '{name}' is not defined")))
            }
            _ => Err(self.fail(format!("'{}' object is not subscriptable", t.type_name()))),
        }
    }

    fn slice(&mut self, t: &Value, b: [Option<i64>; 3]) -> R<Value> {
        let step = b[2].unwrap_or(1);
        if step == 0 {
            return Err(self.fail("slice step cannot be zero"));
        }
        let pick = |n: usize| -> Vec<usize> {
            let n = n as i64;
            let norm = |x: i64, lo: i64, hi: i64| {
                let x = if x < 0 { x + n } else { x };
                x.clamp(lo, hi)
            };
            let mut out = Vec::new();
            if step > 0 {
                let start = b[0].map_or(0, |x| norm(x, 0, n));
                let stop = b[1].map_or(n, |x| norm(x, 0, n));
                let mut i = start;
                while i < stop {
                    out.push(i as usize);
                    i += step;
                }
            } else {
                let start = b[0].map_or(n - 1, |x| norm(x, -1, n - 1));
                let stop = b[1].map_or(-1, |x| norm(x, -1, n - 1));
                let mut i = start;
                while i > stop {
                    out.push(i as usize);
                    i += step;
                }
            }
            out
        };
        match t {
            Value::List(items) => Ok(Value::List(Rc::new(
                pick(items.len())
                    .into_iter()
                    .map(|i| items[i].clone())
                    .collect(),
            ))),
            Value::Tuple(items) => Ok(Value::Tuple(Rc::new(
                pick(items.len())
                    .into_iter()
                    .map(|i| items[i].clone())
                    .collect(),
            ))),
            Value::Str(s) => {
                let chars: Vec<char> = s.chars().collect();
                let out: String = pick(chars.len()).into_iter().map(|i| chars[i]).collect();
                Ok(Value::str(&out))
            }
            _ => Err(self.fail(format!("'{}' object is not subscriptable", t.type_name()))),
        }
    }

    /// The items of an iterable (list, tuple, string characters, dict keys).
    pub(crate) fn iterate(&self, v: &Value) -> R<Vec<Value>> {
        match v {
            Value::List(items) | Value::Tuple(items) => Ok(items.to_vec()),
            Value::Str(s) => Ok(s.chars().map(|c| Value::str(&c.to_string())).collect()),
            Value::Dict(d) => Ok(d.entries.iter().map(|(k, _)| k.clone()).collect()),
            _ => Err(self.fail(format!("'{}' object is not iterable", v.type_name()))),
        }
    }
    fn compare(&mut self, op: CmpOp, a: &Value, b: &Value) -> R<bool> {
        Ok(match op {
            CmpOp::Eq => py_eq(a, b),
            CmpOp::Ne => !py_eq(a, b),
            CmpOp::Is => match (a, b) {
                (Value::None, Value::None) => true,
                (Value::Bool(x), Value::Bool(y)) => x == y,
                _ => false,
            },
            CmpOp::IsNot => !self.compare(CmpOp::Is, a, b)?,
            CmpOp::In | CmpOp::NotIn => {
                let found = match b {
                    Value::Str(s) => match a {
                        Value::Str(x) => s.contains(&**x),
                        _ => {
                            return Err(self.fail(format!(
                                "'in <string>' requires string as left operand, not {}",
                                a.type_name()
                            )));
                        }
                    },
                    Value::List(items) | Value::Tuple(items) => items.iter().any(|v| py_eq(v, a)),
                    Value::Dict(d) => d.get(a).is_some(),
                    Value::Ns(s) => s.contains(&a.to_py_str()),
                    _ => {
                        return Err(self.fail(format!(
                            "argument of type '{}' is not iterable",
                            b.type_name()
                        )));
                    }
                };
                found == (op == CmpOp::In)
            }
            CmpOp::Lt | CmpOp::Le | CmpOp::Gt | CmpOp::Ge => {
                let ord = self.order(a, b, op)?;
                match op {
                    CmpOp::Lt => ord == std::cmp::Ordering::Less,
                    CmpOp::Le => ord != std::cmp::Ordering::Greater,
                    CmpOp::Gt => ord == std::cmp::Ordering::Greater,
                    _ => ord != std::cmp::Ordering::Less,
                }
            }
        })
    }

    fn order(&self, a: &Value, b: &Value, op: CmpOp) -> R<std::cmp::Ordering> {
        use std::cmp::Ordering;
        if let (Some(x), Some(y)) = (a.as_f64(), b.as_f64()) {
            // NaN compares false both ways: report it as "not less, not greater".
            return Ok(x.partial_cmp(&y).unwrap_or(match op {
                CmpOp::Le | CmpOp::Lt => Ordering::Greater,
                _ => Ordering::Less,
            }));
        }
        match (a, b) {
            (Value::Str(x), Value::Str(y)) => Ok(x.cmp(y)),
            (Value::List(x), Value::List(y)) | (Value::Tuple(x), Value::Tuple(y)) => {
                for (p, q) in x.iter().zip(y.iter()) {
                    if !py_eq(p, q) {
                        return self.order(p, q, op);
                    }
                }
                Ok(x.len().cmp(&y.len()))
            }
            _ => Err(self.fail(format!(
                "'<' not supported between instances of '{}' and '{}'",
                a.type_name(),
                b.type_name()
            ))),
        }
    }

    fn min_max(&mut self, args: Vec<Value>, max: bool) -> R<Value> {
        let items = if args.len() == 1 {
            self.iterate(&args[0])?
        } else {
            args
        };
        let mut best: Option<Value> = None;
        for v in items {
            best = Some(match best {
                None => v,
                Some(b) => {
                    let o = self.order(&v, &b, CmpOp::Lt)?;
                    if (max && o == std::cmp::Ordering::Greater)
                        || (!max && o == std::cmp::Ordering::Less)
                    {
                        v
                    } else {
                        b
                    }
                }
            });
        }
        best.ok_or_else(|| {
            self.fail(format!(
                "{}() arg is an empty sequence",
                if max { "max" } else { "min" }
            ))
        })
    }

    fn num(&self, v: &Value, f: &str) -> R<f64> {
        v.as_f64()
            .ok_or_else(|| self.fail(format!("{f}(): must be real number, not {}", v.type_name())))
    }

    fn call(
        &mut self,
        f: &Value,
        args: Vec<Value>,
        kwargs: Vec<(String, Value)>,
        env: Env<'_>,
    ) -> R<Value> {
        match f {
            Value::Func(name) => self.call_builtin(name, args, kwargs, env),
            Value::Method(m) => self.call_method(&m.0, &m.1, args, kwargs),
            other => Err(self.fail(format!("'{}' object is not callable", other.type_name()))),
        }
    }

    fn arity(&self, name: &str, args: &[Value], min: usize, max: usize) -> R<()> {
        if args.len() < min || args.len() > max {
            let expected = if min == max {
                format!("{min}")
            } else {
                format!("{min} to {max}")
            };
            return Err(self.fail(format!(
                "{name}() takes {expected} arguments ({} given)",
                args.len()
            )));
        }
        Ok(())
    }
}

/// Inserts or replaces a key.
pub(crate) fn dict_insert(d: &mut Dict, k: Value, v: Value) {
    match d.entries.iter_mut().find(|(key, _)| py_eq(key, &k)) {
        Some(slot) => slot.1 = v,
        None => d.entries.push((k, v)),
    }
}

/// `convert_value(value, 'auto')` of substitution args: a number (float when the text
/// has a `.`), `true`/`false` in any case a bool, else the text.
pub(crate) fn convert_auto(s: &str) -> Value {
    if s.contains('.') {
        if let Some(f) = parse_py_float(s) {
            return Value::Float(f);
        }
    } else if let Some(i) = parse_py_int(s) {
        return Value::Int(i);
    }
    match s.to_lowercase().as_str() {
        "true" => Value::Bool(true),
        "false" => Value::Bool(false),
        _ => Value::str(s),
    }
}
