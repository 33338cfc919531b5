//! The fused passes' matrix product where the CPU has AVX-512: `C[m×n] (+)= A[m×k] · B[k×n]` with
//! `B` and `C` row-major and `A` read through strides (so `Aᵀ` needs no copy), register-blocked
//! 6 rows × 32 columns, no packing. At these sizes (rows 32–300, inner 5–256, columns 32–256) the
//! packing a general gemm does costs as much as the products (README, "Training speed").

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// Whether this CPU runs the kernel (checked once). `ABIL_KERNEL=gemm` in the environment
/// multiplies with gemm even where it does: the two round differently, so a report made on a CPU
/// without AVX-512 is reproduced bit for bit only that way.
pub fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static AVX512: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        *AVX512.get_or_init(|| {
            is_x86_feature_detected!("avx512f")
                && std::env::var_os("ABIL_KERNEL").is_none_or(|v| v != "gemm")
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// `c[m×n] (+)= A · b`, `A[i][p] = a[i·a_rs + p·a_cs]`, `b` `[k×n]` row-major.
///
/// # Safety
/// The CPU has AVX-512F ([`available`]); `a` holds every `i·a_rs + p·a_cs` for `i < m`, `p < k`;
/// `b` holds `k·n` numbers and `c` `m·n`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
pub unsafe fn product(
    (m, k, n): (usize, usize, usize),
    a: *const f32,
    (a_rs, a_cs): (usize, usize),
    b: *const f32,
    c: *mut f32,
    acc: bool,
) {
    let mut i = 0;
    while i < m {
        let rows = (m - i).min(6);
        let mut j = 0;
        while j < n {
            let cols = n - j;
            let m0: __mmask16 = if cols >= 16 {
                0xffff
            } else {
                ((1u32 << cols) - 1) as u16
            };
            let m1: __mmask16 = if cols >= 32 {
                0xffff
            } else if cols > 16 {
                ((1u32 << (cols - 16)) - 1) as u16
            } else {
                0
            };
            let at = Block {
                i,
                j,
                k,
                n,
                m0,
                m1,
                acc,
            };
            // SAFETY: the caller's bounds hold for rows i..i+rows and columns j..j+32 (masked).
            unsafe {
                match rows {
                    6 => block::<6>(&at, a, (a_rs, a_cs), b, c),
                    5 => block::<5>(&at, a, (a_rs, a_cs), b, c),
                    4 => block::<4>(&at, a, (a_rs, a_cs), b, c),
                    3 => block::<3>(&at, a, (a_rs, a_cs), b, c),
                    2 => block::<2>(&at, a, (a_rs, a_cs), b, c),
                    _ => block::<1>(&at, a, (a_rs, a_cs), b, c),
                }
            }
            j += 32;
        }
        i += rows;
    }
}

/// Where a block of `R` rows × 32 columns starts, and its column masks.
#[cfg(target_arch = "x86_64")]
struct Block {
    i: usize,
    j: usize,
    k: usize,
    n: usize,
    m0: __mmask16,
    m1: __mmask16,
    acc: bool,
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn block<const R: usize>(
    at: &Block,
    a: *const f32,
    (a_rs, a_cs): (usize, usize),
    b: *const f32,
    c: *mut f32,
) {
    let Block {
        i,
        j,
        k,
        n,
        m0,
        m1,
        acc,
    } = *at;
    // SAFETY (every pointer below): within the bounds `product`'s caller guarantees; the masked
    // loads and stores touch only the columns below `n` (masked-out lanes do not fault).
    unsafe {
        let mut s0 = [_mm512_setzero_ps(); R];
        let mut s1 = [_mm512_setzero_ps(); R];
        if acc {
            for r in 0..R {
                let row = c.add((i + r) * n + j);
                s0[r] = _mm512_maskz_loadu_ps(m0, row);
                s1[r] = _mm512_maskz_loadu_ps(m1, row.add(16));
            }
        }
        for p in 0..k {
            let brow = b.add(p * n + j);
            let b0 = _mm512_maskz_loadu_ps(m0, brow);
            let b1 = _mm512_maskz_loadu_ps(m1, brow.add(16));
            for r in 0..R {
                let x = _mm512_set1_ps(*a.add((i + r) * a_rs + p * a_cs));
                s0[r] = _mm512_fmadd_ps(x, b0, s0[r]);
                s1[r] = _mm512_fmadd_ps(x, b1, s1[r]);
            }
        }
        for r in 0..R {
            let row = c.add((i + r) * n + j);
            _mm512_mask_storeu_ps(row, m0, s0[r]);
            _mm512_mask_storeu_ps(row.add(16), m1, s1[r]);
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_kernel_multiplies_as_the_definition_does_for_every_shape_and_transposition() {
        if !super::available() {
            return;
        }
        for &(m, k, n) in &[
            (1, 1, 1),
            (7, 5, 33),
            (32, 80, 256),
            (13, 3, 17),
            (6, 64, 48),
        ] {
            for ta in [false, true] {
                for acc in [false, true] {
                    let a: Vec<f32> = (0..m * k).map(|x| ((x * 7) % 11) as f32 - 5.0).collect();
                    let b: Vec<f32> = (0..k * n).map(|x| ((x * 3) % 13) as f32 - 6.0).collect();
                    let c0: Vec<f32> = (0..m * n).map(|x| (x % 5) as f32).collect();
                    let at = |i: usize, p: usize| if ta { a[p * m + i] } else { a[i * k + p] };
                    let mut want = c0.clone();
                    for i in 0..m {
                        for jj in 0..n {
                            let s: f32 = (0..k).map(|p| at(i, p) * b[p * n + jj]).sum();
                            want[i * n + jj] = if acc { want[i * n + jj] + s } else { s };
                        }
                    }
                    let mut got = c0.clone();
                    let strides = if ta { (1, m) } else { (k, 1) };
                    // SAFETY: AVX-512 checked above; the buffers have the sizes the shapes say.
                    unsafe {
                        super::product(
                            (m, k, n),
                            a.as_ptr(),
                            strides,
                            b.as_ptr(),
                            got.as_mut_ptr(),
                            acc,
                        )
                    };
                    assert_eq!(want, got, "{m}×{k}×{n} ta={ta} acc={acc}");
                }
            }
        }
    }
}
