//! Run-time choice of the vector instruction set for the hot loops.
//!
//! Each hot loop is compiled twice, for the baseline target and with AVX2 enabled, and the
//! AVX2 copy runs when the CPU has it. The loops use integer and min / max arithmetic only,
//! so both copies give the same bits. `VTS_TRACKER_NO_AVX2=1` forces the baseline (to
//! compare the two, or to rule the choice out when hunting a bug).

use std::sync::OnceLock;

/// Whether the AVX2 copies run.
pub fn avx2() -> bool {
    static CHOICE: OnceLock<bool> = OnceLock::new();
    *CHOICE.get_or_init(|| {
        let forced_off = std::env::var_os("VTS_TRACKER_NO_AVX2").is_some_and(|v| v == "1");
        #[cfg(target_arch = "x86_64")]
        let has = std::arch::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let has = false;
        has && !forced_off
    })
}
