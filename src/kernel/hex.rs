//! Fast hex formatting of golden vectors: each line packs several fields MSB-first into one
//! word of `W = Σ bits` bits (at most 128), written as `⌈W/4⌉` lowercase hex digits and `\n`
//! — the format `$readmemh` reads.
//!
//! ```
//! use glint::kernel::hex::{write_hex_lines, Field};
//! let x = [0x1_0000u64, 0x0_8000];
//! let n = [16u64, 1024];
//! let lobe = [0x1_0000u64, 0x0_0001];
//! let mut buf = Vec::new();
//! // 17 + 11 + 17 = 45 bits → 12 hex digits per line
//! write_hex_lines(&[Field::new(&x, 17), Field::new(&n, 11), Field::new(&lobe, 17)], &mut buf);
//! let x0 = (0x1_0000u128 << 28) | (16 << 17) | 0x1_0000;
//! assert_eq!(String::from_utf8(buf).unwrap(), format!("{x0:012x}\n{:012x}\n",
//!     (0x8000u128 << 28) | (1024 << 17) | 1));
//! ```

const DIGITS: &[u8; 16] = b"0123456789abcdef";

/// One column of a vector file: its values and its width in bits (1..=64). Values are masked
/// to the width.
#[derive(Debug, Clone, Copy)]
pub struct Field<'a> {
    /// One value per line.
    pub values: &'a [u64],
    /// The field's width in bits.
    pub bits: u32,
}

impl<'a> Field<'a> {
    /// A field of `bits` bits (1..=64).
    pub fn new(values: &'a [u64], bits: u32) -> Field<'a> {
        assert!((1..=64).contains(&bits), "a field is 1..=64 bits wide");
        Field { values, bits }
    }
}

/// Hex digits per line for fields of these widths: `⌈Σ bits / 4⌉`.
///
/// ```
/// assert_eq!(glint::kernel::hex::line_digits(&[17, 11, 17]), 12);
/// ```
pub fn line_digits(bits: &[u32]) -> usize {
    (bits.iter().sum::<u32>() as usize).div_ceil(4)
}

/// Write `word`'s low `dst.len()` hex digits into `dst`, most significant first.
///
/// ```
/// let mut d = [0u8; 5];
/// glint::kernel::hex::hex_word(0xabc, &mut d);
/// assert_eq!(&d, b"00abc");
/// ```
#[inline]
pub fn hex_word(word: u128, dst: &mut [u8]) {
    let mut w = word;
    for b in dst.iter_mut().rev() {
        *b = DIGITS[(w & 15) as usize];
        w >>= 4;
    }
}

/// Append one line per sample to `out`: the fields packed MSB-first (the first field in the
/// top bits), `⌈W/4⌉` hex digits and `\n`. Every field has the same number of values; the
/// total width is at most 128 bits. Allocates only to grow `out` (once).
pub fn write_hex_lines(fields: &[Field], out: &mut Vec<u8>) {
    let rows = fields.first().map_or(0, |f| f.values.len());
    assert!(
        fields.iter().all(|f| f.values.len() == rows),
        "every field has the same number of values"
    );
    let total: u32 = fields.iter().map(|f| f.bits).sum();
    assert!(total <= 128, "a line is at most 128 bits wide");
    let d = (total as usize).div_ceil(4);
    let start = out.len();
    out.resize(start + rows * (d + 1), b'\n');
    let lines = out[start..].chunks_exact_mut(d + 1);
    if total <= 64 {
        for (i, line) in lines.enumerate() {
            let mut w = 0u64;
            for f in fields {
                let mask = u64::MAX >> (64 - f.bits);
                // bits ≤ 64 and total ≤ 64: the first shift of a full 64-bit field is of 0.
                w = w.checked_shl(f.bits).unwrap_or(0) | (f.values[i] & mask);
            }
            for b in line[..d].iter_mut().rev() {
                *b = DIGITS[(w & 15) as usize];
                w >>= 4;
            }
        }
    } else {
        for (i, line) in lines.enumerate() {
            let mut w = 0u128;
            for f in fields {
                let mask = u64::MAX >> (64 - f.bits);
                w = (w << f.bits) | (f.values[i] & mask) as u128;
            }
            hex_word(w, &mut line[..d]);
        }
    }
}
