//! The CSV of every variable: one column list gives both the header and the rows.

use std::fmt::Write as _;
use std::io::Write;

use super::run::{fmi_call, Access, Buffers};
use super::types::{MasterError, VarType};
use super::Unit;

/// The variables of one FMU and call type, read with one fmi2Get* call per row.
#[derive(Debug, Clone)]
struct ColumnRead {
    unit: usize,
    ty: VarType,
    vrs: Vec<u32>,
}

/// The CSV columns after `time`: every non-String variable of every FMU, as
/// `instance.variable`, per FMU its Reals, then Integers (and Enumerations), then Booleans, each
/// in model-description order.
#[derive(Debug, Clone)]
pub(crate) struct OutputColumns {
    names: Vec<String>,
    reads: Vec<ColumnRead>,
}

/// The CSV writer the master writes with (records end in `\n`).
pub(crate) type CsvWriter<'a> = csv::Writer<&'a mut dyn Write>;

pub(crate) fn csv_error(e: csv::Error) -> MasterError {
    MasterError {
        call: "writing the CSV".into(),
        message: e.to_string(),
        log: vec![],
    }
}

impl OutputColumns {
    pub(crate) fn new(units: &[Unit]) -> OutputColumns {
        let mut names = Vec::new();
        let mut reads = Vec::new();
        for (ui, u) in units.iter().enumerate() {
            for ty in [VarType::Real, VarType::Integer, VarType::Boolean] {
                let vars: Vec<_> = u.vars.iter().filter(|v| v.ty.call_type() == ty).collect();
                if vars.is_empty() {
                    continue;
                }
                names.extend(vars.iter().map(|v| format!("{}.{}", u.name, v.name)));
                reads.push(ColumnRead {
                    unit: ui,
                    ty,
                    vrs: vars.iter().map(|v| v.vr).collect(),
                });
            }
        }
        OutputColumns { names, reads }
    }

    /// `time` and the variables' columns.
    pub(crate) fn header(&self) -> impl Iterator<Item = &str> {
        std::iter::once("time").chain(self.names.iter().map(String::as_str))
    }

    pub(crate) fn write_header(&self, w: &mut CsvWriter) -> Result<(), MasterError> {
        w.write_record(self.header()).map_err(csv_error)
    }

    /// One row: `t` and every variable now (Booleans as 0 or 1), floats as Rust prints them.
    /// Nothing is written unless every value was read.
    pub(crate) fn write_row<L: Access>(
        &self,
        w: &mut CsvWriter,
        t: f64,
        units: &[Unit],
        lives: &mut [L],
        buf: &mut Buffers,
    ) -> Result<(), MasterError> {
        let Buffers { reals, ints, row } = buf;
        let mut f = Fields::default();
        row.clear();
        f.real(row, t);
        for g in &self.reads {
            let (name, inst) = (&units[g.unit].name, lives[g.unit].comp());
            let n = g.vrs.len();
            match g.ty {
                VarType::Real => {
                    reals.resize(n, 0.0);
                    fmi_call(name, "fmi2GetReal", inst.get_real(&g.vrs, reals))?;
                    reals.iter().for_each(|&x| f.real(row, x));
                }
                VarType::Integer => {
                    ints.resize(n, 0);
                    fmi_call(name, "fmi2GetInteger", inst.get_integer(&g.vrs, ints))?;
                    ints.iter().for_each(|x| f.display(row, x));
                }
                _ => {
                    ints.resize(n, 0);
                    fmi_call(name, "fmi2GetBoolean", inst.get_boolean(&g.vrs, ints))?;
                    ints.iter()
                        .for_each(|x| f.display(row, &((*x != 0) as i32)));
                }
            }
        }
        w.write_byte_record(row).map_err(csv_error)
    }
}

/// Formats a row's fields.
#[derive(Default)]
struct Fields {
    text: String,
    shortest: ryu::Buffer,
}

impl Fields {
    fn display(&mut self, row: &mut csv::ByteRecord, x: &dyn std::fmt::Display) {
        self.text.clear();
        write!(self.text, "{x}").expect("formatting into a String");
        row.push_field(self.text.as_bytes());
    }

    /// An integral value as an integer ("1500", as Display writes it), any other finite one
    /// as the shortest string that reads back to it (`ryu`: "1.5e-9", not Display's
    /// "0.0000000015", and 3x faster), NaN and infinities as Display writes them.
    fn real(&mut self, row: &mut csv::ByteRecord, x: f64) {
        if x.is_finite() && x.fract() == 0.0 && x.abs() < 1e15 {
            self.display(row, &(x as i64));
        } else if x.is_finite() {
            row.push_field(self.shortest.format_finite(x).as_bytes());
        } else {
            self.display(row, &x);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Fields;

    fn field(x: f64) -> String {
        let mut row = csv::ByteRecord::new();
        Fields::default().real(&mut row, x);
        String::from_utf8(row[0].to_vec()).unwrap()
    }

    /// Every value reads back bit for bit; integers and non-finite values as Display writes
    /// them, small and large ones with an exponent.
    #[test]
    fn a_real_field_is_the_shortest_string_that_reads_back_to_it() {
        assert_eq!(field(1500.0), "1500");
        assert_eq!(field(0.05), "0.05");
        assert_eq!(field(1.5e-9), "1.5e-9");
        assert_eq!(field(f64::NAN), "NaN");
        assert_eq!(field(f64::NEG_INFINITY), "-inf");
        for x in [
            0.1 + 0.2,
            248224.23491090589,
            -7237.0,
            1e300,
            f64::MIN_POSITIVE,
            5e-324,
            1e15,
            -3.3717435237313374e-11,
        ] {
            let back: f64 = field(x).parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x} as {}", field(x));
        }
    }
}
