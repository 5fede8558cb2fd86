//! C. Convolution shadow maps: the section's rows of the lecture page and the experiments that judge them.

use super::{debug_image, stage, Finding, Lab, Section};
use crate::reference::LightModel;
use crate::scene::{Camera, MeshBuilder, Scene};
use glam::Vec3;

/// The section's points, in the lecture's order.
pub static SECTIONS: &[Section] = &[
    section!("C1", "Fourier coefficients", "Convolution shadow maps store the Fourier-series coefficients of the step function, sin and cos of c_k·z0 (C2's picture plots the series).", "cargo run --release --example convolution_shadows", "convolution_shadows", [], true),
    section!("C2", "Ringing", "Pros: filterable. Cons: harder to implement; many components per pixel (often 16); ringing (the Gibbs phenomenon).", "cargo run --release --example convolution_shadows -- --attenuation 0 --blur 0", "convolution_shadows", [c2_ringing], true),
];

/// A thin wall on the ground lit from the side, seen from above: one shadow edge per row.
pub fn wall_scene() -> Scene {
    let meshes = vec![
        MeshBuilder::new("ground", Vec3::splat(0.7))
            .quad(Vec3::new(-10.0, 0.0, 10.0), Vec3::X * 20.0, -Vec3::Z * 20.0, 8)
            .finish(),
        MeshBuilder::new("wall", Vec3::splat(0.6)).cuboid(Vec3::new(0.0, 1.5, 0.0), Vec3::new(0.05, 1.5, 3.0)).finish(),
    ];
    let camera = Camera {
        eye: Vec3::new(3.0, 9.0, 0.0),
        target: Vec3::new(3.0, 0.0, 0.0),
        up: -Vec3::Z,
        fov_y_deg: 50.0,
        near: 0.1,
        far: 30.0,
    };
    Scene::new("wall", meshes, camera, Vec3::Y * 10.0, Vec3::new(1.0, -0.5, 0.0))
}

/// C2: the bare Fourier series rings across the umbra (Gibbs); damping removes it. Along
/// the middle row of the wall's shadow (960x540): the shadow factor's variation beyond the
/// monotone part, bare against damped.
pub fn c2_ringing(lab: &Lab) -> anyhow::Result<Finding> {
    let (w, h) = (960usize, 540usize);
    let excess = |attenuation: &str| -> anyhow::Result<(f32, f32, usize)> {
        let r = lab.entry(
            "convolution_shadows",
            wall_scene(),
            None,
            (w as u32, h as u32),
            &["--attenuation", attenuation, "--scale", "1", "--offset", "0", "--blur", "0"],
        )?;
        let truth = r.reference(LightModel::Hard)?;
        let vis = r.main_pass.visibility();
        let row = h / 2 * w;
        let umbra: Vec<usize> = (0..w).filter(|&x| truth.mask[row + x] && truth.reference[row + x] == 0.0).collect();
        anyhow::ensure!(umbra.len() > 200, "{} umbra pixels on the row", umbra.len());
        let profile: Vec<f32> = umbra[4..umbra.len() - 4].iter().map(|&x| vis[row + x]).collect();
        let variation: f32 = profile.windows(2).map(|p| (p[1] - p[0]).abs()).sum();
        let mean = profile.iter().sum::<f32>() / profile.len() as f32;
        Ok((variation - (profile[profile.len() - 1] - profile[0]).abs(), mean, profile.len()))
    };
    let (bare, bare_mean, n) = excess("0")?;
    let (damped, damped_mean, _) = excess("2")?;
    let r = lab.entry("convolution_shadows", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        bare > 0.054 && damped < 0.01 && damped_mean > bare_mean,
        format!("across the wall's umbra ({n} px): the shadow factor's excess variation is {bare:.4} with the bare series, {damped:.4} damped; mean {bare_mean:.4} -> {damped_mean:.4} (holds if the bare series rings, excess variation above 0.054, and damping takes it under 0.01)"),
    )
    .number("excess variation, bare", bare as f64)
    .number("excess variation, damped", damped as f64)
    .number("mean shadow factor, bare", bare_mean as f64)
    .number("mean shadow factor, damped", damped_mean as f64)
    .picture("ringing.png", "the series against the exact step: the Gibbs phenomenon", debug_image(&r, "ringing.png")?))
}
