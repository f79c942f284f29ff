//! 8-bit 5x5 median by sorted columns and a pruned merge network.
//!
//! For each output row the five source rows are first sorted column by
//! column (a 9-comparator sorting network for 5 values, over whole rows), so
//! each 5x5 window is five sorted columns, shared by the five windows that
//! contain them. The median of the 25 values is then selected by Batcher's
//! odd-even merge sort network (K. E. Batcher, "Sorting networks and their
//! applications", 1968) pruned twice: to the comparators on which output 12
//! depends, and to those that can exchange anything when every column is
//! already sorted (checked on all 6^5 column-sorted 0/1 inputs, which by the
//! 0-1 principle covers all inputs). That leaves 85 comparators (24 of them
//! need only the min or the max), run on 32 pixels at a time as min/max over
//! byte lanes.

use super::separable::fill_padding;
use crate::border::Border;
use crate::simd::isa::isa_fn;

#[inline(always)]
fn vmin<const L: usize>(a: [u8; L], b: [u8; L]) -> [u8; L] {
    let mut o = [0u8; L];
    for i in 0..L {
        o[i] = a[i].min(b[i]);
    }
    o
}

#[inline(always)]
fn vmax<const L: usize>(a: [u8; L], b: [u8; L]) -> [u8; L] {
    let mut o = [0u8; L];
    for i in 0..L {
        o[i] = a[i].max(b[i]);
    }
    o
}

/// The 5-input sorting network with 9 comparators (D. E. Knuth, TAOCP vol. 3,
/// 5.3.4) on lane vectors, written out so the values stay in registers.
#[inline(always)]
fn sort5<const L: usize>(v: [[u8; L]; 5]) -> [[u8; L]; 5] {
    let [mut a0, mut a1, mut a2, mut a3, mut a4] = v;
    macro_rules! cs {
        ($x:ident, $y:ident) => {{
            let t = vmin($x, $y);
            $y = vmax($x, $y);
            $x = t;
        }};
    }
    cs!(a0, a1);
    cs!(a3, a4);
    cs!(a2, a4);
    cs!(a2, a3);
    cs!(a0, a3);
    cs!(a0, a2);
    cs!(a1, a4);
    cs!(a1, a3);
    cs!(a1, a2);
    [a0, a1, a2, a3, a4]
}

/// `cols[r][off + i]` = the `r`-th smallest of `rows[0][i], ..., rows[4][i]`
/// for `i < n`: the 9-comparator network, `L` columns at a time (the last
/// block overlapping the one before it; fewer than `L` columns one by one).
#[inline(always)]
fn sort_columns<const L: usize>(rows: [&[u8]; 5], cols: &mut [Vec<u8>; 5], off: usize, n: usize) {
    if n < L {
        for i in 0..n {
            let mut v = [[0u8; L]; 5];
            for (e, r) in v.iter_mut().zip(rows) {
                e[0] = r[i];
            }
            for (c, e) in cols.iter_mut().zip(sort5(v)) {
                c[off + i] = e[0];
            }
        }
        return;
    }
    let mut i = 0;
    loop {
        let i0 = i.min(n - L);
        let ld = |k: usize| -> [u8; L] { rows[k][i0..i0 + L].try_into().expect("L lanes") };
        let [v0, v1, v2, v3, v4] = sort5([ld(0), ld(1), ld(2), ld(3), ld(4)]);
        let [c0, c1, c2, c3, c4] = &mut *cols;
        c0[off + i0..off + i0 + L].copy_from_slice(&v0);
        c1[off + i0..off + i0 + L].copy_from_slice(&v1);
        c2[off + i0..off + i0 + L].copy_from_slice(&v2);
        c3[off + i0..off + i0 + L].copy_from_slice(&v3);
        c4[off + i0..off + i0 + L].copy_from_slice(&v4);
        if i0 + L == n {
            break;
        }
        i += L;
    }
}

/// Median of 25 values given as five sorted columns (`v[5 c + r]` is rank
/// `r` of column `c`), 32 pixels at a time: the pruned merge network.
#[inline(always)]
fn merge25<const L: usize>(mut v: [[u8; L]; 25]) -> [u8; L] {
    macro_rules! cs {
        ($a:literal, $b:literal) => {{
            let (x, y) = (v[$a], v[$b]);
            v[$a] = vmin(x, y);
            v[$b] = vmax(x, y);
        }};
    }
    macro_rules! lo {
        ($a:literal, $b:literal) => {
            v[$a] = vmin(v[$a], v[$b])
        };
    }
    macro_rules! hi {
        ($a:literal, $b:literal) => {
            v[$b] = vmax(v[$a], v[$b])
        };
    }
    #[rustfmt::skip]
    let () = {
        cs!(4, 5); cs!(14, 15); cs!(5, 7); cs!(8, 10); cs!(9, 11); cs!(12, 14); cs!(5, 6);
        cs!(9, 10); cs!(13, 14); cs!(0, 4); cs!(1, 5); cs!(2, 6); cs!(8, 12); cs!(10, 14);
        cs!(11, 15); cs!(16, 20); cs!(17, 21); cs!(18, 22); cs!(19, 23); cs!(2, 4); cs!(3, 5);
        cs!(10, 12); cs!(11, 13); cs!(18, 20); cs!(19, 21); cs!(1, 2); cs!(3, 4); cs!(5, 6);
        cs!(9, 10); cs!(11, 12); cs!(13, 14); cs!(17, 18); cs!(19, 20); cs!(21, 22); cs!(0, 8);
        cs!(1, 9); cs!(2, 10); cs!(3, 11); cs!(4, 12); cs!(5, 13); cs!(6, 14); lo!(7, 15);
        cs!(4, 8); cs!(5, 9); cs!(6, 10); cs!(7, 11); cs!(20, 24); cs!(2, 4); cs!(3, 5);
        cs!(6, 8); cs!(7, 9); cs!(10, 12); cs!(11, 13); cs!(22, 24); cs!(1, 2); cs!(3, 4);
        cs!(5, 6); cs!(7, 8); cs!(9, 10); cs!(11, 12); lo!(13, 14); cs!(21, 22); cs!(23, 24);
        hi!(0, 16); hi!(1, 17); hi!(2, 18); hi!(3, 19); hi!(4, 20); hi!(5, 21); lo!(6, 22);
        lo!(7, 23); lo!(8, 24); hi!(8, 16); hi!(9, 17); lo!(10, 18); lo!(11, 19); lo!(12, 20);
        lo!(13, 21); hi!(6, 10); hi!(7, 11); lo!(12, 16); lo!(13, 17); hi!(10, 12); lo!(11, 13);
        hi!(11, 12);
    };
    v[12]
}

/// The 25 lane vectors of the windows starting at channel `j`:
/// `v[5 dx + r] = cols[r][j + dx cn ..][..L]`.
#[inline(always)]
#[rustfmt::skip]
fn load25<const L: usize>(cols: [&[u8]; 5], j: usize, cn: usize) -> [[u8; L]; 25] {
    let at = |r: usize, dx: usize| -> [u8; L] {
        let o = j + dx * cn;
        cols[r][o..o + L].try_into().expect("L lanes")
    };
    [
        at(0, 0), at(1, 0), at(2, 0), at(3, 0), at(4, 0),
        at(0, 1), at(1, 1), at(2, 1), at(3, 1), at(4, 1),
        at(0, 2), at(1, 2), at(2, 2), at(3, 2), at(4, 2),
        at(0, 3), at(1, 3), at(2, 3), at(3, 3), at(4, 3),
        at(0, 4), at(1, 4), at(2, 4), at(3, 4), at(4, 4),
    ]
}

/// One output row of the 5x5 median from the five source rows `rows`
/// (channel rows of `n = out.len()` values, `y - 2 ..= y + 2` after the
/// border rule), `L` pixels at a time. `cols` are five scratch rows of
/// `n + 4 cn` values: the sorted columns with a 2-pixel padding filled by
/// `border` (sorting is column-wise, so the padding of the sorted columns
/// equals sorting the padded columns).
#[inline(always)]
pub(crate) fn median5_row_impl<const L: usize>(
    rows: [&[u8]; 5],
    cn: usize,
    border: Border,
    cols: &mut [Vec<u8>; 5],
    out: &mut [u8],
) {
    let n = out.len();
    let w = n / cn;
    sort_columns::<L>(rows, cols, 2 * cn, n);
    for c in cols.iter_mut() {
        fill_padding(&mut c[..n + 4 * cn], w, cn, 2, border);
    }
    let c: [&[u8]; 5] = [&cols[0], &cols[1], &cols[2], &cols[3], &cols[4]];
    if n < L {
        // Fewer values than lanes: run one block on zero-extended copies.
        let mut v = [[0u8; L]; 25];
        for (k, e) in v.iter_mut().enumerate() {
            let o = (k / 5) * cn;
            e[..n].copy_from_slice(&c[k % 5][o..o + n]);
        }
        out.copy_from_slice(&merge25(v)[..n]);
        return;
    }
    let mut j = 0;
    loop {
        // The last block overlaps the one before it (same values rewritten).
        let j0 = j.min(n - L);
        out[j0..j0 + L].copy_from_slice(&merge25(load25::<L>(c, j0, cn)));
        if j0 + L == n {
            break;
        }
        j += L;
    }
}

isa_fn! {
    /// [`median5_row_impl`] with 32 lanes in the AVX2 build and 16 lanes in
    /// the portable one; the same results in both. (An AVX-512 build
    /// measured slower here.)
    pub(crate) fn median5_row(rows: [&[u8]; 5], cn: usize, border: Border, cols: &mut [Vec<u8>; 5], out: &mut [u8])
        => avx2: median5_row_impl::<32>, portable: median5_row_impl::<16>
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 0-1 principle: all 32 binary inputs, one per lane, both lane widths.
    #[test]
    fn sort5_sorts_every_binary_input() {
        fn check<const L: usize>() {
            for base in (0u32..32).step_by(L) {
                let v: [[u8; L]; 5] = std::array::from_fn(|i| {
                    std::array::from_fn(|l| (((base + l as u32) >> i) & 1) as u8)
                });
                let s = sort5(v);
                for l in 0..L {
                    let bits = base + l as u32;
                    let mut want: Vec<u8> = (0..5).map(|i| ((bits >> i) & 1) as u8).collect();
                    want.sort();
                    let got: Vec<u8> = s.iter().map(|r| r[l]).collect();
                    assert_eq!(got, want, "{bits:05b}");
                }
            }
        }
        check::<16>();
        check::<32>();
    }

    /// Both lane widths (16: portable build, 32: AVX2 build).
    #[test]
    fn merge_selects_the_median_of_sorted_columns() {
        check_merge::<16>();
        check_merge::<32>();
    }

    fn check_merge<const L: usize>() {
        // 0-1 principle over all 6^5 column-sorted binary inputs (column c
        // has z_c zeros then ones), one input per lane.
        let mut all = Vec::new();
        for code in 0..6usize.pow(5) {
            let z: Vec<usize> = (0..5).map(|c| code / 6usize.pow(c as u32) % 6).collect();
            all.push(z);
        }
        for chunk in all.chunks(L) {
            let mut v = [[0u8; L]; 25];
            for (l, z) in chunk.iter().enumerate() {
                for c in 0..5 {
                    for r in 0..5 {
                        v[5 * c + r][l] = u8::from(r >= z[c]);
                    }
                }
            }
            let m = merge25::<L>(v);
            for (l, z) in chunk.iter().enumerate() {
                let zeros: usize = z.iter().sum();
                assert_eq!(m[l], u8::from(zeros <= 12), "{z:?}");
            }
        }
    }
}
