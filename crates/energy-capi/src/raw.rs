//! The only place this crate touches raw pointers from C.
//!
//! Each function turns a pointer (and a length) from the caller into a Rust reference or
//! slice, refusing NULL; the caller's side of the contract is stated on every exported
//! function (`# Safety`) and in the header.

/// A shared reference to `*p`, or `None` for NULL.
///
/// # Safety
/// `p` is NULL or points to a valid, initialised `T` not written during the call.
#[inline]
pub(crate) unsafe fn as_ref<'a, T>(p: *const T) -> Option<&'a T> {
    // SAFETY: the caller guarantees p is NULL or valid for reads for the call's duration;
    // `as_ref` maps NULL to None.
    unsafe { p.as_ref() }
}

/// The most elements any array argument may have: far more muscles than any body has
/// (a human has about 600), and small enough that `n * size_of::<T>()` cannot overflow
/// (issue #17, item 9: `n = 2^62` with a 3-element array was read as a slice).
pub(crate) const MAX_ELEMENTS: usize = 1 << 20;

/// Why an array argument was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ArrayError {
    /// The pointer is NULL.
    Null,
    /// The count is above [`MAX_ELEMENTS`] (or its size in bytes would overflow).
    TooLong,
}

/// Whether `n` elements of `T` are a count an array can have: at most [`MAX_ELEMENTS`]
/// and at most `isize::MAX` bytes.
#[inline]
pub(crate) fn count_ok<T>(n: usize) -> bool {
    n <= MAX_ELEMENTS
        && n.checked_mul(std::mem::size_of::<T>())
            .is_some_and(|bytes| bytes <= isize::MAX as usize)
}

/// A shared slice of `n` elements at `p`; [`ArrayError::Null`] for NULL,
/// [`ArrayError::TooLong`] for a count above [`MAX_ELEMENTS`] (an empty slice for n = 0).
///
/// # Safety
/// `p` is NULL or points to `n` valid, initialised, contiguous `T` not written during the
/// call.
#[inline]
pub(crate) unsafe fn as_slice<'a, T>(p: *const T, n: usize) -> Result<&'a [T], ArrayError> {
    if p.is_null() {
        return Err(ArrayError::Null);
    }
    if !count_ok::<T>(n) {
        return Err(ArrayError::TooLong);
    }
    if n == 0 {
        return Ok(&[]);
    }
    // SAFETY: p is non-NULL and, by the caller's contract, points to n initialised T that
    // nobody writes during the call; a C array of T is aligned for T; n * size_of::<T>()
    // is at most isize::MAX (checked above), as from_raw_parts requires.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// Output memory for `len` values of `T` supplied by the caller (possibly uninitialised:
/// it is only written, never read or referenced).
pub(crate) struct Out<T> {
    ptr: std::ptr::NonNull<T>,
    len: usize,
}

impl<T> Out<T> {
    /// The output array of `n` elements at `p`; [`ArrayError::Null`] for NULL,
    /// [`ArrayError::TooLong`] for a count above [`MAX_ELEMENTS`].
    ///
    /// # Safety
    /// `p` is NULL or points to `n` contiguous, aligned `T` writable by this call and not
    /// accessed otherwise during it.
    #[inline]
    pub(crate) unsafe fn new(p: *mut T, n: usize) -> Result<Self, ArrayError> {
        let ptr = std::ptr::NonNull::new(p).ok_or(ArrayError::Null)?;
        if !count_ok::<T>(n) {
            return Err(ArrayError::TooLong);
        }
        Ok(Out { ptr, len: n })
    }

    /// Number of elements.
    #[inline]
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// Writes element `i` (ignored if `i` is out of range, which callers never ask).
    #[inline]
    pub(crate) fn write(&mut self, i: usize, value: T) {
        if i < self.len {
            // SAFETY: i < len and, by the contract of `new`, ptr points to len writable,
            // aligned T used by no one else during the call; `write` does not read or
            // drop the old (possibly uninitialised) value.
            unsafe { self.ptr.as_ptr().add(i).write(value) }
        }
    }
}
