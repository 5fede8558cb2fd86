//! Reading pixels back. GL's row 0 is the bottom of the image; PNG's is the top, so every
//! readback that becomes an image flips rows here, once.

use glow::HasContext;
use image::{Rgba, RgbaImage};

use super::{Framebuffer, Gl, Texture};

fn flip_rows<T: Copy>(data: &mut [T], row_len: usize) {
    let rows = data.len() / row_len;
    for y in 0..rows / 2 {
        let (top, bottom) = data.split_at_mut((rows - 1 - y) * row_len);
        top[y * row_len..(y + 1) * row_len].swap_with_slice(&mut bottom[..row_len]);
    }
}

/// Colour attachment `index` of `fb` as an RGBA8 image, top row first.
pub fn read_rgba8(gl: &Gl, fb: &Framebuffer, index: u32) -> RgbaImage {
    read_rgba8_from(gl, Some(fb.raw), glow::COLOR_ATTACHMENT0 + index, fb.width as usize, fb.height as usize)
}

/// The window's back buffer (`w`×`h`) as an RGBA8 image, top row first: the viewer's
/// screenshot.
pub fn read_window_rgba8(gl: &Gl, w: u32, h: u32) -> RgbaImage {
    read_rgba8_from(gl, None, glow::BACK, w as usize, h as usize)
}

fn read_rgba8_from(gl: &Gl, fb: Option<glow::Framebuffer>, buffer: u32, w: usize, h: usize) -> RgbaImage {
    let mut data = vec![0u8; w * h * 4];
    unsafe {
        gl.bind_framebuffer(glow::READ_FRAMEBUFFER, fb);
        gl.read_buffer(buffer);
        gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
        gl.read_pixels(
            0,
            0,
            w as i32,
            h as i32,
            glow::RGBA,
            glow::UNSIGNED_BYTE,
            glow::PixelPackData::Slice(Some(&mut data)),
        );
    }
    flip_rows(&mut data, w * 4);
    RgbaImage::from_raw(w as u32, h as u32, data).unwrap_or_else(|| RgbaImage::from_pixel(1, 1, Rgba([0, 0, 0, 255])))
}

/// Colour attachment `index` as RGBA floats, top row first (w*h*4 values).
pub fn read_rgba_f32(gl: &Gl, fb: &Framebuffer, index: u32) -> Vec<f32> {
    let (w, h) = (fb.width as usize, fb.height as usize);
    let mut data = vec![0f32; w * h * 4];
    unsafe {
        gl.bind_framebuffer(glow::READ_FRAMEBUFFER, Some(fb.raw));
        gl.read_buffer(glow::COLOR_ATTACHMENT0 + index);
        gl.read_pixels(
            0,
            0,
            w as i32,
            h as i32,
            glow::RGBA,
            glow::FLOAT,
            glow::PixelPackData::Slice(Some(bytes_mut(&mut data))),
        );
    }
    flip_rows(&mut data, w * 4);
    data
}

/// The depth attachment of `fb` as window-space depth in [0, 1], top row first.
pub fn read_depth(gl: &Gl, fb: &Framebuffer) -> Vec<f32> {
    let (w, h) = (fb.width as usize, fb.height as usize);
    super::texture::note_readback((w * h * 8) as u64);
    let mut data = vec![0f32; w * h];
    unsafe {
        gl.bind_framebuffer(glow::READ_FRAMEBUFFER, Some(fb.raw));
        gl.read_pixels(
            0,
            0,
            w as i32,
            h as i32,
            glow::DEPTH_COMPONENT,
            glow::FLOAT,
            glow::PixelPackData::Slice(Some(bytes_mut(&mut data))),
        );
    }
    flip_rows(&mut data, w);
    data
}

/// One image of a depth texture (`target` = GL_TEXTURE_2D or a cube face target) read with
/// glGetTexImage, in GL's own row order (row 0 = t = 0): cube faces are shown that way.
pub fn read_texture_depth(gl: &Gl, texture: &Texture, target: u32) -> Vec<f32> {
    note_texture_readback(texture, 1);
    let mut data = vec![0f32; (texture.width * texture.height) as usize];
    unsafe {
        gl.bind_texture(texture.target, Some(texture.raw));
        gl.get_tex_image(
            target,
            0,
            glow::DEPTH_COMPONENT,
            glow::FLOAT,
            glow::PixelPackData::Slice(Some(bytes_mut(&mut data))),
        );
    }
    data
}

/// The red channel of a float colour texture's level 0 (glGetTexImage), in GL's row order.
pub fn read_texture_red(gl: &Gl, texture: &Texture) -> Vec<f32> {
    read_texture_channels(gl, texture, glow::RED, 1)
}

/// Level 0 of a float colour texture as `format` (GL_RED, GL_RG, GL_RGBA with `channels`
/// floats per texel), in GL's row order.
pub fn read_texture_channels(gl: &Gl, texture: &Texture, format: u32, channels: usize) -> Vec<f32> {
    note_texture_readback(texture, channels);
    let mut data = vec![0f32; (texture.width * texture.height) as usize * channels];
    unsafe {
        gl.bind_texture(texture.target, Some(texture.raw));
        gl.pixel_store_i32(glow::PACK_ALIGNMENT, 4);
        gl.get_tex_image(
            texture.target,
            0,
            format,
            glow::FLOAT,
            glow::PixelPackData::Slice(Some(bytes_mut(&mut data))),
        );
    }
    data
}

/// Counts a readback of one image of `texture` as `channels` floats a texel, and the
/// driver's copy of it in the texture's format, in the run's memory estimate.
fn note_texture_readback(texture: &Texture, channels: usize) {
    let texels = texture.width as u64 * texture.height as u64;
    super::texture::note_readback(texels * (4 * channels as u64 + super::bytes_per_texel(texture.internal_format)));
}

fn bytes_mut(v: &mut [f32]) -> &mut [u8] {
    // SAFETY: any byte pattern written by GL is a valid f32.
    unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr().cast(), std::mem::size_of_val(v)) }
}

#[cfg(test)]
mod tests {
    #[test]
    fn flip_rows_reverses_row_order() {
        let mut v = vec![1, 1, 2, 2, 3, 3];
        super::flip_rows(&mut v, 2);
        assert_eq!(v, vec![3, 3, 2, 2, 1, 1]);
    }
}
