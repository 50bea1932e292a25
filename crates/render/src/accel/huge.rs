//! Large arrays in transparent huge pages (Linux `madvise(MADV_HUGEPAGE)`): the BVH's
//! nodes and primitives are read at random by incoherent rays, and with 4 KiB pages
//! nearly every read would also miss the TLB.

/// An empty vector with room for `n` elements, its memory advised to use huge pages
/// before it is first touched.
pub fn vec<T>(n: usize) -> Vec<T> {
    let v: Vec<T> = Vec::with_capacity(n);
    advise(v.as_ptr() as usize, n * std::mem::size_of::<T>());
    v
}

#[cfg(target_os = "linux")]
fn advise(addr: usize, len: usize) {
    const HUGE: usize = 2 << 20;
    let start = addr.div_ceil(HUGE) * HUGE;
    let end = (addr + len) / HUGE * HUGE;
    if end > start {
        // SAFETY: the range lies inside the vector's allocation (rounded inwards to whole
        // huge pages); madvise only changes how the kernel backs it.
        unsafe {
            libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn advise(_addr: usize, _len: usize) {}
