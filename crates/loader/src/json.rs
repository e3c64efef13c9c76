//! How Armature writes numbers in JSON: an `f32` in the shortest decimal that reads back
//! to the same `f32` (`0.04`, not `0.03999999910593033`).
//!
//! `serde_json` keeps every floating-point number as `f64`, so an `f32` put into a
//! [`Value`] (by `json!`, `Value::from`, or serialising a struct) is widened, and printed
//! with the 17 digits that name the widened `f64`. The one rule applied wherever
//! Armature writes JSON (`inspect --json` and its library document, the `--json`
//! summaries of `render` and `convert`, glTF files written by `convert`, the Python
//! package's `inspect()`): a number that is exactly an `f32` is written as that `f32`'s
//! shortest round-trip decimal ([`shortest_f32`]). Reading it back as `f32` (what every
//! glTF reader and Armature do) gives the same bits; integers are left as they are.
//! A genuine `f64` that happens to be exactly an `f32` is written with `f32` precision
//! (about 7 significant digits), which is all an Armature scene stores.
//!
//! ```
//! use armature_loader::json::{shortened, shortest_f32};
//! use serde_json::json;
//! assert_eq!(shortest_f32(f64::from(0.04f32)), 0.04);
//! let v = shortened(json!({"limit": 0.04f32, "count": 3, "bounds": [-373.29352f32]}));
//! assert_eq!(v["limit"].to_string(), "0.04");
//! assert_eq!(v["bounds"].to_string(), "[-373.29352]");
//! assert_eq!(v["count"].to_string(), "3");
//! ```

use serde_json::{Number, Value};

/// `x` when it is not exactly an `f32` (or not finite); else the `f64` nearest to the
/// `f32`'s shortest round-trip decimal, which `serde_json` then prints as that decimal.
pub fn shortest_f32(x: f64) -> f64 {
    let narrow = x as f32;
    if !x.is_finite() || f64::from(narrow) != x {
        return x;
    }
    // ryu's text of an `f32` is its shortest round-trip decimal (no allocation); it
    // always parses.
    ryu::Buffer::new()
        .format_finite(narrow)
        .parse::<f64>()
        .unwrap_or(x)
}

/// Rewrites every floating-point number of `value` (recursively) by [`shortest_f32`].
pub fn shorten(value: &mut Value) {
    match value {
        Value::Number(n) if n.is_f64() => {
            if let Some(x) = n.as_f64()
                && let Some(short) = Number::from_f64(shortest_f32(x))
            {
                *n = short;
            }
        }
        Value::Array(items) => items.iter_mut().for_each(shorten),
        Value::Object(map) => map.values_mut().for_each(shorten),
        _ => {}
    }
}

/// `value` with [`shorten`] applied.
pub fn shortened(mut value: Value) -> Value {
    shorten(&mut value);
    value
}

/// Writes `value`'s compact JSON text to `out`, exactly the text of [`shortened`]`(value)`,
/// without copying `value`: a number that is exactly an `f32` is printed as that `f32`
/// (its shortest round-trip decimal) while it is written.
///
/// # Errors
/// `out`'s.
pub fn write(out: &mut impl std::io::Write, value: &Value) -> std::io::Result<()> {
    use serde::Serialize;
    let mut serializer = serde_json::Serializer::with_formatter(out, ShortF32);
    value
        .serialize(&mut serializer)
        .map_err(std::io::Error::from)
}

/// serde_json's compact formatter, printing every `f64` through [`shortest_f32`] (so an
/// `f64` that is exactly a finite `f32` gets the `f32`'s shortest round-trip digits).
struct ShortF32;

impl serde_json::ser::Formatter for ShortF32 {
    fn write_f64<W: ?Sized + std::io::Write>(
        &mut self,
        writer: &mut W,
        value: f64,
    ) -> std::io::Result<()> {
        let narrow = value as f32;
        if f64::from(narrow) == value && (value == 0.0 || FIXED_BOTH.contains(&value.abs())) {
            // An f32 in the magnitudes both of zmij's layouts print in fixed notation
            // (f32: decimal exponents -6..=12, f64: -5..=15; serde_json prints its f64s with
            // zmij): the f32's shortest digits are those of the f64 nearest them (a
            // decimal of at most 9 digits reads back through f64 unchanged), so printing
            // the f32 is the text `shortest_f32` gives, without formatting it, parsing
            // it back and formatting it again.
            return writer.write_all(zmij::Buffer::new().format_finite(narrow).as_bytes());
        }
        serde_json::ser::CompactFormatter.write_f64(writer, shortest_f32(value))
    }
}

/// The magnitudes printed straight from the `f32` (see `ShortF32::write_f64`), kept clear of
/// both layouts' switches to exponent notation by a decade on each side.
const FIXED_BOTH: std::ops::Range<f64> = 1e-4..1e12;

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use serde_json::json;

    #[test]
    fn widened_f32s_print_short_and_the_rest_is_left_alone() {
        // Panda's finger limit and 2CylinderEngine's bounds, as the issue saw them.
        assert_eq!(
            json!(0.04f32).to_string(),
            "0.03999999910593033",
            "serde_json widens"
        );
        assert_eq!(shortened(json!(0.04f32)).to_string(), "0.04");
        assert_eq!(
            shortened(json!(-373.29351806640625f64)).to_string(),
            "-373.29352"
        );
        // A number that is not an f32 (0.1 in f64) keeps its f64 digits; integers and
        // other values are untouched.
        assert_eq!(shortened(json!(0.1f64)).to_string(), "0.1");
        assert_eq!(
            shortened(json!(0.123456789012f64)).to_string(),
            "0.123456789012"
        );
        let v = shortened(json!({"a": [1, -2, u64::MAX], "b": "0.03999999910593033", "c": null}));
        assert_eq!(
            v.to_string(),
            r#"{"a":[1,-2,18446744073709551615],"b":"0.03999999910593033","c":null}"#
        );
        assert_eq!(shortest_f32(f64::MAX), f64::MAX);
        assert_eq!(shortest_f32(f64::from(f32::MAX)), 3.4028235e38);
        let mut text = Vec::new();
        write(&mut text, &json!([0.04f32, {"x": 1.1f32}])).unwrap();
        assert_eq!(String::from_utf8(text).unwrap(), r#"[0.04,{"x":1.1}]"#);
    }

    proptest! {
        /// Every finite f32 reads back from the text bit for bit.
        #[test]
        fn every_f32_reads_back_the_same(bits in any::<u32>()) {
            let x = f32::from_bits(bits);
            prop_assume!(x.is_finite());
            let text = shortened(json!(x)).to_string();
            let back: f32 = text.parse().unwrap();
            prop_assert_eq!(back.to_bits(), x.to_bits(), "{}", text);
        }

        /// [`write`] prints what [`shortened`] gives for f32s of every magnitude, the
        /// fast path's edges (1e-4, 1e12) and both exponent switches included.
        #[test]
        fn write_matches_shortened_across_magnitudes(exp in -45i32..39, mantissa in 1.0f64..10.0, neg in any::<bool>()) {
            let x = (mantissa * 10f64.powi(exp)) as f32;
            let x = if neg { -x } else { x };
            prop_assume!(x.is_finite());
            for y in [x, f32::from_bits(x.to_bits().wrapping_add(1)), f32::from_bits(x.to_bits().wrapping_sub(1))] {
                let mut text = Vec::new();
                write(&mut text, &json!(y)).unwrap();
                prop_assert_eq!(String::from_utf8(text).unwrap(), shortened(json!(y)).to_string());
            }
        }

        /// [`write`] prints exactly what [`shortened`] gives, for f32s, genuine f64s
        /// and integers alike.
        #[test]
        fn write_prints_what_shortened_gives(bits in any::<u32>(), wide in any::<u64>(), n in any::<i64>()) {
            let x = f32::from_bits(bits);
            let y = f64::from_bits(wide);
            prop_assume!(x.is_finite() && y.is_finite());
            let value = json!({"f32": x, "f64": y, "int": n, "list": [x, y, 0.04f32]});
            let mut text = Vec::new();
            write(&mut text, &value).unwrap();
            prop_assert_eq!(String::from_utf8(text).unwrap(), shortened(value).to_string());
        }
    }
}
