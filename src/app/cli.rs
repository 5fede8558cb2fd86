//! Flags every example takes; their value parsers are in [`crate::params`].

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

use glam::Vec3;

use crate::context::Backend;
use crate::params::{parse_crease, parse_direction, parse_fov, parse_size, parse_vec3, positive, Ranged, LENGTH};
use crate::scene::{CameraPath, Light, Scene};
use crate::techniques::{idle_when, IdleFlag, LightKind, TechniqueBuild};

/// `--frames`: one frame to ten thousand (a run's medians are over them).
pub const FRAMES: Ranged<u32> = Ranged::whole(1, 10_000, 1, "");
/// `--reference-samples`: rays per pixel of a soft or AO reference.
pub const REFERENCE_SAMPLES: Ranged<u32> = Ranged::whole(1, 4096, 1, "rays per pixel");
/// `--device`: an EGL device's index (a machine has a handful).
pub const DEVICE: Ranged<u32> = Ranged::whole(0, 255, 1, "");

#[derive(clap::Args, Clone, Debug)]
pub struct CommonArgs {
    /// Directory for the images and report.json (default out/NAME)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Size of the rendered image, WIDTHxHEIGHT
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// The scene: default (the lecture's stage), large (a 1.2 km street), gaps (two plates at two heights: contact hardening), sphere (a sphere floating over a plane: the plainest stage), peer-directional, peer-point, peer-cascades (the tutorials' stages, for bench --peer) or a path to an .obj file
    #[arg(long, default_value = "default")]
    pub scene: String,
    /// Frames to render; with more than one, each pass's time is the median over them
    #[arg(long, default_value_t = 1, value_parser = FRAMES, add = FRAMES)]
    pub frames: u32,
    /// Move the camera over the frames: orbit (0.5° a frame about the target) or dolly (0.5% closer a frame); a fixed observer camera then measures shimmer (F1, F2)
    #[arg(long, value_enum, default_value_t = CameraPath::None)]
    pub path: CameraPath,
    /// Where GL comes from: egl (headless device platform) or osmesa (libOSMesa)
    #[arg(long, value_enum, default_value_t = Backend::Egl)]
    pub backend: Backend,
    /// Force EGL device N (also SHADOWLAB_EGL_DEVICE=N); default: a hardware device if any, else software
    #[arg(long, value_parser = DEVICE, add = DEVICE)]
    pub device: Option<u32>,
    /// Camera position X,Y,Z (default: the scene's)
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Point the camera looks at, X,Y,Z
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Vertical field of view of the camera, degrees
    #[arg(long, value_parser = parse_fov, allow_negative_numbers = true)]
    pub fov: Option<f32>,
    /// The camera's near plane (default: fitted each frame to the nearest geometry the camera sees)
    #[arg(long, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub camera_near: Option<f32>,
    /// The camera's far plane (default: fitted each frame to the farthest geometry the camera sees)
    #[arg(long, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub camera_far: Option<f32>,
    /// Place the point light at X,Y,Z
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub light_pos: Option<Vec3>,
    /// Direction a directional light travels (from the light into the scene), X,Y,Z
    #[arg(long, value_parser = parse_direction, allow_hyphen_values = true)]
    pub light_dir: Option<Vec3>,
    /// Also trace the ground truth (CPU rays from every shaded pixel) and score the technique against it: reference.png, error.png, report.reference
    #[arg(long)]
    pub reference: bool,
    /// Make the ground truth an area light of this radius (scene units for a point light, degrees for a directional one): the reference for filtered, soft shadows; implies --reference
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub reference_soft: Option<f32>,
    /// Rays per pixel for a soft or AO reference (stratified, rounded up to a square)
    #[arg(long, default_value_t = 64, value_parser = REFERENCE_SAMPLES, add = REFERENCE_SAMPLES)]
    pub reference_samples: u32,
    /// Open the interactive viewer: the technique live in a window with its parameter panel (with --frames N it closes itself after N frames)
    #[arg(long)]
    pub window: bool,
    /// Paint the parameter panel (the window's egui panel) over the left of NAME.png
    #[arg(long)]
    pub ui: bool,
    /// A loaded model: leave out the ground plane it is stood on
    #[arg(long)]
    pub no_ground: bool,
    /// A loaded model: keep the file's own coordinates (no scaling, no ground; a Cornell box is a room of its own)
    #[arg(long)]
    pub raw: bool,
    /// A loaded model without normals: faces meeting at more than this angle keep a hard edge (0 = flat faces, 180 = smooth everywhere); OBJ smoothing groups are honoured within it
    #[arg(long, default_value_t = crate::scene::LoadOptions::DEFAULT_CREASE_DEG, value_parser = parse_crease, allow_negative_numbers = true)]
    pub crease: f32,
    /// How a frame is timed: passes (a glFinish around each pass: timing_ms has each pass and the frame) or frame (one glFinish at the frame's end, as an application or a tutorial times it: timing_ms has the frame alone)
    #[arg(long, value_enum, default_value_t = Timing::Passes)]
    pub timing: Timing,
}

/// `--timing`: where the glFinish calls of a timed frame go.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Timing {
    /// A glFinish around each pass: per-pass times, the frame their sum.
    Passes,
    /// One glFinish at the frame's end, none between its passes.
    Frame,
}

impl CommonArgs {
    /// How `--scene PATH.obj` is read.
    pub fn load_options(&self) -> crate::scene::LoadOptions {
        crate::scene::LoadOptions { no_ground: self.no_ground, raw: self.raw, crease_deg: self.crease }
    }

    /// The ground truth asked for, if any.
    pub fn reference_model(&self) -> Option<crate::reference::LightModel> {
        use crate::reference::LightModel;
        match (self.reference, self.reference_soft) {
            (_, Some(radius)) => Some(LightModel::Soft { radius, samples: self.reference_samples }),
            (true, None) => Some(LightModel::Hard),
            (false, None) => None,
        }
    }
}

/// Refuses the first flag of `idle` that was given on the command line (issue 28, item 7):
/// "--FLAG changes nothing here: WHY". Flags left at their defaults pass.
pub fn refuse_idle(command: &clap::Command, matches: &clap::ArgMatches, idle: &[IdleFlag]) -> anyhow::Result<()> {
    for (id, why) in idle {
        let Some(arg) = command.get_arguments().find(|a| a.get_id() == id) else {
            anyhow::bail!("internal: {} has no flag {id}", command.get_name());
        };
        if matches.value_source(id) == Some(clap::parser::ValueSource::CommandLine) {
            let flag = arg.get_long().unwrap_or(id);
            anyhow::bail!("--{flag} changes nothing here: {why}");
        }
    }
    Ok(())
}

/// The shared flags that change nothing with this scene and these flags.
pub fn common_idle(common: &CommonArgs, scene: &Scene) -> Vec<IdleFlag> {
    let mut idle = idle_when(scene.import.is_none(), &["raw", "no_ground", "crease"], || {
        format!("it is for a loaded model (--scene PATH.obj), and the built-in stage '{}' has its own geometry, ground and normals", scene.name)
    });
    idle.extend(idle_when(common.raw, &["no_ground"], || {
        "--raw already keeps the model alone in its own coordinates, with no ground".to_string()
    }));
    idle.extend(idle_when(common.reference_soft.is_some(), &["reference"], || {
        "--reference-soft traces the soft reference and implies --reference; leave --reference out".to_string()
    }));
    idle.extend(idle_when(common.path != CameraPath::None && common.frames < 2, &["path"], || {
        "it moves the camera from frame to frame, and with one frame there is nothing to compare (shimmer needs two); add --frames 2 or more".to_string()
    }));
    idle
}

/// A soft reference's light that is still a light outside the scene (issue 28, item 8: a
/// point light's sphere of radius 1e30, or a directional cone of 720°, scored the technique
/// against an all-lit or meaningless truth): a sphere that reaches no surface, a cone of at
/// most 45° (PCSS's own --light-angle range).
pub fn check_reference_soft(common: &CommonArgs, light: &Light, scene: &Scene) -> anyhow::Result<()> {
    let Some(radius) = common.reference_soft else { return Ok(()) };
    match light {
        Light::Point { position } => {
            let nearest = crate::projection::cube::distance_to_triangles(*position, scene.triangles());
            if radius >= nearest {
                anyhow::bail!("--reference-soft {} is a sphere light that reaches the scene (its nearest surface is {nearest:.3} from the light's centre): give less than {nearest:.3}", crate::params::number(radius as f64));
            }
        }
        Light::Directional { .. } if radius > MAX_SOFT_ANGLE => {
            anyhow::bail!("--reference-soft {radius} is a cone of {radius}° around a directional light; past {MAX_SOFT_ANGLE}° it is no longer one direction's light: give at most {MAX_SOFT_ANGLE}")
        }
        Light::Directional { .. } => {}
    }
    Ok(())
}

/// The widest directional soft light, degrees.
const MAX_SOFT_ANGLE: f32 = 45.0;

/// The error and its causes as one line.
pub fn sentence(e: &anyhow::Error) -> String {
    e.chain().map(|c| c.to_string()).collect::<Vec<_>>().join(": ")
}

/// The scene named by `--scene`, with the camera flags applied.
pub fn load_scene(common: &CommonArgs) -> anyhow::Result<Scene> {
    let mut scene = Scene::load(&common.scene, common.load_options())?;
    let cam = &mut scene.camera;
    if let Some(eye) = common.eye {
        cam.eye = eye;
    }
    if let Some(target) = common.target {
        cam.target = target;
    }
    if let Some(fov) = common.fov {
        cam.fov_y_deg = fov;
    }
    // How far apart eye and target are is checked with the rest (after how far from the scene).
    if cam.eye == cam.target {
        anyhow::bail!(
            "the camera cannot look from {} towards {}: they are the same point",
            eye_name(common),
            target_name(common)
        );
    }
    // Straight down (a top view) or straight up: the usual up vector is the view direction
    // itself, so screen-up becomes -z (north on the ground) instead.
    let forward = (cam.target - cam.eye).normalize();
    if forward.cross(cam.up).length() < 1e-4 {
        cam.up = if forward.y < 0.0 { glam::Vec3::NEG_Z } else { glam::Vec3::Z };
    }
    let bounds = scene.bounds;
    scene.camera.fit_depth_range(&bounds);
    // Either plane pinned pins both: the other keeps the scene-bounds value.
    if common.camera_near.is_some() || common.camera_far.is_some() {
        scene.camera.near = common.camera_near.unwrap_or(scene.camera.near);
        scene.camera.far = common.camera_far.unwrap_or(scene.camera.far);
        scene.camera_range = crate::scene::CameraRange::Pinned;
        // Issue 28, item 8: a near plane 1e-6 blanked or garbled the frame. Measured on the
        // default stage (far 22.3): near 1e-3 (1:2.2e4) 0.48% wrong, 1e-4 (1:2.2e5) 3.8%.
        let (near, far) = (scene.camera.near, scene.camera.far);
        if near > 0.0 && far / near > MAX_CAMERA_DEPTH_RATIO {
            anyhow::bail!("--camera-near {near} is {:.1e} times nearer than the camera's far plane ({far:.3}), past the {MAX_CAMERA_DEPTH_RATIO:e} at which the depth buffer still orders the scene: give at least {:.3e}", far / near, far / MAX_CAMERA_DEPTH_RATIO);
        }
        if scene.camera.far <= scene.camera.near {
            anyhow::bail!(
                "--camera-far {} must be larger than the camera's near plane ({})",
                scene.camera.far,
                scene.camera.near
            );
        }
    }
    check_setup(&scene, common)?;
    Ok(scene)
}

/// The fewest pixels the scene's bounding sphere may span on screen: fewer, and the frame is
/// blank or a dot.
const MIN_SCENE_PIXELS: f64 = 4.0;

/// How far from the scene (in scene radii) an eye or a point light may be: further, and a
/// float32 depth range no longer tells the scene's parts apart.
pub const MAX_DISTANCE_IN_RADII: f32 = 1e4;

/// One check, before any GL or BVH work, that the numbers the run will use are finite and
/// sane: the scene's bounds, the camera's matrices, the light flags. Names the flag at fault.
pub fn check_setup(scene: &Scene, common: &CommonArgs) -> anyhow::Result<()> {
    let b = &scene.bounds;
    if !(b.min.is_finite() && b.max.is_finite()) {
        anyhow::bail!("the scene's bounds are not finite numbers ({:?} to {:?})", b.min, b.max);
    }
    // In f64: the diagonal of ±1e30 overflows float32, though every coordinate fits.
    let radius64 = b.size().as_dvec3().length() * 0.5;
    if radius64 > MAX_SCENE_RADIUS {
        anyhow::bail!("the scene is {:.3e} across ({} to {}), past the {:e} that float32 depth and matrix arithmetic can frame; scale the model down (or drop --raw, which keeps its coordinates)", 2.0 * radius64, fmt_vec(b.min), fmt_vec(b.max), 2.0 * MAX_SCENE_RADIUS);
    }
    let radius = radius64 as f32;
    // In f64: the distance of 1e30,1e30,1e30 overflows float32.
    let far = |p: glam::Vec3| (p.as_dvec3().distance(b.center().as_dvec3()) / (radius as f64).max(1e-30)) as f32;
    let cam = &scene.camera;
    if far(cam.eye) > MAX_DISTANCE_IN_RADII {
        anyhow::bail!("{} at {} is {:.3e} scene radii from the scene (at most {MAX_DISTANCE_IN_RADII}): its depth range would lose the scene in float32", eye_name(common), fmt_vec(cam.eye), far(cam.eye));
    }
    // The target gets the eye's check (issue 42, M3: a target at 1e30 was refused as "the
    // camera's matrices are not finite", naming no flag).
    if far(cam.target) > MAX_DISTANCE_IN_RADII {
        anyhow::bail!("{} at {} is {:.3e} scene radii from the scene (at most {MAX_DISTANCE_IN_RADII}): look at a point nearer the scene", target_name(common), fmt_vec(cam.target), far(cam.target));
    }
    // Apart by more than float32's resolution where they are (0.125 apart at 1e6 passed as
    // "the same point" while the real fault was the distance, checked above).
    let apart = cam.eye.as_dvec3().distance(cam.target.as_dvec3());
    let resolution = 64.0 * f32::EPSILON as f64 * cam.eye.abs().max(cam.target.abs()).max_element().max(1e-30) as f64;
    if apart <= resolution {
        anyhow::bail!(
            "{} at {} and {} at {} are {apart:.3e} apart, too close for float32 to tell a direction there; {}",
            eye_name(common),
            fmt_vec(cam.eye),
            target_name(common),
            fmt_vec(cam.target),
            if common.eye.is_some() || common.target.is_some() {
                "move them apart"
            } else {
                "the model is too small where it lies: drop --raw so it is scaled to the stage"
            }
        );
    }
    // A camera that sees nothing renders a blank frame (issue 42, S1). Judged on the scene's
    // bounding sphere, which holds every triangle: a far plane that ends before the sphere, or
    // a sphere under a few pixels across, leaves no triangle to see.
    let distance = cam.eye.as_dvec3().distance(b.center().as_dvec3());
    if distance > radius64 {
        let nearest = distance - radius64;
        if common.camera_far.is_some() && (cam.far as f64) < nearest {
            anyhow::bail!("--camera-far {} ends before the scene: its bounding sphere begins {nearest:.3} from {} (give a far plane beyond it)", cam.far, eye_name(common));
        }
        let across = radius64 / (distance * (cam.fov_y_deg.to_radians() as f64 / 2.0).tan()) * common.size.1 as f64;
        if across < MIN_SCENE_PIXELS {
            anyhow::bail!("{} at {} sees the scene {across:.2} pixels across at {}x{} (fewer than {MIN_SCENE_PIXELS}): move it nearer or widen --fov", eye_name(common), fmt_vec(cam.eye), common.size.0, common.size.1);
        }
    }
    let aspect = common.size.0 as f32 / common.size.1 as f32;
    // Written so that a NaN near or far fails too.
    let ordered = cam.near > 0.0 && cam.far > cam.near;
    if !cam.view().is_finite() || !cam.projection(aspect).is_finite() || !ordered {
        anyhow::bail!(
            "the camera's matrices are not finite numbers (eye {}, target {}, near {}, far {})",
            fmt_vec(cam.eye),
            fmt_vec(cam.target),
            cam.near,
            cam.far
        );
    }
    if let Some(p) = common.light_pos {
        if far(p) > MAX_DISTANCE_IN_RADII {
            anyhow::bail!("--light-pos {} is {:.3e} scene radii from the scene (at most {MAX_DISTANCE_IN_RADII}): its depth range would lose every shadow in float32; use --light-dir for a light that far", fmt_vec(p), far(p));
        }
    }
    Ok(())
}

/// The largest far/near the camera may have (measured, see `load_scene`).
const MAX_CAMERA_DEPTH_RATIO: f32 = 1e4;

/// Past this radius the scene's matrices and depth ranges overflow float32 (1e38) in their
/// squares and products.
const MAX_SCENE_RADIUS: f64 = 1e17;

/// The camera's position as the user knows it: the flag, or the scene's default camera.
fn eye_name(common: &CommonArgs) -> &'static str {
    if common.eye.is_some() {
        "--eye"
    } else {
        "the scene's default camera"
    }
}

fn target_name(common: &CommonArgs) -> &'static str {
    if common.target.is_some() {
        "--target"
    } else {
        "the scene's default target"
    }
}

fn fmt_vec(v: glam::Vec3) -> String {
    format!("{:?},{:?},{:?}", v.x, v.y, v.z)
}

pub fn choose_light<T: TechniqueBuild>(common: &CommonArgs, scene: &Scene) -> Light {
    match (common.light_pos, common.light_dir) {
        (Some(position), _) => Light::Point { position },
        (None, Some(direction)) => Light::Directional { direction },
        (None, None) => T::default_light(scene),
    }
}

/// `--light-pos` / `--light-dir` apply to the techniques of their kind.
pub fn light_for(kind: LightKind, common: &CommonArgs) -> Option<Light> {
    match kind {
        LightKind::Point => common.light_pos.map(|position| Light::Point { position }),
        LightKind::Directional | LightKind::Ambient => {
            common.light_dir.map(|direction| Light::Directional { direction })
        }
    }
}

/// A program's whole `main`: `run` with the process's arguments; any error is printed as one
/// sentence and exits non-zero.
pub fn exit_with(run: impl FnOnce(Vec<OsString>) -> anyhow::Result<ExitCode>) -> ExitCode {
    mesa_cache_somewhere_writable();
    // The environment first: a budget that does not parse is refused before any work.
    match crate::gl::memory_variable().and_then(|_| run(std::env::args_os().collect())) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", sentence(&e));
            ExitCode::FAILURE
        }
    }
}

/// Mesa keeps its shader cache under $XDG_CACHE_HOME (or $HOME/.cache) and, where it cannot
/// make that folder, prints "Failed to create … for shader cache" before anything the program
/// says (issue 42, M6: under a HOME that cannot be written, that line came before the run's
/// own sentence). Then the cache goes to the temp folder instead, which is what Mesa's own
/// MESA_SHADER_CACHE_DIR is for; one the user set is left alone.
fn mesa_cache_somewhere_writable() {
    if std::env::var_os("MESA_SHADER_CACHE_DIR").is_some() {
        return;
    }
    let non_empty = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    let base = non_empty("XDG_CACHE_HOME").or_else(|| non_empty("HOME").map(|h| h.join(".cache")));
    if base.is_some_and(|b| std::fs::create_dir_all(&b).is_ok()) {
        return;
    }
    // Before any thread or GL context exists: nothing else reads the environment yet.
    std::env::set_var("MESA_SHADER_CACHE_DIR", std::env::temp_dir().join("shadowlab-mesa-cache"));
}

/// `--flag -inf` (or -infinity, -nan) joined into `--flag=-inf`, so that the flag's own check
/// says the value is not a finite number (issue 42, M1: clap read "-inf" as the short flag
/// "-i": "unexpected argument '-i' found"). Only those words: any other hyphen stays clap's.
fn infinities_as_values(args: Vec<OsString>) -> Vec<OsString> {
    let mut out: Vec<OsString> = Vec::with_capacity(args.len());
    for arg in args {
        let word = arg.to_string_lossy().to_ascii_lowercase();
        let infinite = matches!(word.as_str(), "-inf" | "-infinity" | "-nan");
        match out.last_mut() {
            Some(flag)
                if infinite && flag.to_string_lossy().starts_with("--") && !flag.to_string_lossy().contains('=') =>
            {
                flag.push("=");
                flag.push(&arg);
            }
            _ => out.push(arg),
        }
    }
    out
}

/// `args` parsed by `command`; where clap printed help or a flag error instead, the exit
/// code it chose (0 and 2).
pub fn parse(command: clap::Command, args: Vec<OsString>) -> Result<clap::ArgMatches, ExitCode> {
    command.try_get_matches_from(infinities_as_values(args)).map_err(|e| {
        let _ = e.print();
        ExitCode::from(e.exit_code() as u8)
    })
}
