//! The builtin functions: Python's (`len`, `int`, `sorted`, `range`, …, also as
//! `python.x`), xacro's (`xacro.load_yaml`, `xacro.arg`, `xacro.tokenize`, …) and those
//! of `$(eval …)` (`arg`, `env`, `optenv`, `find`), grouped by kind.

use std::rc::Rc;

use super::super::expr::{BinOp, CmpOp};
use super::super::process::{Processor, R};
use super::super::value::{Dict, Value, float_repr, parse_py_float, parse_py_int, py_eq};
use super::{Env, convert_auto, dict_insert};

impl Processor<'_> {
    /// Calls the builtin `name` (`len`, `python.len`, `math.sin`, `xacro.arg`, …).
    pub(super) fn call_builtin(
        &mut self,
        name: &str,
        args: Vec<Value>,
        kwargs: Vec<(String, Value)>,
        env: Env<'_>,
    ) -> R<Value> {
        let short = name.rsplit('.').next().unwrap_or(name);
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
        match short {
            "len" | "str" | "repr" | "float" | "int" | "bool" | "abs" | "round" | "ord" | "chr"
            | "divmod" => self.call_scalar(name, short, args, &kwargs),
            "min" | "max" | "sum" | "all" | "any" | "map" | "filter" => {
                self.call_fold(name, short, args, env)
            }
            "list" | "tuple" | "set" | "frozenset" | "dict" | "sorted" | "reversed" | "range"
            | "enumerate" | "zip" => self.call_collection(name, short, args, kwargs),
            "isinstance" | "type" | "hash" => {
                Err(self.fail(format!("python.{short}() is not supported")))
            }
            _ => self.call_xacro(name, short, args, &kwargs),
        }
    }

    /// Conversions and functions of one or two values: `len str repr float int bool abs
    /// round ord chr divmod`.
    fn call_scalar(
        &mut self,
        name: &str,
        short: &str,
        args: Vec<Value>,
        kwargs: &[(String, Value)],
    ) -> R<Value> {
        let one = |args: &Vec<Value>| args.first().cloned().unwrap_or(Value::None);
        Ok(match short {
            "int" => self.builtin_int(&args)?,
            "round" => self.builtin_round(&args, kwargs)?,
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
            "divmod" => {
                self.arity("divmod", &args, 2, 2)?;
                let q = self.binary(BinOp::FloorDiv, &args[0], &args[1])?;
                let r = self.binary(BinOp::Mod, &args[0], &args[1])?;
                Value::Tuple(Rc::new(vec![q, r]))
            }
            _ => return Err(self.fail(format!("{name}() is not supported"))),
        })
    }

    /// `int(x)` and `int(text, base)`.
    fn builtin_int(&self, args: &[Value]) -> R<Value> {
        let one = |args: &[Value]| args.first().cloned().unwrap_or(Value::None);
        self.arity("int", args, 0, 2)?;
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
        Ok(match one(args) {
            Value::None => Value::Int(0),
            Value::Str(s) => Value::Int(parse_py_int(&s).ok_or_else(|| {
                self.fail(format!("invalid literal for int() with base 10: '{s}'"))
            })?),
            Value::Float(f) => {
                if !f.is_finite() {
                    return Err(
                        self.fail(format!("cannot convert float {} to integer", float_repr(f)))
                    );
                }
                Value::Int(f.trunc() as i64)
            }
            v => Value::Int(v.as_int().ok_or_else(|| {
                self.fail(format!(
                    "int() argument must be a string or a number, not '{}'",
                    v.type_name()
                ))
            })?),
        })
    }

    /// `round(x)` (an int, ties to even) and `round(x, ndigits)`.
    fn builtin_round(&self, args: &[Value], kwargs: &[(String, Value)]) -> R<Value> {
        let kw = |k: &str| kwargs.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
        self.arity("round", args, 1, 2)?;
        let x = self.num(&args[0], "round")?;
        let nd = args.get(1).cloned().or_else(|| kw("ndigits"));
        Ok(match nd.and_then(|n| n.as_int()) {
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
        })
    }

    /// Reductions and the functions taking a function: `min max sum all any map filter`.
    fn call_fold(
        &mut self,
        name: &str,
        short: &str,
        mut args: Vec<Value>,
        env: Env<'_>,
    ) -> R<Value> {
        Ok(match short {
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
            _ => return Err(self.fail(format!("{name}() is not supported"))),
        })
    }

    /// The functions making a list, tuple or dict: `list tuple set frozenset dict sorted
    /// reversed range enumerate zip`.
    fn call_collection(
        &mut self,
        name: &str,
        short: &str,
        args: Vec<Value>,
        kwargs: Vec<(String, Value)>,
    ) -> R<Value> {
        Ok(match short {
            "dict" => self.builtin_dict(&args, kwargs)?,
            "sorted" => self.builtin_sorted(&args, &kwargs)?,
            "range" => self.builtin_range(&args)?,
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
            "reversed" => {
                self.arity("reversed", &args, 1, 1)?;
                let mut items = self.iterate(&args[0])?;
                items.reverse();
                Value::List(Rc::new(items))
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
            _ => return Err(self.fail(format!("{name}() is not supported"))),
        })
    }

    /// `dict()`, `dict(mapping)`, `dict(pairs)`, `dict(key=value, …)`.
    fn builtin_dict(&self, args: &[Value], kwargs: Vec<(String, Value)>) -> R<Value> {
        self.arity("dict", args, 0, 1)?;
        let mut d = Dict::default();
        if let Some(src) = args.first() {
            match src {
                Value::Dict(s) => d.entries.clone_from(&s.entries),
                other => {
                    for pair in self.iterate(other)? {
                        let kv = self.iterate(&pair)?;
                        if kv.len() != 2 {
                            return Err(self
                                .fail("dictionary update sequence element has the wrong length"));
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
        Ok(Value::Dict(Rc::new(d)))
    }

    /// `sorted(items, reverse=…)`.
    fn builtin_sorted(&self, args: &[Value], kwargs: &[(String, Value)]) -> R<Value> {
        let kw = |k: &str| kwargs.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
        self.arity("sorted", args, 1, 1)?;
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
        Ok(Value::List(Rc::new(items)))
    }

    /// `range(stop)`, `range(start, stop[, step])`, charged to the text budget.
    fn builtin_range(&self, args: &[Value]) -> R<Value> {
        self.arity("range", args, 1, 3)?;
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
            (stop - start).max(0).div_euclid(step) + i64::from((stop - start).max(0) % step != 0)
        } else {
            (start - stop).max(0).div_euclid(-step)
                + i64::from((start - stop).max(0) % (-step) != 0)
        };
        self.charge_text((n.max(0) as usize).saturating_mul(16))?;
        Ok(Value::List(Rc::new(
            (0..n).map(|i| Value::Int(start + i * step)).collect(),
        )))
    }

    /// xacro's functions and those of `$(eval …)`: `load_yaml abs_filename dotify arg
    /// message warning error print_location fatal tokenize env optenv find dirname`.
    fn call_xacro(
        &mut self,
        name: &str,
        short: &str,
        args: Vec<Value>,
        kwargs: &[(String, Value)],
    ) -> R<Value> {
        let kw = |k: &str| kwargs.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
        Ok(match short {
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
}
