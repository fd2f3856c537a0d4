//! Per-pixel visit marks for the breadth-first walks of a frame, cleared in O(1).
//!
//! Each walk takes a new number and marks the pixels it visits with it; a pixel is visited
//! by this walk when it holds this walk's number, so nothing is cleared between walks
//! (the marks are zeroed only when the numbers run out, once in 2³² walks).

/// The marks, a `u32` a pixel.
#[derive(Debug, Clone, Default)]
pub struct Visits {
    mark: Vec<u32>,
    walk: u32,
}

impl Visits {
    /// Sizes the marks for `n` pixels (allocates only when `n` changes).
    pub fn prepare(&mut self, n: usize) {
        if self.mark.len() != n {
            self.mark.clear();
            self.mark.resize(n, 0);
            self.walk = 0;
        }
    }

    /// Starts a new walk: no pixel is visited by it yet.
    pub fn begin(&mut self) {
        if self.walk == u32::MAX {
            self.mark.fill(0);
            self.walk = 0;
        }
        self.walk += 1;
    }

    /// Whether pixel `p` is visited by the current walk.
    #[inline]
    pub fn visited(&self, p: usize) -> bool {
        self.mark[p] == self.walk
    }

    /// Marks pixel `p` visited by the current walk.
    #[inline]
    pub fn visit(&mut self, p: usize) {
        self.mark[p] = self.walk;
    }
}
