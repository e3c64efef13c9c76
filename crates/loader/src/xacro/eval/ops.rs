//! The binary operators (`+ - * / // % **`) with Python's rules for ints, floats and
//! sequences, and `%`-formatting of strings.

use std::rc::Rc;

use super::super::expr::BinOp;
use super::super::process::{Processor, R};
use super::super::value::{Value, float_repr};

/// Python's message for operand types an operator does not take.
fn unsupported(op: BinOp, a: &Value, b: &Value) -> String {
    let sym = match op {
        BinOp::Add => "+",
        BinOp::Sub => "-",
        BinOp::Mul => "*",
        BinOp::Div => "/",
        BinOp::FloorDiv => "//",
        BinOp::Mod => "%",
        BinOp::Pow => "**",
    };
    format!(
        "unsupported operand type(s) for {sym}: '{}' and '{}'",
        a.type_name(),
        b.type_name()
    )
}

impl Processor<'_> {
    /// `a op b`: sequences first (concatenation, repetition, `%`-formatting), then two
    /// ints (checked, no big integers), then two numbers as floats.
    pub(super) fn binary(&mut self, op: BinOp, a: &Value, b: &Value) -> R<Value> {
        if let Some(v) = self.sequence_binary(op, a, b)? {
            return Ok(v);
        }
        if let (Some(x), Some(y)) = (a.as_int(), b.as_int()) {
            return self.int_binary(op, x, y);
        }
        let (Some(x), Some(y)) = (a.as_f64(), b.as_f64()) else {
            return Err(self.fail(unsupported(op, a, b)));
        };
        self.float_binary(op, x, y)
    }

    /// The operators on strings, lists and tuples; `None` when neither operand is one
    /// of those (or the operator does not apply to them).
    fn sequence_binary(&mut self, op: BinOp, a: &Value, b: &Value) -> R<Option<Value>> {
        match (op, a, b) {
            (BinOp::Add, Value::Str(x), Value::Str(y)) => {
                self.charge_text(x.len() + y.len())?;
                return Ok(Some(Value::str(&format!("{x}{y}"))));
            }
            (BinOp::Add, Value::List(x), Value::List(y)) => {
                self.charge_text((x.len() + y.len()) * 16)?;
                return Ok(Some(Value::List(Rc::new(
                    x.iter().chain(y.iter()).cloned().collect(),
                ))));
            }
            (BinOp::Add, Value::Tuple(x), Value::Tuple(y)) => {
                self.charge_text((x.len() + y.len()) * 16)?;
                return Ok(Some(Value::Tuple(Rc::new(
                    x.iter().chain(y.iter()).cloned().collect(),
                ))));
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
                let out = match seq {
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
                    _ => Err(self.fail(unsupported(op, a, b))),
                };
                return out.map(Some);
            }
            (BinOp::Mod, Value::Str(fmt), args) => {
                return self.percent_format(fmt, args).map(Some);
            }
            _ => {}
        }
        Ok(None)
    }

    /// Two ints (bools count as ints).
    fn int_binary(&self, op: BinOp, x: i64, y: i64) -> R<Value> {
        let overflow = || self.fail("integer overflow (Python's big integers are not supported)");
        Ok(match op {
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
        })
    }

    /// Two numbers, at least one a float.
    fn float_binary(&self, op: BinOp, x: f64, y: f64) -> R<Value> {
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
}
