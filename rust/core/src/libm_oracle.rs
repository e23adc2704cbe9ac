//! For the tests of the ported C library functions (`atan2`, `sincos`):
//! which C library this binary calls, and bit equality with NaN as NaN.

/// glibc's (major, minor) version on x86_64 Linux, where its float
/// functions are the code the simulator ports; None anywhere else (i686's
/// use x87 precision, aarch64's are compiled with fused multiply-adds).
pub(crate) fn x86_64_glibc_version() -> Option<(u32, u32)> {
    #[cfg(all(target_os = "linux", target_env = "gnu", target_arch = "x86_64"))]
    {
        extern "C" {
            fn gnu_get_libc_version() -> *const std::os::raw::c_char;
        }
        // SAFETY: glibc returns a static NUL-terminated string.
        let version = unsafe { std::ffi::CStr::from_ptr(gnu_get_libc_version()) };
        let mut parts = version.to_str().ok()?.split('.');
        let major = parts.next()?.parse().ok()?;
        let minor = parts.next()?.parse().ok()?;
        Some((major, minor))
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu", target_arch = "x86_64")))]
    {
        None
    }
}

/// The same bits, or both NaN.
pub(crate) fn same(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}
