//! Evaluation: `eval_text` (text with `${…}`, `$(…)` and `$$` escapes) and the
//! interpreter of parsed expressions, with the names xacro's Python evaluation offers:
//! the properties in scope, `list dict map len str float int True False min max round`,
//! `sorted` and `range` (deprecated: a warning), every `math` name (also as `math.x`),
//! `python.<builtin>`, and `xacro.load_yaml/arg/warning/error/message/fatal/tokenize/…`.

use std::rc::Rc;

use super::expr::{self, BinOp, CmpOp, Expr};
use super::process::{Processor, R};
use super::scope::Scope;
use super::value::{Dict, Value, float_repr, parse_py_float, parse_py_int, py_eq};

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
            Expr::List(items) => {
                let mut v = Vec::with_capacity(items.len());
                for i in items {
                    v.push(self.eval(i, env)?);
                }
                Value::List(Rc::new(v))
            }
            Expr::Tuple(items) => {
                let mut v = Vec::with_capacity(items.len());
                for i in items {
                    v.push(self.eval(i, env)?);
                }
                Value::Tuple(Rc::new(v))
            }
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
            Expr::Slice(target, parts) => {
                let t = self.eval(target, env)?;
                let mut bounds = [None, None, None];
                for (k, p) in parts.iter().enumerate() {
                    if let Some(p) = p {
                        match self.eval(p, env)? {
                            Value::None => {}
                            v => {
                                bounds[k] = Some(v.as_int().ok_or_else(|| {
                                    self.fail("slice indices must be integers or None")
                                })?)
                            }
                        }
                    }
                }
                self.slice(&t, bounds)?
            }
            Expr::Call(f, args, kwargs) => {
                let f = self.eval(f, env)?;
                let mut a = Vec::with_capacity(args.len());
                for x in args {
                    a.push(self.eval(x, env)?);
                }
                let mut kw = Vec::with_capacity(kwargs.len());
                for (k, x) in kwargs {
                    kw.push((k.clone(), self.eval(x, env)?));
                }
                self.call(&f, a, kw, env)?
            }
            Expr::Neg(x) => match self.eval(x, env)? {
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
            },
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
            } => {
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
                Value::List(Rc::new(out))
            }
        })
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

    fn binary(&mut self, op: BinOp, a: &Value, b: &Value) -> R<Value> {
        let sym = match op {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::FloorDiv => "//",
            BinOp::Mod => "%",
            BinOp::Pow => "**",
        };
        let unsupported = || {
            format!(
                "unsupported operand type(s) for {sym}: '{}' and '{}'",
                a.type_name(),
                b.type_name()
            )
        };
        // Sequences first.
        match (op, a, b) {
            (BinOp::Add, Value::Str(x), Value::Str(y)) => {
                self.charge_text(x.len() + y.len())?;
                return Ok(Value::str(&format!("{x}{y}")));
            }
            (BinOp::Add, Value::List(x), Value::List(y)) => {
                self.charge_text((x.len() + y.len()) * 16)?;
                return Ok(Value::List(Rc::new(
                    x.iter().chain(y.iter()).cloned().collect(),
                )));
            }
            (BinOp::Add, Value::Tuple(x), Value::Tuple(y)) => {
                self.charge_text((x.len() + y.len()) * 16)?;
                return Ok(Value::Tuple(Rc::new(
                    x.iter().chain(y.iter()).cloned().collect(),
                )));
            }
            (BinOp::Mul, Value::Str(_) | Value::List(_) | Value::Tuple(_), n)
            | (BinOp::Mul, n, Value::Str(_) | Value::List(_) | Value::Tuple(_))
                if n.as_int().is_some() =>
            {
                let seq = if n.as_int().is_some() && !matches!(a, Value::Int(_) | Value::Bool(_)) {
                    a
                } else {
                    b
                };
                let count = n.as_int().unwrap_or(0).max(0) as usize;
                return match seq {
                    Value::Str(s) => {
                        self.charge_text(s.len().saturating_mul(count))?;
                        Ok(Value::str(&s.repeat(count)))
                    }
                    Value::List(l) | Value::Tuple(l) => {
                        self.charge_text(l.len().saturating_mul(count).saturating_mul(16))?;
                        let v: Vec<Value> = (0..count).flat_map(|_| l.iter().cloned()).collect();
                        Ok(if matches!(seq, Value::List(_)) {
                            Value::List(Rc::new(v))
                        } else {
                            Value::Tuple(Rc::new(v))
                        })
                    }
                    _ => Err(self.fail(unsupported())),
                };
            }
            (BinOp::Mod, Value::Str(fmt), args) => {
                return self.percent_format(fmt, args);
            }
            _ => {}
        }
        if let (Some(x), Some(y)) = (a.as_int(), b.as_int()) {
            let overflow =
                || self.fail("integer overflow (Python's big integers are not supported)");
            return Ok(match op {
                BinOp::Add => Value::Int(x.checked_add(y).ok_or_else(overflow)?),
                BinOp::Sub => Value::Int(x.checked_sub(y).ok_or_else(overflow)?),
                BinOp::Mul => Value::Int(x.checked_mul(y).ok_or_else(overflow)?),
                BinOp::Div => {
                    if y == 0 {
                        return Err(self.fail("division by zero"));
                    }
                    Value::Float(x as f64 / y as f64)
                }
                BinOp::FloorDiv => {
                    if y == 0 {
                        return Err(self.fail("integer division or modulo by zero"));
                    }
                    Value::Int(x.div_euclid(y) - i64::from(y < 0 && x.rem_euclid(y) != 0))
                }
                BinOp::Mod => {
                    if y == 0 {
                        return Err(self.fail("integer division or modulo by zero"));
                    }
                    let r = x.rem_euclid(y);
                    Value::Int(if y < 0 && r != 0 { r + y } else { r })
                }
                BinOp::Pow => {
                    if y >= 0 {
                        let e = u32::try_from(y).map_err(|_| overflow())?;
                        Value::Int(x.checked_pow(e).ok_or_else(overflow)?)
                    } else if x == 0 {
                        return Err(self.fail("0.0 cannot be raised to a negative power"));
                    } else {
                        Value::Float((x as f64).powf(y as f64))
                    }
                }
            });
        }
        let (Some(x), Some(y)) = (a.as_f64(), b.as_f64()) else {
            return Err(self.fail(unsupported()));
        };
        Ok(Value::Float(match op {
            BinOp::Add => x + y,
            BinOp::Sub => x - y,
            BinOp::Mul => x * y,
            BinOp::Div => {
                if y == 0.0 {
                    return Err(self.fail("float division by zero"));
                }
                x / y
            }
            BinOp::FloorDiv => {
                if y == 0.0 {
                    return Err(self.fail("float floor division by zero"));
                }
                (x / y).floor()
            }
            BinOp::Mod => {
                if y == 0.0 {
                    return Err(self.fail("float modulo"));
                }
                let r = x % y;
                if r != 0.0 && (r < 0.0) != (y < 0.0) {
                    r + y
                } else {
                    r
                }
            }
            BinOp::Pow => {
                if x == 0.0 && y < 0.0 {
                    return Err(self.fail("0.0 cannot be raised to a negative power"));
                }
                if x < 0.0 && y.fract() != 0.0 {
                    return Err(self.fail(
                        "a negative number raised to a fractional power is complex (not supported)",
                    ));
                }
                x.powf(y)
            }
        }))
    }

    fn percent_format(&mut self, fmt: &str, args: &Value) -> R<Value> {
        let args: Vec<Value> = match args {
            Value::Tuple(t) => t.to_vec(),
            v => vec![v.clone()],
        };
        let mut it = args.into_iter();
        let mut out = String::new();
        let mut chars = fmt.chars().peekable();
        while let Some(c) = chars.next() {
            if c != '%' {
                out.push(c);
                continue;
            }
            let mut spec = String::new();
            while let Some(&d) = chars.peek() {
                if d.is_ascii_digit() || d == '.' || d == '-' || d == '+' || d == ' ' {
                    spec.push(d);
                    chars.next();
                } else {
                    break;
                }
            }
            let Some(conv) = chars.next() else {
                return Err(self.fail("incomplete format"));
            };
            if conv == '%' {
                out.push('%');
                continue;
            }
            let v = it
                .next()
                .ok_or_else(|| self.fail("not enough arguments for format string"))?;
            let prec: Option<usize> = spec.split_once('.').and_then(|(_, p)| p.parse().ok());
            match conv {
                's' => out.push_str(&v.to_py_str()),
                'r' => v.write_repr(&mut out),
                'd' | 'i' => {
                    let f = v.as_f64().ok_or_else(|| {
                        self.fail(format!(
                            "%d format: a number is required, not {}",
                            v.type_name()
                        ))
                    })?;
                    out.push_str(&format!("{}", f.trunc() as i64));
                }
                'f' | 'F' => {
                    let f = v.as_f64().ok_or_else(|| {
                        self.fail(format!("must be real number, not {}", v.type_name()))
                    })?;
                    out.push_str(&format!("{:.*}", prec.unwrap_or(6), f));
                }
                'g' | 'e' => {
                    let f = v.as_f64().ok_or_else(|| {
                        self.fail(format!("must be real number, not {}", v.type_name()))
                    })?;
                    out.push_str(&float_repr(f));
                }
                other => {
                    return Err(self.fail(format!("unsupported format character '{other}'")));
                }
            }
        }
        Ok(Value::str(&out))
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

    fn call_builtin(
        &mut self,
        name: &str,
        mut args: Vec<Value>,
        kwargs: Vec<(String, Value)>,
        env: Env<'_>,
    ) -> R<Value> {
        let short = name.rsplit('.').next().unwrap_or(name);
        let kw = |k: &str| kwargs.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
        if !kwargs.is_empty() && !matches!(short, "dict" | "round" | "sorted" | "tokenize") {
            return Err(self.fail(format!("{short}() takes no keyword arguments")));
        }
        match name {
            "sorted" | "range" => {
                self.warn(format!(
                    "Using {name}() directly is deprecated. Use python.{name}() instead."
                ));
            }
            "load_yaml" | "abs_filename" | "dotify" => {
                self.warn(format!(
                    "Using {name}() directly is deprecated. Use xacro.{name}() instead."
                ));
            }
            _ => {}
        }
        if let Some(m) = name.strip_prefix("math.") {
            return self.call_math(m, &args);
        }
        let one = |args: &Vec<Value>| args.first().cloned().unwrap_or(Value::None);
        Ok(match short {
            "len" => {
                self.arity("len", &args, 1, 1)?;
                let n = match &args[0] {
                    Value::Str(s) => s.chars().count(),
                    Value::List(l) | Value::Tuple(l) => l.len(),
                    Value::Dict(d) => d.entries.len(),
                    v => {
                        return Err(
                            self.fail(format!("object of type '{}' has no len()", v.type_name()))
                        );
                    }
                };
                Value::Int(n as i64)
            }
            "str" => {
                self.arity("str", &args, 0, 1)?;
                let s = args.first().map(Value::to_py_str).unwrap_or_default();
                self.charge_text(s.len())?;
                Value::str(&s)
            }
            "repr" => {
                self.arity("repr", &args, 1, 1)?;
                let mut s = String::new();
                args[0].write_repr(&mut s);
                Value::str(&s)
            }
            "float" => {
                self.arity("float", &args, 0, 1)?;
                match one(&args) {
                    Value::None => Value::Float(0.0),
                    Value::Str(s) => Value::Float(parse_py_float(&s).ok_or_else(|| {
                        self.fail(format!("could not convert string to float: '{s}'"))
                    })?),
                    v => Value::Float(self.num(&v, "float")?),
                }
            }
            "int" => {
                self.arity("int", &args, 0, 2)?;
                if args.len() == 2 {
                    let (Value::Str(s), Some(base)) = (&args[0], args[1].as_int()) else {
                        return Err(self.fail("int() can't convert non-string with explicit base"));
                    };
                    let t = s.trim().replace('_', "");
                    let t = if base == 16 {
                        t.trim_start_matches("0x")
                            .trim_start_matches("0X")
                            .to_owned()
                    } else {
                        t
                    };
                    let v = u32::try_from(base)
                        .ok()
                        .filter(|b| (2..=36).contains(b))
                        .and_then(|b| i64::from_str_radix(&t, b).ok())
                        .ok_or_else(|| {
                            self.fail(format!("invalid literal for int() with base {base}: '{s}'"))
                        })?;
                    return Ok(Value::Int(v));
                }
                match one(&args) {
                    Value::None => Value::Int(0),
                    Value::Str(s) => Value::Int(parse_py_int(&s).ok_or_else(|| {
                        self.fail(format!("invalid literal for int() with base 10: '{s}'"))
                    })?),
                    Value::Float(f) => {
                        if !f.is_finite() {
                            return Err(self.fail(format!(
                                "cannot convert float {} to integer",
                                float_repr(f)
                            )));
                        }
                        Value::Int(f.trunc() as i64)
                    }
                    v => Value::Int(v.as_int().ok_or_else(|| {
                        self.fail(format!(
                            "int() argument must be a string or a number, not '{}'",
                            v.type_name()
                        ))
                    })?),
                }
            }
            "bool" => {
                self.arity("bool", &args, 0, 1)?;
                Value::Bool(one(&args).truthy())
            }
            "abs" => {
                self.arity("abs", &args, 1, 1)?;
                match &args[0] {
                    Value::Float(f) => Value::Float(f.abs()),
                    v => Value::Int(
                        v.as_int()
                            .ok_or_else(|| {
                                self.fail(format!(
                                    "bad operand type for abs(): '{}'",
                                    v.type_name()
                                ))
                            })?
                            .checked_abs()
                            .ok_or_else(|| self.fail("integer overflow"))?,
                    ),
                }
            }
            "round" => {
                self.arity("round", &args, 1, 2)?;
                let x = self.num(&args[0], "round")?;
                let nd = args.get(1).cloned().or_else(|| kw("ndigits"));
                match nd.and_then(|n| n.as_int()) {
                    None => {
                        if let Value::Int(i) = args[0] {
                            return Ok(Value::Int(i));
                        }
                        if !x.is_finite() {
                            return Err(self.fail("cannot convert float to integer"));
                        }
                        Value::Int(x.round_ties_even() as i64)
                    }
                    Some(n) => {
                        if let Value::Int(i) = args[0]
                            && n >= 0
                        {
                            return Ok(Value::Int(i));
                        }
                        if n >= 0 && x.is_finite() {
                            let s = format!("{:.*}", n.min(300) as usize, x);
                            Value::Float(s.parse().unwrap_or(x))
                        } else {
                            let p = 10f64.powi(n.clamp(-300, 300) as i32);
                            Value::Float((x * p).round_ties_even() / p)
                        }
                    }
                }
            }
            "min" => self.min_max(args, false)?,
            "max" => self.min_max(args, true)?,
            "sum" => {
                self.arity("sum", &args, 1, 2)?;
                let items = self.iterate(&args[0])?;
                let mut acc = args.get(1).cloned().unwrap_or(Value::Int(0));
                for v in items {
                    acc = self.binary(BinOp::Add, &acc, &v)?;
                }
                acc
            }
            "all" | "any" => {
                self.arity(short, &args, 1, 1)?;
                let items = self.iterate(&args[0])?;
                let want = short == "any";
                Value::Bool(if want {
                    items.iter().any(Value::truthy)
                } else {
                    items.iter().all(Value::truthy)
                })
            }
            "list" | "tuple" | "set" | "frozenset" => {
                self.arity(short, &args, 0, 1)?;
                let mut items = match args.first() {
                    Some(v) => self.iterate(v)?,
                    None => Vec::new(),
                };
                if matches!(short, "set" | "frozenset") {
                    let mut uniq: Vec<Value> = Vec::new();
                    for v in items {
                        if !uniq.iter().any(|u| py_eq(u, &v)) {
                            uniq.push(v);
                        }
                    }
                    items = uniq;
                }
                if short == "tuple" {
                    Value::Tuple(Rc::new(items))
                } else {
                    Value::List(Rc::new(items))
                }
            }
            "dict" => {
                self.arity("dict", &args, 0, 1)?;
                let mut d = Dict::default();
                if let Some(src) = args.first() {
                    match src {
                        Value::Dict(s) => d.entries.clone_from(&s.entries),
                        other => {
                            for pair in self.iterate(other)? {
                                let kv = self.iterate(&pair)?;
                                if kv.len() != 2 {
                                    return Err(self.fail(
                                        "dictionary update sequence element has the wrong length",
                                    ));
                                }
                                let mut kv = kv.into_iter();
                                let k = kv.next().unwrap_or(Value::None);
                                let v = kv.next().unwrap_or(Value::None);
                                dict_insert(&mut d, k, v);
                            }
                        }
                    }
                }
                for (k, v) in kwargs {
                    dict_insert(&mut d, Value::str(&k), v);
                }
                Value::Dict(Rc::new(d))
            }
            "map" => {
                if args.len() < 2 {
                    return Err(self.fail("map() must have at least two arguments."));
                }
                let f = args.remove(0);
                let lists: Vec<Vec<Value>> =
                    args.iter().map(|a| self.iterate(a)).collect::<R<_>>()?;
                let n = lists.iter().map(Vec::len).min().unwrap_or(0);
                let mut out = Vec::with_capacity(n);
                for i in 0..n {
                    let a: Vec<Value> = lists.iter().map(|l| l[i].clone()).collect();
                    out.push(self.call(&f, a, Vec::new(), env)?);
                }
                Value::List(Rc::new(out))
            }
            "filter" => {
                self.arity("filter", &args, 2, 2)?;
                let items = self.iterate(&args[1])?;
                let mut out = Vec::new();
                for v in items {
                    let keep = match &args[0] {
                        Value::None => v.truthy(),
                        f => self.call(f, vec![v.clone()], Vec::new(), env)?.truthy(),
                    };
                    if keep {
                        out.push(v);
                    }
                }
                Value::List(Rc::new(out))
            }
            "sorted" => {
                self.arity("sorted", &args, 1, 1)?;
                let mut items = self.iterate(&args[0])?;
                let mut err = None;
                items.sort_by(|a, b| {
                    self.order(a, b, CmpOp::Lt).unwrap_or_else(|e| {
                        err = Some(e);
                        std::cmp::Ordering::Equal
                    })
                });
                if let Some(e) = err {
                    return Err(e);
                }
                if kw("reverse").is_some_and(|v| v.truthy()) {
                    items.reverse();
                }
                Value::List(Rc::new(items))
            }
            "reversed" => {
                self.arity("reversed", &args, 1, 1)?;
                let mut items = self.iterate(&args[0])?;
                items.reverse();
                Value::List(Rc::new(items))
            }
            "range" => {
                self.arity("range", &args, 1, 3)?;
                let ints: Vec<i64> = args
                    .iter()
                    .map(|a| {
                        a.as_int().ok_or_else(|| {
                            self.fail(format!(
                                "'{}' object cannot be interpreted as an integer",
                                a.type_name()
                            ))
                        })
                    })
                    .collect::<R<_>>()?;
                let (start, stop, step) = match ints.as_slice() {
                    [stop] => (0, *stop, 1),
                    [a, b] => (*a, *b, 1),
                    [a, b, c] => (*a, *b, *c),
                    _ => (0, 0, 1),
                };
                if step == 0 {
                    return Err(self.fail("range() arg 3 must not be zero"));
                }
                let n = if step > 0 {
                    (stop - start).max(0).div_euclid(step)
                        + i64::from((stop - start).max(0) % step != 0)
                } else {
                    (start - stop).max(0).div_euclid(-step)
                        + i64::from((start - stop).max(0) % (-step) != 0)
                };
                self.charge_text((n.max(0) as usize).saturating_mul(16))?;
                Value::List(Rc::new(
                    (0..n).map(|i| Value::Int(start + i * step)).collect(),
                ))
            }
            "enumerate" => {
                self.arity("enumerate", &args, 1, 2)?;
                let start = args.get(1).and_then(Value::as_int).unwrap_or(0);
                let items = self.iterate(&args[0])?;
                Value::List(Rc::new(
                    items
                        .into_iter()
                        .enumerate()
                        .map(|(i, v)| Value::Tuple(Rc::new(vec![Value::Int(start + i as i64), v])))
                        .collect(),
                ))
            }
            "zip" => {
                let lists: Vec<Vec<Value>> =
                    args.iter().map(|a| self.iterate(a)).collect::<R<_>>()?;
                let n = lists.iter().map(Vec::len).min().unwrap_or(0);
                Value::List(Rc::new(
                    (0..n)
                        .map(|i| {
                            Value::Tuple(Rc::new(lists.iter().map(|l| l[i].clone()).collect()))
                        })
                        .collect(),
                ))
            }
            "divmod" => {
                self.arity("divmod", &args, 2, 2)?;
                let q = self.binary(BinOp::FloorDiv, &args[0], &args[1])?;
                let r = self.binary(BinOp::Mod, &args[0], &args[1])?;
                Value::Tuple(Rc::new(vec![q, r]))
            }
            "ord" => {
                self.arity("ord", &args, 1, 1)?;
                match &args[0] {
                    Value::Str(s) if s.chars().count() == 1 => {
                        Value::Int(s.chars().next().map_or(0, |c| c as i64))
                    }
                    _ => return Err(self.fail("ord() expected a character")),
                }
            }
            "chr" => {
                self.arity("chr", &args, 1, 1)?;
                let c = args[0]
                    .as_int()
                    .and_then(|i| u32::try_from(i).ok())
                    .and_then(char::from_u32)
                    .ok_or_else(|| self.fail("chr() arg not in range"))?;
                Value::str(&c.to_string())
            }
            "isinstance" | "type" | "hash" => {
                return Err(self.fail(format!("python.{short}() is not supported")));
            }
            "load_yaml" => {
                self.arity("load_yaml", &args, 1, 1)?;
                let file = args[0].to_py_str();
                self.load_yaml(&file)?
            }
            "abs_filename" => {
                self.arity("abs_filename", &args, 1, 1)?;
                Value::str(
                    &self
                        .abs_filename(&args[0].to_py_str())
                        .display()
                        .to_string(),
                )
            }
            "dotify" => {
                self.arity("dotify", &args, 1, 1)?;
                match &args[0] {
                    Value::Dict(d) => Value::Dict(Rc::new(Dict {
                        entries: d.entries.clone(),
                        dotted: true,
                    })),
                    v => v.clone(),
                }
            }
            "arg" => {
                self.arity("arg", &args, 1, 1)?;
                let n = args[0].to_py_str();
                match self.args.get(&n) {
                    Some(v) if name == "eval.arg" => convert_auto(v),
                    Some(v) => Value::str(v),
                    None => {
                        return Err(self.fail(format!("Undefined substitution argument {n}")));
                    }
                }
            }
            "message" | "warning" | "error" | "print_location" => {
                let text: Vec<String> = args.iter().map(Value::to_py_str).collect();
                if short != "print_location" {
                    self.warn(text.join(" "));
                }
                Value::str("")
            }
            "fatal" => {
                let text: Vec<String> = args.iter().map(Value::to_py_str).collect();
                return Err(self.fail(text.join(" ")));
            }
            "tokenize" => {
                self.arity("tokenize", &args, 1, 3)?;
                let s = args[0].to_py_str();
                let sep = args
                    .get(1)
                    .cloned()
                    .or_else(|| kw("sep"))
                    .map_or_else(|| ",; ".to_owned(), |v| v.to_py_str());
                let skip = args
                    .get(2)
                    .cloned()
                    .or_else(|| kw("skip_empty"))
                    .is_none_or(|v| v.truthy());
                Value::List(Rc::new(
                    s.split(|c| sep.contains(c))
                        .filter(|t| !skip || !t.is_empty())
                        .map(Value::str)
                        .collect(),
                ))
            }
            "env" | "optenv" => {
                self.arity(short, &args, 1, 2)?;
                let n = args[0].to_py_str();
                match (self.env)(&n) {
                    Some(v) => Value::str(&v),
                    None if short == "optenv" => {
                        args.get(1).cloned().unwrap_or_else(|| Value::str(""))
                    }
                    None => {
                        return Err(self.fail(format!("environment variable '{n}' is not set")));
                    }
                }
            }
            "find" => {
                self.arity("find", &args, 1, 1)?;
                Value::str(&self.find_package(&args[0].to_py_str())?)
            }
            "dirname" => {
                return Err(self.fail(
                    "Cannot substitute $(dirname),no file/directory information available.",
                ));
            }
            _ => return Err(self.fail(format!("{name}() is not supported"))),
        })
    }

    fn call_math(&mut self, m: &str, args: &[Value]) -> R<Value> {
        let n = |i: usize| -> R<f64> {
            let v = args
                .get(i)
                .ok_or_else(|| self.fail(format!("math.{m}() is missing an argument")))?;
            self.num(v, m)
        };
        let domain = |x: f64| -> R<Value> {
            if x.is_nan() {
                Err(self.fail("math domain error"))
            } else {
                Ok(Value::Float(x))
            }
        };
        let int_of = |x: f64| -> R<Value> {
            if x.is_finite() {
                Ok(Value::Int(x as i64))
            } else {
                Err(self.fail("cannot convert float infinity or NaN to integer"))
            }
        };
        let count = match m {
            "atan2" | "copysign" | "fmod" | "pow" | "remainder" | "ldexp" | "gcd" | "lcm"
            | "comb" | "perm" | "dist" => 2,
            "log" | "isclose" | "hypot" | "prod" | "fsum" => usize::MAX,
            _ => 1,
        };
        if count != usize::MAX {
            self.arity(&format!("math.{m}"), args, count, count)?;
        }
        Ok(match m {
            "sin" => Value::Float(n(0)?.sin()),
            "cos" => Value::Float(n(0)?.cos()),
            "tan" => Value::Float(n(0)?.tan()),
            "asin" => domain(n(0)?.asin())?,
            "acos" => domain(n(0)?.acos())?,
            "atan" => Value::Float(n(0)?.atan()),
            "atan2" => Value::Float(n(0)?.atan2(n(1)?)),
            "sinh" => Value::Float(n(0)?.sinh()),
            "cosh" => Value::Float(n(0)?.cosh()),
            "tanh" => Value::Float(n(0)?.tanh()),
            "asinh" => Value::Float(n(0)?.asinh()),
            "acosh" => domain(n(0)?.acosh())?,
            "atanh" => domain(n(0)?.atanh())?,
            "sqrt" => {
                let x = n(0)?;
                if x < 0.0 {
                    return Err(self.fail("math domain error"));
                }
                Value::Float(x.sqrt())
            }
            "cbrt" => Value::Float(n(0)?.cbrt()),
            "exp" => Value::Float(n(0)?.exp()),
            "exp2" => Value::Float(n(0)?.exp2()),
            "expm1" => Value::Float(n(0)?.exp_m1()),
            "log" => {
                self.arity("math.log", args, 1, 2)?;
                let x = n(0)?;
                if x <= 0.0 {
                    return Err(self.fail("math domain error"));
                }
                match args.get(1) {
                    Some(_) => Value::Float(x.ln() / n(1)?.ln()),
                    None => Value::Float(x.ln()),
                }
            }
            "log10" | "log2" | "log1p" => {
                let x = n(0)?;
                if x <= 0.0 && m != "log1p" || m == "log1p" && x <= -1.0 {
                    return Err(self.fail("math domain error"));
                }
                Value::Float(match m {
                    "log10" => x.log10(),
                    "log2" => x.log2(),
                    _ => x.ln_1p(),
                })
            }
            "pow" => Value::Float(n(0)?.powf(n(1)?)),
            "fabs" => Value::Float(n(0)?.abs()),
            "floor" => match &args[0] {
                Value::Int(i) => Value::Int(*i),
                _ => int_of(n(0)?.floor())?,
            },
            "ceil" => match &args[0] {
                Value::Int(i) => Value::Int(*i),
                _ => int_of(n(0)?.ceil())?,
            },
            "trunc" => int_of(n(0)?.trunc())?,
            "radians" => Value::Float(n(0)?.to_radians()),
            "degrees" => Value::Float(n(0)?.to_degrees()),
            "hypot" => {
                let mut s = 0.0f64;
                for i in 0..args.len() {
                    s = s.hypot(n(i)?);
                }
                Value::Float(s)
            }
            "fmod" => Value::Float(n(0)? % n(1)?),
            "remainder" => {
                let (x, y) = (n(0)?, n(1)?);
                Value::Float(x - (x / y).round_ties_even() * y)
            }
            "copysign" => Value::Float(n(0)?.copysign(n(1)?)),
            "isnan" => Value::Bool(n(0)?.is_nan()),
            "isinf" => Value::Bool(n(0)?.is_infinite()),
            "isfinite" => Value::Bool(n(0)?.is_finite()),
            "isclose" => {
                self.arity("math.isclose", args, 2, 2)?;
                let (a, b) = (n(0)?, n(1)?);
                Value::Bool(a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs()))
            }
            "ldexp" => Value::Float(n(0)? * 2f64.powi(n(1)? as i32)),
            "factorial" => {
                let k = args[0]
                    .as_int()
                    .filter(|k| *k >= 0)
                    .ok_or_else(|| self.fail("factorial() not defined for negative values"))?;
                let mut acc: i64 = 1;
                for i in 2..=k {
                    acc = acc
                        .checked_mul(i)
                        .ok_or_else(|| self.fail("integer overflow"))?;
                }
                Value::Int(acc)
            }
            "gcd" | "lcm" => {
                let (mut a, mut b) = (
                    args[0].as_int().unwrap_or(0).abs(),
                    args[1].as_int().unwrap_or(0).abs(),
                );
                let (x, y) = (a, b);
                while b != 0 {
                    (a, b) = (b, a % b);
                }
                if m == "gcd" {
                    Value::Int(a)
                } else if a == 0 {
                    Value::Int(0)
                } else {
                    Value::Int(x / a * y)
                }
            }
            "prod" | "fsum" => {
                let items = self.iterate(args.first().unwrap_or(&Value::None))?;
                let mut acc = if m == "prod" {
                    Value::Int(1)
                } else {
                    Value::Float(0.0)
                };
                for v in items {
                    acc =
                        self.binary(if m == "prod" { BinOp::Mul } else { BinOp::Add }, &acc, &v)?;
                }
                acc
            }
            "dist" => {
                let (p, q) = (self.iterate(&args[0])?, self.iterate(&args[1])?);
                let mut s = 0.0f64;
                for (a, b) in p.iter().zip(q.iter()) {
                    s = s.hypot(self.num(a, "dist")? - self.num(b, "dist")?);
                }
                Value::Float(s)
            }
            "modf" => {
                let x = n(0)?;
                Value::Tuple(Rc::new(vec![
                    Value::Float(x.fract()),
                    Value::Float(x.trunc()),
                ]))
            }
            _ => return Err(self.fail(format!("math.{m}() is not supported"))),
        })
    }

    fn call_method(
        &mut self,
        recv: &Value,
        name: &str,
        args: Vec<Value>,
        kwargs: Vec<(String, Value)>,
    ) -> R<Value> {
        let kw = |k: &str| kwargs.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
        let arg_str = |i: usize| args.get(i).map(Value::to_py_str);
        match recv {
            Value::Str(s) => {
                let s: &str = s;
                Ok(match name {
                    "split" | "rsplit" => {
                        let sep = args.first().cloned().or_else(|| kw("sep"));
                        let max = args
                            .get(1)
                            .cloned()
                            .or_else(|| kw("maxsplit"))
                            .and_then(|v| v.as_int())
                            .unwrap_or(-1);
                        let parts: Vec<String> = match sep {
                            None | Some(Value::None) => {
                                if max < 0 {
                                    s.split_whitespace().map(str::to_owned).collect()
                                } else {
                                    let mut out = Vec::new();
                                    let mut rest = s.trim_start();
                                    while !rest.is_empty() && (out.len() as i64) < max {
                                        let end =
                                            rest.find(char::is_whitespace).unwrap_or(rest.len());
                                        out.push(rest[..end].to_owned());
                                        rest = rest[end..].trim_start();
                                    }
                                    if !rest.is_empty() {
                                        out.push(rest.to_owned());
                                    }
                                    out
                                }
                            }
                            Some(sep) => {
                                let sep = sep.to_py_str();
                                if sep.is_empty() {
                                    return Err(self.fail("empty separator"));
                                }
                                if max < 0 {
                                    s.split(sep.as_str()).map(str::to_owned).collect()
                                } else if name == "rsplit" {
                                    let mut v: Vec<String> = s
                                        .rsplitn(max as usize + 1, sep.as_str())
                                        .map(str::to_owned)
                                        .collect();
                                    v.reverse();
                                    v
                                } else {
                                    s.splitn(max as usize + 1, sep.as_str())
                                        .map(str::to_owned)
                                        .collect()
                                }
                            }
                        };
                        Value::List(Rc::new(parts.iter().map(|p| Value::str(p)).collect()))
                    }
                    "splitlines" => Value::List(Rc::new(s.lines().map(Value::str).collect())),
                    "strip" | "lstrip" | "rstrip" => {
                        let chars = arg_str(0);
                        let pred = |c: char| match &chars {
                            Some(cs) => cs.contains(c),
                            None => c.is_whitespace(),
                        };
                        Value::str(match name {
                            "strip" => s.trim_matches(pred),
                            "lstrip" => s.trim_start_matches(pred),
                            _ => s.trim_end_matches(pred),
                        })
                    }
                    "lower" => Value::str(&s.to_lowercase()),
                    "upper" => Value::str(&s.to_uppercase()),
                    "capitalize" => {
                        let mut c = s.chars();
                        Value::str(&match c.next() {
                            Some(f) => {
                                f.to_uppercase().collect::<String>() + &c.as_str().to_lowercase()
                            }
                            None => String::new(),
                        })
                    }
                    "title" => {
                        let mut out = String::new();
                        let mut prev_alpha = false;
                        for c in s.chars() {
                            if prev_alpha {
                                out.extend(c.to_lowercase());
                            } else {
                                out.extend(c.to_uppercase());
                            }
                            prev_alpha = c.is_alphabetic();
                        }
                        Value::str(&out)
                    }
                    "replace" => {
                        self.arity("replace", &args, 2, 3)?;
                        let (a, b) = (args[0].to_py_str(), args[1].to_py_str());
                        let out = match args.get(2).and_then(Value::as_int) {
                            Some(n) if n >= 0 => s.replacen(&a, &b, n as usize),
                            _ => s.replace(&a, &b),
                        };
                        self.charge_text(out.len())?;
                        Value::str(&out)
                    }
                    "startswith" | "endswith" => {
                        self.arity(name, &args, 1, 1)?;
                        let pats = match &args[0] {
                            Value::Tuple(t) => t.iter().map(Value::to_py_str).collect(),
                            v => vec![v.to_py_str()],
                        };
                        Value::Bool(pats.iter().any(|p| {
                            if name == "startswith" {
                                s.starts_with(p.as_str())
                            } else {
                                s.ends_with(p.as_str())
                            }
                        }))
                    }
                    "join" => {
                        self.arity("join", &args, 1, 1)?;
                        let items = self.iterate(&args[0])?;
                        let mut parts = Vec::with_capacity(items.len());
                        for v in items {
                            match v {
                                Value::Str(x) => parts.push(x.to_string()),
                                other => {
                                    return Err(self.fail(format!(
                                        "sequence item: expected str instance, {} found",
                                        other.type_name()
                                    )));
                                }
                            }
                        }
                        let out = parts.join(s);
                        self.charge_text(out.len())?;
                        Value::str(&out)
                    }
                    "find" | "index" => {
                        self.arity(name, &args, 1, 1)?;
                        let p = args[0].to_py_str();
                        match s.find(p.as_str()) {
                            Some(i) => Value::Int(s[..i].chars().count() as i64),
                            None if name == "find" => Value::Int(-1),
                            None => return Err(self.fail("substring not found")),
                        }
                    }
                    "count" => {
                        self.arity("count", &args, 1, 1)?;
                        let p = args[0].to_py_str();
                        Value::Int(if p.is_empty() {
                            s.chars().count() as i64 + 1
                        } else {
                            s.matches(p.as_str()).count() as i64
                        })
                    }
                    "isdigit" => {
                        Value::Bool(!s.is_empty() && s.chars().all(|c| c.is_ascii_digit()))
                    }
                    "isalpha" => Value::Bool(!s.is_empty() && s.chars().all(char::is_alphabetic)),
                    "zfill" => {
                        let w = args.first().and_then(Value::as_int).unwrap_or(0).max(0) as usize;
                        let len = s.chars().count();
                        if len >= w {
                            Value::str(s)
                        } else {
                            let (sign, body) = match s.strip_prefix(['-', '+']) {
                                Some(b) => (&s[..1], b),
                                None => ("", s),
                            };
                            Value::str(&format!("{sign}{}{body}", "0".repeat(w - len)))
                        }
                    }
                    "format" => {
                        let mut out = String::new();
                        let mut auto = 0usize;
                        let mut rest = s;
                        while let Some(i) = rest.find(['{', '}']) {
                            out.push_str(&rest[..i]);
                            let c = rest.as_bytes()[i];
                            if rest[i + 1..].starts_with(c as char) {
                                out.push(c as char);
                                rest = &rest[i + 2..];
                                continue;
                            }
                            if c == b'}' {
                                return Err(self.fail("Single '}' encountered in format string"));
                            }
                            let end = rest[i..].find('}').ok_or_else(|| {
                                self.fail("Single '{' encountered in format string")
                            })?;
                            let field = &rest[i + 1..i + end];
                            let (key, spec) = field.split_once(':').unwrap_or((field, ""));
                            let v = if key.is_empty() {
                                auto += 1;
                                args.get(auto - 1).cloned()
                            } else if let Ok(k) = key.parse::<usize>() {
                                args.get(k).cloned()
                            } else {
                                kw(key)
                            }
                            .ok_or_else(|| {
                                self.fail(format!("Replacement index {key} out of range"))
                            })?;
                            match (
                                spec.strip_prefix('.').and_then(|p| p.strip_suffix('f')),
                                v.as_f64(),
                            ) {
                                (Some(p), Some(f)) => {
                                    let p: usize = p.parse().unwrap_or(6);
                                    out.push_str(&format!("{f:.p$}"));
                                }
                                _ => out.push_str(&v.to_py_str()),
                            }
                            rest = &rest[i + end + 1..];
                        }
                        out.push_str(rest);
                        Value::str(&out)
                    }
                    _ => return Err(self.fail(format!("str.{name}() is not supported"))),
                })
            }
            Value::List(items) | Value::Tuple(items) => {
                self.arity(name, &args, 1, 1)?;
                Ok(match name {
                    "index" => match items.iter().position(|v| py_eq(v, &args[0])) {
                        Some(i) => Value::Int(i as i64),
                        None => {
                            return Err(
                                self.fail(format!("{} is not in list", args[0].to_py_str()))
                            );
                        }
                    },
                    _ => Value::Int(items.iter().filter(|v| py_eq(v, &args[0])).count() as i64),
                })
            }
            Value::Dict(d) => Ok(match name {
                "get" => {
                    self.arity("get", &args, 1, 2)?;
                    d.get(&args[0])
                        .cloned()
                        .unwrap_or_else(|| args.get(1).cloned().unwrap_or(Value::None))
                }
                "keys" => Value::List(Rc::new(d.entries.iter().map(|(k, _)| k.clone()).collect())),
                "values" => {
                    Value::List(Rc::new(d.entries.iter().map(|(_, v)| v.clone()).collect()))
                }
                _ => Value::List(Rc::new(
                    d.entries
                        .iter()
                        .map(|(k, v)| Value::Tuple(Rc::new(vec![k.clone(), v.clone()])))
                        .collect(),
                )),
            }),
            _ => Err(self.fail(format!("{name}() is not supported"))),
        }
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
