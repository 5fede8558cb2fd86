//! Every shadow technique against a closed-form answer, not the ray tracer: a square plate
//! over a ground plane and a cube standing on it, whose exact shadow at each pixel follows
//! from the frame's own camera matrix (the pixel's ray meets the ground) and its light (does
//! the segment towards the light cross an occluder's box?). Both light kinds, each at a steep and a grazing angle; pixels
//! within one pixel of the exact shadow edge are left out. The ray tracer is held to the same
//! answer, so the reference is not its own judge.

mod common;

use glam::{Mat4, Vec3, Vec4};
use shadowlab::app::Renderer;
use shadowlab::reference::LightModel;
use shadowlab::scene::{Camera, Light, MeshBuilder, Scene};
use shadowlab::techniques::{LightKind, REGISTRY};

/// The occluders, as boxes (min, max): a 2 m square plate, 4 cm thick, its underside 1 m
/// over the ground; and a 0.8 m cube resting on the ground, whose shadow must start at its
/// foot (a bias that detaches it, peter-panning, shows there).
const BOXES: [(Vec3, Vec3); 2] =
    [(Vec3::new(-1.0, 1.0, -1.0), Vec3::new(1.0, 1.04, 1.0)), (Vec3::new(1.6, 0.0, -2.4), Vec3::new(2.4, 0.8, -1.6))];
/// The ground: y = 0, |x|, |z| ≤ GROUND.
const GROUND: f32 = 9.0;
const SIZE: (u32, u32) = (480, 270);

fn plate_scene() -> Scene {
    let meshes = vec![
        MeshBuilder::new("ground", Vec3::splat(0.7))
            .quad(Vec3::new(-GROUND, 0.0, GROUND), Vec3::X * 2.0 * GROUND, -Vec3::Z * 2.0 * GROUND, 16)
            .finish(),
        BOXES
            .iter()
            .fold(MeshBuilder::new("occluders", Vec3::splat(0.6)), |b, (lo, hi)| {
                b.cuboid((*lo + *hi) * 0.5, (*hi - *lo) * 0.5)
            })
            .finish(),
    ];
    let camera = Camera::looking_at(Vec3::new(1.5, 4.5, 5.5), Vec3::new(0.3, 0.0, 0.0), 50.0, 40.0);
    Scene::new("plate", meshes, camera, Vec3::new(0.4, 4.0, 0.3), Vec3::new(0.3, -1.0, 0.2))
}

/// The parameter t ≥ 0 where the ray o + t·d enters the box [lo, hi] (slabs), if it does
/// before `t_max`.
fn hits_box(o: Vec3, d: Vec3, t_max: f32, lo: Vec3, hi: Vec3) -> Option<f32> {
    let (a, b) = ((lo - o) / d, (hi - o) / d);
    let (near, far) = (a.min(b).max_element(), a.max(b).min_element());
    (near <= far && far >= 0.0 && near <= t_max).then_some(near.max(0.0))
}

/// Whether the ray o + t·d, 0 ≤ t ≤ t_max, meets any occluder.
fn hits_any(o: Vec3, d: Vec3, t_max: f32) -> bool {
    BOXES.iter().any(|(lo, hi)| hits_box(o, d, t_max, *lo, *hi).is_some())
}

/// What one pixel's centre sees of the ground: whether the camera ray reaches it (no
/// occluder in front, within the ground's extent), and whether the ground point on that ray
/// is lit (an occluder in front left out). `None` where the ray never meets y = 0.
fn ground_at(inverse: Mat4, eye: Vec3, light: Light, w: u32, h: u32, x: f32, y: f32) -> Option<(bool, bool)> {
    let ndc = Vec4::new(2.0 * x / w as f32 - 1.0, 1.0 - 2.0 * y / h as f32, 1.0, 1.0);
    let far = inverse * ndc;
    let d = (far.truncate() / far.w - eye).normalize();
    if d.y >= 0.0 {
        return None;
    }
    let t = -eye.y / d.y;
    let g = eye + d * t;
    let seen = g.x.abs() <= GROUND && g.z.abs() <= GROUND && !hits_any(eye, d, t);
    let (to_light, reach) = match light {
        Light::Directional { direction } => (-direction.normalize(), f32::INFINITY),
        Light::Point { position } => ((position - g).normalize(), (position - g).length()),
    };
    Some((seen, !hits_any(g, to_light, reach)))
}

/// Per pixel (top row first): `Some(lit)` where the pixel sees the ground and the exact
/// answer is the same at its centre and at its eight neighbours' centres, `None` elsewhere.
/// A neighbour that sees an occluder is no edge of the shadow: it is judged by the ground
/// point behind the occluder.
fn exact_answer(r: &Renderer) -> Vec<Option<bool>> {
    let (w, h) = (r.view.width as u32, r.view.height as u32);
    let (inverse, eye, light) = (r.view.view_projection().inverse(), r.view.eye(), r.technique.light());
    let at: Vec<Option<(bool, bool)>> =
        (0..w * h).map(|i| ground_at(inverse, eye, light, w, h, (i % w) as f32 + 0.5, (i / w) as f32 + 0.5)).collect();
    let lit_behind = |x: i64, y: i64| {
        let inside = x >= 0 && y >= 0 && x < w as i64 && y < h as i64;
        inside.then(|| at[(y * w as i64 + x) as usize].map(|(_, lit)| lit)).flatten()
    };
    (0..(w * h) as i64)
        .map(|i| {
            let (x, y) = (i % w as i64, i / w as i64);
            let (seen, lit) = at[i as usize]?;
            let neighbours = [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)];
            (seen && neighbours.iter().all(|(dx, dy)| lit_behind(x + dx, y + dy) == Some(lit))).then_some(lit)
        })
        .collect()
}

/// A frame judged against the exact answer.
struct Judged {
    pixels: usize,
    in_shadow: usize,
    /// Pixels whose shadow factor lies on the other side of 0.5 from the answer.
    wrong: usize,
    /// Mean |shadow factor − answer| over the judged pixels: a filter's grey where the answer
    /// is black or white (a faded contact shadow, a leak) counts here even above 0.5.
    mae: f32,
}

impl Judged {
    fn wrong_pct(&self) -> f32 {
        100.0 * self.wrong as f32 / self.pixels as f32
    }
}

fn judge(values: &[f32], answer: &[Option<bool>]) -> Judged {
    let judged: Vec<(f32, f32)> =
        values.iter().zip(answer).filter_map(|(v, a)| a.map(|lit| (*v, if lit { 1.0 } else { 0.0 }))).collect();
    Judged {
        pixels: judged.len(),
        in_shadow: judged.iter().filter(|(_, a)| *a == 0.0).count(),
        wrong: judged.iter().filter(|(v, a)| (*v > 0.5) != (*a > 0.5)).count(),
        mae: judged.iter().map(|(v, a)| (v - a).abs()).sum::<f32>() / judged.len().max(1) as f32,
    }
}

/// The four lights: (name, light). Steep: 65–80° over the horizon; grazing: about 20°.
fn lights(kind: LightKind) -> Vec<(&'static str, Light)> {
    match kind {
        LightKind::Directional => vec![
            ("steep", Light::Directional { direction: Vec3::new(0.3, -1.0, 0.2).normalize() }),
            ("grazing", Light::Directional { direction: Vec3::new(-0.9, -0.36, 0.35).normalize() }),
        ],
        LightKind::Point => vec![
            ("steep", Light::Point { position: Vec3::new(0.4, 4.0, 0.3) }),
            ("grazing", Light::Point { position: Vec3::new(-4.0, 1.9, 0.6) }),
        ],
        LightKind::Ambient => vec![],
    }
}

/// Wrong pixels and MAE.
type Measured = (usize, f32);

/// What each entry measured here (480x270, 512² maps, 256² cube faces), per light:
/// (entry, steep (wrong pixels, MAE), grazing (wrong pixels, MAE)). The test allows 1.3x
/// each, and at least [`MIN_WRONG`] pixels and an MAE of [`MIN_MAE`] where the measurement
/// is (near) zero.
const MEASURED: &[(&str, Measured, Measured)] = &[
    ("point_shadows", (0, 0.00000), (1, 0.00001)),
    ("directional_shadows:scene", (0, 0.00000), (0, 0.00000)),
    ("directional_shadows:visible", (0, 0.00000), (0, 0.00000)),
    ("directional_shadows:visible+tight", (0, 0.00000), (0, 0.00000)),
    ("directional_shadows:snap", (10, 0.00009), (49, 0.00045)),
    ("bias:constant", (0, 0.00000), (0, 0.00000)),
    ("bias:slope", (0, 0.00000), (0, 0.00000)),
    // The lookup moved along the normal moves the shadow's edge on the plate's receiver.
    ("bias:normal-offset", (1, 0.00001), (114, 0.00104)),
    ("bias:receiver-plane", (1, 0.00001), (0, 0.00000)),
    ("bias:adaptive", (0, 0.00000), (0, 0.00000)),
    ("pcf:nearest", (0, 0.00000), (0, 0.00000)),
    ("pcf:linear-depth", (4, 0.00004), (3, 0.00003)),
    ("pcf:hardware", (0, 0.00001), (0, 0.00000)),
    ("pcf:grid", (1, 0.00106), (1, 0.00170)),
    ("esm", (0, 0.00045), (0, 0.00073)),
    ("esm:log-space", (0, 0.00037), (0, 0.00063)),
    ("esm:mipmaps", (0, 0.00062), (0, 0.00102)),
    ("vsm", (0, 0.00047), (0, 0.00074)),
    ("vsm:bleed-reduction", (0, 0.00030), (0, 0.00051)),
    ("vsm:mipmaps", (0, 0.00066), (0, 0.00107)),
    ("evsm", (0, 0.00055), (0, 0.00086)),
    ("evsm:2", (0, 0.00048), (0, 0.00067)),
    ("msm", (0, 0.00050), (0, 0.00079)),
    ("msm:quantize", (0, 0.00051), (0, 0.00082)),
    ("pcss", (0, 0.00003), (0, 0.00005)),
    // Grazing: the far end of the cube's long shadow is softened by one texel of the face
    // (the smallest footprint), as hardware PCF softens it; no pixel is wrong.
    ("pcss:point", (0, 0.00000), (0, 0.00099)),
    ("convolution_shadows", (6, 0.00894), (33, 0.00977)),
    ("convolution_shadows:m8", (6, 0.00986), (3, 0.01059)),
    ("convolution_shadows:mipmaps", (9, 0.00919), (34, 0.01027)),
    ("psm:uniform", (0, 0.00000), (0, 0.00000)),
    ("psm:psm", (0, 0.00001), (1, 0.00005)),
    ("psm:lispsm", (0, 0.00000), (0, 0.00001)),
    ("cascaded_shadows", (0, 0.00001), (0, 0.00016)),
    ("cascaded_shadows:tight", (0, 0.00000), (0, 0.00001)),
    ("cascaded_shadows:vsm", (0, 0.00009), (0, 0.00066)),
    ("cascaded_shadows:sdsm", (0, 0.00000), (0, 0.00000)),
];

/// ~0.01% of the judged pixels.
const MIN_WRONG: usize = 11;
const MIN_MAE: f32 = 0.0005;

/// The most wrong pixels and the largest MAE `entry` may have under `light`.
fn bound(entry: &str, light: &str) -> (usize, f32) {
    let &(_, steep, grazing) =
        MEASURED.iter().find(|b| b.0 == entry).unwrap_or_else(|| panic!("{entry}: measure it and add it to MEASURED"));
    let (wrong, mae) = if light == "steep" { steep } else { grazing };
    (((wrong as f32 * 1.3).ceil() as usize).max(MIN_WRONG), (mae * 1.3).max(MIN_MAE))
}

#[test]
fn every_shadow_technique_matches_the_exact_shadow_of_a_square() {
    let _lock = common::gl_lock();
    let mut failures = Vec::new();
    for entry in REGISTRY {
        for (name, light) in lights(entry.light) {
            let mut flags: Vec<&str> = Vec::new();
            if entry.flag_names().iter().any(|f| f == "shadow-size") {
                flags.extend(["--shadow-size", "512"]);
            }
            // A light of (nearly) no size: PCSS must then give the hard shadow the answer is.
            if entry.info.name == "pcss" {
                flags.extend(["--light-angle", "0.05", "--light-size", "0.005"]);
            }
            let r = common::render_entry(entry.name, plate_scene(), Some(light), SIZE, &flags);
            let answer = exact_answer(&r);
            if std::env::var("ANALYTIC_PICTURES").is_ok_and(|v| v == "1") {
                let dir = common::actual_dir().join("analytic");
                std::fs::create_dir_all(&dir).unwrap();
                r.main_pass
                    .lit()
                    .save(dir.join(format!("{}_{name}.png", entry.name.replace([':', '+'], "_"))))
                    .unwrap();
            }
            let j = judge(&r.main_pass.visibility(), &answer);
            assert!(
                j.pixels > 40_000 && j.in_shadow > 3_000,
                "{} {name}: {} pixels judged, {} in shadow",
                entry.name,
                j.pixels,
                j.in_shadow
            );
            let (max_wrong, max_mae) = bound(entry.name, name);
            eprintln!(
                "{:<36} {name:<8} wrong {:>4} of {} ({:.3}%, bound {max_wrong}), MAE {:.5} (bound {max_mae:.5})",
                entry.name,
                j.wrong,
                j.pixels,
                j.wrong_pct(),
                j.mae
            );
            if j.wrong > max_wrong || j.mae > max_mae {
                failures.push(format!(
                    "{} {name}: {} pixels wrong (bound {max_wrong}), MAE {:.5} (bound {max_mae:.5})",
                    entry.name, j.wrong, j.mae
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The ray tracer, from the same pixels (the depth buffer unprojected), gives the exact answer
/// on every judged pixel, for all four lights.
#[test]
fn the_ray_tracer_gives_the_exact_shadow_of_a_square() {
    let _lock = common::gl_lock();
    for (entry, kind) in
        [("directional_shadows:visible+tight", LightKind::Directional), ("point_shadows", LightKind::Point)]
    {
        for (name, light) in lights(kind) {
            let r = common::render_entry(entry, plate_scene(), Some(light), SIZE, &[]);
            let answer = exact_answer(&r);
            let truth = r.reference(LightModel::Hard).unwrap();
            let j = judge(&truth.reference, &answer);
            eprintln!(
                "ray tracer, {kind:?} {name}: {} of {} judged pixels wrong, {} in shadow",
                j.wrong, j.pixels, j.in_shadow
            );
            assert!(j.pixels > 40_000 && j.in_shadow > 3_000, "{} judged, {} in shadow", j.pixels, j.in_shadow);
            assert_eq!(
                j.wrong, 0,
                "the ray tracer disagrees with the exact answer on {} pixels ({kind:?} {name})",
                j.wrong
            );
        }
    }
}
