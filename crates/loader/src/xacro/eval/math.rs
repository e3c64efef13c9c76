//! `math.*`: Python's `math` module over xacro's values (floats, and ints where Python
//! keeps them: `floor`, `ceil`, `factorial`, `gcd`, …).

use std::rc::Rc;

use super::super::expr::BinOp;
use super::super::process::{Processor, R};
use super::super::value::Value;

impl Processor<'_> {
    /// `math.m(args…)`: the arity check, then the function.
    pub(super) fn call_math(&mut self, m: &str, args: &[Value]) -> R<Value> {
        let count = match m {
            "atan2" | "copysign" | "fmod" | "pow" | "remainder" | "ldexp" | "gcd" | "lcm"
            | "comb" | "perm" | "dist" => 2,
            "log" | "isclose" | "hypot" | "prod" | "fsum" => usize::MAX,
            _ => 1,
        };
        if count != usize::MAX {
            self.arity(&format!("math.{m}"), args, count, count)?;
        }
        match m {
            "floor" | "ceil" | "trunc" | "isnan" | "isinf" | "isfinite" | "isclose"
            | "factorial" | "gcd" | "lcm" | "prod" | "fsum" | "dist" | "modf" => {
                self.math_other(m, args)
            }
            _ => self.math_real(m, args),
        }
    }

    /// Argument `i` of `math.m()` as a float.
    fn math_arg(&self, m: &str, args: &[Value], i: usize) -> R<f64> {
        let v = args
            .get(i)
            .ok_or_else(|| self.fail(format!("math.{m}() is missing an argument")))?;
        self.num(v, m)
    }

    /// A float result, NaN being Python's domain error.
    fn math_domain(&self, x: f64) -> R<Value> {
        if x.is_nan() {
            Err(self.fail("math domain error"))
        } else {
            Ok(Value::Float(x))
        }
    }

    /// A float rounded to an int result (not for infinities or NaN).
    fn math_int(&self, x: f64) -> R<Value> {
        if x.is_finite() {
            Ok(Value::Int(x as i64))
        } else {
            Err(self.fail("cannot convert float infinity or NaN to integer"))
        }
    }

    /// The functions from floats to a float.
    fn math_real(&self, m: &str, args: &[Value]) -> R<Value> {
        let n = |i: usize| self.math_arg(m, args, i);
        let domain = |x: f64| self.math_domain(x);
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
            "ldexp" => Value::Float(n(0)? * 2f64.powi(n(1)? as i32)),
            _ => return Err(self.fail(format!("math.{m}() is not supported"))),
        })
    }

    /// Rounding to ints, the float tests, the integer functions and those over
    /// sequences.
    fn math_other(&mut self, m: &str, args: &[Value]) -> R<Value> {
        let n = |i: usize| self.math_arg(m, args, i);
        let int_of = |x: f64| self.math_int(x);
        Ok(match m {
            "floor" => match &args[0] {
                Value::Int(i) => Value::Int(*i),
                _ => int_of(n(0)?.floor())?,
            },
            "ceil" => match &args[0] {
                Value::Int(i) => Value::Int(*i),
                _ => int_of(n(0)?.ceil())?,
            },
            "trunc" => int_of(n(0)?.trunc())?,
            "isnan" => Value::Bool(n(0)?.is_nan()),
            "isinf" => Value::Bool(n(0)?.is_infinite()),
            "isfinite" => Value::Bool(n(0)?.is_finite()),
            "isclose" => {
                self.arity("math.isclose", args, 2, 2)?;
                let (a, b) = (n(0)?, n(1)?);
                Value::Bool(a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs()))
            }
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
}
