//! Vertex arrays with their buffers: an indexed mesh, and the full-screen triangle.

use glow::HasContext;

use super::Gl;

/// One indexed triangle list with interleaved float attributes.
pub struct MeshBuffers {
    gl: Gl,
    vao: glow::VertexArray,
    vbo: glow::Buffer,
    ebo: glow::Buffer,
    pub index_count: i32,
    /// (first index, index count) of each object, when the buffer holds several.
    pub ranges: Vec<(i32, i32)>,
}

impl MeshBuffers {
    /// `layout` lists the float count of each attribute in order (location 0, 1, ...).
    pub fn new(gl: &Gl, vertices: &[f32], indices: &[u32], layout: &[i32]) -> MeshBuffers {
        let stride: i32 = layout.iter().sum::<i32>() * 4;
        unsafe {
            let vao = gl.create_vertex_array().expect("glGenVertexArrays");
            let vbo = gl.create_buffer().expect("glGenBuffers");
            let ebo = gl.create_buffer().expect("glGenBuffers");
            gl.bind_vertex_array(Some(vao));
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
            gl.buffer_data_u8_slice(glow::ARRAY_BUFFER, as_bytes(vertices), glow::STATIC_DRAW);
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(ebo));
            gl.buffer_data_u8_slice(glow::ELEMENT_ARRAY_BUFFER, as_bytes(indices), glow::STATIC_DRAW);
            let mut offset = 0;
            for (loc, &n) in layout.iter().enumerate() {
                gl.enable_vertex_attrib_array(loc as u32);
                gl.vertex_attrib_pointer_f32(loc as u32, n, glow::FLOAT, false, stride, offset);
                offset += n * 4;
            }
            gl.bind_vertex_array(None);
            MeshBuffers {
                gl: gl.clone(),
                vao,
                vbo,
                ebo,
                index_count: indices.len() as i32,
                ranges: vec![(0, indices.len() as i32)],
            }
        }
    }

    pub fn draw(&self) {
        unsafe {
            self.gl.bind_vertex_array(Some(self.vao));
            self.gl.draw_elements(glow::TRIANGLES, self.index_count, glow::UNSIGNED_INT, 0);
        }
    }

    /// Draws object `i` of [`MeshBuffers::ranges`] alone.
    pub fn draw_object(&self, i: usize) {
        let (first, count) = self.ranges[i];
        unsafe {
            self.gl.bind_vertex_array(Some(self.vao));
            self.gl.draw_elements(glow::TRIANGLES, count, glow::UNSIGNED_INT, first * 4);
        }
    }
}

fn as_bytes<T: Copy>(v: &[T]) -> &[u8] {
    // SAFETY: f32 and u32 have no padding and any bit pattern is a valid u8.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast(), std::mem::size_of_val(v)) }
}

impl Drop for MeshBuffers {
    fn drop(&mut self) {
        unsafe {
            self.gl.delete_vertex_array(self.vao);
            self.gl.delete_buffer(self.vbo);
            self.gl.delete_buffer(self.ebo);
        }
    }
}

/// A triangle covering the viewport, generated from gl_VertexID (glsl/common/fullscreen.vert);
/// core profile still wants a vertex array bound, so this owns an empty one.
pub struct FullscreenTriangle {
    gl: Gl,
    vao: glow::VertexArray,
}

impl FullscreenTriangle {
    pub fn new(gl: &Gl) -> FullscreenTriangle {
        FullscreenTriangle { gl: gl.clone(), vao: unsafe { gl.create_vertex_array() }.expect("glGenVertexArrays") }
    }
    pub fn draw(&self) {
        unsafe {
            self.gl.bind_vertex_array(Some(self.vao));
            self.gl.draw_arrays(glow::TRIANGLES, 0, 3);
        }
    }
}

impl Drop for FullscreenTriangle {
    fn drop(&mut self) {
        unsafe { self.gl.delete_vertex_array(self.vao) };
    }
}
