//! A result CSV parsed into typed columns, without the GIL: the parsing half of [`crate::table`].
//!
//! A file is cut into one chunk of whole lines per core (only when it is large and has no quoted
//! cell), and each chunk is parsed into one [`Builder`] per column. A chunk without a quote is
//! scanned once, byte by byte: a number cell is split off and parsed in the same pass. A chunk
//! with a quote (a fault's text) goes through the `csv` crate record by record.
//!
//! # Contract
//! - A number is the f64 nearest the cell's decimal text (as Python's `float()` of it), so a
//!   value compares equal to the CLI's cell read by any correct parser.
//! - A missing cell at a line's end is an empty cell; cells past the header's count are ignored;
//!   empty lines are skipped; a line may end in `\r\n`.
//! - A cell that does not fit its column's kind is an error naming its row and column.

use std::path::Path;

/// How to parse one column.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Kind {
    Int,
    NullableInt,
    Float,
    Bool,
    Cat,
    Str,
}

impl Kind {
    pub fn of(name: &str) -> Option<Kind> {
        Some(match name {
            "int" => Kind::Int,
            "int?" => Kind::NullableInt,
            "float" => Kind::Float,
            "bool" => Kind::Bool,
            "cat" => Kind::Cat,
            "str" => Kind::Str,
            _ => return None,
        })
    }
}

/// Powers of ten that f64 holds exactly.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The standard library's parse of a cell, for text off the fast paths.
fn slow<T: std::str::FromStr>(s: &[u8]) -> Option<T> {
    std::str::from_utf8(s).ok()?.parse().ok()
}

/// The f64 nearest a decimal cell. Fixed-point text of at most 15 digits (every number the
/// station writes) takes the exact fast path: its digits and its power of ten are both exact
/// f64s, so one correctly rounded division gives the nearest f64 (Clinger's fast path); any
/// other text goes to the standard library's parser.
pub fn parse_f64(s: &[u8]) -> Option<f64> {
    let (neg, digits) = match s.first() {
        Some(b'-') => (true, &s[1..]),
        Some(b'+') => (false, &s[1..]),
        _ => (false, s),
    };
    let mut mantissa: u64 = 0;
    let mut count = 0usize;
    let mut dot: Option<usize> = None;
    for (i, &b) in digits.iter().enumerate() {
        let d = b.wrapping_sub(b'0');
        if d <= 9 {
            mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
            count += 1;
        } else if b == b'.' && dot.is_none() {
            dot = Some(i);
        } else {
            return slow(s);
        }
    }
    if count == 0 || count > 15 {
        return slow(s);
    }
    let scale = dot.map_or(0, |i| digits.len() - i - 1);
    let v = mantissa as f64 / POW10[scale];
    Some(if neg { -v } else { v })
}

/// An integer cell: up to 18 digits on the fast path, else the standard library's parser.
pub fn parse_i64(s: &[u8]) -> Option<i64> {
    let (neg, digits) = match s.first() {
        Some(b'-') => (true, &s[1..]),
        _ => (false, s),
    };
    if digits.is_empty() || digits.len() > 18 {
        return slow(s);
    }
    let mut v: i64 = 0;
    for &b in digits {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        v = v * 10 + i64::from(d);
    }
    Some(if neg { -v } else { v })
}

/// Where the cell that starts at `at` ends: the index of its `,` or `\n`, or the text's end.
fn cell_end(b: &[u8], mut at: usize) -> usize {
    while let Some(&c) = b.get(at) {
        if c == b',' || c == b'\n' {
            break;
        }
        at += 1;
    }
    at
}

/// The cell `b[from..to]` without the `\r` of a `\r\n` line end.
fn cell(b: &[u8], from: usize, to: usize) -> &[u8] {
    let c = &b[from..to];
    match c.strip_suffix(b"\r") {
        Some(s) if b.get(to) != Some(&b',') => s,
        _ => c,
    }
}

/// The digits from `b[at]` on: their value (wrapping past 19 digits) and where they end.
fn digits(b: &[u8], mut at: usize, mut v: u64) -> (u64, usize) {
    while let Some(&c) = b.get(at) {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        v = v.wrapping_mul(10).wrapping_add(u64::from(d));
        at += 1;
    }
    (v, at)
}

/// Whether `b[at]` ends a cell.
fn ends(b: &[u8], at: usize) -> bool {
    matches!(b.get(at), None | Some(b',' | b'\n'))
}

/// Splits off and parses the number cell at `at` in one pass: its value (NaN when empty, `None`
/// when it is not a number) and where it ends.
fn scan_f64(b: &[u8], at: usize) -> (Option<f64>, usize) {
    let neg = matches!(b.get(at), Some(b'-'));
    let first = at + usize::from(neg || matches!(b.get(at), Some(b'+')));
    let (mut mantissa, mut i) = digits(b, first, 0);
    let mut count = i - first;
    let mut frac = 0;
    if b.get(i) == Some(&b'.') {
        let (m, end) = digits(b, i + 1, mantissa);
        (mantissa, frac) = (m, end - i - 1);
        count += frac;
        i = end;
    }
    if ends(b, i) {
        if i == at {
            return (Some(f64::NAN), i);
        }
        if count > 0 && count <= 15 {
            let v = mantissa as f64 / POW10[frac];
            return (Some(if neg { -v } else { v }), i);
        }
    }
    let end = cell_end(b, i);
    (parse_f64(cell(b, at, end)), end)
}

/// Splits off and parses the integer cell at `at` in one pass: its value (`Some(None)` when
/// empty, `None` when it is not an integer) and where it ends.
fn scan_i64(b: &[u8], at: usize) -> (Option<Option<i64>>, usize) {
    let neg = matches!(b.get(at), Some(b'-'));
    let first = at + usize::from(neg);
    let (v, i) = digits(b, first, 0);
    if ends(b, i) {
        if i == at {
            return (Some(None), i);
        }
        if i > first && i - first <= 18 {
            let v = v as i64;
            return (Some(Some(if neg { -v } else { v })), i);
        }
    }
    let end = cell_end(b, i);
    let c = cell(b, at, end);
    (
        if c.is_empty() {
            Some(None)
        } else {
            parse_i64(c).map(Some)
        },
        end,
    )
}

/// Whether the cell at `b[at]` is `text`, as a whole.
fn is_cell(b: &[u8], at: usize, text: &[u8]) -> bool {
    let end = at + text.len();
    end <= b.len() && b[at..end].iter().zip(text).all(|(x, y)| x == y) && ends(b, end)
}

/// A column being filled row by row, as its kind says; a column the schema does not name keeps
/// its cells (`Raw`) until its kind can be told from all of them.
pub enum Builder {
    /// Values and a missing-mask (1 = missing; a missing value is 0).
    Int(Vec<i64>, Vec<u8>),
    Float(Vec<f64>),
    Bool(Vec<u8>),
    /// Codes (-1 for an empty cell), the categories in order of appearance, the last code.
    Cat(Vec<i32>, Vec<Vec<u8>>, i32),
    Str(Vec<String>),
    Raw(Vec<Vec<u8>>),
}

impl Builder {
    pub fn new(kind: Option<Kind>, rows: usize) -> Builder {
        match kind {
            Some(Kind::Int | Kind::NullableInt) => {
                Builder::Int(Vec::with_capacity(rows), Vec::with_capacity(rows))
            }
            Some(Kind::Float) => Builder::Float(Vec::with_capacity(rows)),
            Some(Kind::Bool) => Builder::Bool(Vec::with_capacity(rows)),
            Some(Kind::Cat) => Builder::Cat(Vec::with_capacity(rows), Vec::new(), -1),
            Some(Kind::Str) => Builder::Str(Vec::with_capacity(rows)),
            None => Builder::Raw(Vec::with_capacity(rows)),
        }
    }

    /// Adds one cell; `None` when it does not fit the column's kind.
    pub fn push(&mut self, c: &[u8]) -> Option<()> {
        match self {
            Builder::Int(v, mask) => {
                let missing = c.is_empty();
                v.push(if missing { 0 } else { parse_i64(c)? });
                mask.push(u8::from(missing));
            }
            Builder::Float(v) => v.push(if c.is_empty() {
                f64::NAN
            } else {
                parse_f64(c)?
            }),
            Builder::Bool(v) => v.push(match c {
                b"true" => 1,
                b"false" => 0,
                _ => return None,
            }),
            Builder::Cat(codes, cats, last) => codes.push(if c.is_empty() {
                -1
            } else if *last >= 0 && cats[*last as usize] == c {
                *last
            } else {
                // Few categories: a look along them beats hashing.
                *last = match cats.iter().position(|k| k.as_slice() == c) {
                    Some(i) => i as i32,
                    None => {
                        cats.push(c.to_vec());
                        cats.len() as i32 - 1
                    }
                };
                *last
            }),
            Builder::Str(v) => v.push(String::from_utf8_lossy(c).into_owned()),
            Builder::Raw(v) => v.push(c.to_vec()),
        }
        Some(())
    }

    /// Adds the cell that starts at `b[at]`; where it ends, or `None` when it does not fit.
    fn scan(&mut self, b: &[u8], at: usize) -> Option<usize> {
        match self {
            Builder::Float(v) => {
                let (x, end) = scan_f64(b, at);
                v.push(x?);
                Some(end)
            }
            Builder::Int(v, mask) => {
                let (x, end) = scan_i64(b, at);
                let x = x?;
                v.push(x.unwrap_or(0));
                mask.push(u8::from(x.is_none()));
                Some(end)
            }
            // The cell most often repeats the row above's.
            Builder::Cat(codes, cats, last)
                if *last >= 0 && is_cell(b, at, &cats[*last as usize]) =>
            {
                codes.push(*last);
                Some(at + cats[*last as usize].len())
            }
            _ => {
                let end = cell_end(b, at);
                self.push(cell(b, at, end))?;
                Some(end)
            }
        }
    }

    /// The number of rows so far.
    pub fn len(&self) -> usize {
        match self {
            Builder::Int(v, _) => v.len(),
            Builder::Float(v) => v.len(),
            Builder::Bool(v) => v.len(),
            Builder::Cat(v, _, _) => v.len(),
            Builder::Str(v) => v.len(),
            Builder::Raw(v) => v.len(),
        }
    }
}

/// A row and column (0-based column; rows counted from 1 after the header) of a cell that does
/// not fit, or 0 for a record the CSV reader could not read.
pub type Bad = (usize, usize);

/// Parses a chunk without quotes in one pass; rows counted from `first`.
fn scan_chunk(body: &[u8], cols: &mut [Builder], first: usize) -> Result<(), Bad> {
    let mut row = first;
    let mut i = 0;
    while i < body.len() {
        match body[i] {
            b'\n' => {
                i += 1;
                continue;
            }
            b'\r' if body.get(i + 1) == Some(&b'\n') => {
                i += 2;
                continue;
            }
            _ => {}
        }
        row += 1;
        let mut at_end = false;
        for (j, col) in cols.iter_mut().enumerate() {
            if at_end {
                col.push(b"").ok_or((row, j))?;
                continue;
            }
            i = col.scan(body, i).ok_or((row, j))?;
            if body.get(i) == Some(&b',') {
                i += 1;
            } else {
                at_end = true;
            }
        }
        if !at_end {
            // Cells past the header's: skipped.
            i += memchr::memchr(b'\n', &body[i..]).unwrap_or(body.len() - i);
        }
        i += 1;
    }
    Ok(())
}

/// Parses a chunk with quoted cells through the CSV reader; rows counted from `first`.
fn read_chunk(body: &[u8], cols: &mut [Builder], first: usize) -> Result<(), Bad> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(body);
    let mut rec = csv::ByteRecord::new();
    let mut row = first;
    loop {
        match r.read_byte_record(&mut rec) {
            Ok(true) => {}
            Ok(false) => return Ok(()),
            Err(_) => return Err((row + 1, 0)),
        }
        if rec.len() == 1 && rec[0].is_empty() {
            continue;
        }
        row += 1;
        for (j, b) in cols.iter_mut().enumerate() {
            b.push(rec.get(j).unwrap_or(b"")).ok_or((row, j))?;
        }
    }
}

/// A chunk of whole records: its text, the lines before it (so errors name the file's row,
/// exactly when no line is empty) and its own.
struct Chunk<'a> {
    text: &'a [u8],
    before: usize,
    lines: usize,
}

/// Parses a chunk into one builder per column of `kinds`; `quoted`: whether the file has a
/// quote.
fn parse_chunk(c: &Chunk<'_>, kinds: &[Option<Kind>], quoted: bool) -> Result<Vec<Builder>, Bad> {
    let mut cols: Vec<Builder> = kinds
        .iter()
        .map(|k| Builder::new(*k, c.lines + 1))
        .collect();
    if quoted {
        read_chunk(c.text, &mut cols, c.before)?;
    } else {
        scan_chunk(c.text, &mut cols, c.before)?;
    }
    Ok(cols)
}

/// `body` cut into `n` chunks of whole records, after newlines; one chunk when a cell is quoted
/// (a quoted cell may hold a newline).
fn chunks(body: &[u8], n: usize, quoted: bool) -> Vec<Chunk<'_>> {
    let mut starts = vec![0];
    if !quoted {
        for k in 1..n {
            let at = body.len() * k / n;
            if let Some(nl) = memchr::memchr(b'\n', &body[at..]) {
                let start = at + nl + 1;
                if start < body.len() && start > *starts.last().unwrap_or(&0) {
                    starts.push(start);
                }
            }
        }
    }
    let mut before = 0;
    starts
        .iter()
        .enumerate()
        .map(|(i, &s)| {
            let text = &body[s..starts.get(i + 1).copied().unwrap_or(body.len())];
            let lines = memchr::memchr_iter(b'\n', text).count();
            before += lines;
            Chunk {
                text,
                before: before - lines,
                lines,
            }
        })
        .collect()
}

/// A parsed file: its header, its rows, and each column as the parts its chunks parsed, in
/// order (all of one `Builder` variant, no `Raw`).
pub struct Parsed {
    pub names: Vec<String>,
    pub rows: usize,
    pub columns: Vec<Vec<Builder>>,
}

/// The kind a column's values call for: all integers `Int`; all numbers or empty `Float`; else
/// `Cat`.
fn infer(cells: &[Vec<u8>]) -> Kind {
    let filled = || cells.iter().filter(|c| !c.is_empty());
    if cells.iter().all(|c| !c.is_empty()) && filled().all(|c| parse_i64(c).is_some()) {
        Kind::Int
    } else if filled().all(|c| parse_f64(c).is_some()) {
        Kind::Float
    } else {
        Kind::Cat
    }
}

/// A column the schema does not name, its kind told from all its cells.
fn typed(parts: Vec<Builder>) -> Vec<Builder> {
    let cells: Vec<Vec<u8>> = parts
        .into_iter()
        .flat_map(|b| match b {
            Builder::Raw(v) => v,
            _ => Vec::new(),
        })
        .collect();
    let mut b = Builder::new(Some(infer(&cells)), cells.len());
    for c in &cells {
        // The inferred kind fits every cell.
        let _ = b.push(c);
    }
    vec![b]
}

/// The chunks parsed, side by side on threads when there are several.
fn parse_chunks(
    chunks: &[Chunk<'_>],
    kinds: &[Option<Kind>],
    quoted: bool,
) -> Vec<Result<Vec<Builder>, Bad>> {
    if let [one] = chunks {
        return vec![parse_chunk(one, kinds, quoted)];
    }
    std::thread::scope(|s| {
        let handles: Vec<_> = chunks
            .iter()
            .map(|c| s.spawn(move || parse_chunk(c, kinds, quoted)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or(Err((0, 0))))
            .collect()
    })
}

/// Reads and parses the CSV at `path`, each column as `kind_of` its name says (`None`: told from
/// its values); a file of 1 MB or more in chunks on every core.
pub fn parse_file(path: &Path, kind_of: impl Fn(&str) -> Option<Kind>) -> Result<Parsed, String> {
    let name = path.display();
    let bytes = std::fs::read(path).map_err(|e| format!("{name}: cannot read the file: {e}"))?;
    let header_end = memchr::memchr(b'\n', &bytes).map_or(bytes.len(), |i| i + 1);
    let mut r = csv::ReaderBuilder::new().from_reader(&bytes[..header_end]);
    let names: Vec<String> = r
        .headers()
        .map_err(|e| format!("{name}: {e}"))?
        .iter()
        .map(String::from)
        .collect();
    let kinds: Vec<Option<Kind>> = names.iter().map(|n| kind_of(n)).collect();
    let body = &bytes[header_end..];
    let quoted = memchr::memchr(b'"', body).is_some();
    let threads = if body.len() < 1 << 20 {
        1
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get().min(8))
    };
    let bad = |(row, j): Bad| {
        format!(
            "{name}: row {row}, column {}: a cell that is not its kind",
            names.get(j).map_or("?", String::as_str)
        )
    };
    let mut columns: Vec<Vec<Builder>> = kinds.iter().map(|_| Vec::new()).collect();
    for p in parse_chunks(&chunks(body, threads, quoted), &kinds, quoted) {
        for (parts, b) in columns.iter_mut().zip(p.map_err(bad)?) {
            parts.push(b);
        }
    }
    let rows = columns
        .first()
        .map_or(0, |parts| parts.iter().map(Builder::len).sum());
    let columns = columns
        .into_iter()
        .zip(&kinds)
        .map(|(parts, k)| if k.is_none() { typed(parts) } else { parts })
        .collect();
    Ok(Parsed {
        names,
        rows,
        columns,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fast_path_gives_the_nearest_f64() {
        for s in [
            "2.3630",
            "0.00000",
            "-0.4610",
            "120.000",
            "5",
            "0.1",
            "123456.789012345",
            "-0",
            "1e-3",
            "7.",
            ".5",
        ] {
            let want: f64 = s.parse().unwrap();
            assert_eq!(
                parse_f64(s.as_bytes()).map(f64::to_bits),
                Some(want.to_bits()),
                "{s}"
            );
        }
        assert_eq!(parse_f64(b""), None);
        assert_eq!(parse_f64(b"ok"), None);
    }
}
