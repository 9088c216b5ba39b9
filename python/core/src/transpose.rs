//! A batch between numpy's layout (one state after the other) and the batched kernels'
//! (`[entry][lane]`: each entry's `L` lanes side by side): [`pack`] the inputs, [`unpack`]
//! the outputs. As many loads and stores as the kernel's inputs and outputs, so written to
//! cost little beside it: 4 x 4 tiles by AVX shuffles where the CPU has them (f64, a
//! multiple of 4 lanes), the entries one by one otherwise. Values are moved, not computed:
//! every path gives the same bits.

use core::mem::MaybeUninit;

/// `block` (`L` states of `n` values each, one after the other) into `out` (`n` rows of `L`
/// lanes).
pub fn pack<T: Copy + 'static, const L: usize>(block: &[T], out: &mut [[T; L]]) {
    let n = out.len();
    assert_eq!(block.len(), L * n, "L states of the rows");
    #[cfg(target_arch = "x86_64")]
    if L.is_multiple_of(4) && core::any::TypeId::of::<T>() == core::any::TypeId::of::<f64>() && std::is_x86_feature_detected!("avx") {
        // SAFETY: T is f64 (checked), so the casts reinterpret the same memory; the CPU has
        // AVX (checked).
        unsafe {
            let block = core::slice::from_raw_parts(block.as_ptr().cast::<f64>(), block.len());
            let out = core::slice::from_raw_parts_mut(out.as_mut_ptr().cast::<[f64; L]>(), n);
            return pack_f64_avx::<L>(block, out);
        }
    }
    for (l, state) in block.chunks_exact(n).enumerate() {
        for (lanes, &x) in out.iter_mut().zip(state) {
            lanes[l] = x;
        }
    }
}

/// # Safety
/// The CPU must have AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn pack_f64_avx<const L: usize>(block: &[f64], out: &mut [[f64; L]]) {
    use core::arch::x86_64::*;
    let n = out.len();
    assert!(L.is_multiple_of(4) && block.len() == L * n, "L states of the rows, L a multiple of 4");
    let tiles = n / 4;
    for quad in (0..L).step_by(4) {
        for t in 0..tiles {
            let e = 4 * t;
            // SAFETY: states quad..quad+4 have values e..e+4 (e + 4 <= n); rows e..e+4 of
            // `out` exist and have lanes quad..quad+4.
            unsafe {
                let state = |j: usize| block.as_ptr().add((quad + j) * n + e);
                let (r0, r1, r2, r3) =
                    (_mm256_loadu_pd(state(0)), _mm256_loadu_pd(state(1)), _mm256_loadu_pd(state(2)), _mm256_loadu_pd(state(3)));
                let (a, b) = (_mm256_unpacklo_pd(r0, r1), _mm256_unpackhi_pd(r0, r1));
                let (c, d) = (_mm256_unpacklo_pd(r2, r3), _mm256_unpackhi_pd(r2, r3));
                _mm256_storeu_pd(out[e].as_mut_ptr().add(quad), _mm256_permute2f128_pd(a, c, 0x20));
                _mm256_storeu_pd(out[e + 1].as_mut_ptr().add(quad), _mm256_permute2f128_pd(b, d, 0x20));
                _mm256_storeu_pd(out[e + 2].as_mut_ptr().add(quad), _mm256_permute2f128_pd(a, c, 0x31));
                _mm256_storeu_pd(out[e + 3].as_mut_ptr().add(quad), _mm256_permute2f128_pd(b, d, 0x31));
            }
        }
    }
    for e in 4 * tiles..n {
        for l in 0..L {
            out[e][l] = block[l * n + e];
        }
    }
}

/// Asks for `block`'s cache lines ahead of [`unpack`]: issued before the kernel runs, their
/// fetch overlaps its arithmetic instead of stalling the stores after it (a batch's outputs
/// are larger than L2: M of 1,000 states is 800 KB).
pub fn prefetch<T>(block: &[MaybeUninit<T>]) {
    #[cfg(target_arch = "x86_64")]
    {
        use core::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let (start, bytes) = (block.as_ptr().cast::<i8>(), core::mem::size_of_val(block));
        for offset in (0..bytes).step_by(64) {
            // SAFETY: a prefetch never faults and changes no value; the address is inside
            // `block`.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(start.add(offset)) };
        }
    }
}

/// `o` (`entries` rows of `L` lanes) into `block` (`L` states of `entries`).
pub fn unpack<T: Copy + 'static, const L: usize>(o: &[[T; L]], block: &mut [MaybeUninit<T>]) {
    #[cfg(target_arch = "x86_64")]
    if L.is_multiple_of(4) && core::any::TypeId::of::<T>() == core::any::TypeId::of::<f64>() && std::is_x86_feature_detected!("avx") {
        // SAFETY: T is f64 (checked), so the casts reinterpret the same memory; the CPU has
        // AVX (checked).
        unsafe {
            let o = core::slice::from_raw_parts(o.as_ptr().cast::<[f64; L]>(), o.len());
            let block = core::slice::from_raw_parts_mut(block.as_mut_ptr().cast::<MaybeUninit<f64>>(), block.len());
            return unpack_f64_avx::<L>(o, block);
        }
    }
    unpack_scalar(o, block);
}

fn unpack_scalar<T: Copy, const L: usize>(o: &[[T; L]], block: &mut [MaybeUninit<T>]) {
    for (l, state) in block.chunks_exact_mut(o.len()).enumerate() {
        for (value, lanes) in state.iter_mut().zip(o) {
            value.write(lanes[l]);
        }
    }
}

/// # Safety
/// The CPU must have AVX; `L` is a multiple of 4.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn unpack_f64_avx<const L: usize>(o: &[[f64; L]], block: &mut [MaybeUninit<f64>]) {
    use core::arch::x86_64::*;
    let entries = o.len();
    assert!(L.is_multiple_of(4) && block.len() == L * entries, "L states of the entries, L a multiple of 4");
    let tiles = entries / 4;
    let base = block.as_mut_ptr().cast::<f64>();
    for quad in (0..L).step_by(4) {
        for t in 0..tiles {
            let e = 4 * t;
            // SAFETY: rows e..e+4 exist (t < tiles) with lanes quad..quad+4 (quad + 4 <= L);
            // each store writes 4 entries of one state's row, inside `block`
            // ((quad + 3) * entries + e + 4 <= L * entries).
            unsafe {
                let r0 = _mm256_loadu_pd(o[e].as_ptr().add(quad));
                let r1 = _mm256_loadu_pd(o[e + 1].as_ptr().add(quad));
                let r2 = _mm256_loadu_pd(o[e + 2].as_ptr().add(quad));
                let r3 = _mm256_loadu_pd(o[e + 3].as_ptr().add(quad));
                // [e0 l0, e1 l0, e0 l2, e1 l2], [e0 l1, e1 l1, e0 l3, e1 l3], and the same of e2, e3.
                let (a, b) = (_mm256_unpacklo_pd(r0, r1), _mm256_unpackhi_pd(r0, r1));
                let (c, d) = (_mm256_unpacklo_pd(r2, r3), _mm256_unpackhi_pd(r2, r3));
                let row = base.add(quad * entries + e);
                _mm256_storeu_pd(row, _mm256_permute2f128_pd(a, c, 0x20));
                _mm256_storeu_pd(row.add(entries), _mm256_permute2f128_pd(b, d, 0x20));
                _mm256_storeu_pd(row.add(2 * entries), _mm256_permute2f128_pd(a, c, 0x31));
                _mm256_storeu_pd(row.add(3 * entries), _mm256_permute2f128_pd(b, d, 0x31));
            }
        }
    }
    for (e, lanes) in o.iter().enumerate().skip(4 * tiles) {
        for (l, &x) in lanes.iter().enumerate() {
            block[l * entries + e].write(x);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check<T: Copy + PartialEq + core::fmt::Debug + 'static, const L: usize>(make: impl Fn(usize) -> T) {
        for entries in [1, 3, 4, 7, 100, 103] {
            let o: Vec<[T; L]> = (0..entries).map(|e| core::array::from_fn(|l| make(e * L + l))).collect();
            let mut block = vec![MaybeUninit::<T>::uninit(); L * entries];
            unpack::<T, L>(&o, &mut block);
            for l in 0..L {
                for e in 0..entries {
                    // SAFETY: unpack wrote every entry (checked by value).
                    assert_eq!(unsafe { block[l * entries + e].assume_init() }, o[e][l], "entries {entries}, lane {l}, entry {e}");
                }
            }
        }
    }

    fn check_pack<T: Copy + PartialEq + core::fmt::Debug + Default + 'static, const L: usize>(make: impl Fn(usize) -> T) {
        for n in [1, 3, 4, 7, 10, 13] {
            let block: Vec<T> = (0..L * n).map(&make).collect();
            let mut out = vec![[T::default(); L]; n];
            pack::<T, L>(&block, &mut out);
            for l in 0..L {
                for e in 0..n {
                    assert_eq!(out[e][l], block[l * n + e], "n {n}, lane {l}, value {e}");
                }
            }
        }
    }

    #[test]
    fn packing_is_a_transpose() {
        check_pack::<f64, 4>(|i| i as f64 + 0.25);
        check_pack::<f64, 8>(|i| -(i as f64));
        check_pack::<f32, 8>(|i| i as f32);
        check_pack::<f32, 16>(|i| i as f32 * 3.0);
    }

    #[test]
    fn every_width_is_a_transpose() {
        check::<f64, 4>(|i| i as f64 * 1.5 - 7.0);
        check::<f64, 8>(|i| i as f64);
        check::<f32, 8>(|i| i as f32);
        check::<f32, 16>(|i| -(i as f32));
    }
}
