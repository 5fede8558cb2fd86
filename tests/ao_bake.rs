//! Baking (A1–A2): the open ground bakes to 1, a floor texel beside a wall bakes to the
//! analytic unoccluded fraction, per-object baking misses the occlusion between objects that
//! scene baking has, and the example's golden image.

mod common;

use shadowlab::app::claims;

use glam::Vec3;
use shadowlab::reference::bake::{bake_scene, texel_points, wall_edge_fraction, BakeMode, BakeParams};
use shadowlab::scene::MeshBuilder;

#[test]
fn the_open_ground_bakes_to_one() {
    let (baked, _) = bake_scene(
        &common::scene_of("bake test", vec![common::ground(5.0, 4)]),
        BakeMode::Scene,
        BakeParams { radius: 1.0, samples: 16 },
    );
    assert!(baked[0].1.iter().all(|v| *v == 1.0));
}

/// A floor meeting a large wall at 90°: at distance d from the wall the unoccluded
/// cosine-weighted fraction is 1 − (acos(q) − q·√(1 − q²))/π, q = d/R.
#[test]
fn a_floor_texel_beside_a_wall_bakes_to_the_analytic_fraction() {
    let wall = MeshBuilder::new("wall", Vec3::ONE)
        .quad(Vec3::new(0.0, 0.0, 50.0), -Vec3::Z * 100.0, Vec3::Y * 50.0, 1)
        .finish();
    // The floor only on the wall's open side, so every floor texel has the wall at x = 0.
    let floor =
        MeshBuilder::new("floor", Vec3::ONE).quad(Vec3::new(0.0, 0.0, 2.0), Vec3::X * 2.0, -Vec3::Z * 4.0, 12).finish();
    let s = common::scene_of("bake test", vec![floor, wall]);
    let (radius, samples) = (1.0, 256);
    let (baked, _) = bake_scene(&s, BakeMode::Scene, BakeParams { radius, samples });
    let points = texel_points(&s.meshes[0], baked[0].0);
    let (mut checked, mut worst) = (0, 0.0f32);
    for (p, v) in points.iter().zip(&baked[0].1) {
        let Some(p) = p else { continue };
        let expected = wall_edge_fraction(p.x, radius);
        // Three standard deviations of the stratified estimate (plain Monte Carlo's bound).
        let tolerance = 3.0 * (expected * (1.0 - expected) / samples as f32).sqrt() + 1e-3;
        assert!((v - expected).abs() <= tolerance, "texel at {p}: baked {v}, analytic {expected}");
        worst = worst.max((v - expected).abs());
        checked += 1;
    }
    eprintln!("{checked} floor texels agree with the analytic fraction, worst by {worst:.4}");
    assert!(checked > 1000);
}

claim_test!(
    /// A2's limitation: baked alone, the ground under a box's edge stays at 1; baked with the
    /// box, it darkens.
    per_object_baking_misses_the_box_on_the_ground,
    "A2",
    claims::ambient_occlusion::a2_baking_misses_other_objects
);

/// Exported files often name every mesh alike; each still gets its own AO file, listed once.
#[test]
fn meshes_that_share_a_name_get_their_own_files() {
    let dir = std::env::temp_dir().join(format!("shadowlab-samename-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut obj = String::new();
    for k in 0..3 {
        let x = k as f32 * 2.0;
        obj += &format!("o part\nv {x} 0 0\nv {} 0 0\nv {} 1 0\nv {x} 1 0\nf -4 -3 -2 -1\n", x + 1.0, x + 1.0);
    }
    std::fs::write(dir.join("parts.obj"), obj).unwrap();
    let out = dir.join("out");
    let (code, log) = common::run_example(
        "ao_bake",
        &[
            "--scene",
            dir.join("parts.obj").to_str().unwrap(),
            "--size",
            "64x36",
            "--samples",
            "16",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{log}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let outputs: Vec<&str> = report["outputs"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    let mut unique = outputs.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), outputs.len(), "a file is listed twice: {outputs:?}");
    let ao: Vec<_> = outputs.iter().filter(|f| f.starts_with("ao_part")).collect();
    assert_eq!(ao.len(), 3, "{outputs:?}");
    for f in &outputs {
        assert!(out.join(f).is_file(), "{f} is listed but missing");
    }
}

/// A poisoned cache (NaN where a bake or a reference was) is recomputed, not read back as valid.
#[test]
fn a_poisoned_cache_is_recomputed() {
    let cache = std::env::temp_dir().join(format!("shadowlab-poisoned-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cache);
    let out = cache.join("out");
    let run = || {
        let (code, log) = common::run_command(
            std::process::Command::new(common::example("ao_bake"))
                .args([
                    "--size",
                    "96x54",
                    "--samples",
                    "16",
                    "--reference",
                    "--reference-samples",
                    "16",
                    "--out",
                    out.to_str().unwrap(),
                ])
                .env("SHADOWLAB_CACHE_DIR", &cache),
        );
        assert_eq!(code, 0, "{log}");
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
        (report["reference"]["mae"].as_f64().unwrap(), log)
    };
    let (clean, _) = run();
    let mut poisoned = 0;
    for f in std::fs::read_dir(&cache)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "f32"))
    {
        let len = std::fs::metadata(&f).unwrap().len() as usize / 4;
        std::fs::write(&f, f32::NAN.to_le_bytes().repeat(len)).unwrap();
        poisoned += 1;
    }
    assert!(poisoned >= 2, "the bake and the AO reference are cached: {poisoned} files");
    let (again, log) = run();
    assert!(log.contains("ignoring the cache file"), "{log}");
    assert!(again.is_finite() && (again - clean).abs() < 1e-9, "MAE {clean} before, {again} from a poisoned cache");
}
