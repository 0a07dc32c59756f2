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
pub(crate) const POW10: [f64; 23] = [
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

/// The low `k` bytes of a word set (`k` up to 8).
fn low_bytes(k: usize) -> u64 {
    if k >= 8 {
        u64::MAX
    } else {
        (1u64 << (8 * k)) - 1
    }
}

/// Per byte of `z`, 0x80 where the byte is not zero (exact: no carry crosses bytes).
fn nonzero(z: u64) -> u64 {
    const LOW7: u64 = 0x7F7F_7F7F_7F7F_7F7F;
    (((z & LOW7).wrapping_add(LOW7)) | z) & 0x8080_8080_8080_8080
}

/// Per byte of `w`, 0x80 where the byte is not an ASCII digit: a digit's high nibble is 3 and
/// stays 3 when 6 is added. (Adding 6 to a byte of 0xFA or more carries into the next byte,
/// which is then past a non-digit and not looked at.)
fn non_digits(w: u64) -> u64 {
    const HIGH: u64 = 0xF0F0_F0F0_F0F0_F0F0;
    const THREES: u64 = 0x3030_3030_3030_3030;
    nonzero((w & HIGH) ^ THREES) | nonzero((w.wrapping_add(0x0606_0606_0606_0606) & HIGH) ^ THREES)
}

/// The value of the 8 ASCII digits of `w`, the first in its lowest byte.
fn eight_digits(w: u64) -> u64 {
    let w = (w & 0x0F0F_0F0F_0F0F_0F0F).wrapping_mul(2561) >> 8;
    let w = (w & 0x00FF_00FF_00FF_00FF).wrapping_mul(6_553_601) >> 16;
    (w & 0x0000_FFFF_0000_FFFF).wrapping_mul(42_949_672_960_001) >> 32
}

/// A fixed-point number cell of at most 7 characters after its sign (every number the station
/// writes but the longest) parsed from one 8-byte word without a loop: its digits as a signed
/// integer, the count of them after the point, and where it ends; `None` for any other cell.
fn word_f64(b: &[u8], at: usize) -> Option<(Decimal, usize)> {
    let neg = b.get(at) == Some(&b'-');
    let s = at + usize::from(neg);
    let w = u64::from_le_bytes(b.get(s..s + 8)?.try_into().ok()?);
    let nd = non_digits(w);
    let first = (nd.trailing_zeros() / 8) as usize;
    let (digits, n, frac, end) = if first < 8 && b[s + first] == b'.' {
        let rest = nd & !low_bytes(first + 1);
        let second = (rest.trailing_zeros() / 8) as usize;
        let frac = second.min(8) - first - 1;
        let fraction = w.checked_shr(8 * (first as u32 + 1)).unwrap_or(0) & low_bytes(frac);
        let digits = (w & low_bytes(first)) | (fraction << (8 * first));
        (digits, first + frac, frac, s + second)
    } else {
        (w & low_bytes(first), first, 0, s + first)
    };
    if n == 0 || end >= s + 8 || !ends(b, end) {
        return None;
    }
    // Leading zeros make it 8 digits.
    let padded = (digits << (8 * (8 - n))) | (0x3030_3030_3030_3030 & low_bytes(8 - n));
    let v = eight_digits(padded) as i64 as f64;
    Some(((if neg { -v } else { v }, frac), end))
}

/// A number as its digits (an exact f64) and the count of them after the point: the value is
/// `digits / 10^scale`, which one correctly rounded division gives.
pub(crate) type Decimal = (f64, usize);

/// Splits off and parses the number cell at `at` in one pass: the number (NaN when empty; a
/// scale of 0 for a value the standard library parsed), `None` when it is not a number, and
/// where the cell ends.
pub(crate) fn scan_f64(b: &[u8], at: usize) -> (Option<Decimal>, usize) {
    if ends(b, at) {
        return (Some((f64::NAN, 0)), at);
    }
    if let Some((d, end)) = word_f64(b, at) {
        return (Some(d), end);
    }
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
    if ends(b, i) && count > 0 && count <= 15 {
        let v = mantissa as i64 as f64;
        return (Some((if neg { -v } else { v }, frac)), i);
    }
    let end = cell_end(b, i);
    (parse_f64(cell(b, at, end)).map(|v| (v, 0)), end)
}

/// A number column: while every number has had the same scale, the digits wait for one
/// division pass at the end (which the compiler runs on vectors); at the first other scale the
/// numbers so far are divided and every later one on its own.
pub struct Floats {
    values: Vec<f64>,
    scale: Option<usize>,
    settled: bool,
}

impl Floats {
    fn new(rows: usize) -> Floats {
        Floats {
            values: Vec::with_capacity(rows),
            scale: None,
            settled: false,
        }
    }

    #[inline]
    fn push(&mut self, (digits, scale): Decimal) {
        if self.settled || digits.is_nan() {
            self.values.push(digits / POW10[scale]);
            return;
        }
        match self.scale {
            Some(s) if s != scale => {
                self.settle();
                self.values.push(digits / POW10[scale]);
            }
            _ => {
                self.scale = Some(scale);
                self.values.push(digits);
            }
        }
    }

    /// Divides the numbers waiting for their scale.
    fn settle(&mut self) {
        if !self.settled {
            let p = POW10[self.scale.unwrap_or(0)];
            self.values.iter_mut().for_each(|v| *v /= p);
            self.settled = true;
        }
    }

    /// The values, each the f64 nearest its cell.
    pub fn values(&self) -> &[f64] {
        debug_assert!(self.settled);
        &self.values
    }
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
    Float(Floats),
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
            Some(Kind::Float) => Builder::Float(Floats::new(rows)),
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
                (f64::NAN, 0)
            } else {
                (parse_f64(c)?, 0)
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

    /// Ends the column's parse: a number column divides the numbers still waiting.
    fn settle(&mut self) {
        if let Builder::Float(f) = self {
            f.settle();
        }
    }

    /// The number of rows so far.
    pub fn len(&self) -> usize {
        match self {
            Builder::Int(v, _) => v.len(),
            Builder::Float(v) => v.values.len(),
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
    struct Columns<'c>(&'c mut [Builder]);
    impl Cells for Columns<'_> {
        fn cell(&mut self, body: &[u8], j: usize, at: usize) -> Option<usize> {
            self.0[j].scan(body, at)
        }
        fn missing(&mut self, j: usize) -> Option<()> {
            self.0[j].push(b"")
        }
    }
    let width = cols.len();
    scan_rows(body, width, first, &mut Columns(cols)).map(|_| ())
}

/// What takes the cells [`scan_rows`] walks over (`None`: the cell does not fit).
pub(crate) trait Cells {
    /// Splits off and takes cell `j` of a line, which starts at `at`; where it ends.
    fn cell(&mut self, body: &[u8], j: usize, at: usize) -> Option<usize>;
    /// Takes the empty cell `j` of a line that ends before it.
    fn missing(&mut self, j: usize) -> Option<()>;
}

/// Walks the records of `body` (no quotes), `width` cells each, into `cells`, rows counted from
/// `first`: empty lines are skipped, a line may end in `\r\n`, cells past `width` are skipped.
/// The last row's number, or the row and column of a cell that does not fit.
pub(crate) fn scan_rows(
    body: &[u8],
    width: usize,
    first: usize,
    cells: &mut impl Cells,
) -> Result<usize, Bad> {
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
        for j in 0..width {
            if at_end {
                cells.missing(j).ok_or((row, j))?;
                continue;
            }
            i = cells.cell(body, j, i).ok_or((row, j))?;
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
    Ok(row)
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
    cols.iter_mut().for_each(Builder::settle);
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
    b.settle();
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

/// The column names of a header line: split at its commas, or, when it has a quote, read by the
/// CSV reader (whose set-up costs more than parsing a small file).
pub(crate) fn header(line: &[u8]) -> Result<Vec<String>, csv::Error> {
    if memchr::memchr(b'"', line).is_some() {
        let mut r = csv::ReaderBuilder::new().from_reader(line);
        return Ok(r.headers()?.iter().map(String::from).collect());
    }
    let line = line.strip_suffix(b"\n").unwrap_or(line);
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    if line.is_empty() {
        return Ok(Vec::new());
    }
    Ok(line
        .split(|&b| b == b',')
        .map(|c| String::from_utf8_lossy(c).into_owned())
        .collect())
}

/// Reads and parses the CSV at `path`, each column as `kind_of` its name says (`None`: told from
/// its values); a file of 1 MB or more in chunks on every core.
pub fn parse_file(path: &Path, kind_of: impl Fn(&str) -> Option<Kind>) -> Result<Parsed, String> {
    let name = path.display();
    let bytes = std::fs::read(path).map_err(|e| format!("{name}: cannot read the file: {e}"))?;
    let header_end = memchr::memchr(b'\n', &bytes).map_or(bytes.len(), |i| i + 1);
    let names = header(&bytes[..header_end]).map_err(|e| format!("{name}: {e}"))?;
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
        for s in [
            "0.7550,",
            "-0.4610\n",
            "120.000,",
            "5,",
            "12,",
            "7.,",
            ".5,",
            "0.00000,",
            "-1234567,",
            "1234567,",
            "99.9,",
            "-0,",
            "3.14159,",
        ] {
            let want: f64 = s[..s.len() - 1].parse().unwrap();
            let padded = format!("{s}xxxxxxxx");
            let (got, end) = scan_f64(padded.as_bytes(), 0);
            let got = got.map(|(digits, scale)| (digits / POW10[scale]).to_bits());
            assert_eq!(got, Some(want.to_bits()), "{s}");
            assert_eq!(end, s.len() - 1, "{s}");
        }
        assert_eq!(parse_f64(b"ok"), None);
    }
}
