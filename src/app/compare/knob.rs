//! One knob's line search for `compare --tune` (tune.rs): its listed values, then past an
//! end of the list while the best value sits there, within the flag's declared range.

use crate::techniques::Entry;

/// What trying one value of a knob did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Tried {
    /// It scored strictly better than the best so far (it is the best now).
    Better,
    /// It scored no better, or could not be scored.
    NotBetter,
    /// That setting was tried before.
    Before,
    /// The budget is spent; nothing was tried.
    OutOfTime,
}

/// How one knob's search ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum KnobEnd {
    Done,
    /// The best value sits at an end of the knob's declared range.
    AtRangeEnd,
    OutOfTime,
}

/// The knobs' lists stop somewhere; this is how far past an end a search may go.
const PAST_END_STEPS: usize = 12;

/// One knob's line search: its `listed` values, then, while the best value (`start` before
/// any was better) is the lowest or highest value tried, past that end of the list: each step
/// the list's last ratio (or difference, from 0) again, rounded to what the flag takes and
/// clamped to its declared `range`, until a value scores no better. So a list that stops while
/// the score still improves (every hard map's bias at 1024 on the default stage) does not stop
/// the search there.
pub(super) fn search_knob(
    listed: &[f32],
    range: Option<&crate::params::Range>,
    start: Option<f32>,
    mut try_value: impl FnMut(f32) -> Tried,
) -> KnobEnd {
    let mut best = start;
    let mut tried: Vec<f32> = start.into_iter().collect();
    for &v in listed {
        match try_value(v) {
            Tried::OutOfTime => return KnobEnd::OutOfTime,
            Tried::Better => best = Some(v),
            _ => {}
        }
        tried.push(v);
    }
    for _ in 0..PAST_END_STEPS {
        let Some(b) = best else { return KnobEnd::Done };
        let mut sorted = tried.clone();
        sorted.sort_by(f32::total_cmp);
        sorted.dedup();
        if sorted.len() < 2 {
            return KnobEnd::Done;
        }
        let (lo, hi) = (sorted[0], sorted[sorted.len() - 1]);
        let next = if b == hi {
            let prev = sorted[sorted.len() - 2];
            if prev > 0.0 {
                b * (b / prev)
            } else {
                b + (b - prev)
            }
        } else if b == lo {
            let second = sorted[1];
            if b > 0.0 {
                b * (b / second)
            } else {
                return at_end(range, b);
            }
        } else {
            return KnobEnd::Done;
        };
        let next = range.map_or(next, |r| r.nearest_allowed(next as f64) as f32);
        if tried.contains(&next) {
            return at_end(range, b);
        }
        match try_value(next) {
            Tried::OutOfTime => return KnobEnd::OutOfTime,
            Tried::Better => best = Some(next),
            Tried::NotBetter | Tried::Before => return KnobEnd::Done,
        }
        tried.push(next);
    }
    KnobEnd::Done
}

/// Done, or at the range's end if `v` sits there.
fn at_end(range: Option<&crate::params::Range>, v: f32) -> KnobEnd {
    if at_range_end(range, Some(v)) {
        KnobEnd::AtRangeEnd
    } else {
        KnobEnd::Done
    }
}

/// Whether `v` sits at an end of `range` (the score was still improving there).
pub(super) fn at_range_end(range: Option<&crate::params::Range>, v: Option<f32>) -> bool {
    range.zip(v).is_some_and(|(r, v)| v as f64 <= r.min || v as f64 >= r.max)
}

/// The declared range of `entry`'s `--flag`, if it has one.
pub(super) fn entry_range(entry: &Entry, flag: &str) -> Option<crate::params::Range> {
    (entry.flags)().get_arguments().find(|a| a.get_long() == Some(flag)).and_then(crate::params::range_of)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs [`search_knob`] on a made-up score; returns (best value, every value tried, end).
    fn line_search(
        listed: &[f32],
        range: crate::params::Range,
        start: f32,
        score: impl Fn(f32) -> f32,
    ) -> (f32, Vec<f32>, KnobEnd) {
        let (mut best, mut tried) = ((start, score(start)), Vec::new());
        let end = search_knob(listed, Some(&range), Some(start), |v| {
            tried.push(v);
            if score(v) < best.1 {
                best = (v, score(v));
                Tried::Better
            } else {
                Tried::NotBetter
            }
        });
        (best.0, tried, end)
    }

    #[test]
    fn a_knob_whose_best_lies_past_its_list_is_found() {
        use crate::techniques::depth_map::BIAS_CONSTANT;
        // The hard maps' bias list stops at 1024; a score best at 20000 units.
        let listed = [0.0, 4.0, 16.0, 64.0, 256.0, 1024.0];
        let (best, tried, end) = line_search(&listed, BIAS_CONSTANT.range, 4.0, |v| (v.max(1.0) / 20000.0).ln().abs());
        assert_eq!(best, 16384.0, "tried {tried:?}");
        assert_eq!(&tried[6..], &[4096.0, 16384.0, 65536.0], "the list's last ratio (4) again, until no better");
        assert_eq!(end, KnobEnd::Done);
        // Still improving at the declared range's end (1e6): the search stops there and says so.
        let (best, tried, end) = line_search(&listed, BIAS_CONSTANT.range, 4.0, |v| -v);
        assert_eq!(best, 1e6, "tried {tried:?}");
        assert_eq!(end, KnobEnd::AtRangeEnd);
        // Below the list: a best at its first value goes down by the same ratio.
        let (best, tried, _) = line_search(&[1e-5, 3e-5, 1e-4], BIAS_CONSTANT.range, 1e-4, |v| (v / 1e-7).ln().abs());
        assert!((best - 1e-7).abs() < 3e-8, "best {best}, tried {tried:?}");
        // A whole number with a step (an odd kernel) steps onto allowed values.
        let kernel = crate::params::Ranged::whole(1, 15, 2, "").range;
        let (best, tried, _) = line_search(&[3.0, 5.0, 7.0, 9.0], kernel, 3.0, |v| (v - 13.0).abs());
        assert_eq!(best, 13.0, "tried {tried:?}");
        assert!(tried.iter().all(|v| v % 2.0 == 1.0), "{tried:?}");
        // A best inside the list stays where it is: nothing past either end is tried.
        let (best, tried, end) = line_search(&listed, BIAS_CONSTANT.range, 4.0, |v| (v - 64.0).abs());
        assert_eq!((best, tried.len(), end), (64.0, listed.len(), KnobEnd::Done));
    }
}
