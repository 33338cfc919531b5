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

/// `dst[p·n + j] = src[j·k + p]`: `src` `[n, k]` row-major written out `[k, n]`, in 16 × 16 tiles
/// transposed in registers (the edges masked). Every one of `dst`'s `k·n` numbers is written.
///
/// # Safety
/// The CPU has AVX-512F ([`available`]); `src` holds `n·k` numbers and `dst` room for `k·n`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
pub unsafe fn transpose(src: *const f32, (n, k): (usize, usize), dst: *mut f32) {
    let mask = |len: usize| -> __mmask16 {
        if len >= 16 {
            0xffff
        } else {
            ((1u32 << len) - 1) as u16
        }
    };
    let mut j0 = 0;
    while j0 < n {
        let rows = (n - j0).min(16);
        let mut p0 = 0;
        while p0 < k {
            let cols = (k - p0).min(16);
            // SAFETY: rows j0..j0+rows of `src`, columns p0..p0+cols (masked), and rows
            // p0..p0+cols of `dst`, columns j0..j0+rows (masked), are within the caller's bounds.
            unsafe {
                let mut r = [_mm512_setzero_ps(); 16];
                for (i, ri) in r.iter_mut().enumerate().take(rows) {
                    *ri = _mm512_maskz_loadu_ps(mask(cols), src.add((j0 + i) * k + p0));
                }
                let t = transpose16(&r);
                for (q, tq) in t.iter().enumerate().take(cols) {
                    _mm512_mask_storeu_ps(dst.add((p0 + q) * n + j0), mask(rows), *tq);
                }
            }
            p0 += 16;
        }
        j0 += 16;
    }
}

/// `t[q]` lane `i` = `r[i]` lane `q`: 32-bit pairs interleaved, then 64-bit pairs (each 128-bit
/// lane then holds one column of four rows), then the 4 × 4 transpose of 128-bit lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
fn transpose16(r: &[__m512; 16]) -> [__m512; 16] {
    let mut a = [_mm512_setzero_ps(); 16];
    for i in 0..8 {
        a[2 * i] = _mm512_unpacklo_ps(r[2 * i], r[2 * i + 1]);
        a[2 * i + 1] = _mm512_unpackhi_ps(r[2 * i], r[2 * i + 1]);
    }
    // b[4g + c], 128-bit lane l: column 4l + c of rows 4g..4g+4.
    let mut b = [_mm512_setzero_ps(); 16];
    for g in 0..4 {
        let x0 = _mm512_castps_pd(a[4 * g]);
        let x1 = _mm512_castps_pd(a[4 * g + 1]);
        let x2 = _mm512_castps_pd(a[4 * g + 2]);
        let x3 = _mm512_castps_pd(a[4 * g + 3]);
        b[4 * g] = _mm512_castpd_ps(_mm512_unpacklo_pd(x0, x2));
        b[4 * g + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(x0, x2));
        b[4 * g + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(x1, x3));
        b[4 * g + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(x1, x3));
    }
    let mut t = [_mm512_setzero_ps(); 16];
    for c in 0..4 {
        let (b0, b1, b2, b3) = (b[c], b[4 + c], b[8 + c], b[12 + c]);
        let u0 = _mm512_shuffle_f32x4::<0x44>(b0, b1);
        let u1 = _mm512_shuffle_f32x4::<0xEE>(b0, b1);
        let u2 = _mm512_shuffle_f32x4::<0x44>(b2, b3);
        let u3 = _mm512_shuffle_f32x4::<0xEE>(b2, b3);
        t[c] = _mm512_shuffle_f32x4::<0x88>(u0, u2);
        t[4 + c] = _mm512_shuffle_f32x4::<0xDD>(u0, u2);
        t[8 + c] = _mm512_shuffle_f32x4::<0x88>(u1, u3);
        t[12 + c] = _mm512_shuffle_f32x4::<0xDD>(u1, u3);
    }
    t
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_transpose_moves_every_number_for_every_shape() {
        if !super::available() {
            return;
        }
        for &(n, k) in &[
            (1, 1),
            (3, 17),
            (16, 16),
            (17, 33),
            (128, 4),
            (4, 128),
            (70, 256),
        ] {
            let src: Vec<f32> = (0..n * k).map(|x| x as f32).collect();
            let mut got = vec![f32::NAN; k * n];
            // SAFETY: AVX-512 checked above; the buffers have the sizes the shapes say.
            unsafe { super::transpose(src.as_ptr(), (n, k), got.as_mut_ptr()) };
            for p in 0..k {
                for j in 0..n {
                    assert_eq!(got[p * n + j], src[j * k + p], "{n}×{k} at ({p}, {j})");
                }
            }
        }
    }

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
