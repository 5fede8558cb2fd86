//! Every registered technique against the ray-traced ground truth on the default scene at
//! 1280x720: its mismatch (pixels on the wrong side of lit/shadowed) stays under the bound
//! written here beside it. A technique without a bound fails the test: each technique issue
//! adds its line, with the reason for its number.

mod common;

use shadowlab::reference::LightModel;
use shadowlab::techniques::REGISTRY;

/// (entry, largest mismatch %, why that much error remains). The score counts receivers
/// whose shading depends on visibility (N·L > 0.01, `app::renderer::FACING`); the measured value
/// is in the comment beside each bound (the figure over all receivers, edge-on and
/// back-facing faces included, in brackets), and each bound is 1.3x the measurement.
const BOUNDS: &[(&str, f64)] = &[
    // 0.093% (all receivers 0.26%) measured: a 1024² face spreads a texel over ~1 cm at 5 m; the staircase of F1 along
    // every shadow edge, and a few acne specks where the torus turns from the light.
    ("point_shadows", 0.125),
    // 0.102% (all receivers 0.17%): the whole 14 m stage in 1024 texels, ~1.4 cm texels: edge staircase (F1, D5).
    ("directional_shadows:scene", 0.135),
    // 0.096% (all receivers 0.155%): the view covers almost the whole stage, so the visible fit gains little here.
    ("directional_shadows:visible", 0.125),
    // 0.082% (all receivers 0.14%): the tightest texels of the three (D7); what remains is the edge staircase.
    ("directional_shadows:visible+tight", 0.110),
    // 0.181% (all receivers 0.28%): the stable extent is a sphere around the whole view frustum out to the far plane
    // (~45 m across), so texels are ~3x coarser than the visible fit's: stability costs
    // resolution (F2).
    ("directional_shadows:snap", 0.240),
    // 0.082% (all receivers 0.138%): the same map as directional_shadows:visible+tight, read the same way (F1).
    ("pcf:nearest", 0.110),
    // 0.150% (false 0.116%): 16384 units, the B6 sweep's acne-free constant, still leaves specks where the light
    // grazes the curved objects' flanks, which only the slope-scaled offset follows.
    ("bias:constant", 0.200),
    // 0.081%: glPolygonOffset(2, 4) with one nearest texel: directional_shadows:visible+tight's picture (B6).
    ("bias:slope", 0.110),
    // 0.086% (false 0.057%): the lookups moved along the normal shift the shadow's edge by a fraction of a texel.
    ("bias:normal-offset", 0.115),
    // 0.567% (false 0.533%): the dFdx/dFdy plane means nothing where a 2x2 quad spans two triangles of a curved mesh
    // or a silhouette: acne specks on the sphere, the torus and the object edges (B6).
    ("bias:receiver-plane", 0.750),
    // 0.251% (false 0.217%): the triangle's own plane is exact on flat faces; on a concave curve (the torus's inner
    // ring) the neighbouring triangle at the texel's centre rises above it and shadows falsely (B6).
    ("bias:adaptive", 0.330),
    // 0.113% (all receivers 0.181%): F4's artefact: interpolated depths bend the edge and add false shadow where
    // depths differ a lot (silhouettes), on top of the staircase.
    ("pcf:linear-depth", 0.150),
    // 0.066% (all receivers 0.119%): 2x2 PCF blends the staircase; what remains is the edge's half-texel offset.
    ("pcf:hardware", 0.090),
    // 0.047% (all receivers 0.104%): 5x5 taps with receiver-plane bias: a penumbra ±2.5 texels wide, centred on the
    // hard edge, so only its outer half is on the wrong side of 0.5.
    ("pcf:grid", 0.065),
    // 0.113% (all receivers 0.242%), mostly missing shadow: at C = 80 exp(-C·(z - z0)) stays above 0.5 where the
    // receiver is within ~0.9% of the light-space depth range below its occluder (contacts,
    // the floating plate), and the blur lights the rim of small shadows (E4's leak).
    ("esm", 0.150),
    // 0.109% (all receivers 0.235%): as esm; log space changes the overflow, not the leak.
    ("esm:log-space", 0.145),
    // 0.115% (all receivers 0.254%) on the first frame: trilinear reads of the mip chain widen the blur a little at a
    // distance; the leak is esm's.
    ("esm:mipmaps", 0.150),
    // 0.046% (all receivers 0.157%), mostly missing shadow: the blurred moments' Chebyshev bound stays above 0.5 on
    // the rim of small shadows (the pole's, the plates'), and V9's bleeding under the stacked
    // occluders.
    ("vsm", 0.060),
    // 0.092% (all receivers 0.191%): linstep(0.3, 1, p) removes the bleeding but darkens the outer half of every
    // penumbra, where p < 0.3 becomes shadow (false shadow rises).
    ("vsm:bleed-reduction", 0.120),
    // 0.045% (all receivers 0.165%) on the first frame: as vsm, the coarser levels soften distant edges.
    ("vsm:mipmaps", 0.060),
    // 0.043% (false 0.024%, missing 0.018%): as vsm, the blurred bound on the rim of small shadows; the
    // warps leave less missing shadow under the stacked occluders and a little more false shadow.
    ("evsm", 0.060),
    // 0.045% (false 0.020%, missing 0.024%): the positive warp alone.
    ("evsm:2", 0.060),
    // 0.045% (false 0.014%, missing 0.031%): as vsm, the blurred bound lights the rim of small shadows; the
    // four moments bleed less under the stacked occluders.
    ("msm", 0.060),
    // 0.053% (false 0.012%, missing 0.061%) against the hard reference: the 2° light's penumbrae, half of each
    // on the wrong side of 0.5 where the gap is large (the stacked occluders, the pillar's far shadow).
    // 0.053% (false 0.012%, missing 0.041%): as msm; the 16-bit storage and its larger bias light a little more of
    // the small shadows' rims.
    ("msm:quantize", 0.070),
    ("pcss", 0.070),
    // 0.058% (false 0.019%, missing 0.066%): as pcss, with the 0.1-unit disk of the point light.
    ("pcss:point", 0.075),
    // 0.358% (all receivers 0.50%), almost all missing shadow: four terms resolve the step only to ~1/(4M·scale) of
    // the light-space depth range (~0.3 m here), so casters closer than that to their
    // receiver (the boxes' contact shadows, the floating plate) leak light (C2).
    ("convolution_shadows", 0.470),
    // 0.190% (all receivers 0.30%): eight terms halve the leak band; the ringing is damped by the attenuation.
    ("convolution_shadows:m8", 0.250),
    // 0.383% (all receivers 0.53%) on the first frame: as convolution_shadows, the leak band of four terms.
    ("convolution_shadows:mipmaps", 0.500),
    // 0.034% (all receivers 0.061%): the visible fit at psm's default 2048²: the finest uniform map here.
    ("psm:uniform", 0.045),
    // 0.164% (all receivers 0.29%), mostly missing shadow: this light comes from behind the camera, so PSM takes the
    // inverted projection; with the depth order reversed the polygon offset pulls receivers
    // towards their occluders and light leaks along the sphere's and torus's terminators.
    ("psm:psm", 0.215),
    // 0.053% (all receivers 0.088%): the warp spends texels near the eye; on this small stage it gains little over
    // uniform (the large scene is where it wins, tests/psm.rs).
    ("psm:lispsm", 0.070),
    // 0.092% (0.085% before the range was snapped to 1/8-octave steps for stability; all
    // receivers 0.161%): the splits divide 6.6–21 m, where the camera sees the objects (they divided
    // 0.05–22 m and every pixel fell into the last cascade: 0.249%); each cascade is a
    // stable sphere around its slice, so the near ones still span most of the stage.
    ("cascaded_shadows", 0.120),
    // 0.069% (all receivers 0.122%) (0.212% when the splits divided [near, far]): tight sub-frustum boxes, more
    // texels per cascade.
    ("cascaded_shadows:tight", 0.090),
    // 0.081% (0.074% with the range unsnapped; all receivers 0.172%): VSM per cascade: soft edges, the missing-shadow rim
    // of small shadows.
    ("cascaded_shadows:vsm", 0.110),
    // 0.067% (all receivers 0.105%): SDSM (B4), the depth buffer's range and each cascade's box fitted to its own
    // samples: the tightest boxes of all the cascade entries.
    ("cascaded_shadows:sdsm", 0.090),
];

/// AO techniques: (entry, largest MAE against ray-traced AO at the technique's radius).
const AO_BOUNDS: &[(&str, f64)] = &[
    // 0.0054 measured (correlation 0.975): the same rays as the reference, from texel centres
    // 3.6 cm apart on the ground instead of from every pixel, quantised to 8 bits.
    ("ao_bake", 0.02),
    // 0.026 measured (correlation 0.84): SSAO sees only the depth buffer, so occluders hidden
    // behind the first surface and the range check's fade make it lighter than the truth
    // under the sphere and torus; the box blur softens creases.
    ("ssao:hemisphere", 0.05),
    // 0.030 (correlation 0.79): the whole sphere without normals, doubled; flat surfaces are
    // right, creases are coarser.
    ("ssao:crytek", 0.06),
    // 0.0139 measured (correlation 0.926): the horizons see only the depth buffer too, so occluders hidden
    // behind the first surface are missed (under the sphere and the torus, inside the niche), but the
    // closed-form cosine-weighted arc needs no bias and reads 1 on open ground.
    ("gtao", 0.018),
];

#[test]
fn every_technique_stays_under_its_mismatch_bound() {
    let _lock = common::gl_lock();
    let mut failures = Vec::new();
    for entry in REGISTRY {
        let ambient = entry.light == shadowlab::techniques::LightKind::Ambient;
        let bounds = if ambient { AO_BOUNDS } else { BOUNDS };
        let Some(&(_, bound)) = bounds.iter().find(|(n, _)| *n == entry.name) else {
            failures.push(format!("{}: no bound in tests/mismatch.rs", entry.name));
            continue;
        };
        let r = common::render_entry(entry.name, common::default_scene(), None, (1280, 720), &[]);
        let reference = r.reference(LightModel::Hard).unwrap();
        if ambient {
            let ao = reference.ao.expect("an AO technique gets an AO reference");
            eprintln!("{:<36} AO MAE {:.4} (bound {bound}), correlation {:.3}", entry.name, ao.mae, ao.correlation);
            if ao.mae > bound {
                failures.push(format!("{}: AO MAE {:.4} over its bound {bound}", entry.name, ao.mae));
            }
            common::assert_no_gl_errors(&r.gpu);
            continue;
        }
        let m = reference.metrics;
        eprintln!(
            "{:<36} mismatch {:.3}% (bound {bound}%), false {:.3}%, missing {:.3}%",
            entry.name, m.mismatch_pct, m.false_shadow_pct, m.missing_shadow_pct
        );
        if m.mismatch_pct > bound {
            failures.push(format!("{}: mismatch {:.3}% over its bound {bound}%", entry.name, m.mismatch_pct));
        }
        common::assert_no_gl_errors(&r.gpu);
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
