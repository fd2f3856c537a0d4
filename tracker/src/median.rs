//! Median filter (3×3 or 5×5) that ignores missing samples.
//!
//! Contract, for a window of `n = k²` samples around a pixel:
//! - the output is valid only when more than half the window (`2·valid > n`) holds a
//!   measurement; it is then the *lower* median of the valid samples (with `m` valid samples
//!   sorted ascending, the one at index `(m − 1) / 2`), so it is always one of the samples;
//! - otherwise, and in the outermost `k / 2` rows and columns, the output is 0 (missing).
//!
//! The fast path sorts 16 pixels at once with a Batcher odd–even merge network (pruned to
//! `n` inputs) over `i16` lanes, so missing samples (0) sort first and their count selects
//! the order statistic without a branch. On CPUs with AVX2 the network runs written out in
//! 256-bit registers ([`avx2`]); elsewhere a portable copy walks the network's table. It works only across the columns that the key's
//! row spans can reach: elsewhere every window is empty, so the output is 0 either way.
//! [`median_naive`] is the definition, and a proptest holds the two equal.

use serde::{Deserialize, Serialize};

use crate::image::DepthImage;
use crate::keying::KeyStats;
use crate::TrackerError;

/// The filter's window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MedianSize {
    /// No filtering: the keyed image passes through.
    Off,
    /// 3×3 window.
    #[serde(rename = "3x3")]
    M3,
    /// 5×5 window.
    #[serde(rename = "5x5")]
    M5,
}

impl MedianSize {
    /// How much the filter scales the σ of Gaussian noise on a flat surface: √(π / 2n) for
    /// the median of n samples (asymptotically; 0.42 for 3×3, 0.25 for 5×5).
    pub fn noise_factor(self) -> f32 {
        let n = (2 * self.radius() + 1).pow(2) as f32;
        if n <= 1.0 {
            1.0
        } else {
            (std::f32::consts::PI / (2.0 * n)).sqrt()
        }
    }

    /// Half the window's side.
    pub fn radius(self) -> usize {
        match self {
            MedianSize::Off => 0,
            MedianSize::M3 => 1,
            MedianSize::M5 => 2,
        }
    }
}

/// The lower median of the valid samples of one window, by definition (the reference).
fn window_median(src: &DepthImage, x: usize, y: usize, r: usize, buf: &mut Vec<u16>) -> u16 {
    buf.clear();
    for yy in y - r..=y + r {
        buf.extend(
            src.row(yy)[x - r..=x + r]
                .iter()
                .copied()
                .filter(|&z| z != 0),
        );
    }
    let n = (2 * r + 1) * (2 * r + 1);
    if 2 * buf.len() <= n {
        return 0;
    }
    buf.sort_unstable();
    buf[(buf.len() - 1) / 2]
}

/// The median filter by its definition, pixel by pixel (the reference for tests).
pub fn median_naive(
    src: &DepthImage,
    size: MedianSize,
    dst: &mut DepthImage,
) -> Result<(), TrackerError> {
    src.check_same_size(dst, "median")?;
    let r = size.radius();
    if r == 0 {
        dst.data_mut().copy_from_slice(src.data());
        return Ok(());
    }
    let (w, h) = (src.width(), src.height());
    let mut buf = Vec::new();
    dst.fill(0);
    if w <= 2 * r || h <= 2 * r {
        return Ok(());
    }
    for y in r..h - r {
        for x in r..w - r {
            let m = window_median(src, x, y, r, &mut buf);
            dst.row_mut(y)[x] = m;
        }
    }
    Ok(())
}

const LANES: usize = 16;

/// Batcher's odd–even merge sort network for `2^p ≥ n` inputs, keeping only comparators
/// between the first `n` (exact when the missing inputs would be +∞). Fills `out` (when
/// given room) and returns the comparator count. [`avx2`] holds this function's networks
/// for 9 and 25 written out (a test checks they are equal).
fn batcher(n: usize, out: &mut [(u8, u8)]) -> usize {
    let mut size = 1;
    while size < n {
        size *= 2;
    }
    let mut count = 0;
    let mut p = 1;
    while p < size {
        let mut k = p;
        while k >= 1 {
            let mut j = k % p;
            while j + k < size {
                let mut i = 0;
                while i < k && i < size - j - k {
                    let (a, b) = (i + j, i + j + k);
                    if a / (2 * p) == b / (2 * p) && a < n && b < n {
                        if count < out.len() {
                            out[count] = (a as u8, b as u8);
                        }
                        count += 1;
                    }
                    i += 1;
                }
                j += 2 * k;
            }
            k /= 2;
        }
        p *= 2;
    }
    count
}

fn batcher_network(n: usize) -> Vec<(u8, u8)> {
    let mut v = vec![(0, 0); batcher(n, &mut [])];
    batcher(n, &mut v);
    v
}

/// Scratch of the fast median: the portable path's networks, and the reference's buffer
/// for spans narrower than 16.
#[derive(Debug, Clone)]
pub struct Median {
    net9: Vec<(u8, u8)>,
    net25: Vec<(u8, u8)>,
    buf: Vec<u16>,
}

impl Default for Median {
    fn default() -> Self {
        Self {
            net9: batcher_network(9),
            net25: batcher_network(25),
            buf: Vec::with_capacity(25),
        }
    }
}

/// Sorts `N` lanes-wide rows with `net`, then picks each lane's lower median of its
/// non-zero values (0 when too few).
#[inline(always)]
fn sort_and_pick<const N: usize>(s: &mut [[i16; LANES]; N], net: &[(u8, u8)], out: &mut [u16]) {
    for &(a, b) in net {
        let (a, b) = (a as usize, b as usize);
        let (lo, hi) = s.split_at_mut(b);
        let (x, y) = (&mut lo[a], &mut hi[0]);
        for l in 0..LANES {
            let (p, q) = (x[l], y[l]);
            x[l] = p.min(q);
            y[l] = p.max(q);
        }
    }
    let mut zeros = [0i16; LANES];
    for row in s.iter() {
        for l in 0..LANES {
            zeros[l] += (row[l] == 0) as i16;
        }
    }
    let mut idx = [0i16; LANES];
    let mut ok = [0i16; LANES];
    for l in 0..LANES {
        let valid = N as i16 - zeros[l];
        idx[l] = zeros[l] + (valid - 1) / 2;
        ok[l] = -((2 * valid > N as i16) as i16);
    }
    let mut res = [0i16; LANES];
    for (k, row) in s.iter().enumerate() {
        for l in 0..LANES {
            res[l] |= row[l] & -((idx[l] == k as i16) as i16);
        }
    }
    for l in 0..LANES {
        out[l] = (res[l] & ok[l]) as u16;
    }
}

#[inline(always)]
fn chunk<const N: usize, const R: usize>(
    src: &DepthImage,
    x: usize,
    y: usize,
    net: &[(u8, u8)],
    out: &mut [u16; LANES],
) {
    let mut s = [[0i16; LANES]; N];
    let side = 2 * R + 1;
    for dy in 0..side {
        let row = &src.row(y + dy - R)[x - R..x - R + LANES + 2 * R];
        for dx in 0..side {
            let dst = &mut s[dy * side + dx];
            for l in 0..LANES {
                dst[l] = row[dx + l] as i16;
            }
        }
    }
    sort_and_pick::<N>(&mut s, net, out);
}

/// Runs `chunk(x, y, out)` (16 outputs from column `x` of row `y`) over every stretch
/// the key's spans can reach; the rest of `dst` becomes 0.
#[inline(always)]
fn filter_rows<const R: usize>(
    src: &DepthImage,
    spans: &[Option<(u32, u32)>],
    buf: &mut Vec<u16>,
    dst: &mut DepthImage,
    mut chunk: impl FnMut(usize, usize, &mut [u16; LANES]),
) {
    let (w, h) = (src.width(), src.height());
    if w <= 2 * R || h <= 2 * R {
        dst.data_mut().fill(0);
        return;
    }
    // Only what no window reaches is cleared: the border rows, and per row the columns
    // outside the stretch computed below.
    for y in (0..R).chain(h - R..h) {
        dst.row_mut(y).fill(0);
    }
    for y in R..h - R {
        let (mut lo, mut hi) = (usize::MAX, 0usize);
        for s in spans[y - R..=y + R].iter().flatten() {
            lo = lo.min(s.0 as usize);
            hi = hi.max(s.1 as usize);
        }
        let x0 = lo.saturating_sub(R).max(R);
        let x1 = hi.saturating_add(R + 1).min(w - R); // exclusive
        if lo > hi || x1 <= x0 {
            dst.row_mut(y).fill(0);
            continue;
        }
        let row = dst.row_mut(y);
        row[..x0].fill(0);
        row[x1..].fill(0);
        let mut out = [0u16; LANES];
        if x1 - x0 < LANES {
            for x in x0..x1 {
                let m = window_median(src, x, y, R, buf);
                dst.row_mut(y)[x] = m;
            }
            continue;
        }
        let mut x = x0;
        loop {
            // The last chunk is moved back to end at x1; it recomputes a few equal outputs.
            let cx = x.min(x1 - LANES);
            chunk(cx, y, &mut out);
            dst.row_mut(y)[cx..cx + LANES].copy_from_slice(&out);
            if cx + LANES >= x1 {
                break;
            }
            x += LANES;
        }
    }
}

fn dispatch<const N: usize, const R: usize>(
    src: &DepthImage,
    spans: &[Option<(u32, u32)>],
    net: &[(u8, u8)],
    buf: &mut Vec<u16>,
    dst: &mut DepthImage,
    allow_avx2: bool,
) {
    #[cfg(target_arch = "x86_64")]
    if allow_avx2 && crate::simd::avx2() {
        // SAFETY: the CPU supports AVX2 (checked at run time just above).
        unsafe { avx2::filter::<N, R>(src, spans, buf, dst) };
        return;
    }
    let _ = allow_avx2;
    filter_rows::<R>(src, spans, buf, dst, |x, y, out| {
        chunk::<N, R>(src, x, y, net, out)
    })
}

#[cfg(target_arch = "x86_64")]
pub mod avx2 {
    //! The AVX2 copy: the same networks, written out so all 9 (or 25) rows of 16 lanes
    //! stay in registers.
    use std::arch::x86_64::*;

    use super::{filter_rows, LANES};
    use crate::image::DepthImage;

    /// Defines a network once: as a table (`$table`, which a test compares with Batcher's)
    /// and as `$sort`, the same comparators written out on 256-bit registers.
    macro_rules! sorting_network {
        ($table:ident, $sort:ident, $n:literal, [$(($a:literal, $b:literal)),* $(,)?]) => {
            /// The network's comparators, in order.
            pub const $table: &[(u8, u8)] = &[$(($a, $b)),*];

            /// Sorts every lane of `v` ascending with the network.
            #[inline]
            #[target_feature(enable = "avx2")]
            fn $sort(v: &mut [__m256i; $n]) {
                $( {
                    let lo = _mm256_min_epi16(v[$a], v[$b]);
                    v[$b] = _mm256_max_epi16(v[$a], v[$b]);
                    v[$a] = lo;
                } )*
            }
        };
    }

    #[rustfmt::skip]
    sorting_network!(NET9, sort9, 9, [
        (0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (1, 2), (5, 6), (0, 4),
        (1, 5), (2, 6), (3, 7), (2, 4), (3, 5), (1, 2), (3, 4), (5, 6), (0, 8), (4, 8), (2, 4),
        (3, 5), (6, 8), (1, 2), (3, 4), (5, 6), (7, 8),
    ]);

    #[rustfmt::skip]
    sorting_network!(NET25, sort25, 25, [
        (0, 1), (2, 3), (4, 5), (6, 7), (8, 9), (10, 11), (12, 13), (14, 15), (16, 17),
        (18, 19), (20, 21), (22, 23), (0, 2), (1, 3), (4, 6), (5, 7), (8, 10), (9, 11),
        (12, 14), (13, 15), (16, 18), (17, 19), (20, 22), (21, 23), (1, 2), (5, 6), (9, 10),
        (13, 14), (17, 18), (21, 22), (0, 4), (1, 5), (2, 6), (3, 7), (8, 12), (9, 13),
        (10, 14), (11, 15), (16, 20), (17, 21), (18, 22), (19, 23), (2, 4), (3, 5), (10, 12),
        (11, 13), (18, 20), (19, 21), (1, 2), (3, 4), (5, 6), (9, 10), (11, 12), (13, 14),
        (17, 18), (19, 20), (21, 22), (0, 8), (1, 9), (2, 10), (3, 11), (4, 12), (5, 13),
        (6, 14), (7, 15), (16, 24), (4, 8), (5, 9), (6, 10), (7, 11), (20, 24), (2, 4), (3, 5),
        (6, 8), (7, 9), (10, 12), (11, 13), (18, 20), (19, 21), (22, 24), (1, 2), (3, 4),
        (5, 6), (7, 8), (9, 10), (11, 12), (13, 14), (17, 18), (19, 20), (21, 22), (23, 24),
        (0, 16), (1, 17), (2, 18), (3, 19), (4, 20), (5, 21), (6, 22), (7, 23), (8, 24),
        (8, 16), (9, 17), (10, 18), (11, 19), (12, 20), (13, 21), (14, 22), (15, 23), (4, 8),
        (5, 9), (6, 10), (7, 11), (12, 16), (13, 17), (14, 18), (15, 19), (20, 24), (2, 4),
        (3, 5), (6, 8), (7, 9), (10, 12), (11, 13), (14, 16), (15, 17), (18, 20), (19, 21),
        (22, 24), (1, 2), (3, 4), (5, 6), (7, 8), (9, 10), (11, 12), (13, 14), (15, 16),
        (17, 18), (19, 20), (21, 22), (23, 24),
    ]);

    #[target_feature(enable = "avx2")]
    fn chunk<const N: usize, const R: usize>(
        src: &DepthImage,
        x: usize,
        y: usize,
        out: &mut [u16; LANES],
    ) {
        let side = 2 * R + 1;
        let mut v = [_mm256_setzero_si256(); N];
        for dy in 0..side {
            let row = &src.row(y + dy - R)[x - R..x + R + LANES];
            for dx in 0..side {
                let lanes = &row[dx..dx + LANES];
                // SAFETY: `lanes` holds exactly 16 u16 = 32 bytes; the load is unaligned.
                v[dy * side + dx] = unsafe { _mm256_loadu_si256(lanes.as_ptr().cast()) };
            }
        }
        // N is 9 or 25; the conversions are free after monomorphisation.
        if let Ok(v9) = <&mut [__m256i; 9]>::try_from(&mut v[..]) {
            sort9(v9);
        } else if let Ok(v25) = <&mut [__m256i; 25]>::try_from(&mut v[..]) {
            sort25(v25);
        }
        let zero = _mm256_setzero_si256();
        let mut neg_zeros = zero;
        for r in &v {
            neg_zeros = _mm256_add_epi16(neg_zeros, _mm256_cmpeq_epi16(*r, zero));
        }
        // valid = N − zeros; the pick is zeros + (valid − 1) / 2; valid only when 2·valid > N.
        let valid = _mm256_add_epi16(_mm256_set1_epi16(N as i16), neg_zeros);
        let zeros = _mm256_sub_epi16(zero, neg_zeros);
        let idx = _mm256_add_epi16(
            zeros,
            _mm256_srai_epi16::<1>(_mm256_sub_epi16(valid, _mm256_set1_epi16(1))),
        );
        let ok = _mm256_cmpgt_epi16(_mm256_add_epi16(valid, valid), _mm256_set1_epi16(N as i16));
        let mut res = zero;
        for (k, r) in v.iter().enumerate() {
            let hit = _mm256_cmpeq_epi16(idx, _mm256_set1_epi16(k as i16));
            res = _mm256_or_si256(res, _mm256_and_si256(*r, hit));
        }
        res = _mm256_and_si256(res, ok);
        // SAFETY: `out` is 16 u16 = 32 bytes; the store is unaligned.
        unsafe { _mm256_storeu_si256(out.as_mut_ptr().cast(), res) };
    }

    /// The filter with AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub unsafe fn filter<const N: usize, const R: usize>(
        src: &DepthImage,
        spans: &[Option<(u32, u32)>],
        buf: &mut Vec<u16>,
        dst: &mut DepthImage,
    ) {
        filter_rows::<R>(src, spans, buf, dst, |x, y, out| {
            chunk::<N, R>(src, x, y, out)
        })
    }
}

impl Median {
    /// Filters the keyed image `src` into `dst` (same size). `key` must be the keying
    /// stage's statistics for `src`: outside its spans `src` must hold no sample.
    pub fn apply(
        &mut self,
        src: &DepthImage,
        key: &KeyStats,
        size: MedianSize,
        dst: &mut DepthImage,
    ) -> Result<(), TrackerError> {
        self.apply_with(src, key, size, dst, true)
    }

    /// [`Median::apply`] on the portable path even where AVX2 exists (to test and time the
    /// two copies against each other).
    pub fn apply_portable(
        &mut self,
        src: &DepthImage,
        key: &KeyStats,
        size: MedianSize,
        dst: &mut DepthImage,
    ) -> Result<(), TrackerError> {
        self.apply_with(src, key, size, dst, false)
    }

    fn apply_with(
        &mut self,
        src: &DepthImage,
        key: &KeyStats,
        size: MedianSize,
        dst: &mut DepthImage,
        avx2: bool,
    ) -> Result<(), TrackerError> {
        src.check_same_size(dst, "median")?;
        if key.spans.len() != src.height() {
            return Err(TrackerError::SizeMismatch {
                stage: "median (key spans)",
                src_w: src.width(),
                src_h: src.height(),
                dst_w: src.width(),
                dst_h: key.spans.len(),
            });
        }
        match size {
            MedianSize::Off => dst.data_mut().copy_from_slice(src.data()),
            MedianSize::M3 => {
                dispatch::<9, 1>(src, &key.spans, &self.net9, &mut self.buf, dst, avx2)
            }
            MedianSize::M5 => {
                dispatch::<25, 2>(src, &key.spans, &self.net25, &mut self.buf, dst, avx2)
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_networks_sort_every_zero_one_input() {
        // The 0-1 principle: a network that sorts every 0/1 input sorts everything.
        for n in [9usize, 25] {
            let net = batcher_network(n);
            for bits in (0u32..1 << n).step_by(if n == 25 { 4099 } else { 1 }) {
                let mut v: Vec<u8> = (0..n).map(|i| ((bits >> i) & 1) as u8).collect();
                for &(a, b) in &net {
                    let (a, b) = (a as usize, b as usize);
                    if v[a] > v[b] {
                        v.swap(a, b);
                    }
                }
                assert!(v.windows(2).all(|p| p[0] <= p[1]), "n={n} bits={bits:b}");
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_written_out_networks_are_batchers() {
        assert_eq!(avx2::NET9.to_vec(), batcher_network(9));
        assert_eq!(avx2::NET25.to_vec(), batcher_network(25));
    }
}
