//! Shared graph machinery of the segmenters: a union-find forest with
//! component sizes, and an exact radix sort of weighted edges.
//!
//! An edge is one `u64`: the `f32` bits of its non-negative weight in the
//! high 32 bits (for non-negative floats the bit pattern orders like the
//! value), and `pixel << 2 | direction` in the low 32 bits. Sorting the
//! whole `u64` is therefore "by weight, ties by pixel then direction",
//! with no quantisation of the weights.

/// Union-find (disjoint sets) with path halving and union by rank,
/// tracking each component's size at its root.
#[derive(Debug, Clone, Default)]
pub(crate) struct UnionFind {
    parent: Vec<u32>,
    rank: Vec<u8>,
    size: Vec<u32>,
}

impl UnionFind {
    /// `n` singleton sets (reusing the allocation).
    pub(crate) fn reset(&mut self, n: usize) {
        self.parent.clear();
        self.parent.extend(0..n as u32);
        self.rank.clear();
        self.rank.resize(n, 0);
        self.size.clear();
        self.size.resize(n, 1);
    }

    /// Root of `x`'s set, halving the path on the way.
    #[inline]
    pub(crate) fn find(&mut self, mut x: u32) -> u32 {
        loop {
            let p = self.parent[x as usize];
            if p == x {
                return x;
            }
            let g = self.parent[p as usize];
            self.parent[x as usize] = g;
            x = g;
        }
    }

    /// Size of the set whose ROOT is `r`.
    #[inline]
    pub(crate) fn size(&self, r: u32) -> u32 {
        self.size[r as usize]
    }

    /// Joins the sets of ROOTS `a != b`; returns the new root.
    #[inline]
    pub(crate) fn union(&mut self, a: u32, b: u32) -> u32 {
        let (ra, rb) = (self.rank[a as usize], self.rank[b as usize]);
        let (root, child) = if ra > rb { (a, b) } else { (b, a) };
        if ra == rb {
            self.rank[root as usize] += 1;
        }
        self.parent[child as usize] = root;
        self.size[root as usize] += self.size[child as usize];
        root
    }
}

/// Builds an edge key; `pixel < 2^30`.
#[inline]
pub(crate) fn edge_key(weight: f32, pixel: usize, dir: u32) -> u64 {
    ((weight.to_bits() as u64) << 32) | ((pixel as u64) << 2) | dir as u64
}

/// Weight of an edge key.
#[inline]
pub(crate) fn edge_weight(e: u64) -> f32 {
    f32::from_bits((e >> 32) as u32)
}

/// `(pixel, direction)` of an edge key.
#[inline]
pub(crate) fn edge_ends(e: u64) -> (usize, usize) {
    let lo = e as u32;
    ((lo >> 2) as usize, (lo & 3) as usize)
}

/// Stable LSD radix sort of `keys` by their high 32 bits (three passes of
/// 11/11/10 bits; passes where every key falls in one bucket are skipped).
/// If `keys` are already in increasing order of their low 32 bits, the
/// result equals `keys.sort_unstable()`. `tmp` is scratch; the bucket
/// counts (24 KiB) live on the stack, so a call allocates nothing once
/// `tmp` has grown to `keys.len()`. At most `u32::MAX` keys (the callers'
/// images have fewer than 2^30 pixels, four edges each).
pub(crate) fn radix_sort_high32(keys: &mut Vec<u64>, tmp: &mut Vec<u64>) {
    const SHIFTS: [u32; 3] = [32, 43, 54];
    const BITS: [u32; 3] = [11, 11, 10];
    let n = keys.len();
    debug_assert!(
        u32::try_from(n).is_ok(),
        "radix sort of more than u32::MAX keys"
    );
    let n = n as u32;
    let mut hist = [[0u32; 2048]; 3];
    for &k in keys.iter() {
        for p in 0..3 {
            hist[p][((k >> SHIFTS[p]) & ((1 << BITS[p]) - 1)) as usize] += 1;
        }
    }
    tmp.clear();
    tmp.resize(n as usize, 0);
    for p in 0..3 {
        let h = &mut hist[p];
        if h.contains(&n) {
            continue;
        }
        let mut sum = 0;
        for c in h.iter_mut() {
            let v = *c;
            *c = sum;
            sum += v;
        }
        let mask = (1u64 << BITS[p]) - 1;
        for &k in keys.iter() {
            let b = ((k >> SHIFTS[p]) & mask) as usize;
            tmp[h[b] as usize] = k;
            h[b] += 1;
        }
        std::mem::swap(keys, tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radix_equals_sort_on_ordered_low_bits() {
        let mut s = 12345u64;
        let mut keys: Vec<u64> = (0..5000u64)
            .map(|i| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                // Few distinct weights -> many ties.
                let w = ((s % 40) as f32 * 0.37).sqrt() * 100.0;
                edge_key(w, i as usize / 4, (i % 4) as u32)
            })
            .collect();
        let mut expect = keys.clone();
        expect.sort_unstable();
        radix_sort_high32(&mut keys, &mut Vec::new());
        assert_eq!(keys, expect);
    }

    #[test]
    fn union_find_sizes() {
        let mut uf = UnionFind::default();
        uf.reset(5);
        let r = uf.union(uf.clone().find(0), 1);
        assert_eq!(uf.size(r), 2);
        let a = uf.find(3);
        let b = uf.find(0);
        let r = uf.union(a, b);
        assert_eq!(uf.size(r), 3);
        assert_eq!(uf.find(1), uf.find(3));
        assert_ne!(uf.find(2), uf.find(3));
    }
}
