//! GL_TIME_ELAPSED queries.

use glow::HasContext;

use super::Gl;

/// GL_TIME_ELAPSED around one pass. On llvmpipe it under-reports, so reports show it only
/// beside the CPU time measured with glFinish.
pub struct TimerQuery {
    gl: Gl,
    raw: glow::Query,
}

impl TimerQuery {
    pub fn new(gl: &Gl) -> TimerQuery {
        TimerQuery { gl: gl.clone(), raw: unsafe { gl.create_query() }.expect("glGenQueries") }
    }
    pub fn begin(&self) {
        unsafe { self.gl.begin_query(glow::TIME_ELAPSED, self.raw) };
    }
    pub fn end(&self) {
        unsafe { self.gl.end_query(glow::TIME_ELAPSED) };
    }
    /// The elapsed time in milliseconds, if the query has a result (call after glFinish, or
    /// it may still be pending).
    pub fn millis(&self) -> Option<f64> {
        unsafe {
            if self.gl.get_query_parameter_u32(self.raw, glow::QUERY_RESULT_AVAILABLE) == 0 {
                return None;
            }
            let ms = self.gl.get_query_parameter_u64(self.raw, glow::QUERY_RESULT) as f64 / 1.0e6;
            ms.is_finite().then_some(ms)
        }
    }
}

impl Drop for TimerQuery {
    fn drop(&mut self) {
        unsafe { self.gl.delete_query(self.raw) };
    }
}
