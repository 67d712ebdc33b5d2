//! The chunks a state covers, as sorted disjoint half-open ranges: a shard's state holds one
//! range, a merge of contiguous shards one range too, so the state file and the merge's memory
//! do not grow with the chunk count (16.5 M chunks per config in a 32-bit exhaustive sweep).
//!
//! Serialized as `[[lo, hi], …]` (chunks `lo..hi`). A state written before the ranges listed
//! every chunk index (`[0, 1, 2, …]`); such a list is still read (each index is the range
//! `k..k+1`, adjacent ones joined) and written back as ranges.

use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::ops::Range;

/// A set of chunk indices as sorted, disjoint, non-adjacent, non-empty ranges.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ChunkSet {
    ranges: Vec<Range<u32>>,
}

impl ChunkSet {
    /// The chunks `r` (empty when `r` is).
    pub fn from_range(r: Range<u32>) -> ChunkSet {
        let mut s = ChunkSet::default();
        s.push(r);
        s
    }

    /// The ranges, sorted, disjoint and non-adjacent.
    pub fn ranges(&self) -> &[Range<u32>] {
        &self.ranges
    }

    /// The number of chunks.
    pub fn len(&self) -> u64 {
        self.ranges.iter().map(|r| (r.end - r.start) as u64).sum()
    }

    /// Whether no chunk is included.
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// Whether the set is exactly the chunks `r`.
    pub fn is(&self, r: Range<u32>) -> bool {
        match &self.ranges[..] {
            [] => r.is_empty(),
            [one] => *one == r,
            _ => false,
        }
    }

    /// The first range of chunks in both sets, if any.
    pub fn overlap(&self, o: &ChunkSet) -> Option<Range<u32>> {
        let (mut i, mut j) = (0, 0);
        while i < self.ranges.len() && j < o.ranges.len() {
            let (a, b) = (&self.ranges[i], &o.ranges[j]);
            let (lo, hi) = (a.start.max(b.start), a.end.min(b.end));
            if lo < hi {
                return Some(lo..hi);
            }
            if a.end <= b.end {
                i += 1;
            } else {
                j += 1;
            }
        }
        None
    }

    /// The chunks of `0..total` in no range, as ranges (at most `limit` of them).
    pub fn gaps(&self, total: u32, limit: usize) -> Vec<Range<u32>> {
        let mut v = vec![];
        let mut next = 0;
        let starts = self.ranges.iter().map(|r| (r.start, r.end));
        for (start, stop) in starts.chain(std::iter::once((total, total))) {
            if v.len() == limit {
                break;
            }
            let end = start.min(total);
            if next < end {
                v.push(next..end);
            }
            next = next.max(stop);
        }
        v
    }

    /// The union with `o` (chunks in both are kept once; callers that must not double-count
    /// check [`ChunkSet::overlap`] first). Linear in the number of ranges.
    pub fn union(&mut self, o: &ChunkSet) {
        if o.ranges.is_empty() {
            return;
        }
        // the common case in a parallel reduction and a merge of shards in order: `o` follows
        if self
            .ranges
            .last()
            .is_none_or(|l| l.end <= o.ranges[0].start)
        {
            for r in &o.ranges {
                self.push(r.clone());
            }
            return;
        }
        let mut all = std::mem::take(&mut self.ranges);
        all.extend(o.ranges.iter().cloned());
        all.sort_unstable_by_key(|r| r.start);
        for r in all {
            self.push(r);
        }
    }

    /// Append `r`, which starts no earlier than the last range: joined with it when they
    /// touch or overlap.
    fn push(&mut self, r: Range<u32>) {
        if r.is_empty() {
            return;
        }
        match self.ranges.last_mut() {
            Some(l) if r.start <= l.end => l.end = l.end.max(r.end),
            _ => self.ranges.push(r),
        }
    }
}

impl Serialize for ChunkSet {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.ranges.iter().map(|r| [r.start, r.end]))
    }
}

/// One element of the serialized list: a range `[lo, hi]`, or a chunk index (the format
/// before ranges).
#[derive(Deserialize)]
#[serde(untagged)]
enum Item {
    Index(u32),
    Range([u32; 2]),
}

impl<'de> Deserialize<'de> for ChunkSet {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<ChunkSet, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ChunkSet;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a list of increasing disjoint chunk ranges [lo, hi] with lo < hi")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<ChunkSet, A::Error> {
                let mut s = ChunkSet::default();
                let mut end = None::<u32>;
                while let Some(item) = a.next_element::<Item>()? {
                    let r = match item {
                        Item::Index(k) => {
                            k..k.checked_add(1).ok_or_else(|| {
                                de::Error::custom(format!("chunk index {k} out of range"))
                            })?
                        }
                        Item::Range([lo, hi]) => lo..hi,
                    };
                    if r.is_empty() || end.is_some_and(|e| r.start < e) {
                        return Err(de::Error::custom(format!(
                            "chunks {}..{} are empty, or overlap or precede the previous ones (allowed: increasing disjoint ranges [lo, hi], lo < hi)",
                            r.start, r.end
                        )));
                    }
                    end = Some(r.end);
                    s.push(r);
                }
                Ok(s)
            }
        }
        d.deserialize_seq(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(rs: &[(u32, u32)]) -> ChunkSet {
        let mut s = ChunkSet::default();
        for &(a, b) in rs {
            s.union(&ChunkSet::from_range(a..b));
        }
        s
    }

    #[test]
    fn union_joins_touching_ranges_in_any_order() {
        let a = set(&[(4, 6), (0, 2), (2, 4), (10, 12)]);
        assert_eq!(a.ranges(), &[0..6, 10..12]);
        assert_eq!(a.len(), 8);
        let mut b = set(&[(6, 10)]);
        b.union(&a);
        assert!(b.is(0..12), "{b:?}");
        assert!(ChunkSet::default().is(5..5));
        assert!(!a.is(0..6));
    }

    #[test]
    fn overlap_and_gaps_are_found() {
        let a = set(&[(0, 4), (8, 12)]);
        assert_eq!(a.overlap(&set(&[(4, 8)])), None);
        assert_eq!(a.overlap(&set(&[(3, 5)])), Some(3..4));
        assert_eq!(a.overlap(&set(&[(5, 6), (11, 20)])), Some(11..12));
        assert_eq!(a.gaps(16, 10), vec![4..8, 12..16]);
        assert_eq!(a.gaps(16, 1), vec![4..8]);
        assert_eq!(set(&[(0, 16)]).gaps(16, 10), vec![]);
        assert_eq!(ChunkSet::default().gaps(3, 10), vec![0..3]);
    }

    #[test]
    fn serialized_as_ranges_and_old_index_lists_still_read() {
        let a = set(&[(0, 3), (7, 9)]);
        let text = serde_json::to_string(&a).unwrap();
        assert_eq!(text, "[[0,3],[7,9]]");
        assert_eq!(serde_json::from_str::<ChunkSet>(&text).unwrap(), a);
        let old: ChunkSet = serde_json::from_str("[0,1,2,7,8]").unwrap();
        assert_eq!(old, a);
        for bad in [
            "[2,1]",
            "[1,1]",
            "[[3,3]]",
            "[[0,4],[3,6]]",
            "[[5,9],1]",
            "[[1,2,3]]",
        ] {
            assert!(serde_json::from_str::<ChunkSet>(bad).is_err(), "{bad}");
        }
    }
}
