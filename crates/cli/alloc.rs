//! The process's allocator: the system's (glibc's `malloc` on Linux),
//! each block of 2 MB or more advised for transparent huge pages
//! (`madvise(MADV_HUGEPAGE)`, what glibc does itself under
//! `GLIBC_TUNABLES=glibc.malloc.hugetlb=1`, a tunable it reads only from
//! the environment at start-up).
//!
//! A large scene's render writes its big lists once each (the view pass's
//! edges and faces, the light pass's pairs and shadows, the scan's spans),
//! each page a fault: 1 M boxes took 482 k faults, 1.4 s of system time.
//! A block that large is a mapping of its own, and with the advice the
//! kernel backs it with pages of 2 MB, one fault for 512. 1 M boxes then
//! take 165 k faults and 0.6-0.9 s of system time; with the heaps' pad
//! (`main.rs`), the 100 k scale scenes take 11-26 % less CPU
//! (docs/performance.md, "Sixteenth session").
//!
//! The advice covers the block's every page, as glibc's does: a mapping
//! advised in part is split into two or three, and `mremap`, with which
//! glibc grows a mapped block in place of a copy, moves only one (so a
//! growing list was copied at every step, and the 100 k grazing forest
//! took 592 MB instead of 488 MB). Where the kernel has no transparent
//! huge pages (`never`), the call fails and nothing changes; where it
//! uses them always, it changes nothing either. The heaps' small blocks
//! are left as they are: advising them from outside glibc did worse than
//! nothing (glibc grows and trims them in whole huge pages only under its
//! own tunable).

use std::alloc::{GlobalAlloc, Layout, System};

/// The allocator of the `umbra` binary (see the module docs).
pub struct Alloc;

/// A huge page.
#[cfg(target_os = "linux")]
const HUGE: usize = 2 << 20;

/// After `malloc` gave `p` of `size` bytes: advised, if it is that large.
#[cfg(target_os = "linux")]
#[inline]
fn advise(p: *mut u8, size: usize) {
    /// The kernel's base page.
    const PAGE: usize = 4096;
    if size >= HUGE && !p.is_null() {
        // The whole block's pages (see the module docs).
        let from = p as usize / PAGE * PAGE;
        let to = (p as usize + size).next_multiple_of(PAGE);
        // SAFETY: `MADV_HUGEPAGE` changes only how the kernel backs the
        // pages, never what they hold (so a page the block shares with a
        // neighbour may be advised too); on a range it does not map, or
        // pages of another size, it fails and does nothing.
        unsafe {
            libc::madvise(from as *mut libc::c_void, to - from, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
#[inline]
fn advise(_: *mut u8, _: usize) {}

// SAFETY: every call is the system allocator's; the advice changes how
// the kernel backs the pages, not what they hold.
unsafe impl GlobalAlloc for Alloc {
    #[inline]
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as the caller's.
        let p = unsafe { System.alloc(layout) };
        advise(p, layout.size());
        p
    }

    #[inline]
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as the caller's.
        let p = unsafe { System.alloc_zeroed(layout) };
        advise(p, layout.size());
        p
    }

    #[inline]
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        // SAFETY: as the caller's.
        unsafe { System.dealloc(p, layout) }
    }

    #[inline]
    unsafe fn realloc(&self, p: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as the caller's.
        let q = unsafe { System.realloc(p, layout, new_size) };
        advise(q, new_size);
        q
    }
}
