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
        let mut field = String::new();
        let mut put = |row: &mut csv::ByteRecord, x: &dyn std::fmt::Display| {
            field.clear();
            write!(field, "{x}").expect("formatting into a String");
            row.push_field(field.as_bytes());
        };
        row.clear();
        put(row, &t);
        for g in &self.reads {
            let (name, inst) = (&units[g.unit].name, lives[g.unit].comp());
            let n = g.vrs.len();
            match g.ty {
                VarType::Real => {
                    reals.resize(n, 0.0);
                    fmi_call(name, "fmi2GetReal", inst.get_real(&g.vrs, reals))?;
                    reals.iter().for_each(|x| put(row, x));
                }
                VarType::Integer => {
                    ints.resize(n, 0);
                    fmi_call(name, "fmi2GetInteger", inst.get_integer(&g.vrs, ints))?;
                    ints.iter().for_each(|x| put(row, x));
                }
                _ => {
                    ints.resize(n, 0);
                    fmi_call(name, "fmi2GetBoolean", inst.get_boolean(&g.vrs, ints))?;
                    ints.iter().for_each(|x| put(row, &((*x != 0) as i32)));
                }
            }
        }
        w.write_byte_record(row).map_err(csv_error)
    }
}
