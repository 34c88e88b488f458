//! Integer cell keys and point indices packed into one u64 whose order is the `(key, index)`
//! order, so a sort of plain u64 values groups points by cell, cells in key order `(x, y, z)`,
//! and keeps each cell's points in index order (the sorts behind voxel downsampling, the fine
//! target's merge and the voxel hash's layout).

use rayon::prelude::*;

/// The packing of keys within `lo..=hi` per axis and indices below `n` (tight: as many bits per
/// axis as its span needs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeyPacking {
    lo: [i64; 3],
    /// Left shift of each axis' offset from `lo`.
    shifts: [u32; 3],
    bits: [u32; 3],
    index_bits: u32,
}

/// Bits that hold every value up to `span`.
fn bits_for(span: u64) -> u32 {
    u64::BITS - span.leading_zeros()
}

impl KeyPacking {
    /// A packing of the keys within `lo..=hi` (per axis) and indices below `n`; None when they do
    /// not fit 63 bits together (callers then sort wider tuples).
    pub fn new(lo: [i64; 3], hi: [i64; 3], n: usize) -> Option<Self> {
        if (0..3).any(|a| hi[a] < lo[a]) {
            return None;
        }
        let bits = [0, 1, 2].map(|a| bits_for(hi[a].abs_diff(lo[a])));
        let index_bits = bits_for(n as u64);
        if bits.iter().sum::<u32>() + index_bits > 63 {
            return None;
        }
        let shifts = [index_bits + bits[2] + bits[1], index_bits + bits[2], index_bits];
        Some(Self { lo, shifts, bits, index_bits })
    }

    /// The packing of `keys` (indices = positions): their per-axis range; None when empty or too wide.
    pub fn of_keys(keys: &[[i64; 3]]) -> Option<Self> {
        let first = *keys.first()?;
        let (lo, hi) = keys
            .par_iter()
            .fold(
                || (first, first),
                |(lo, hi), k| ([0, 1, 2].map(|a| lo[a].min(k[a])), [0, 1, 2].map(|a| hi[a].max(k[a]))),
            )
            .reduce(
                || (first, first),
                |(a, b), (c, d)| ([0, 1, 2].map(|i| a[i].min(c[i])), [0, 1, 2].map(|i| b[i].max(d[i]))),
            );
        Self::new(lo, hi, keys.len())
    }

    /// `key` (within the packing's range) and `index` (below its n) as one value.
    #[inline]
    pub fn pack(&self, key: [i64; 3], index: usize) -> u64 {
        (0..3).fold(index as u64, |packed, a| packed | ((key[a] - self.lo[a]) as u64) << self.shifts[a])
    }

    /// The index of a packed value.
    #[inline]
    pub fn index(&self, packed: u64) -> usize {
        (packed & ((1u64 << self.index_bits) - 1)) as usize
    }

    /// The cell of a packed value (equal for equal keys, ordered as the keys).
    #[inline]
    pub fn cell(&self, packed: u64) -> u64 {
        packed >> self.index_bits
    }

    /// The key of a packed value.
    #[inline]
    pub fn key(&self, packed: u64) -> [i64; 3] {
        [0, 1, 2].map(|a| self.lo[a] + ((packed >> self.shifts[a]) & ((1u64 << self.bits[a]) - 1)) as i64)
    }
}

/// Below this many values a comparison sort beats the radix passes.
const RADIX_MIN_VALUES: usize = 512;

/// Bits per radix pass at most (2^11 counters stay in L1).
const RADIX_MAX_DIGIT_BITS: u32 = 11;

/// `keys[i]` with `i`, packed by `packing` and sorted (unique values: one result whatever the
/// thread count or the sort used).
///
/// The values are made in index order, so a stable sort by their cell bits alone gives the
/// (key, index) order: an LSD radix sort over the key bits only, in passes of at most
/// `RADIX_MAX_DIGIT_BITS` (cheaper than a comparison sort of all 64 bits).
pub fn sorted_packed(packing: &KeyPacking, keys: impl IndexedParallelIterator<Item = [i64; 3]>) -> Vec<u64> {
    let mut packed: Vec<u64> = keys.enumerate().map(|(i, k)| packing.pack(k, i)).collect();
    let key_bits: u32 = packing.bits.iter().sum();
    if packed.len() < RADIX_MIN_VALUES || key_bits == 0 {
        packed.sort_unstable();
        return packed;
    }
    let passes = key_bits.div_ceil(RADIX_MAX_DIGIT_BITS);
    let digit_bits = key_bits.div_ceil(passes);
    let mut spare = vec![0u64; packed.len()];
    let mut counts = vec![0usize; 1 << digit_bits];
    for pass in 0..passes {
        let shift = packing.index_bits + pass * digit_bits;
        let mask = (1u64 << digit_bits) - 1;
        let digit = |v: u64| ((v >> shift) & mask) as usize;
        counts.fill(0);
        for &v in &packed {
            counts[digit(v)] += 1;
        }
        let mut start = 0;
        for c in counts.iter_mut() {
            (*c, start) = (start, start + *c);
        }
        for &v in &packed {
            let d = digit(v);
            spare[counts[d]] = v;
            counts[d] += 1;
        }
        std::mem::swap(&mut packed, &mut spare);
    }
    packed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_order_is_key_then_index_order() {
        let keys: Vec<[i64; 3]> =
            vec![[3, -1, 0], [-2, 5, 7], [3, -2, 9], [-2, 5, -7], [0, 0, 0], [3, -1, 0], [-2, 5, 7]];
        let packing = KeyPacking::of_keys(&keys).expect("small keys fit");
        let sorted = sorted_packed(&packing, keys.par_iter().copied());
        let mut expected: Vec<([i64; 3], usize)> = keys.iter().copied().zip(0..).collect();
        expected.sort_unstable();
        let got: Vec<([i64; 3], usize)> = sorted.iter().map(|&v| (packing.key(v), packing.index(v))).collect();
        assert_eq!(got, expected);
        // [-2, 5, -7], then [-2, 5, 7] twice (indices 1 and 6): one cell.
        assert_ne!(packing.cell(sorted[0]), packing.cell(sorted[1]));
        assert_eq!(packing.cell(sorted[1]), packing.cell(sorted[2]));
        assert!(KeyPacking::new([0; 3], [1 << 30, 1 << 30, 0], 1 << 10).is_none(), "71 bits do not fit");
        // Enough values for the radix passes: the same order as a comparison sort.
        let many: Vec<[i64; 3]> =
            (0..5000i64).map(|i| [(i * 7919) % 301 - 150, (i * 104_729) % 97, (i * 31) % 13 - 6]).collect();
        let packing = KeyPacking::of_keys(&many).expect("fits");
        let radix = sorted_packed(&packing, many.par_iter().copied());
        let mut compared: Vec<u64> = many.iter().enumerate().map(|(i, &k)| packing.pack(k, i)).collect();
        compared.sort_unstable();
        assert_eq!(radix, compared);
        assert!(KeyPacking::of_keys(&[]).is_none());
    }
}
