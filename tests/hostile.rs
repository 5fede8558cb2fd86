//! Hostile input, round two (issue 28): one row per case, so the next one is a line to add.
//! Each row names the example, its flags (`{dir}` is the row's own scratch folder), the files
//! it plants there, and what must happen: refused with one sentence containing a phrase
//! (exit ≠ 0), or a run that finishes (exit 0, within the hang guard) and says a phrase.
//! Never a panic, never a hang.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::Duration;

/// A file a row plants in its folder before the run.
enum Plant {
    Text(&'static str, &'static str),
    /// A named pipe: reading it blocks forever.
    Fifo(&'static str),
    /// A symbolic link to `target`.
    Link(&'static str, &'static str),
    /// A sparse file of `size` bytes: reading it whole takes all memory.
    Sparse(&'static str, u64),
    /// A face that comes back to the same three corners, `corners` long.
    Revisiting(&'static str, usize),
    Folder(&'static str),
    /// The output folder `out`, locked by this test as a run writing into it would be.
    HeldLock,
    /// One triangle in an object whose name is `chars` long.
    LongName(&'static str, usize),
    /// These bytes as they are.
    Raw(&'static str, &'static [u8]),
    /// The text in UTF-16, little-endian or not, with a byte-order mark or not.
    Utf16(&'static str, &'static str, bool, bool),
    /// A `v` line of this many bytes.
    LongLine(&'static str, usize),
    /// A flat grid of n × n quads (2n² triangles).
    Grid(&'static str, usize),
}

enum Expect {
    /// Exit ≠ 0, one "error:" sentence containing the phrase.
    Refused(&'static str),
    /// Exit 0 (within the hang guard); the output contains the phrase ("" for none).
    Runs(&'static str),
    /// Exit 0, and report.json has nothing at this JSON pointer.
    ReportWithout(&'static str),
}

struct Case {
    name: &'static str,
    example: &'static str,
    args: &'static [&'static str],
    plant: &'static [Plant],
    env: &'static [(&'static str, &'static str)],
    expect: Expect,
}

use Expect::{Refused, ReportWithout, Runs};
use Plant::{Fifo, Folder, Grid, HeldLock, Link, LongLine, LongName, Raw, Revisiting, Sparse, Text, Utf16};

/// The memory budget the rows of item 5 run under.
const MIB_4096: (&str, &str) = ("SHADOWLAB_MAX_MEMORY_MIB", "4096");

/// A row: the case's name, the example and its flags, what is planted, the environment, and
/// what must happen.
const fn case(
    name: &'static str,
    example: &'static str,
    args: &'static [&'static str],
    plant: &'static [Plant],
    env: &'static [(&'static str, &'static str)],
    expect: Expect,
) -> Case {
    Case { name, example, args, plant, env, expect }
}

/// A row with nothing planted: refused with `phrase`.
const fn refused(
    name: &'static str,
    example: &'static str,
    args: &'static [&'static str],
    phrase: &'static str,
) -> Case {
    case(name, example, args, &[], &[], Refused(phrase))
}

const ONE_TRIANGLE_WITH: &str = "mtllib m.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

// One case a line: the table is read down its rows.
#[rustfmt::skip]
const CASES: &[Case] = &[
    // 1. Material lines tobj panicked on (its lib.rs:783): the file and the line are named.
    case("obj one outlier vertex", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 1e38 0 0\nf 1 2 3\nf 2 4 3\nf 1 2 5\n")], &[], Runs("one vertex, at (1.00e38, 0.000, 0.000), sets the model's size")),
    // Issue 42, M4: the format's grey (g and b default to r) is read, not refused; every
    // statement tobj refuses is named by its line; UTF-16 and binary libraries are told apart.
    case("mtl Kd 1, the format's grey", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", ONE_TRIANGLE_WITH), Text("m.mtl", "newmtl a\nKd 1\n")], &[], Runs("")),
    case("mtl Kd xyz", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", ONE_TRIANGLE_WITH), Text("m.mtl", "newmtl a\nKd xyz 0.4 0.4 0.4\n")], &[], Runs("")),
    case("mtl Kd spectral", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", ONE_TRIANGLE_WITH), Text("m.mtl", "newmtl a\nKd spectral steel.rfl\n")], &[], Runs("line 2: the spectral colour Kd is not read")),
    case("mtl Ns with no value", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", ONE_TRIANGLE_WITH), Text("m.mtl", "newmtl a\nKd 1 1 1\nNs\n")], &[], Refused("line 3: 'Ns' is a statement tobj cannot read")),
    case("mtl d x", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", ONE_TRIANGLE_WITH), Text("m.mtl", "newmtl a\nd x\n")], &[], Refused("line 2: 'd x'")),
    case("mtl illum abc", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", ONE_TRIANGLE_WITH), Text("m.mtl", "newmtl a\n\nillum abc\n")], &[], Refused("line 3: 'illum abc'")),
    case("mtl in UTF-16", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", ONE_TRIANGLE_WITH), Utf16("m.mtl", "newmtl a\nKd 0.5 0.5 0.5\n", true, true)], &[], Runs("")),
    case("mtl binary", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", ONE_TRIANGLE_WITH), Raw("m.mtl", b"\x00\x01\x02\x03newmtl")], &[], Refused("binary file, not text")),
    // M5: a UTF-8 byte-order mark, UTF-16 and a line no statement is.
    case("obj with a UTF-8 BOM", "point_shadows", &["--scene", "{dir}/t.obj"], &[Raw("t.obj", b"\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")], &[], Runs("")),
    case("obj in UTF-16LE with a BOM", "point_shadows", &["--scene", "{dir}/t.obj"], &[Utf16("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", true, true)], &[], Runs("")),
    case("obj in UTF-16BE, no BOM", "point_shadows", &["--scene", "{dir}/t.obj"], &[Utf16("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", false, false)], &[], Runs("")),
    case("obj with a 2 MiB v line", "point_shadows", &["--scene", "{dir}/t.obj"], &[LongLine("t.obj", 2 << 20)], &[], Refused("line 1: a 'v' statement 2048 KiB long")),
    case("mtl Kd 0.5 0.5", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", ONE_TRIANGLE_WITH), Text("m.mtl", "newmtl a\nKd 0.5 0.5\n")], &[], Refused("the colour Kd needs three numbers")),
    case("mtl Ka 1", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", ONE_TRIANGLE_WITH), Text("m.mtl", "newmtl a\nKa 1\n")], &[], Runs("")),
    case("mtl Ks 0.1 0.2", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", ONE_TRIANGLE_WITH), Text("m.mtl", "newmtl a\nKs 0.1 0.2\n")], &[], Refused("the colour Ks needs three numbers")),
    case("mtl empty Kd", "point_shadows", &["--scene", "{dir}/t.obj"], &[Text("t.obj", ONE_TRIANGLE_WITH), Text("m.mtl", "newmtl a\nKd\n")], &[], Refused("m.mtl is not a valid material library (.mtl): line 2")),
    // 2. A shadow distance at or inside the camera's near plane panicked "min > max".
    case("cascades distance 1", "cascaded_shadows", &["--shadow-distance", "1"], &[], &[], Runs("is inside the camera's near plane")),
    case("cascades distance 5.9, stable", "cascaded_shadows", &["--shadow-distance", "5.9", "--fit", "stable"], &[], &[], Runs("is inside the camera's near plane")),
    case("cascades distance 3, tight", "cascaded_shadows", &["--shadow-distance", "3", "--partition", "tight"], &[], &[], Runs("is inside the camera's near plane")),
    case("cascades distance 3, depth", "cascaded_shadows", &["--shadow-distance", "3", "--split-range", "depth"], &[], &[], Runs("is inside the camera's near plane")),
    // 3. A face revisiting three corners took 235 s at 10,000 corners; 600k never finished.
    case("revisiting face, 10k corners", "point_shadows", &["--scene", "{dir}/r.obj"], &[Revisiting("r.obj", 10_000)], &[], Runs("")),
    case("revisiting face, 600k corners", "point_shadows", &["--scene", "{dir}/r.obj"], &[Revisiting("r.obj", 600_000)], &[], Runs("")),
    // 4. What is not a regular file blocked forever or grew past 4.9 GB.
    case("scene is a named pipe", "point_shadows", &["--scene", "{dir}/pipe.obj"], &[Fifo("pipe.obj")], &[], Refused("is not a regular file (a folder, a pipe or a device)")),
    case("scene links to /dev/zero", "point_shadows", &["--scene", "{dir}/zero.obj"], &[Link("zero.obj", "/dev/zero")], &[], Refused("is not a regular file")),
    case("scene links to /dev/urandom", "esm", &["--scene", "{dir}/random.obj"], &[Link("random.obj", "/dev/urandom")], &[], Refused("is not a regular file")),
    case("scene is an 8 GB sparse file", "point_shadows", &["--scene", "{dir}/sparse.obj"], &[Sparse("sparse.obj", 8 << 30)], &[], Refused("it is 8192 MiB, more than the 1024 MiB an .obj may be here")),
    case("scene is a folder", "point_shadows", &["--scene", "{dir}/folder.obj"], &[Folder("folder.obj")], &[], Refused("is not a regular file")),
    // 7 (part). A flag that changes nothing in this run is refused.
    case("reference samples, hard reference", "point_shadows", &["--reference", "--reference-samples", "256"], &[], &[], Refused("--reference-samples changes nothing here: it sets the rays per pixel of a soft reference")),
    case("reference samples, no reference", "ssao", &["--reference-samples", "16"], &[], &[], Refused("this run traces neither")),
    refused("esm's C, cascades --filter pcf", "cascaded_shadows", &["--c", "40"], "--c changes nothing here: it is ESM's C and --filter is pcf"),
    refused("vsm's floor, cascades --filter esm", "cascaded_shadows", &["--filter", "esm", "--min-variance", "1e-5"], "--min-variance changes nothing here"),
    refused("vsm's bleed, cascades --filter pcf", "cascaded_shadows", &["--bleed-reduction", "0.3"], "--bleed-reduction changes nothing here"),
    refused("moment blur, cascades --filter nearest", "cascaded_shadows", &["--filter", "nearest", "--blur", "3"], "--blur changes nothing here"),
    refused("split ends out of order", "cascaded_shadows", &["--split-at", "10,5,20,30"], "each cascade must end past the one before, and 5 follows 10"),
    refused("split ends not depths", "cascaded_shadows", &["--split-at", "10,x,20,30"], "'x' is not a positive view depth"),
    refused("split ends one per cascade", "cascaded_shadows", &["--split-at", "10,20", "--cascades", "5"], "--split-at gives 2 cascade ends and --cascades is 5"),
    refused("λ with fixed splits", "cascaded_shadows", &["--split-at", "1,2,5,9", "--lambda", "0.5"], "--lambda changes nothing here: --split-at fixes"),
    refused("taps of prefiltered cascades", "cascaded_shadows", &["--filter", "vsm", "--kernel", "3"], "--kernel changes nothing here"),
    refused("lambda, log splits", "cascaded_shadows", &["--split", "log", "--lambda", "0.5"], "--lambda changes nothing here"),
    refused("pcf kernel, hardware filter", "pcf", &["--kernel", "3"], "--kernel changes nothing here: it shapes grid PCF's N×N taps (F6) and --filter is hardware"),
    refused("pcf taps, nearest filter", "pcf", &["--filter", "nearest", "--taps", "nearest"], "--taps changes nothing here"),
    refused("pcf plane bias, linear depth", "pcf", &["--filter", "linear-depth", "--plane-bias", "false"], "--plane-bias changes nothing here"),
    refused("snap with the scene fit", "directional_shadows", &["--fit", "scene", "--snap"], "--snap changes nothing here: --fit scene boxes the whole scene"),
    refused("--timing in bench", "bench", &["--quick", "--timing", "frame"], "--timing changes nothing here: bench times each pass, and with --peer also each frame whole"),
    refused("--timing in the viewer", "pcf", &["--window", "--timing", "frame"], "--timing changes nothing here: the viewer's panel times each pass"),
    refused("bias: the slope factor, constant method", "bias", &["--method", "constant", "--bias-slope", "2"], "--bias-slope changes nothing here: it is the slope method's glPolygonOffset factor and --method is constant"),
    refused("bias: polygon offset units, receiver-side method", "bias", &["--method", "adaptive", "--bias-constant", "8"], "--bias-constant changes nothing here: it is glPolygonOffset's units, and --method adaptive biases the receiver"),
    refused("bias: the normal offset, receiver plane", "bias", &["--method", "receiver-plane", "--normal-offset", "2"], "--normal-offset changes nothing here"),
    refused("bias: epsilon, slope method", "bias", &["--epsilon", "4"], "--epsilon changes nothing here"),
    refused("bias: negative normal offset", "bias", &["--method", "normal-offset", "--normal-offset", "-1"], "-1 must not be negative"),
    refused("shadow distance with the scene fit", "pcf", &["--fit", "scene", "--shadow-distance", "10"], "--shadow-distance changes nothing here"),
    refused("lispsm n, uniform", "psm", &["--variant", "uniform", "--lispsm-n", "2"], "--lispsm-n changes nothing here"),
    refused("pullback, lispsm", "psm", &["--variant", "lispsm", "--pullback", "2"], "--pullback changes nothing here"),
    refused("move-by without --move", "ao_bake", &["--move-by", "1,0,0"], "--move-by changes nothing here"),
    refused("light-pos and light-dir", "point_shadows", &["--light-pos", "0,5,0", "--light-dir", "0,-1,0"], "--light-dir changes nothing here: --light-pos already places"),
    refused("pcss point light, light angle", "pcss", &["--light-pos", "0,5,0", "--light-angle", "3"], "--light-angle changes nothing here"),
    refused("pcss directional light, light size", "pcss", &["--light-size", "0.3"], "--light-size changes nothing here"),
    refused("near floor with near", "point_shadows", &["--near", "0.5", "--near-floor", "0.2"], "--near-floor changes nothing here"),
    refused("raw on a built-in stage", "point_shadows", &["--raw"], "--raw changes nothing here: it is for a loaded model"),
    refused("no-ground on a built-in stage", "esm", &["--no-ground"], "--no-ground changes nothing here"),
    refused("crease on a built-in stage", "vsm", &["--crease", "30"], "--crease changes nothing here"),
    refused("path with one frame", "directional_shadows", &["--path", "orbit"], "--path changes nothing here"),
    // Issue 42, S6–S8: the idle-flag rule in every program (directional_shadows --fit scene
    // --axes tight is not idle: the tight axes turn the scene's box, measured different axes).
    refused("pcf plane bias, one tap", "pcf", &["--filter", "grid", "--kernel", "1", "--plane-bias", "false"], "--plane-bias changes nothing here: with --kernel 1"),
    refused("evsm c-neg, two components", "evsm", &["--components", "2", "--c-neg", "3"], "--c-neg changes nothing here"),
    refused("vsm snap, scene fit", "vsm", &["--fit", "scene", "--snap"], "--snap changes nothing here"),
    refused("pcss shadow distance, scene fit", "pcss", &["--fit", "scene", "--shadow-distance", "5"], "--shadow-distance changes nothing here"),
    refused("one cascade, blend band", "cascaded_shadows", &["--cascades", "1", "--blend-band", "0.2"], "--blend-band changes nothing here: with --cascades 1"),
    refused("one cascade, lambda", "cascaded_shadows", &["--cascades", "1", "--lambda", "0.3"], "--lambda changes nothing here"),
    refused("one cascade, split", "cascaded_shadows", &["--cascades", "1", "--split", "log"], "--split changes nothing here"),
    refused("tight partition, fit", "cascaded_shadows", &["--partition", "tight", "--fit", "tight"], "--fit changes nothing here: --partition tight"),
    refused("point fit with --far", "point_shadows", &["--fit", "vertices", "--far", "20"], "--fit changes nothing here"),
    refused("soft reference and --reference", "point_shadows", &["--reference-soft", "0.1", "--reference"], "--reference changes nothing here: --reference-soft"),
    refused("AO with a soft reference", "ssao", &["--reference-soft", "0.2"], "--reference-soft changes nothing here: an AO technique's reference"),
    refused("bench --quick --size", "bench", &["--quick", "--size", "320x180"], "--size changes nothing here: --quick"),
    refused("bench --reference", "bench", &["--quick", "--reference"], "--reference changes nothing here"),
    refused("bench --light-dir", "bench", &["--quick", "--light-dir", "0,-1,0"], "--light-dir changes nothing here"),
    refused("bench --ui", "bench", &["--quick", "--ui"], "--ui changes nothing here"),
    refused("bench --peer --techniques", "bench", &["--peer", "--quick", "--techniques", "esm"], "--techniques changes nothing here: --peer"),
    refused("bench --peer --eye", "bench", &["--peer", "--quick", "--eye", "1,2,3"], "--eye changes nothing here"),
    refused("compare --reference", "compare", &["--reference"], "--reference changes nothing here: compare scores"),
    refused("compare --ui", "compare", &["--ui"], "--ui changes nothing here"),
    refused("compare --path", "compare", &["--path", "orbit", "--frames", "2"], "--path changes nothing here"),
    refused("compare point light, light-dir", "compare", &["--light", "point", "--light-dir", "0,-1,0"], "--light-dir changes nothing here"),
    refused("compare directional light, light-pos", "compare", &["--light", "directional", "--light-pos", "0,4,0"], "--light-pos changes nothing here"),
    // M6: a cache folder Mesa cannot make: the run's own sentence comes first, not Mesa's.
    case("a cache home that cannot be made", "point_shadows", &["--near", "50"], &[], &[("XDG_CACHE_HOME", "/dev/null/cache"), ("HOME", "/dev/null/home")], Refused("--near 50 puts every face's near plane past the whole scene")),
    // S2/S10: values inside their ranges that take every shadow are said (a sparse trace of
    // the truth after the frames), and a plain frame is not warned about.
    case("point light's far short of the casters", "point_shadows", &["--far", "3"], &[], &[], Runs("warning: this frame has lost its shadows")),
    case("esm blurred 32 texels", "esm", &["--blur", "32", "--shadow-size", "256"], &[], &[], Runs("warning: this frame has lost its shadows")),
    case("vsm floor 1", "vsm", &["--min-variance", "1"], &[], &[], Runs("warning: this frame has lost its shadows")),
    case("slope bias 100", "directional_shadows", &["--bias-slope", "100"], &[], &[], Runs("warning: this frame has lost its shadows")),
    case("psm shadow distance 0.5", "psm", &["--shadow-distance", "0.5"], &[], &[], Runs("warning: this frame has lost its shadows")),
    case("convolution attenuation 100", "convolution_shadows", &["--attenuation", "100"], &[], &[], Runs("warning: this frame has lost its shadows")),
    case("lost shadows read from --reference's truth", "point_shadows", &["--far", "3", "--reference"], &[], &[], Runs("warning: this frame has lost its shadows")),
    case("a plain run with --reference keeps its shadows", "point_shadows", &["--reference"], &[], &[], ReportWithout("/lost_shadows")),
    case("a plain point light keeps its shadows", "point_shadows", &[], &[], &[], ReportWithout("/lost_shadows")),
    case("plain esm keeps its shadows", "esm", &["--shadow-size", "256"], &[], &[], ReportWithout("/lost_shadows")),
    case("plain vsm keeps its shadows", "vsm", &[], &[], &[], ReportWithout("/lost_shadows")),
    case("plain psm keeps its shadows", "psm", &[], &[], &[], ReportWithout("/lost_shadows")),
    case("plain convolution keeps its shadows", "convolution_shadows", &[], &[], &[], ReportWithout("/lost_shadows")),
    case("plain directional keeps its shadows", "directional_shadows", &[], &[], &[], ReportWithout("/lost_shadows")),
    // H1: a bake says how long it takes, and one past an hour is refused before it starts.
    case("a bake of hours", "ao_bake", &["--scene", "{dir}/grid.obj", "--samples", "4096"], &[Grid("grid.obj", 400)], &[], Refused("past the hour a bake may take")),
    // M7: a window with no display: one sentence, no path into the crate registry.
    case("a window with no display", "point_shadows", &["--ui", "--window", "--frames", "1"], &[], &[("DISPLAY", ""), ("WAYLAND_DISPLAY", "")], Refused("--window needs a display, and none is set")),
    refused("scenario --timing", "compare", &["--scenario", "acne", "--timing", "frame"], "--timing changes nothing here: --scenario acne"),
    case("compare --shadow-size with an AO entry", "compare", &["--techniques", "ssao:crytek,esm", "--shadow-size", "128", "--frames", "1"], &[], &[], Runs("AO MAE")),
    case("compare, every entry over the memory budget", "compare", &["--techniques", "esm,vsm", "--frames", "1"], &[], &[("SHADOWLAB_MAX_MEMORY_MIB", "0")], Refused("every entry failed, nothing to compare")),
    // B1: a run whose experiments' variants would pass the budget is refused before its first frame.
    case("esm's variants past the budget", "esm", &["--shadow-size", "2048"], &[], &[("SHADOWLAB_MAX_MEMORY_MIB", "150")], Refused("a second esm of this map size, which the example's experiments build")),
    case("bench, every run over the memory budget", "bench", &["--quick"], &[], &[("SHADOWLAB_MAX_MEMORY_MIB", "0")], Refused("nothing was measured; the first:")),
    refused("C -inf", "esm", &["--c", "-inf"], "'-inf' is not a finite number"),
    refused("C -nan", "esm", &["--c", "-NaN"], "'-NaN' is not a finite number"),
    refused("shadow size -inf", "pcf", &["--shadow-size", "-inf"], "'-inf' is not a whole number"),
    refused("fov -inf", "vsm", &["--fov", "-inf"], "'-inf' is not a finite number"),
    refused("compare soft angle -inf", "compare", &["--soft-angle", "-infinity"], "'-infinity' is not a finite number"),
    refused("eye so far the scene is under a pixel", "psm", &["--eye", "1e4,1e4,1e4"], "sees the scene"),
    refused("camera far plane before the scene", "point_shadows", &["--camera-far", "0.5"], "--camera-far 0.5 ends before the scene"),
    refused("target 1e30", "point_shadows", &["--target", "1e30,0,0"], "--target at 1e30"),
    refused("lecture --only empty", "lecture", &["--only", ""], "--only \"\" names an empty section id"),
    refused("lecture --only a comma", "lecture", &["--only", ","], "--only \",\" names an empty section id"),
    refused("lecture --only a trailing comma", "lecture", &["--only", "V7,"], "names an empty section id"),
    refused("compare techniques across a line break", "compare", &["--techniques", "esm\nvsm"], "unknown technique 'esm\\nvsm'"),
    case("memory budget 'lots'", "point_shadows", &[], &[], &[("SHADOWLAB_MAX_MEMORY_MIB", "lots")], Refused("SHADOWLAB_MAX_MEMORY_MIB is \"lots\": give the memory budget as a whole number of MiB")),
    case("memory budget -5", "esm", &[], &[], &[("SHADOWLAB_MAX_MEMORY_MIB", "-5")], Refused("SHADOWLAB_MAX_MEMORY_MIB is \"-5\"")),
    case("memory budget 4096.5", "compare", &[], &[], &[("SHADOWLAB_MAX_MEMORY_MIB", "4096.5")], Refused("SHADOWLAB_MAX_MEMORY_MIB is \"4096.5\"")),
    case("memory budget 1e23", "bench", &["--quick"], &[], &[("SHADOWLAB_MAX_MEMORY_MIB", "1e23")], Refused("SHADOWLAB_MAX_MEMORY_MIB is \"1e23\"")),
    case("memory budget empty", "lecture", &["--quick"], &[], &[("SHADOWLAB_MAX_MEMORY_MIB", "")], Refused("SHADOWLAB_MAX_MEMORY_MIB is \"\"")),
    case("memory budget past 2^40 MiB", "vsm", &[], &[], &[("SHADOWLAB_MAX_MEMORY_MIB", "2199023255552")], Refused("from 0 to 1099511627776")),
    refused("lecture --quick with only slow sections", "lecture", &["--quick", "--only", "V7"], "--quick runs only the sections that take seconds, and none of --only V7 is one"),
    refused("compare scenario at 1x1", "compare", &["--scenario", "acne", "--size", "1x1"], "--size 1x1 is too small for a scenario"),
    refused("compare scenario at 4x4", "compare", &["--scenario", "acne", "--size", "4x4"], "give at least 64x36"),
    refused("compare every scenario at 2x2", "compare", &["--scenario", "all", "--size", "2x2"], "--size 2x2 is too small for a scenario"),
    refused("compare scenario with scene", "compare", &["--scenario", "acne", "--scene", "large"], "--scene changes nothing here: --scenario acne stages its own"),
    refused("compare scenario with techniques", "compare", &["--scenario", "soft", "--techniques", "esm"], "--techniques changes nothing here"),
    refused("compare soft angle, no soft", "compare", &["--no-soft", "--soft-angle", "3"], "--soft-angle changes nothing here"),
    refused("compare soft angle, reference soft", "compare", &["--reference-soft", "2", "--soft-angle", "3"], "--soft-angle changes nothing here"),
    refused("compare tune budget, no tune", "compare", &["--tune-budget", "10"], "--tune-budget changes nothing here: it is --tune's time"),
    refused("compare tune in the viewer", "compare", &["--tune", "--window"], "--tune changes nothing here: the viewer compares"),
    refused("compare tune with a scenario", "compare", &["--scenario", "acne", "--tune"], "--tune changes nothing here: --scenario acne stages"),
    refused("compare tune budget of zero", "compare", &["--tune", "--tune-budget", "0"], "--tune-budget"),
    // 8. In-range numbers that blanked the result: the ranges end where the technique still
    // works (measured: see each check's comment), or the run says what went wrong.
    refused("camera near 1e-6", "point_shadows", &["--camera-near", "1e-6"], "times nearer than the camera's far plane"),
    refused("point near 1e-6", "point_shadows", &["--near", "1e-6"], "times nearer than the faces' far plane"),
    refused("point near 10", "point_shadows", &["--near", "10"], "--near 10 puts every face's near plane past the whole scene"),
    refused("point near floor 9", "point_shadows", &["--near-floor", "9"], "--near-floor 9 puts every face's near plane past"),
    refused("point soft reference 1e30", "point_shadows", &["--reference-soft", "1e30"], "is a sphere light that reaches the scene"),
    refused("directional soft reference 720", "directional_shadows", &["--reference-soft", "720"], "is a cone of 720° around a directional light"),
    refused("lispsm n 1e-6", "psm", &["--variant", "lispsm", "--lispsm-n", "1e-6"], "is under a hundredth of n_opt"),
    refused("esm C 1e-30", "esm", &["--c", "1e-30"], "1e-30 must be at least 5"),
    refused("bake moved 1e30", "ao_bake", &["--move", "boxes", "--move-by", "1e30,0,0"], "more than 10 times the scene's size"),
    // 10. Nulls and figures that were not what they said.
    refused("pcss light sphere around the scene", "pcss", &["--light-pos", "0,5,0", "--light-size", "10000"], "is a sphere light that reaches the scene"),
    refused("pcss hierarchical search for a point light", "pcss", &["--light-pos", "0,5,0", "--blocker-search", "hierarchical"], "--blocker-search hierarchical is for a directional light"),
    case("no shadow timer without a shadow pass", "ssao", &[], &[], &[], ReportWithout("/gpu_timer_ms/shadow")),
    case("no shadow timer for baked AO", "ao_bake", &[], &[], &[], ReportWithout("/gpu_timer_ms/shadow")),
    case("compare's help gives its own default frames", "compare", &["--help"], &[], &[], Runs("[default: 5]")),
    // 5. Sizes inside the ranges past the memory budget: refused before allocating, with the
    // figure (the budget pinned so that the rows mean the same on any machine).
    case("esm 16384 past the budget", "esm", &["--shadow-size", "16384"], &[], &[MIB_4096], Refused("would take 8192 MiB beside the 0 MiB already held, past this run's memory budget of 4096 MiB")),
    case("directional 16384 past the budget", "directional_shadows", &["--shadow-size", "16384"], &[], &[MIB_4096], Refused("a 16384² depth map and its readback would take 6144 MiB")),
    case("convolution 8192 past the budget", "convolution_shadows", &["--shadow-size", "8192"], &[], &[MIB_4096], Refused("past this run's memory budget of 4096 MiB")),
    case("cube 16384 past the budget", "point_shadows", &["--shadow-size", "16384"], &[], &[MIB_4096], Refused("a cube map of six 16384² faces and a face's readback would take 11264 MiB")),
    // A cube's readback is one face at a time (B1): 8192² fits 4096 MiB by the budget, so 2048.
    case("cube 8192 past the budget", "point_shadows", &["--shadow-size", "8192"], &[], &[("SHADOWLAB_MAX_MEMORY_MIB", "2048")], Refused("a cube map of six 8192² faces and a face's readback would take 2816 MiB")),
    case("view 8192x8192 past the budget", "vsm", &["--size", "8192x8192"], &[], &[MIB_4096], Refused("--size 8192x8192: the main pass's targets, readbacks and reference would take 8192 MiB")),
    // 13. Geometry read as written.
    case("flat scene lit along its normal", "directional_shadows", &["--scene", "{dir}/flat.obj", "--no-ground", "--light-dir", "0,0,-1"], &[Text("flat.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")], &[], Runs("")),
    case("CR-only line ends", "point_shadows", &["--scene", "{dir}/cr.obj"], &[Text("cr.obj", "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r")], &[], Runs("")),
    case("a model 2e-12 across", "point_shadows", &["--scene", "{dir}/tiny.obj"], &[Text("tiny.obj", "v 0 0 0\nv 2e-12 0 0\nv 0 2e-12 2e-12\nf 1 2 3\n")], &[], Runs("")),
    case("an object name of 400 characters", "ao_bake", &["--scene", "{dir}/long.obj", "--samples", "4"], &[LongName("long.obj", 400)], &[], Runs("")),
    // 14. Messages that name the real fault.
    case("a raw model 2e30 across", "point_shadows", &["--scene", "{dir}/huge.obj", "--raw"], &[Text("huge.obj", "v -1e30 0 -1e30\nv 1e30 0 -1e30\nv 0 1e30 1e30\nf 1 2 3\n")], &[], Refused("past the 2e17 that float32")),
    refused("eye 1e6 from the stage", "point_shadows", &["--eye", "1e6,0,0", "--target", "1000000.1,0,0"], "scene radii from the scene"),
    refused("negative shadow size", "esm", &["--shadow-size", "-1"], "-1 must be at least 16 texels"),
    refused("negative frames", "point_shadows", &["--frames", "-1"], "-1 must be at least 1"),
    // Issue 42, M2: the counts share the ranged parser and its sentence (Rust's "invalid digit
    // found in string" leaked for each).
    refused("frames nan", "point_shadows", &["--frames", "nan"], "'nan' is not a whole number from 0"),
    refused("frames 1e308", "point_shadows", &["--frames", "1e308"], "1e308 must be at most 10000"),
    refused("frames 0x10", "point_shadows", &["--frames", "0x10"], "'0x10' is not a whole number from 0"),
    refused("reference samples abc", "ssao", &["--reference", "--reference-samples", "abc"], "'abc' is not a whole number from 0"),
    refused("reference samples 0", "ssao", &["--reference", "--reference-samples", "0"], "0 must be at least 1"),
    refused("device 1,2", "point_shadows", &["--device", "1,2"], "'1,2' is not a whole number from 0"),
    refused("device -1", "point_shadows", &["--device", "-1"], "-1 must not be negative"),
    refused("compare shadow size inf", "compare", &["--shadow-size", "inf"], "'inf' is not a whole number from 0"),
    refused("compare shadow size 8", "compare", &["--shadow-size", "8"], "8 must be at least 16"),
    refused("negative width", "point_shadows", &["--size", "-1x5"], "is not a size: write WIDTHxHEIGHT"),
    refused("negative kernel", "pcf", &["--filter", "grid", "--kernel", "-3"], "-3 must be at least 1"),
    refused("seed past u32", "ssao", &["--seed", "4294967296"], "4294967296 must be at most 4294967295"),
    // 11. A second run into a folder a run is writing into is refused while the first holds it.
    case("output folder held by another run", "esm", &[], &[HeldLock], &[], Refused("another run is writing into")),
];

/// Plants `p` in `dir`; what it returns is held for the run (a lock).
fn plant(dir: &Path, p: &Plant) -> Option<std::fs::File> {
    match p {
        Text(name, text) => std::fs::write(dir.join(name), text).unwrap(),
        Fifo(name) => assert!(Command::new("mkfifo").arg(dir.join(name)).status().unwrap().success()),
        Link(name, target) => std::os::unix::fs::symlink(target, dir.join(name)).unwrap(),
        Sparse(name, size) => std::fs::File::create(dir.join(name)).unwrap().set_len(*size).unwrap(),
        Revisiting(name, corners) => {
            let face: Vec<String> = (0..*corners).map(|i| (i % 3 + 1).to_string()).collect();
            std::fs::write(dir.join(name), format!("v 0 0 0\nv 1 0 0\nv 0 1 0\nf {}\n", face.join(" "))).unwrap();
        }
        Folder(name) => std::fs::create_dir_all(dir.join(name)).unwrap(),
        LongName(name, chars) => {
            let text = format!("o {}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "n".repeat(*chars));
            std::fs::write(dir.join(name), text).unwrap()
        }
        Raw(name, bytes) => std::fs::write(dir.join(name), bytes).unwrap(),
        Utf16(name, text, little, bom) => {
            let units = std::iter::once(0xFEFFu16).filter(|_| *bom).chain(text.encode_utf16());
            let bytes: Vec<u8> = units.flat_map(|u| if *little { u.to_le_bytes() } else { u.to_be_bytes() }).collect();
            std::fs::write(dir.join(name), bytes).unwrap()
        }
        Grid(name, n) => {
            let mut text = String::new();
            for z in 0..=*n {
                for x in 0..=*n {
                    text += &format!("v {x} 0 {z}\n");
                }
            }
            let at = |x: usize, z: usize| z * (n + 1) + x + 1;
            for z in 0..*n {
                for x in 0..*n {
                    text += &format!("f {} {} {} {}\n", at(x, z), at(x, z + 1), at(x + 1, z + 1), at(x + 1, z));
                }
            }
            std::fs::write(dir.join(name), text).unwrap()
        }
        LongLine(name, length) => std::fs::write(dir.join(name), format!("v {}\n", "1".repeat(*length))).unwrap(),
        HeldLock => {
            std::fs::create_dir_all(dir.join("out")).unwrap();
            let file = std::fs::File::create(dir.join("out").join(shadowlab::report::LOCK_FILE)).unwrap();
            file.lock().unwrap();
            return Some(file);
        }
    }
    None
}

#[test]
fn every_hostile_case_gets_a_sentence_or_a_right_result() {
    let root = std::env::temp_dir().join(format!("shadowlab-hostile-{}", std::process::id()));
    let mut failures = Vec::new();
    let mut helps = std::collections::HashMap::new();
    for (i, case) in CASES.iter().enumerate() {
        let dir = root.join(i.to_string());
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let _held: Vec<_> = case.plant.iter().filter_map(|p| plant(&dir, p)).collect();
        let d = dir.to_string_lossy().into_owned();
        let mut args: Vec<String> = case.args.iter().map(|a| a.replace("{dir}", &d)).collect();
        let help = helps.entry(case.example).or_insert_with(|| common::run_example(case.example, &["--help"]).1);
        // Not where the run fixes them itself (bench --quick's size, a scenario's map).
        let fixed = |flag: &str| {
            (flag == "--size" && case.example == "bench" && case.args.contains(&"--quick"))
                || (flag == "--shadow-size" && case.args.contains(&"--scenario"))
        };
        for (flag, small) in [("--size", "64x64"), ("--shadow-size", "64")] {
            if !case.args.contains(&flag) && !fixed(flag) && help.contains(&format!("{flag} ")) {
                args.extend([flag.to_string(), small.to_string()]);
            }
        }
        args.extend(["--out".to_string(), format!("{d}/out")]);
        let mut command = Command::new(common::example(case.example));
        command.args(&args).current_dir(&dir).envs(case.env.iter().copied());
        // The hang guard: every case here finishes in seconds. A hang is one more failed row.
        let Some((code, log)) = common::try_run_command_within(&mut command, Duration::from_secs(60)) else {
            failures.push(format!("{}: hung (killed after 60 s)\n  {} {}", case.name, case.example, args.join(" ")));
            let _ = std::fs::remove_dir_all(&dir);
            continue;
        };
        let first = log.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
        let wrong = if log.contains("panicked") || log.contains("RUST_BACKTRACE") {
            Some("panicked".to_string())
        } else {
            match case.expect {
                Refused(phrase) if code == 0 => Some(format!("exited 0, expected a refusal with '{phrase}'")),
                Refused(phrase) if !first.starts_with("error:") || !log.contains(phrase) => {
                    Some(format!("expected one error sentence with '{phrase}'"))
                }
                Runs(_) if code != 0 => Some(format!("exited {code}, expected to run")),
                Runs(phrase) if !log.contains(phrase) => Some(format!("expected '{phrase}' in the output")),
                ReportWithout(_) if code != 0 => Some(format!("exited {code}, expected to run")),
                ReportWithout(pointer) => {
                    let report: serde_json::Value =
                        serde_json::from_slice(&std::fs::read(dir.join("out/report.json")).unwrap_or_default())
                            .unwrap_or_default();
                    report.pointer(pointer).map(|v| format!("report.json has {pointer} = {v}"))
                }
                _ => None,
            }
        };
        if let Some(why) = wrong {
            failures.push(format!("{}: {why}\n  {} {}\n  {}", case.name, case.example, args.join(" "), log.trim()));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    let _ = std::fs::remove_dir_all(&root);
    assert!(failures.is_empty(), "{} of {} cases:\n{}", failures.len(), CASES.len(), failures.join("\n"));
}

/// An empty `SHADOWLAB_CACHE_DIR` means unset: nothing is cached into the current folder (it
/// wrote 13 MB of cache files there).
#[test]
fn an_empty_cache_folder_variable_writes_nothing_here() {
    let dir = std::env::temp_dir().join(format!("shadowlab-hostile-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // ssao's reference is ray-traced AO, which is cached.
    let (code, log) = common::run_command(
        Command::new(common::example("ssao"))
            .args(["--reference", "--size", "64x64", "--out", "out"])
            .current_dir(&dir)
            .env("SHADOWLAB_CACHE_DIR", ""),
    );
    assert_eq!(code, 0, "{log}");
    let here: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(here, ["out"], "files written beside the output: {here:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--reference-samples` sets an AO technique's hard reference (9: it always traced 64 rays,
/// and the 4-sample reference was byte-identical to the 4096-sample one).
#[test]
fn reference_samples_set_the_ao_reference() {
    let out = std::env::temp_dir().join(format!("shadowlab-hostile-ao-{}", std::process::id()));
    let reference = |samples: &str| {
        let dir = out.join(samples);
        let (code, log) = common::run_example(
            "ssao",
            &["--reference", "--reference-samples", samples, "--size", "64x64", "--out", dir.to_str().unwrap()],
        );
        assert_eq!(code, 0, "{log}");
        // The report says how many rays a pixel the reference traced (issue 42).
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
        assert_eq!(report["reference"]["rays_per_pixel"].as_u64(), samples.parse().ok(), "{}", report["reference"]);
        std::fs::read(dir.join("reference.png")).unwrap()
    };
    assert_ne!(reference("4"), reference("256"), "4 and 256 rays traced the same reference");
    let _ = std::fs::remove_dir_all(&out);
}

/// A run that stops halfway (issue 42, outputs left as if finished) must not leave an earlier
/// run's marker of a finished run (`report.json`, `bench.json`, `index.html`) beside its own
/// first files: the marker goes before the run writes anything. Checked without a race: each
/// earlier marker is planted as a folder, which cannot be removed as a file, so the run must
/// stop before it writes `first` (planted too, and left as it was); a program that removed its
/// marker late wrote `first` and failed only then.
struct Halfway {
    example: &'static str,
    args: &'static [&'static str],
    earlier: &'static [&'static str],
    first: &'static str,
}

const HALFWAY: &[Halfway] = &[
    // The sweep's plot and table were written before the earlier report.json was removed.
    Halfway {
        example: "bias",
        args: &["--sweep", "--size", "64x64", "--shadow-size", "64"],
        earlier: &["report.json"],
        first: "bias_sweep.png",
    },
    // bench.json was written before the plots and the compare sub-run, the earlier one never removed.
    Halfway {
        example: "bench",
        args: &["--quick", "--techniques", "esm"],
        earlier: &["bench.json"],
        first: "bench.csv",
    },
    // index.html stayed beside the new pictures.
    Halfway { example: "lecture", args: &["--only", "P6"], earlier: &["index.html"], first: "p6-far.png" },
    // The scenarios not yet run kept their earlier reports.
    Halfway {
        example: "compare",
        args: &["--scenario", "all", "--size", "64x64"],
        earlier: &["acne/report.json", "ao/report.json"],
        first: "acne/grid.png",
    },
];

#[test]
fn a_run_stopped_halfway_leaves_no_earlier_marker_of_a_finished_run() {
    let root = std::env::temp_dir().join(format!("shadowlab-halfway-{}", std::process::id()));
    let mut failures = Vec::new();
    for (i, h) in HALFWAY.iter().enumerate() {
        let out = root.join(i.to_string());
        for marker in h.earlier {
            std::fs::create_dir_all(out.join(marker).join("kept")).unwrap();
        }
        std::fs::create_dir_all(out.join(h.first).parent().unwrap()).unwrap();
        std::fs::write(out.join(h.first), "from an earlier run").unwrap();
        let mut args: Vec<&str> = h.args.to_vec();
        let dir = out.to_string_lossy().into_owned();
        args.extend(["--out", &dir]);
        let (code, log) = common::run_example(h.example, &args);
        let first = std::fs::read(out.join(h.first)).unwrap_or_default();
        if code == 0 || !log.contains("cannot replace") {
            failures.push(format!(
                "{} {:?}: expected the refusal 'cannot replace', got {code}: {}",
                h.example,
                h.args,
                log.trim()
            ));
        } else if first != b"from an earlier run" {
            failures.push(format!(
                "{} {:?}: wrote {} before it found it could not replace the earlier marker",
                h.example, h.args, h.first
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
