//! CSV tables of numbers through the `csv` crate: the benchmark references, the master's CSV
//! read back (verify, mission plots, coupling study), and the writer every CSV output uses.
//!
//! Reading: lines starting with `#` are comments, blank lines are skipped, fields are trimmed;
//! the first line is the header. Every row must have as many fields as the header, and every
//! field must be a number; an error names the file, the line and the column.

use std::io::Write;
use std::path::Path;

/// A CSV writer with `\n` record ends (what every CSV of `aem` uses).
pub fn writer<W: Write>(w: W) -> csv::Writer<W> {
    csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(w)
}

/// Writes `rows` (of already formatted fields) after `header` into `path`.
pub fn write_file<R, F>(path: &Path, header: &[&str], rows: R) -> Result<(), TableError>
where
    R: IntoIterator<Item = Vec<F>>,
    F: AsRef<[u8]>,
{
    let file = path.display().to_string();
    let io = |e: csv::Error| TableError::Write {
        file: file.clone(),
        reason: e.to_string(),
    };
    let f = std::fs::File::create(path).map_err(|e| TableError::Write {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    let mut w = writer(std::io::BufWriter::new(f));
    w.write_record(header).map_err(io)?;
    for r in rows {
        w.write_record(r).map_err(io)?;
    }
    w.flush().map_err(|e| io(e.into()))
}

/// Errors of reading or writing a table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    #[error("{file}: {reason}")]
    Read { file: String, reason: String },
    #[error("{file}: {reason}")]
    Write { file: String, reason: String },
    #[error("{file}: empty")]
    Empty { file: String },
    #[error("{file}:{line}: {fields} fields, the header has {expected}")]
    RowLength {
        file: String,
        line: u64,
        fields: usize,
        expected: usize,
    },
    #[error("{file}:{line}: column '{column}': '{text}' is not a number")]
    NotANumber {
        file: String,
        line: u64,
        column: String,
        text: String,
    },
    #[error("{file}: no column '{column}'")]
    NoColumn { file: String, column: String },
}

/// A table of named columns.
#[derive(Debug, Clone, Default)]
pub struct Table {
    pub names: Vec<String>,
    pub cols: Vec<Vec<f64>>,
    /// Where the table came from (for error messages).
    pub origin: String,
}

/// The rows of CSV text that are not blank, with their line numbers.
fn records<'a>(
    text: &'a str,
    origin: &'a str,
) -> impl Iterator<Item = Result<csv::StringRecord, TableError>> + 'a {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes())
        .into_records()
        .filter(
            |r| !matches!(r, Ok(r) if (r.len() == 1 && r[0].is_empty()) || r[0].starts_with('#')),
        )
        .map(move |r| {
            r.map_err(|e| TableError::Read {
                file: origin.to_string(),
                reason: e.to_string(),
            })
        })
}

/// The line a record starts on.
fn line_of(r: &csv::StringRecord) -> u64 {
    r.position().map_or(0, csv::Position::line)
}

impl Table {
    /// Parses CSV text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Table, TableError> {
        let mut rows = records(text, origin);
        let header = rows.next().ok_or_else(|| TableError::Empty {
            file: origin.to_string(),
        })??;
        let names: Vec<String> = header.iter().map(str::to_string).collect();
        let mut cols = vec![Vec::new(); names.len()];
        for r in rows {
            let r = r?;
            if r.len() != names.len() {
                return Err(TableError::RowLength {
                    file: origin.to_string(),
                    line: line_of(&r),
                    fields: r.len(),
                    expected: names.len(),
                });
            }
            for ((f, col), name) in r.iter().zip(&mut cols).zip(&names) {
                col.push(f.parse().map_err(|_| TableError::NotANumber {
                    file: origin.to_string(),
                    line: line_of(&r),
                    column: name.clone(),
                    text: f.to_string(),
                })?);
            }
        }
        Ok(Table {
            names,
            cols,
            origin: origin.to_string(),
        })
    }

    /// Reads a CSV file.
    pub fn read(path: &Path) -> Result<Table, TableError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| TableError::Read {
            file: file.clone(),
            reason: e.to_string(),
        })?;
        Table::parse(&text, &file)
    }

    pub fn col(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.cols[i].as_slice())
    }

    /// The column `name`, or an error naming the table and the column.
    pub fn column(&self, name: &str) -> Result<&[f64], TableError> {
        self.col(name).ok_or_else(|| TableError::NoColumn {
            file: self.origin.clone(),
            column: name.to_string(),
        })
    }

    /// The table as CSV, numbers as Rust prints them.
    pub fn to_csv(&self) -> String {
        let mut w = writer(Vec::new());
        w.write_record(&self.names).expect("writing to memory");
        for r in 0..self.cols.first().map_or(0, |c| c.len()) {
            w.write_record(self.cols.iter().map(|c| c[r].to_string()))
                .expect("writing to memory");
        }
        String::from_utf8(w.into_inner().expect("writing to memory")).expect("UTF-8 CSV")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_round_trip_and_errors_name_file_line_and_column() {
        let t = Table::parse("# note\na, b\n\n1,2.5\n3, -4e-7\n", "t.csv").unwrap();
        assert_eq!(t.names, ["a", "b"]);
        assert_eq!(t.cols, [vec![1.0, 3.0], vec![2.5, -4e-7]]);
        assert_eq!(t.to_csv(), "a,b\n1,2.5\n3,-0.0000004\n");
        let e = Table::parse("a,b\n1,2\n3\n", "t.csv").unwrap_err();
        assert_eq!(e.to_string(), "t.csv:3: 1 fields, the header has 2");
        let e = Table::parse("# c, d\na,b\n1,2\n3,x\n", "t.csv").unwrap_err();
        assert_eq!(e.to_string(), "t.csv:4: column 'b': 'x' is not a number");
        assert_eq!(
            Table::parse("# c\n", "t.csv").unwrap_err().to_string(),
            "t.csv: empty"
        );
        assert_eq!(
            t.column("c").unwrap_err().to_string(),
            "t.csv: no column 'c'"
        );
    }

    #[test]
    fn text_fields_are_quoted_by_the_writer() {
        let mut w = writer(Vec::new());
        w.write_record(["x", "a, \"b\"\nc"]).unwrap();
        let s = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(s, "x,\"a, \"\"b\"\"\nc\"\n");
    }
}
