//! Hex formatting of golden vectors, the one place that writes and reads packed hex words:
//! each line packs several fields MSB-first into one word of `W = Σ bits` bits, written as
//! `⌈W/4⌉` lowercase hex digits (zero-padded on the left) and `\n` — the format `$readmemh`
//! reads.
//!
//! [`write_hex_lines`] formats whole columns (every readmemh file `glint vectors` writes: one
//! `u64` or `u128` word per line up to 128 bits, a digit stream beyond); [`hex_field`] reads
//! a field back out of a line.
//!
//! ```
//! use glint::vectors::hex::{write_hex_lines, Column};
//! let x = [0x1_0000u64, 0x0_8000];
//! let n = [16u64, 1024];
//! let lobe = [0x1_0000u64, 0x0_0001];
//! let mut buf = Vec::new();
//! // 17 + 11 + 17 = 45 bits → 12 hex digits per line
//! write_hex_lines(&[Column::new(&x, 17), Column::new(&n, 11), Column::new(&lobe, 17)], &mut buf);
//! let x0 = (0x1_0000u128 << 28) | (16 << 17) | 0x1_0000;
//! assert_eq!(String::from_utf8(buf).unwrap(), format!("{x0:012x}\n{:012x}\n",
//!     (0x8000u128 << 28) | (1024 << 17) | 1));
//! ```

const DIGITS: &[u8; 16] = b"0123456789abcdef";

/// One column of a vector file: its values and its width in bits (1..=64). Values are masked
/// to the width.
#[derive(Debug, Clone, Copy)]
pub struct Column<'a> {
    /// One value per line.
    pub values: &'a [u64],
    /// The column's width in bits.
    pub bits: u32,
}

impl<'a> Column<'a> {
    /// A column of `bits` bits (1..=64).
    pub fn new(values: &'a [u64], bits: u32) -> Column<'a> {
        assert!((1..=64).contains(&bits), "a field is 1..=64 bits wide");
        Column { values, bits }
    }
}

/// `v` masked to its low `bits` bits (1..=64).
#[inline(always)]
fn mask(v: u64, bits: u32) -> u64 {
    v & (u64::MAX >> (64 - bits))
}

/// Hex digits per line for fields of these widths: `⌈Σ bits / 4⌉`.
///
/// ```
/// assert_eq!(glint::vectors::hex::line_digits(&[17, 11, 17]), 12);
/// ```
pub fn line_digits(bits: &[u32]) -> usize {
    (bits.iter().sum::<u32>() as usize).div_ceil(4)
}

/// Write `word`'s low `dst.len()` hex digits into `dst`, most significant first.
///
/// ```
/// let mut d = [0u8; 5];
/// glint::vectors::hex::hex_word(0xabc, &mut d);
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

/// Append one line per sample to `out`: the columns packed MSB-first (the first column in
/// the top bits), `⌈W/4⌉` hex digits and `\n`. Every column has the same number of values.
/// Up to 128 bits a line is one machine word; wider lines are streamed digit by digit.
/// Allocates only to grow `out` (once).
pub fn write_hex_lines(columns: &[Column], out: &mut Vec<u8>) {
    let rows = columns.first().map_or(0, |f| f.values.len());
    assert!(
        columns.iter().all(|f| f.values.len() == rows),
        "every field has the same number of values"
    );
    let total: u32 = columns.iter().map(|f| f.bits).sum();
    let d = (total as usize).div_ceil(4);
    let start = out.len();
    out.resize(start + rows * (d + 1), b'\n');
    let lines = out[start..].chunks_exact_mut(d + 1);
    if total <= 64 {
        for (i, line) in lines.enumerate() {
            let mut w = 0u64;
            for f in columns {
                // bits ≤ 64 and total ≤ 64: the first shift of a full 64-bit field is of 0.
                w = w.checked_shl(f.bits).unwrap_or(0) | mask(f.values[i], f.bits);
            }
            for b in line[..d].iter_mut().rev() {
                *b = DIGITS[(w & 15) as usize];
                w >>= 4;
            }
        }
    } else if total <= 128 {
        for (i, line) in lines.enumerate() {
            let mut w = 0u128;
            for f in columns {
                w = (w << f.bits) | mask(f.values[i], f.bits) as u128;
            }
            hex_word(w, &mut line[..d]);
        }
    } else {
        for (i, line) in lines.enumerate() {
            let values = columns.iter().map(|f| (f.values[i], f.bits));
            stream_digits(values, total, &mut line[..d]);
        }
    }
}

/// Fill `dst` (`⌈total/4⌉` bytes) with the hex digits of the fields `(value, width)`, packed
/// MSB-first, `total` = Σ width, any total width.
fn stream_digits(values: impl Iterator<Item = (u64, u32)>, total: u32, dst: &mut [u8]) {
    let mut nb = total.div_ceil(4) * 4 - total; // zero pad bits first
    let mut acc: u128 = 0;
    let mut k = 0;
    for (v, w) in values {
        acc = (acc << w) | mask(v, w) as u128;
        nb += w;
        while nb >= 4 {
            nb -= 4;
            dst[k] = DIGITS[((acc >> nb) & 15) as usize];
            k += 1;
        }
        acc &= (1u128 << nb) - 1;
    }
}

/// The value of the bits `lsb .. lsb + width` (width 1..=64) of a packed hex word, or `None`
/// if a digit in that range is not a hex digit.
///
/// ```
/// use glint::vectors::hex::hex_field;
/// assert_eq!(hex_field(b"fff5", 0, 4), Some(5));
/// assert_eq!(hex_field(b"fff5", 4, 11), Some(0x7ff));
/// assert_eq!(hex_field(b"0x05", 4, 8), None);
/// ```
pub fn hex_field(hex: &[u8], lsb: u32, width: u32) -> Option<u64> {
    let mut v: u128 = 0;
    let lo = (lsb / 4) as usize;
    let hi = (lsb + width).div_ceil(4) as usize;
    for k in (lo..hi).rev() {
        let d = if k < hex.len() {
            (hex[hex.len() - 1 - k] as char).to_digit(16)?
        } else {
            0
        };
        v = (v << 4) | d as u128;
    }
    let v = (v >> (lsb % 4)) & ((1u128 << width) - 1);
    Some(v as u64)
}
