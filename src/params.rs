//! Value parsers for flags: each checks its range and says, in one sentence, what a bad value
//! should have been. A leaf: the flags of every layer (the examples' common flags, each
//! technique's parameter struct) use them.
//!
//! A technique's number parameters are declared with a [`Ranged`] constant beside the field
//! (`value_parser = BLUR, add = BLUR`): its limits, slider step and unit, once. The flag's
//! parser checks them, the panel's slider spans them, `--help` prints them
//! ([`with_ranges`]) and report.json lists them ([`ranges_json`]) — all read that constant.

use std::marker::PhantomData;

use glam::Vec3;

/// A number parameter's limits, step and unit.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Range {
    pub min: f64,
    pub max: f64,
    /// `min` itself is not allowed (a length, a sharpness: greater than 0).
    pub min_exclusive: bool,
    /// `max` itself is not allowed (a fraction below 1).
    pub max_exclusive: bool,
    /// The slider's step (0: continuous). For whole numbers also the values allowed: min,
    /// min + step, … (a PCF kernel's odd sides).
    pub step: f64,
    pub unit: &'static str,
    /// The slider moves logarithmically (values that span decades: sizes, lengths, variances).
    pub logarithmic: bool,
    pub whole: bool,
}

/// A [`Range`] for values of type `T` (`f32` or `u32`): the flag's value parser, and the
/// extension on the clap argument the panel and the report read the range from.
#[derive(Clone, Copy, Debug)]
pub struct Ranged<T> {
    pub range: Range,
    value: PhantomData<fn() -> T>,
}

const fn ranged<T>(range: Range) -> Ranged<T> {
    Ranged { range, value: PhantomData }
}

const BASE: Range = Range {
    min: 0.0,
    max: 0.0,
    min_exclusive: false,
    max_exclusive: false,
    step: 0.0,
    unit: "",
    logarithmic: false,
    whole: false,
};

impl Ranged<u32> {
    /// Whole numbers min, min + step, … up to max.
    pub const fn whole(min: u32, max: u32, step: u32, unit: &'static str) -> Ranged<u32> {
        ranged(Range { min: min as f64, max: max as f64, step: step as f64, unit, whole: true, ..BASE })
    }
}

impl Ranged<f32> {
    /// A number from `min` to `max`, both included; the slider moves in `step`s.
    pub const fn real(min: f64, max: f64, step: f64, unit: &'static str) -> Ranged<f32> {
        ranged(Range { min, max, step, unit, ..BASE })
    }

    /// A number greater than `min`, up to `max`.
    pub const fn above(min: f64, max: f64, step: f64, unit: &'static str) -> Ranged<f32> {
        let r = Ranged::real(min, max, step, unit).range;
        ranged(Range { min_exclusive: true, ..r })
    }

    /// The same range without `max` itself.
    pub const fn below_max(self) -> Ranged<f32> {
        ranged(Range { max_exclusive: true, ..self.range })
    }
}

impl<T> Ranged<T> {
    /// A slider that moves logarithmically.
    pub const fn logarithmic(self) -> Ranged<T> {
        ranged(Range { logarithmic: true, ..self.range })
    }
}

/// A length in scene units, greater than 0 (distances, radii, near and far planes): models
/// come at any scale, so the slider is logarithmic over twelve decades.
pub const LENGTH: Ranged<f32> = Ranged::above(0.0, 1e6, 0.0, "scene units").logarithmic();

impl Range {
    /// The allowed value nearest `v`: clamped into the range (an exclusive end's value itself
    /// is left to `check` to refuse), a whole range's values rounded onto min, min + step, …
    pub fn nearest_allowed(&self, v: f64) -> f64 {
        let v = v.clamp(self.min, self.max);
        if self.whole {
            let step = self.step.max(1.0);
            (self.min + ((v - self.min) / step).round() * step).min(self.max)
        } else {
            v
        }
    }

    /// Why `v` is outside the range, in one sentence; None when it is inside.
    pub fn check(&self, v: f64) -> Option<String> {
        let n = |x: f64| number(x);
        let unit = if self.unit.is_empty() { String::new() } else { format!(" {}", self.unit) };
        if self.min_exclusive && v <= self.min {
            return Some(format!("{} must be greater than {}{unit}", n(v), n(self.min)));
        }
        if v < self.min {
            return Some(if self.min == 0.0 {
                format!("{} must not be negative", n(v))
            } else {
                format!("{} must be at least {}{unit}", n(v), n(self.min))
            });
        }
        if self.max_exclusive && v >= self.max {
            return Some(format!("{} must be below {}{unit}", n(v), n(self.max)));
        }
        if v > self.max {
            return Some(format!("{} must be at most {}{unit}", n(v), n(self.max)));
        }
        if self.whole && self.step > 1.0 && (v - self.min) % self.step != 0.0 {
            let (a, b) = (self.min, self.min + self.step);
            return Some(format!("{} is not one of {}, {}, … {}", n(v), n(a), n(b), n(self.max)));
        }
        None
    }
}

/// `x` as a person writes it: 0.02, 16384, 1e-7 (at the f32 precision the parameters have).
pub fn number(x: f64) -> String {
    // A whole number is printed whole: u32::MAX as 4.2949673e9 was itself refused.
    if x.fract() == 0.0 && x.abs() < 1e15 {
        return format!("{x:.0}");
    }
    // Past float32's reach (1e308 given to a count) the f64 itself, not its f32 "inf".
    if x.is_finite() && (x as f32).is_infinite() {
        return format!("{x:e}");
    }
    let x = x as f32;
    if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e7) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// For `--help`: "0 ≤ x < 1, step 0.01", "0 < x ≤ 1000000, scene units".
impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let low = if self.min_exclusive { "<" } else { "≤" };
        let high = if self.max_exclusive { "<" } else { "≤" };
        write!(f, "{} {low} x {high} {}", number(self.min), number(self.max))?;
        // A whole number's step of 1 says nothing; a step of 2 (odd kernels) does.
        if self.step > 0.0 && (!self.whole || self.step > 1.0) {
            write!(f, ", step {}", number(self.step))?;
        }
        if !self.unit.is_empty() {
            write!(f, ", {}", self.unit)?;
        }
        Ok(())
    }
}

/// The two kinds of number a [`Ranged`] parameter holds.
pub trait RangedValue: Copy + std::fmt::Debug + Send + Sync + 'static {
    fn parse(s: &str) -> Result<Self, String>;
    fn to_f64(self) -> f64;
}

impl RangedValue for f32 {
    fn parse(s: &str) -> Result<f32, String> {
        parse_f32(s)
    }
    /// The decimal the f32 prints as, not its binary value widened: 0.1f32 is
    /// 0.100000001490116 as an f64, which a declared maximum of 0.1 would refuse.
    fn to_f64(self) -> f64 {
        self.to_string().parse().unwrap_or(self as f64)
    }
}

impl RangedValue for u32 {
    fn parse(s: &str) -> Result<u32, String> {
        s.trim().parse().map_err(|_| format!("'{s}' is not a whole number from 0"))
    }
    fn to_f64(self) -> f64 {
        self as f64
    }
}

impl<T: RangedValue> clap::builder::TypedValueParser for Ranged<T> {
    type Value = T;
    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<T, clap::Error> {
        let range = self.range;
        // Through clap's own function parser, so the message reads like every other flag's.
        let check = move |s: &str| -> Result<T, String> {
            // A number the type cannot hold (-1 or 2^32 for a whole number) is out of range,
            // and the range says so ("must be at least 1"), not the parser.
            // An infinity or NaN is not a finite number, whatever the range (issue 42, M1).
            let finite = |f: &f64| f.is_finite();
            let v = T::parse(s)
                .map_err(|e| s.trim().parse::<f64>().ok().filter(finite).and_then(|f| range.check(f)).unwrap_or(e))?;
            range.check(v.to_f64()).map_or(Ok(v), Err)
        };
        check.parse_ref(cmd, arg, value)
    }
}

impl<T: RangedValue> clap::builder::ArgExt for Ranged<T> {}

/// The range an argument was declared with, if any.
pub fn range_of(arg: &clap::Arg) -> Option<Range> {
    arg.get::<Ranged<f32>>().map(|r| r.range).or_else(|| arg.get::<Ranged<u32>>().map(|r| r.range))
}

/// `command` with each ranged argument's range at the end of its help line, and every
/// value free to be negative: `--shadow-size -1` was clap's "unexpected argument '-1'", now
/// the range check's "must be at least 16".
pub fn with_ranges(command: clap::Command) -> clap::Command {
    negative_values_reach_the_checks(command).mut_args(|arg| match range_of(&arg) {
        Some(range) => {
            let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
            arg.help(format!("{help} [{range}]"))
        }
        None => arg,
    })
}

/// Every flag of `command` that takes a value takes a negative number as one, so its own
/// check answers.
pub fn negative_values_reach_the_checks(command: clap::Command) -> clap::Command {
    command.mut_args(|arg| {
        if arg.get_action().takes_values() && !arg.is_positional() {
            if arg.get_id() == "size" {
                // "-1x5" is not a number to clap: let parse_size read it.
                arg.allow_hyphen_values(true)
            } else {
                arg.allow_negative_numbers(true)
            }
        } else {
            arg
        }
    })
}

/// Each ranged argument of `command` by its field name, for report.json.
pub fn ranges_json(command: &clap::Command) -> serde_json::Value {
    let ranges: serde_json::Map<String, serde_json::Value> = command
        .get_arguments()
        .filter_map(|arg| Some((arg.get_id().to_string(), serde_json::to_value(range_of(arg)?).ok()?)))
        .collect();
    serde_json::Value::Object(ranges)
}

/// A choice as the command line spells it (`linear-depth`), for sentences about flags.
pub fn flag_value(v: &impl clap::ValueEnum) -> String {
    v.to_possible_value().map(|p| p.get_name().to_string()).unwrap_or_default()
}

/// WIDTHxHEIGHT, each side from 1 to 16384.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("'{s}' is not a size: write WIDTHxHEIGHT with each side from 1 to 16384, e.g. 1280x720");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?);
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|c| c.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("'{s}' is not X,Y,Z"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("'{s}' is not X,Y,Z with three finite numbers")),
    }
}

pub fn parse_direction(s: &str) -> Result<Vec3, String> {
    let v = parse_vec3(s)?;
    // Scaled by its largest component first: the length of 1e30,-1e30,0 overflows float32.
    let largest = v.abs().max_element();
    (v / largest)
        .try_normalize()
        .filter(|_| largest > 0.0)
        .ok_or_else(|| format!("'{s}' has no direction (it is the zero vector)"))
}

pub fn parse_f32(s: &str) -> Result<f32, String> {
    s.trim().parse::<f32>().ok().filter(|v| v.is_finite()).ok_or_else(|| format!("'{s}' is not a finite number"))
}

pub fn parse_fov(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    (1.0..=170.0).contains(&v).then_some(v).ok_or_else(|| format!("{v} is outside 1..170 degrees"))
}

pub fn parse_crease(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    (0.0..=180.0).contains(&v).then_some(v).ok_or_else(|| format!("{v} is outside 0..180 degrees"))
}

/// A number > 0.
pub fn positive(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    (v > 0.0).then_some(v).ok_or_else(|| format!("{v} must be greater than 0"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_maximum_f32_cannot_hold_exactly_is_still_allowed() {
        const TENTH: Ranged<f32> = Ranged::real(0.0, 0.1, 0.01, "");
        assert!(TENTH.range.check(f32::parse("0.1").unwrap().to_f64()).is_none());
        assert!(TENTH.range.check(f32::parse("0.10001").unwrap().to_f64()).is_some());
    }

    #[test]
    fn sizes() {
        assert_eq!(parse_size("320x180"), Ok((320, 180)));
        assert!(parse_size("0x0").is_err());
        assert!(parse_size("wide").is_err());
        assert!(parse_size("99999x2").is_err());
    }

    #[test]
    fn vectors() {
        assert_eq!(parse_vec3("1,-2,3.5"), Ok(Vec3::new(1.0, -2.0, 3.5)));
        assert!(parse_vec3("1,2").is_err());
        assert!(parse_vec3("1,2,nan").is_err());
        assert!(parse_direction("0,0,0").is_err());
        let huge = parse_direction("1e30,-1e30,0").unwrap();
        assert!((huge - Vec3::new(1.0, -1.0, 0.0).normalize()).length() < 1e-6, "{huge}");
    }
}
