//! One parameter table: every number parameter of every technique carries one declared range
//! (`shadowlab::params::Ranged`), and what reads it agrees — the flag's parser accepts the
//! range's ends and refuses just past them, the default lies inside, the panel gives it a
//! slider over that range, `--help` prints it and report.json lists it.

mod common;

use std::any::TypeId;

use shadowlab::app::ui::{FieldKind, ParamPanel};
use shadowlab::params::{range_of, Range};
use shadowlab::techniques::REGISTRY;

/// Does `command` accept `--long value`?
fn accepts(command: &clap::Command, long: &str, value: String) -> bool {
    command.clone().try_get_matches_from([format!("--{long}"), value]).is_ok()
}

/// Numbers just inside and just outside `range`'s ends: (value, accepted?).
fn probes(range: &Range) -> Vec<(f64, bool)> {
    // Whole numbers step from one allowed value to the next (a kernel's odd sides), and one
    // past an end; real numbers move by a thousandth of the range.
    let (inside, outside) = if range.whole {
        (range.step.max(1.0), 1.0)
    } else {
        ((range.max - range.min) * 1e-3, (range.max - range.min) * 1e-3)
    };
    let mut p = vec![
        (range.min, !range.min_exclusive),
        (range.max, !range.max_exclusive),
        (range.min + inside, true),
        (range.max - inside, true),
        (range.max + outside, false),
    ];
    if !range.whole || range.min > 0.0 {
        p.push((range.min - outside, false));
    }
    if range.whole && range.step > 1.0 {
        p.push((range.min + 1.0, false));
    }
    // u32::MAX + 1 does not parse as a u32 at all: refused either way.
    p
}

fn write(range: &Range, v: f64) -> String {
    if range.whole {
        format!("{}", v as i64)
    } else {
        format!("{}", v as f32)
    }
}

#[test]
fn every_number_parameter_has_a_range_its_parser_keeps() {
    let mut checked = 0;
    for entry in REGISTRY {
        let command = (entry.flags)();
        assert!(command.clone().try_get_matches_from(Vec::<String>::new()).is_ok(), "{}: defaults", entry.name);
        for arg in command.get_arguments() {
            let long = arg.get_long().unwrap_or_default();
            let number =
                [TypeId::of::<f32>(), TypeId::of::<u32>()].iter().any(|t| arg.get_value_parser().type_id() == *t);
            let Some(range) = range_of(arg) else {
                assert!(!number, "{}: --{long} is a number without a declared range", entry.name);
                continue;
            };
            assert!(number, "{}: --{long} has a range but does not parse numbers", entry.name);
            for (v, ok) in probes(&range) {
                let text = write(&range, v);
                assert_eq!(
                    accepts(&command, long, text.clone()),
                    ok,
                    "{}: --{long} {text} against [{range}]",
                    entry.name
                );
            }
            for default in arg.get_default_values() {
                let d: f64 = default.to_str().unwrap().parse().unwrap();
                assert!(range.check(d).is_none(), "{}: --{long}'s default {d} is outside [{range}]", entry.name);
            }
            let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
            assert!(help.ends_with(&format!("[{range}]")), "{}: --{long}'s help lacks its range: {help}", entry.name);
            checked += 1;
        }
    }
    // The 28 entries' ranged flags together (measured: 162), so the loop cannot pass empty.
    assert!(checked >= 162, "only {checked} ranged flags checked");
}

/// The panel's sliders are the declared ranges.
#[test]
fn the_panel_slides_each_number_over_its_range() {
    for entry in REGISTRY {
        let command = (entry.flags)();
        let defaults = command.clone().try_get_matches_from(Vec::<String>::new()).unwrap();
        let panel = ParamPanel::from_command(entry.name, &command, &defaults);
        for field in &panel.fields {
            let arg = command.get_arguments().find(|a| a.get_long() == Some(field.long.as_str())).unwrap();
            match (&field.kind, range_of(arg)) {
                (FieldKind::Number { range, optional }, Some(declared)) => {
                    assert_eq!(*range, declared, "{}: --{}", entry.name, field.long);
                    assert_eq!(*optional, field.value.is_empty(), "{}: --{}", entry.name, field.long);
                }
                (kind, None) => assert!(!matches!(kind, FieldKind::Number { .. }), "{}: --{}", entry.name, field.long),
                (kind, Some(_)) => panic!("{}: --{} is ranged but shows as {kind:?}", entry.name, field.long),
            }
        }
    }
}

/// report.json lists each ranged parameter beside `params`, with the same limits.
#[test]
fn the_report_lists_the_ranges() {
    let _lock = common::gl_lock();
    let out = std::env::temp_dir().join(format!("shadowlab-params-{}", std::process::id()));
    let (code, log) =
        common::run_example("vsm", &["--size", "64x36", "--shadow-size", "64", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{log}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    let ranges = &report["param_ranges"];
    let command = REGISTRY.iter().find(|e| e.name == "vsm").map(|e| (e.flags)()).unwrap();
    let declared: Vec<_> =
        command.get_arguments().filter_map(|a| Some((a.get_id().to_string(), range_of(a)?))).collect();
    assert_eq!(ranges.as_object().map(|o| o.len()), Some(declared.len()), "{ranges}");
    for (id, range) in declared {
        assert!(report["params"].get(&id).is_some(), "{id} is ranged but not in params");
        assert_eq!(ranges[&id]["max"], range.max, "{id}");
        assert_eq!(ranges[&id]["unit"], range.unit, "{id}");
    }
    assert_eq!(ranges["bleed_reduction"]["max_exclusive"], true);
}
