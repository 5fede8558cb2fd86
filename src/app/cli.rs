//! Flags every example takes, and the value parsers that keep each in range.

use std::path::PathBuf;

use glam::Vec3;

use crate::context::Backend;
use crate::scene::CameraPath;

#[derive(clap::Args, Clone, Debug)]
pub struct CommonArgs {
    /// Directory for the images and report.json (default out/NAME)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Size of the rendered image, WIDTHxHEIGHT
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// The scene: default (the lecture's stage), large (a 1.2 km street) or a path to an .obj file
    #[arg(long, default_value = "default")]
    pub scene: String,
    /// Frames to render; with more than one, each pass's time is the median over them
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=10000))]
    pub frames: u32,
    /// Move the camera over the frames: orbit (0.5° a frame about the target) or dolly (0.5% closer a frame); a fixed observer camera then measures shimmer (F1, F2)
    #[arg(long, value_enum, default_value_t = CameraPath::None)]
    pub path: CameraPath,
    /// Where GL comes from: egl (headless device platform) or osmesa (libOSMesa)
    #[arg(long, value_enum, default_value_t = Backend::Egl)]
    pub backend: Backend,
    /// Force EGL device N (also SHADOWLAB_EGL_DEVICE=N); default: a hardware device if any, else software
    #[arg(long)]
    pub device: Option<usize>,
    /// Camera position X,Y,Z (default: the scene's)
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Point the camera looks at, X,Y,Z
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Vertical field of view of the camera, degrees
    #[arg(long, value_parser = parse_fov, allow_negative_numbers = true)]
    pub fov: Option<f32>,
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
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=4096))]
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
}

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

fn parse_f32(s: &str) -> Result<f32, String> {
    s.trim().parse::<f32>().ok().filter(|v| v.is_finite()).ok_or_else(|| format!("'{s}' is not a finite number"))
}

fn parse_fov(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    (1.0..=170.0).contains(&v).then_some(v).ok_or_else(|| format!("{v} is outside 1..170 degrees"))
}

fn parse_crease(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    (0.0..=180.0).contains(&v).then_some(v).ok_or_else(|| format!("{v} is outside 0..180 degrees"))
}

/// A number > 0.
pub fn positive(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    (v > 0.0).then_some(v).ok_or_else(|| format!("{v} must be greater than 0"))
}

/// A number ≥ 0.
pub fn non_negative(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    (v >= 0.0).then_some(v).ok_or_else(|| format!("{v} must not be negative"))
}

#[cfg(test)]
mod tests {
    use super::*;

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
