//! A CSV of numbers only (a kept trace: `t_ms,volts,amps`) parsed straight into rows of f64, the
//! layout of a numpy record array, in one pass: no column buffers and no transposition after.
//!
//! # Contract
//! - The values are those of [`crate::csvparse`]: each the f64 nearest its decimal text; an empty
//!   or missing cell is NaN; cells past the header's count are ignored; empty lines are skipped; a
//!   line may end in `\r\n`.
//! - A cell that is not a number is an error naming its row (from 1 after the header) and column.
//! - A file with a quote is not parsed here (`Ok(None)`): its cells go through the CSV reader.

use crate::csvparse::{header, scan_f64, scan_rows, Cells, POW10};
use std::path::Path;

/// The rows of a numbers-only CSV.
pub struct Records {
    pub names: Vec<String>,
    pub rows: usize,
    /// Row after row, `names.len()` values each.
    pub values: Vec<f64>,
}

/// Reads and parses the CSV at `path`; `Ok(None)` when it has a quote.
pub fn parse_records(path: &Path) -> Result<Option<Records>, String> {
    let name = path.display();
    let bytes = std::fs::read(path).map_err(|e| format!("{name}: cannot read the file: {e}"))?;
    if memchr::memchr(b'"', &bytes).is_some() {
        return Ok(None);
    }
    let header_end = memchr::memchr(b'\n', &bytes).map_or(bytes.len(), |i| i + 1);
    let names = header(&bytes[..header_end]).map_err(|e| format!("{name}: {e}"))?;
    let body = &bytes[header_end..];
    let (rows, values) = rows_of(body, names.len()).map_err(|(row, j)| {
        format!(
            "{name}: row {row}, column {}: a cell that is not a number",
            names.get(j).map_or("?", String::as_str)
        )
    })?;
    Ok(Some(Records {
        names,
        rows,
        values,
    }))
}

/// The rows of `body` (the file after its header), `width` values each; a bad cell's row and
/// column.
fn rows_of(body: &[u8], width: usize) -> Result<(usize, Vec<f64>), (usize, usize)> {
    if width == 0 {
        return Ok((0, Vec::new()));
    }
    let lines = memchr::memchr_iter(b'\n', body).count() + 1;
    let mut values = Values(Vec::with_capacity(lines * width));
    let rows = scan_rows(body, width, 0, &mut values)?;
    Ok((rows, values.0))
}

/// The values of the rows, one after the other.
struct Values(Vec<f64>);

impl Cells for Values {
    fn cell(&mut self, body: &[u8], _: usize, at: usize) -> Option<usize> {
        let (number, end) = scan_f64(body, at);
        let (digits, scale) = number?;
        self.0.push(digits / POW10[scale]);
        Some(end)
    }

    fn missing(&mut self, _: usize) -> Option<()> {
        self.0.push(f64::NAN);
        Some(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Option<Records>, String> {
        let dir = std::env::temp_dir().join(format!("records-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(format!(
            "{:x}.csv",
            text.len() * 31 + text.bytes().map(usize::from).sum::<usize>()
        ));
        std::fs::write(&p, text).unwrap();
        let r = parse_records(&p);
        std::fs::remove_file(&p).unwrap();
        r
    }

    #[test]
    fn rows_come_as_the_nearest_f64s_row_after_row() {
        let r = parse("t_ms,volts,amps\n-1.4650,120.000,0.000\n0.005,-3.25,12.5\r\n\n1e-3,,7\n")
            .unwrap()
            .unwrap();
        assert_eq!(r.names, ["t_ms", "volts", "amps"]);
        assert_eq!(r.rows, 3);
        let want = [-1.465, 120.0, 0.0, 0.005, -3.25, 12.5, 1e-3, f64::NAN, 7.0];
        for (k, (&got, &w)) in r.values.iter().zip(&want).enumerate() {
            assert!(
                got == w || (got.is_nan() && w.is_nan()),
                "value {k}: {got} against {w}"
            );
        }
        // Every value is the one Rust's own parser gives for the text.
        assert_eq!(r.values[0], "-1.4650".parse::<f64>().unwrap());
        assert_eq!(r.values[3], "0.005".parse::<f64>().unwrap());
    }

    #[test]
    fn short_rows_are_filled_with_nan_and_long_ones_cut() {
        let r = parse("a,b\n1\n2,3,4\n").unwrap().unwrap();
        assert_eq!(r.rows, 2);
        assert!(r.values[1].is_nan());
        assert_eq!(&r.values[2..], &[2.0, 3.0]);
    }

    #[test]
    fn a_cell_that_is_not_a_number_is_named_by_row_and_column() {
        let e = parse("t_ms,volts\n1,2\n3,x\n").err().unwrap();
        assert!(
            e.ends_with("row 2, column volts: a cell that is not a number"),
            "{e}"
        );
    }

    #[test]
    fn a_quoted_file_is_left_to_the_csv_reader() {
        assert!(parse("a\n\"1\"\n").unwrap().is_none());
    }
}
