//! The procedural stages. `default` is built to exercise every point of the lecture; `large`
//! is a town street over a kilometre long for PSM and cascades (L1-L6); the three `peer-*`
//! stages are built from the public descriptions of the tutorial programs students know
//! best (LearnOpenGL's shadow mapping, point shadows and cascaded shadow mapping), for
//! `bench --peer`; `gaps` holds two plates at two heights over the ground, for contact
//! hardening (PCSS, B3).

use glam::Vec3;

use super::{Camera, MeshBuilder, Scene};

const GROUND: Vec3 = Vec3::new(0.72, 0.72, 0.68);
const CLAY: Vec3 = Vec3::new(0.80, 0.55, 0.42);
const STONE: Vec3 = Vec3::new(0.62, 0.64, 0.70);
const METAL: Vec3 = Vec3::new(0.45, 0.50, 0.58);
const GREEN: Vec3 = Vec3::new(0.35, 0.62, 0.35);
const BLUE: Vec3 = Vec3::new(0.40, 0.52, 0.80);

/// About 30k triangles on a 14 m × 14 m ground:
/// - boxes resting on the ground: contact shadows (peter-panning shows as a gap at the foot);
/// - a tall thin pillar and a 4 cm pole: thin casters that a coarse map loses;
/// - a sphere and a torus: curved receivers, where acne shows first;
/// - a plate floating 5 cm above the ground: too much bias detaches its shadow;
/// - two plates stacked at 1.0 m and 2.0 m over the ground: VSM light bleeding (V9);
/// - a staircase and a concave niche: creases for ambient occlusion (A1).
pub fn default_stage() -> Scene {
    let meshes = vec![
        MeshBuilder::new("ground", GROUND)
            .quad(Vec3::new(-7.0, 0.0, 7.0), Vec3::X * 14.0, -Vec3::Z * 14.0, 48)
            .finish(),
        MeshBuilder::new("boxes", CLAY)
            .block(-2.6, 1.4, 0.0, Vec3::splat(1.0))
            .block(-1.2, 2.6, 0.0, Vec3::new(0.8, 0.6, 0.8))
            .block(-1.75, 1.75, 1.0, Vec3::splat(0.5))
            .finish(),
        MeshBuilder::new("pillar", STONE).block(2.4, -2.4, 0.0, Vec3::new(0.3, 4.0, 0.3)).finish(),
        MeshBuilder::new("pole", METAL).cylinder(Vec3::new(1.3, 0.0, 2.9), 0.04, 3.0, 24).finish(),
        MeshBuilder::new("sphere", BLUE).sphere(Vec3::new(0.6, 0.8, 0.2), 0.8, 96, 48).finish(),
        MeshBuilder::new("torus", GREEN).torus(Vec3::new(2.6, 0.25, 1.4), 0.7, 0.25, 128, 48).finish(),
        MeshBuilder::new("floating_plate", METAL)
            .cuboid(Vec3::new(0.0, 0.075, 2.9), Vec3::new(0.6, 0.025, 0.6))
            .finish(),
        MeshBuilder::new("stacked_occluders", STONE)
            .cuboid(Vec3::new(-3.4, 2.0, -2.0), Vec3::new(0.9, 0.03, 0.9))
            .cuboid(Vec3::new(-3.1, 1.0, -1.7), Vec3::new(0.45, 0.03, 0.45))
            .finish(),
        staircase(Vec3::new(4.2, 0.0, -0.4), 6),
        niche(Vec3::new(-4.6, 0.0, 3.6)),
    ];
    let camera = Camera {
        eye: Vec3::new(6.5, 5.5, 8.5),
        target: Vec3::new(-0.2, 0.6, 0.0),
        up: Vec3::Y,
        fov_y_deg: 50.0,
        near: 0.05,
        far: 40.0,
    };
    Scene::new("default", meshes, camera, Vec3::new(1.0, 5.5, 1.2), Vec3::new(-0.45, -1.0, -0.35))
}

/// Steps rising along -z, each 0.2 m high and 0.3 m deep.
fn staircase(origin: Vec3, steps: u32) -> super::Mesh {
    let mut b = MeshBuilder::new("staircase", CLAY);
    for i in 0..steps {
        let h = 0.2 * (i + 1) as f32;
        b = b.block(origin.x, origin.z - 0.3 * i as f32, 0.0, Vec3::new(1.2, h, 0.3));
    }
    b.finish()
}

/// A cubby open towards +x (towards the default camera): back wall, two side walls and a
/// roof, standing on the ground.
fn niche(c: Vec3) -> super::Mesh {
    MeshBuilder::new("niche", STONE)
        .block(c.x - 0.6, c.z, 0.0, Vec3::new(0.15, 1.4, 1.6))
        .block(c.x, c.z - 0.725, 0.0, Vec3::new(1.05, 1.4, 0.15))
        .block(c.x, c.z + 0.725, 0.0, Vec3::new(1.05, 1.4, 0.15))
        .block(c.x - 0.075, c.z, 1.4, Vec3::new(1.2, 0.12, 1.6))
        .finish()
}

/// The small deterministic generator for point sets and tests (Numerical Recipes' 32-bit
/// LCG): uniform floats in [0, 1) from the top 24 bits, the same on every machine.
pub struct Lcg32(pub u32);

impl Lcg32 {
    pub fn uniform(&mut self) -> f32 {
        self.0 = self.0.wrapping_mul(1664525).wrapping_add(1013904223);
        (self.0 >> 8) as f32 / (1u32 << 24) as f32
    }
}

/// A deterministic generator (a 64-bit LCG) so the town is the same on every machine.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next()
    }
}

/// A straight street 1.2 km long along z, 20 m wide, lined with buildings, street lamps and
/// trees. The camera stands at eye height at one end looking down the street.
pub fn large_town() -> Scene {
    const HALF_LENGTH: f32 = 600.0;
    let mut rng = Lcg(9);
    let mut buildings = MeshBuilder::new("buildings", STONE);
    for side in [-1.0f32, 1.0] {
        let mut z = -HALF_LENGTH;
        while z < HALF_LENGTH - 10.0 {
            let width = rng.range(12.0, 24.0).min(HALF_LENGTH - z);
            let depth = rng.range(10.0, 20.0);
            let height = rng.range(6.0, 36.0);
            let x = side * (12.0 + depth * 0.5);
            buildings = buildings.block(x, z + width * 0.5, 0.0, Vec3::new(depth, height, width - 2.0));
            z += width;
        }
    }
    let mut poles = MeshBuilder::new("poles", METAL);
    let mut trees = MeshBuilder::new("trees", GREEN);
    let mut z = -HALF_LENGTH + 5.0;
    while z < HALF_LENGTH {
        for side in [-1.0f32, 1.0] {
            poles = poles.cylinder(Vec3::new(side * 9.0, 0.0, z), 0.12, 8.0, 10);
            let tz = z + 15.0;
            if tz < HALF_LENGTH {
                trees = trees.cylinder(Vec3::new(side * 7.0, 0.0, tz), 0.25, 3.0, 8).sphere(
                    Vec3::new(side * 7.0, 4.2, tz),
                    rng.range(1.4, 2.0),
                    12,
                    8,
                );
            }
        }
        z += 30.0;
    }
    let ground = MeshBuilder::new("ground", GROUND)
        .quad(Vec3::new(-60.0, 0.0, HALF_LENGTH + 20.0), Vec3::X * 120.0, -Vec3::Z * (2.0 * HALF_LENGTH + 40.0), 24)
        .finish();
    let camera = Camera::looking_at(Vec3::new(-2.0, 1.7, HALF_LENGTH - 20.0), Vec3::new(0.0, 3.0, 0.0), 60.0, 1300.0);
    let mut scene = Scene::new(
        "large",
        vec![ground, buildings.finish(), poles.finish(), trees.finish()],
        camera,
        Vec3::new(0.0, 7.5, HALF_LENGTH - 35.0),
        Vec3::new(-0.6, -0.7, -0.25),
    );
    scene.camera.near = 0.1;
    scene
}

// ---------------------------------------------------------------------------------------------
// The peers' stages (bench --peer), from the tutorials' published descriptions: sizes in
// their units, cubes of side 2 scaled as they scale them.
// ---------------------------------------------------------------------------------------------

/// The camera the tutorials start with: at (0, 0, 3) looking down -z, 45°.
fn tutorial_camera(far: f32) -> Camera {
    Camera { eye: Vec3::new(0.0, 0.0, 3.0), target: Vec3::ZERO, up: Vec3::Y, fov_y_deg: 45.0, near: 0.1, far }
}

/// Shadow mapping (directional): a 25 × 25 plane at y = −0.5 and three cubes, one of them
/// turned 60° about (1, 0, 1); the light at (−2, 4, −1) looks at the origin.
pub fn peer_directional() -> Scene {
    let turned = glam::Quat::from_axis_angle(Vec3::new(1.0, 0.0, 1.0).normalize(), 60f32.to_radians());
    let meshes = vec![
        MeshBuilder::new("plane", GROUND)
            .quad(Vec3::new(-25.0, -0.5, 25.0), Vec3::X * 50.0, -Vec3::Z * 50.0, 1)
            .finish(),
        MeshBuilder::new("cubes", CLAY)
            .cuboid(Vec3::new(0.0, 1.5, 0.0), Vec3::splat(0.5))
            .cuboid(Vec3::new(2.0, 0.0, 1.0), Vec3::splat(0.5))
            .turned_cuboid(Vec3::new(-1.0, 0.0, 2.0), Vec3::splat(0.25), turned)
            .finish(),
    ];
    let light = Vec3::new(-2.0, 4.0, -1.0);
    Scene::new("peer-directional", meshes, tutorial_camera(100.0), light, -light)
}

/// Point shadows: a room (a cube of half side 5 seen from inside) with five cubes, one turned
/// 60°, and the light at the origin.
pub fn peer_point() -> Scene {
    let turned = glam::Quat::from_axis_angle(Vec3::new(1.0, 0.0, 1.0).normalize(), 60f32.to_radians());
    let h = 5.0;
    let room = MeshBuilder::new("room", GROUND)
        .quad(Vec3::new(-h, -h, -h), Vec3::Z * 2.0 * h, Vec3::X * 2.0 * h, 1) // floor, facing +y
        .quad(Vec3::new(-h, h, -h), Vec3::X * 2.0 * h, Vec3::Z * 2.0 * h, 1) // ceiling, facing -y
        .quad(Vec3::new(-h, -h, -h), Vec3::X * 2.0 * h, Vec3::Y * 2.0 * h, 1) // back, facing +z
        .quad(Vec3::new(-h, -h, h), Vec3::Y * 2.0 * h, Vec3::X * 2.0 * h, 1) // front, facing -z
        .quad(Vec3::new(-h, -h, -h), Vec3::Y * 2.0 * h, Vec3::Z * 2.0 * h, 1) // left, facing +x
        .quad(Vec3::new(h, -h, -h), Vec3::Z * 2.0 * h, Vec3::Y * 2.0 * h, 1) // right, facing -x
        .finish();
    let cubes = MeshBuilder::new("cubes", CLAY)
        .cuboid(Vec3::new(4.0, -3.5, 0.0), Vec3::splat(0.5))
        .cuboid(Vec3::new(2.0, 3.0, 1.0), Vec3::splat(0.75))
        .cuboid(Vec3::new(-3.0, -1.0, 0.0), Vec3::splat(0.5))
        .cuboid(Vec3::new(-1.5, 1.0, 1.5), Vec3::splat(0.5))
        .turned_cuboid(Vec3::new(-1.5, 2.0, -3.0), Vec3::splat(0.75), turned)
        .finish();
    Scene::new("peer-point", vec![room, cubes], tutorial_camera(100.0), Vec3::ZERO, Vec3::new(-0.4, -1.0, -0.3))
}

/// Where the cascades tutorial's ten cubes stand: (centre, turn in degrees about (1, 0, 1),
/// half side), as its generator draws them with the seed it keeps commented out (`seed(2)`,
/// mt19937, uniform offsets in [−10, 10] with 10 added to y, turns in [0, 180], half sides in
/// [1, 2]), read off the tutorial's own matrices in a build of it here (g++ 12): the numbers,
/// not the code, so both programs draw the same boxes.
const PEER_CASCADE_CUBES: [([f32; 3], f32, f32); 10] = [
    ([-9.4815, 3.7016, -1.2801], 167.677, 1.5497),
    ([-0.3050, 8.7064, 8.9546], 75.666, 1.3205),
    ([-5.9070, 3.0885, -3.3933], 125.795, 1.6193),
    ([-0.2965, 5.9931, -7.6010], 48.029, 1.6327),
    ([0.5828, 16.3645, 2.4227], 122.945, 1.1346),
    ([1.7359, 10.2716, -0.0288], 33.199, 1.7198),
    ([7.0795, 5.1700, 5.7067], 98.317, 1.4942),
    ([-6.4603, 16.9312, -1.8538], 14.336, 1.9696),
    ([-8.6943, 5.9404, 0.1049], 51.816, 1.4281),
    ([-6.3655, 1.9306, -7.6761], 22.889, 1.4943),
];

/// Cascaded shadow mapping (LearnOpenGL's 2021 guest chapter): a 50 × 50 plane at y = −2 and
/// ten turned cubes of side 2 to 4 floating over it, the light's direction (20, 50, 20)
/// normalised (pointing at the light), a far plane of 500.
pub fn peer_cascades() -> Scene {
    let axis = Vec3::new(1.0, 0.0, 1.0).normalize();
    let mut cubes = MeshBuilder::new("cubes", CLAY);
    for (centre, degrees, half) in PEER_CASCADE_CUBES {
        let turn = glam::Quat::from_axis_angle(axis, degrees.to_radians());
        cubes = cubes.turned_cuboid(Vec3::from(centre), Vec3::splat(half), turn);
    }
    let meshes = vec![
        MeshBuilder::new("plane", GROUND)
            .quad(Vec3::new(-25.0, -2.0, 25.0), Vec3::X * 50.0, -Vec3::Z * 50.0, 1)
            .finish(),
        cubes.finish(),
    ];
    let to_light = Vec3::new(20.0, 50.0, 20.0);
    Scene::new("peer-cascades", meshes, tutorial_camera(500.0), to_light, -to_light)
}

// ---------------------------------------------------------------------------------------------
// Contact hardening (PCSS, B3)
// ---------------------------------------------------------------------------------------------

/// One plate of the `gaps` stage: its height over the ground and the middle of its z range.
#[derive(Clone, Copy, Debug)]
pub struct GapPlate {
    pub gap: f32,
    pub z: f32,
}

/// The `gaps` stage's plates: a small and a large occluder–receiver gap.
pub const GAPS: [GapPlate; 2] = [GapPlate { gap: 0.25, z: -0.65 }, GapPlate { gap: 1.0, z: 0.65 }];
/// Both plates end at this x; their shadows' edges fall on the ground beyond it (x larger).
pub const GAPS_EDGE_X: f32 = 0.0;

/// A 4 m ground and two thin plates 1.6 m × 0.9 m (x from −1.6 to 0), one 0.25 m and one
/// 1 m over it; both lights are to the −x side, so each plate's shadow edge falls on open
/// ground beyond x = 0, where a camera above sees it.
pub fn gaps() -> Scene {
    let mut plates = MeshBuilder::new("plates", METAL);
    for p in GAPS {
        plates = plates.cuboid(Vec3::new(GAPS_EDGE_X - 0.8, p.gap + 0.01, p.z), Vec3::new(0.8, 0.01, 0.45));
    }
    let meshes = vec![
        MeshBuilder::new("ground", GROUND).quad(Vec3::new(-2.0, 0.0, 2.0), Vec3::X * 4.0, -Vec3::Z * 4.0, 16).finish(),
        plates.finish(),
    ];
    let camera = Camera {
        eye: Vec3::new(2.6, 2.2, 2.4),
        target: Vec3::new(0.0, 0.2, 0.0),
        up: Vec3::Y,
        fov_y_deg: 50.0,
        near: 0.05,
        far: 20.0,
    };
    Scene::new("gaps", meshes, camera, Vec3::new(-2.0, 4.0, 0.0), Vec3::new(0.5, -1.0, 0.0))
}

/// The plainest stage, for defaults built on the default stage: a sphere of radius 1 floating
/// 0.5 m over a 12 m ground plane, the light 45° over the horizon. Smooth normals on a
/// tessellated sphere, a lit side that turns from facing the light to grazing it, and a
/// shadow on flat ground: what every bias and filter meets on any scene.
pub fn sphere_over_plane() -> Scene {
    let meshes = vec![
        MeshBuilder::new("ground", GROUND)
            .quad(Vec3::new(-6.0, 0.0, 6.0), Vec3::X * 12.0, -Vec3::Z * 12.0, 16)
            .finish(),
        MeshBuilder::new("sphere", CLAY).sphere(Vec3::new(0.0, 1.5, 0.0), 1.0, 48, 24).finish(),
    ];
    let camera = Camera::looking_at(Vec3::new(4.5, 3.2, 4.5), Vec3::new(-0.3, 0.6, -0.3), 45.0, 30.0);
    Scene::new("sphere", meshes, camera, Vec3::new(-3.0, 5.0, -1.0), Vec3::new(-0.5, -0.71, -0.5))
}

/// Straight down onto the plates' shadow edges (x from −0.2 to 1.2 up the image, z across).
pub fn gaps_top_camera() -> Camera {
    Camera {
        eye: Vec3::new(0.5, 5.0, 0.0),
        target: Vec3::new(0.5, 0.0, 0.0),
        up: Vec3::X,
        fov_y_deg: 16.0,
        near: 3.0,
        far: 6.0,
    }
}
