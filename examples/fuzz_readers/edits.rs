//! The fuzzer's input programs: a pool entry plus a few edits, drawn and shrunk by proptest.
//! Positions are drawn as u32 and taken modulo the input length, so they shrink towards the start.

use proptest::collection::vec;
use proptest::prelude::{any, prop_oneof, BoxedStrategy, Strategy};

/// Values that break readers: zero, all ones, sign bits, NaN, infinities, huge and tiny numbers.
const WORDS: &[&[u8]] = &[
    &0u32.to_le_bytes(),
    &u32::MAX.to_le_bytes(),
    &0x7fff_ffffu32.to_le_bytes(),
    &0x8000_0000u32.to_le_bytes(),
    &u64::MAX.to_le_bytes(),
    &(1u64 << 40).to_le_bytes(),
    &f32::NAN.to_le_bytes(),
    &f32::INFINITY.to_le_bytes(),
    &f32::MAX.to_le_bytes(),
    &f64::NAN.to_le_bytes(),
    &f64::NEG_INFINITY.to_le_bytes(),
    &1e300f64.to_le_bytes(),
    &(-1.0f64).to_le_bytes(),
    &f64::MIN_POSITIVE.to_le_bytes(),
    &0xffffu16.to_le_bytes(),
];

/// Tokens that break text readers.
const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e309",
    "",
    "#",
    ",",
    "\n",
    "1.5e-310",
    "18446744073709551616",
    "[",
    "]",
    "=",
    "\"",
    "-0",
    "4294967296",
    "0x10",
    "1,2",
    "\u{feff}",
    "\r\n",
    "\t",
    "é",
    "999999999999",
    "[[cameras]]",
    "true",
    "{",
    "}",
    "binary_little_endian",
    "ascii",
    "DATA",
    "element",
    "property",
    "end_header",
];

/// One edit of an input.
#[derive(Debug, Clone)]
pub enum Edit {
    /// Flip one bit.
    Flip { at: u32, bit: u8 },
    /// Overwrite one byte.
    Byte { at: u32, value: u8 },
    /// Overwrite with an interesting word (`WORDS`).
    Word { at: u32, word: u8 },
    /// Cut the input at a position.
    Cut { at: u32 },
    /// Remove a run of bytes.
    Remove { at: u32, len: u16 },
    /// Insert bytes.
    Insert { at: u32, bytes: Vec<u8> },
    /// Repeat a run of bytes a few times (long lines, repeated records).
    Repeat { at: u32, len: u16, times: u8 },
    /// Replace the whitespace-delimited token around a position with a bad token (`TOKENS`).
    Token { at: u32, token: u8 },
    /// Copy a run of another pool entry in.
    Splice { from: u32, at: u32, start: u32, len: u16 },
}

fn edit(text: bool) -> BoxedStrategy<Edit> {
    let binary = prop_oneof![
        (any::<u32>(), 0u8..8).prop_map(|(at, bit)| Edit::Flip { at, bit }),
        (any::<u32>(), any::<u8>()).prop_map(|(at, value)| Edit::Byte { at, value }),
        (any::<u32>(), 0..WORDS.len() as u8).prop_map(|(at, word)| Edit::Word { at, word }),
        any::<u32>().prop_map(|at| Edit::Cut { at }),
        (any::<u32>(), 1u16..64).prop_map(|(at, len)| Edit::Remove { at, len }),
        (any::<u32>(), vec(any::<u8>(), 1..16)).prop_map(|(at, bytes)| Edit::Insert { at, bytes }),
        (any::<u32>(), 1u16..256, 1u8..16).prop_map(|(at, len, times)| Edit::Repeat { at, len, times }),
        (any::<u32>(), any::<u32>(), any::<u32>(), 1u16..256).prop_map(|(from, at, start, len)| Edit::Splice {
            from,
            at,
            start,
            len
        }),
    ];
    let token = (any::<u32>(), 0..TOKENS.len() as u8).prop_map(|(at, token)| Edit::Token { at, token });
    // Text formats: half the edits are token edits.
    match text {
        true => prop_oneof![binary, token].boxed(),
        false => binary.boxed(),
    }
}

/// A pool entry index (modulo the pool size) and the edits applied to it.
pub type Program = (u32, Vec<Edit>);

/// A program: which pool entry to start from (modulo the pool size) and 1 to 6 edits.
pub fn program(text: bool) -> impl Strategy<Value = Program> {
    (any::<u32>(), vec(edit(text), 1..6))
}

/// Runs a program on the pool.
pub fn apply(program: &Program, pool: &[Vec<u8>]) -> Vec<u8> {
    let (entry, edits) = program;
    let mut bytes = pool[*entry as usize % pool.len()].clone();
    for e in edits {
        apply_edit(&mut bytes, e, pool);
    }
    bytes
}

fn pos(at: u32, len: usize) -> usize {
    at as usize % (len + 1)
}

fn apply_edit(b: &mut Vec<u8>, e: &Edit, pool: &[Vec<u8>]) {
    match e {
        Edit::Flip { at, bit } if !b.is_empty() => {
            let i = pos(*at, b.len() - 1);
            b[i] ^= 1 << bit;
        }
        Edit::Byte { at, value } if !b.is_empty() => {
            let i = pos(*at, b.len() - 1);
            b[i] = *value;
        }
        Edit::Word { at, word } => {
            let w = WORDS[*word as usize % WORDS.len()];
            let i = pos(*at, b.len().saturating_sub(w.len()));
            let end = (i + w.len()).min(b.len());
            b.splice(i..end, w.iter().copied());
        }
        Edit::Cut { at } => b.truncate(pos(*at, b.len())),
        Edit::Remove { at, len } => {
            let i = pos(*at, b.len());
            b.drain(i..(i + usize::from(*len)).min(b.len()));
        }
        Edit::Insert { at, bytes } => {
            let i = pos(*at, b.len());
            b.splice(i..i, bytes.iter().copied());
        }
        Edit::Repeat { at, len, times } => {
            let i = pos(*at, b.len());
            let run: Vec<u8> = b[i..(i + usize::from(*len)).min(b.len())].to_vec();
            for _ in 0..*times {
                b.splice(i..i, run.iter().copied());
            }
        }
        Edit::Token { at, token } => {
            let i = pos(*at, b.len());
            let is_sep = |c: u8| c.is_ascii_whitespace() || c == b',' || c == b'=';
            let start = b[..i].iter().rposition(|&c| is_sep(c)).map_or(0, |p| p + 1);
            let end = b[i..].iter().position(|&c| is_sep(c)).map_or(b.len(), |p| i + p);
            let t = TOKENS[*token as usize % TOKENS.len()].as_bytes();
            b.splice(start.min(end)..end, t.iter().copied());
        }
        Edit::Splice { from, at, start, len } => {
            let other = &pool[*from as usize % pool.len()];
            let s = pos(*start, other.len());
            let run = &other[s..(s + usize::from(*len)).min(other.len())];
            let i = pos(*at, b.len());
            let end = (i + run.len()).min(b.len());
            b.splice(i..end, run.iter().copied());
        }
        _ => {}
    }
}
