//! Which vector build of the imagers' inner loops this CPU runs. The loops are written once,
//! `#[inline(always)]`, and compiled again inside functions with `#[target_feature]`; the
//! widest build the CPU has is chosen at run time, so one binary runs everywhere and uses
//! AVX2, FMA and AVX-512 where they exist (the portable x86-64 build stops at SSE2).

/// A build of the inner loops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Build {
    Portable,
    /// AVX2 with FMA.
    #[cfg(target_arch = "x86_64")]
    Avx2,
    /// AVX-512F, with AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Build {
    /// The widest build this CPU runs.
    pub fn detect() -> Build {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                if std::is_x86_feature_detected!("avx512f") {
                    return Build::Avx512;
                }
                return Build::Avx2;
            }
        }
        Build::Portable
    }
}
