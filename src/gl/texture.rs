//! Textures that delete themselves: 2D, cube maps face by face, 2D arrays; their formats and sizes.

use glow::HasContext;

use super::Gl;

pub struct Texture {
    gl: Gl,
    pub raw: glow::Texture,
    /// GL_TEXTURE_2D, GL_TEXTURE_CUBE_MAP or GL_TEXTURE_2D_ARRAY.
    pub target: u32,
    pub internal_format: u32,
    pub width: i32,
    pub height: i32,
    /// 6 for a cube map, the layer count for an array, 1 otherwise.
    pub layers: i32,
}

/// Bytes held by live textures in this process (llvmpipe keeps them in system memory).
static HELD: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// The most a [`reserve`] that passed counted (what was held and what it asked for): the
/// run's own estimate of its peak, which report.json prints beside the measured one (issue
/// 42, B1).
static RESERVED: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// The largest total this run's reservations counted, in bytes.
pub fn reserved() -> u64 {
    RESERVED.load(std::sync::atomic::Ordering::Relaxed)
}

/// A readback of `bytes` (this program's copy and the driver's) about to be made beside what
/// is held: counted in the run's estimate as it happens, since it may come when more is held
/// than when its map reserved it (the point light's cube cross after the depth floor).
pub(super) fn note_readback(bytes: u64) {
    let held = HELD.load(std::sync::atomic::Ordering::Relaxed);
    RESERVED.fetch_max(held + bytes, std::sync::atomic::Ordering::Relaxed);
}

/// This process's peak resident memory (VmHWM), in bytes; None where /proc does not say.
pub fn peak_resident() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kib =
        status.lines().find_map(|l| l.strip_prefix("VmHWM:")?.trim().strip_suffix("kB")?.trim().parse::<u64>().ok())?;
    Some(kib << 10)
}

/// The memory a run may hold in maps, targets and their readbacks (issue 28, item 5: sizes
/// inside the documented ranges took all memory and were killed): `SHADOWLAB_MAX_MEMORY_MIB`
/// if set, else half the machine's memory, and no more than three quarters of a process or
/// cgroup limit where one is set.
pub fn memory_budget() -> u64 {
    if let Ok(Some(bytes)) = memory_variable() {
        return bytes;
    }
    let read = |path: &str| std::fs::read_to_string(path).unwrap_or_default();
    let total_kib = read("/proc/meminfo")
        .lines()
        .find_map(|l| l.strip_prefix("MemTotal:")?.trim().strip_suffix("kB")?.trim().parse::<u64>().ok())
        .unwrap_or(8 << 20);
    let mut budget = (total_kib << 10) / 2;
    let address_space = read("/proc/self/limits")
        .lines()
        .find_map(|l| l.strip_prefix("Max address space")?.split_whitespace().next()?.parse::<u64>().ok());
    let cgroup = read("/sys/fs/cgroup/memory.max").trim().parse::<u64>().ok();
    for limit in [address_space, cgroup].into_iter().flatten() {
        budget = budget.min(limit / 4 * 3);
    }
    budget
}

/// The budget `SHADOWLAB_MAX_MEMORY_MIB` sets, in bytes; None where it is not set. A value that
/// is not a whole number of MiB from 0 to 2^40 is refused in one sentence (issue 42, M8: such
/// values were ignored while a refusal said the budget was "set by" the variable); every
/// program checks it before anything else ([`crate::app::cli::exit_with`]).
pub fn memory_variable() -> anyhow::Result<Option<u64>> {
    const MOST: u64 = 1 << 40;
    let Some(raw) = std::env::var_os("SHADOWLAB_MAX_MEMORY_MIB") else { return Ok(None) };
    let text = raw.to_string_lossy();
    match text.trim().parse::<u64>() {
        Ok(mib) if mib <= MOST => Ok(Some(mib << 20)),
        _ => anyhow::bail!(
            "SHADOWLAB_MAX_MEMORY_MIB is {:?}: give the memory budget as a whole number of MiB from 0 to {MOST}, for example 4096",
            text.as_ref()
        ),
    }
}

/// Says whether `bytes` more fit the budget beside what is held, before anything is
/// allocated: refused with the figures and `what` they are for.
pub fn reserve(bytes: u64, what: &str) -> anyhow::Result<()> {
    let held = HELD.load(std::sync::atomic::Ordering::Relaxed);
    let budget = memory_budget();
    if held + bytes > budget {
        let source = if std::env::var_os("SHADOWLAB_MAX_MEMORY_MIB").is_some() {
            "set by SHADOWLAB_MAX_MEMORY_MIB"
        } else {
            "half this machine's memory, or less under a limit; SHADOWLAB_MAX_MEMORY_MIB sets it"
        };
        anyhow::bail!(
            "{what} would take {} MiB beside the {} MiB already held, past this run's memory budget of {} MiB ({source}): choose a smaller size",
            bytes >> 20,
            held >> 20,
            budget >> 20
        );
    }
    RESERVED.fetch_max(held + bytes, std::sync::atomic::Ordering::Relaxed);
    Ok(())
}

/// glTexImage2D of level 0 on `target` (a 2D texture or one cube face), no data: the bound
/// texture's storage.
fn allocate_2d(gl: &Gl, target: u32, internal: u32, w: i32, h: i32) {
    let (format, ty) = pixel_format(internal);
    unsafe {
        gl.tex_image_2d(target, 0, internal as i32, w, h, 0, format, ty, glow::PixelUnpackData::Slice(None));
    }
}

/// (format, type) that pairs with an internal format for allocation and readback.
fn pixel_format(internal: u32) -> (u32, u32) {
    match internal {
        glow::DEPTH_COMPONENT16 | glow::DEPTH_COMPONENT24 | glow::DEPTH_COMPONENT32 => {
            (glow::DEPTH_COMPONENT, glow::UNSIGNED_INT)
        }
        glow::DEPTH_COMPONENT32F => (glow::DEPTH_COMPONENT, glow::FLOAT),
        glow::R8 => (glow::RED, glow::UNSIGNED_BYTE),
        glow::R16F | glow::R32F => (glow::RED, glow::FLOAT),
        glow::RG16F | glow::RG32F => (glow::RG, glow::FLOAT),
        glow::RGBA16F | glow::RGBA32F => (glow::RGBA, glow::FLOAT),
        glow::RGBA16 => (glow::RGBA, glow::UNSIGNED_SHORT),
        _ => (glow::RGBA, glow::UNSIGNED_BYTE),
    }
}

/// Bytes per texel, for the memory figures in reports (V8, L6).
pub fn bytes_per_texel(internal: u32) -> u64 {
    match internal {
        glow::R8 => 1,
        glow::DEPTH_COMPONENT16 | glow::R16F => 2,
        glow::DEPTH_COMPONENT24
        | glow::DEPTH_COMPONENT32
        | glow::DEPTH_COMPONENT32F
        | glow::R32F
        | glow::RG16F
        | glow::RGBA8 => 4,
        glow::RG32F | glow::RGBA16F | glow::RGBA16 => 8,
        glow::RGBA32F => 16,
        _ => 4,
    }
}

impl Texture {
    fn create(gl: &Gl, target: u32, internal: u32, w: i32, h: i32, layers: i32) -> Texture {
        let raw = unsafe { gl.create_texture() }.expect("glGenTextures cannot fail on a live context");
        unsafe {
            gl.bind_texture(target, Some(raw));
            gl.tex_parameter_i32(target, glow::TEXTURE_MIN_FILTER, glow::NEAREST as i32);
            gl.tex_parameter_i32(target, glow::TEXTURE_MAG_FILTER, glow::NEAREST as i32);
            gl.tex_parameter_i32(target, glow::TEXTURE_WRAP_S, glow::CLAMP_TO_EDGE as i32);
            gl.tex_parameter_i32(target, glow::TEXTURE_WRAP_T, glow::CLAMP_TO_EDGE as i32);
            gl.tex_parameter_i32(target, glow::TEXTURE_WRAP_R, glow::CLAMP_TO_EDGE as i32);
            gl.tex_parameter_i32(target, glow::TEXTURE_MAX_LEVEL, 0);
        }
        let t = Texture { gl: gl.clone(), raw, target, internal_format: internal, width: w, height: h, layers };
        HELD.fetch_add(t.bytes(), std::sync::atomic::Ordering::Relaxed);
        t
    }

    /// A 2D texture of `internal` format (depth or colour), nearest-filtered, clamped.
    pub fn new_2d(gl: &Gl, internal: u32, w: i32, h: i32) -> Texture {
        let t = Texture::create(gl, glow::TEXTURE_2D, internal, w, h, 1);
        allocate_2d(gl, glow::TEXTURE_2D, internal, w, h);
        t
    }

    /// A cube map allocated face by face with glTexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + i)
    /// (slide P3): the six targets are consecutive enums in the order +X, -X, +Y, -Y, +Z, -Z.
    pub fn new_cube(gl: &Gl, internal: u32, size: i32) -> Texture {
        let t = Texture::create(gl, glow::TEXTURE_CUBE_MAP, internal, size, size, 6);
        for face in 0..6 {
            allocate_2d(gl, glow::TEXTURE_CUBE_MAP_POSITIVE_X + face, internal, size, size);
        }
        t
    }

    /// A 2D array texture with `layers` layers (cascades, Fourier coefficient sets).
    pub fn new_2d_array(gl: &Gl, internal: u32, w: i32, h: i32, layers: i32) -> Texture {
        let t = Texture::create(gl, glow::TEXTURE_2D_ARRAY, internal, w, h, layers);
        let (format, ty) = pixel_format(internal);
        unsafe {
            gl.tex_image_3d(
                glow::TEXTURE_2D_ARRAY,
                0,
                internal as i32,
                w,
                h,
                layers,
                0,
                format,
                ty,
                glow::PixelUnpackData::Slice(None),
            )
        };
        t
    }

    /// Defines the full mip chain of a 2D texture (filled by [`Texture::generate_mipmaps`]).
    /// Every level must exist before the first glGenerateMipmap: raising GL_TEXTURE_MAX_LEVEL
    /// alone leaves the texture mipmap-incomplete, and sampling an incomplete texture (the
    /// first frame's blur did) reads zeros.
    pub fn allocate_mipmaps(&self) {
        let levels = (self.width.max(self.height) as f32).log2().floor() as i32;
        let (format, ty) = pixel_format(self.internal_format);
        unsafe {
            self.gl.bind_texture(self.target, Some(self.raw));
            for level in 1..=levels {
                let (w, h) = ((self.width >> level).max(1), (self.height >> level).max(1));
                self.gl.tex_image_2d(
                    self.target,
                    level,
                    self.internal_format as i32,
                    w,
                    h,
                    0,
                    format,
                    ty,
                    glow::PixelUnpackData::Slice(None),
                );
            }
            self.gl.tex_parameter_i32(self.target, glow::TEXTURE_MAX_LEVEL, levels);
        }
    }

    /// The mip levels a sampler may read (GL_TEXTURE_BASE_LEVEL..GL_TEXTURE_MAX_LEVEL; a
    /// texelFetch's level counts from the base). Drawing a level while reading only the one
    /// before it is then no feedback loop.
    pub fn set_level_range(&self, base: i32, max: i32) {
        unsafe {
            self.gl.bind_texture(self.target, Some(self.raw));
            self.gl.tex_parameter_i32(self.target, glow::TEXTURE_BASE_LEVEL, base);
            self.gl.tex_parameter_i32(self.target, glow::TEXTURE_MAX_LEVEL, max);
        }
    }

    /// glGenerateMipmap: the prefilter of F7 (and, for a depth map, the pointless one of F4).
    pub fn generate_mipmaps(&self) {
        unsafe {
            self.gl.bind_texture(self.target, Some(self.raw));
            self.gl.generate_mipmap(self.target);
        }
    }

    pub fn set_filter(&self, min: u32, mag: u32) {
        unsafe {
            self.gl.bind_texture(self.target, Some(self.raw));
            self.gl.tex_parameter_i32(self.target, glow::TEXTURE_MIN_FILTER, min as i32);
            self.gl.tex_parameter_i32(self.target, glow::TEXTURE_MAG_FILTER, mag as i32);
        }
    }

    /// Hardware depth comparison (GL_COMPARE_REF_TO_TEXTURE with GL_LEQUAL): the texture is
    /// then read through a shadow sampler, which returns the comparison's result, and with
    /// GL_LINEAR the 2x2 average of four results (hardware PCF, slide F5).
    pub fn set_compare(&self, on: bool) {
        self.set_compare_func(on, glow::LEQUAL);
    }

    /// As [`Texture::set_compare`] with another comparison (GL_GEQUAL for a map that keeps
    /// the greatest depth).
    pub fn set_compare_func(&self, on: bool, func: u32) {
        unsafe {
            self.gl.bind_texture(self.target, Some(self.raw));
            let mode = if on { glow::COMPARE_REF_TO_TEXTURE } else { glow::NONE };
            self.gl.tex_parameter_i32(self.target, glow::TEXTURE_COMPARE_MODE, mode as i32);
            self.gl.tex_parameter_i32(self.target, glow::TEXTURE_COMPARE_FUNC, func as i32);
        }
    }

    /// Binds to texture unit `unit` (see [`Program::set_texture`], which picks the unit).
    pub(super) fn bind(&self, unit: u32) {
        unsafe {
            self.gl.active_texture(glow::TEXTURE0 + unit);
            self.gl.bind_texture(self.target, Some(self.raw));
        }
    }

    pub fn bytes(&self) -> u64 {
        self.width as u64 * self.height as u64 * self.layers as u64 * bytes_per_texel(self.internal_format)
    }

    pub fn format_name(&self) -> &'static str {
        match self.internal_format {
            glow::DEPTH_COMPONENT16 => "DEPTH_COMPONENT16",
            glow::DEPTH_COMPONENT24 => "DEPTH_COMPONENT24",
            glow::DEPTH_COMPONENT32 => "DEPTH_COMPONENT32",
            glow::DEPTH_COMPONENT32F => "DEPTH_COMPONENT32F",
            glow::R8 => "R8",
            glow::RG16F => "RG16F",
            glow::R32F => "R32F",
            glow::RG32F => "RG32F",
            glow::RGBA16 => "RGBA16",
            glow::RGBA16F => "RGBA16F",
            glow::RGBA32F => "RGBA32F",
            glow::RGBA8 => "RGBA8",
            _ => "other",
        }
    }
}

impl Drop for Texture {
    fn drop(&mut self) {
        HELD.fetch_sub(self.bytes(), std::sync::atomic::Ordering::Relaxed);
        unsafe { self.gl.delete_texture(self.raw) };
    }
}
