//! A sweep's per-run table: one row a run, one column each for the run's index, its noise
//! seed, every swept parameter, every [metric](crate::metric) and the run's error; written
//! as CSV and as Parquet from the same rows, and read back from CSV (a shard's part).
//!
//! Numbers are written in the shortest form that reads back to the same `f64`, so a table
//! read from CSV and written again is the same bytes: that is what makes merged shards
//! byte-identical to an unsharded run. An undefined value is an empty CSV field and a
//! Parquet null.

use std::sync::Arc;

use crate::metric::{Kind, METRICS};

use super::spec::{Sweep, Value};

/// What a column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnType {
    /// Whole numbers (Parquet INT64).
    Int,
    /// Real numbers (Parquet DOUBLE).
    Float,
    /// Text (Parquet UTF-8 BYTE_ARRAY).
    Text,
}

/// One column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    /// Its header.
    pub name: String,
    /// What it holds.
    pub ty: ColumnType,
    /// Whether it may be empty.
    pub nullable: bool,
}

/// One value of a row.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A whole number.
    Int(i64),
    /// A real number.
    Float(f64),
    /// Text.
    Text(String),
    /// Undefined.
    Null,
}

impl Cell {
    /// The value as a number, if it is one.
    pub fn number(&self) -> Option<f64> {
        match self {
            Cell::Int(i) => Some(*i as f64),
            Cell::Float(f) => Some(*f),
            _ => None,
        }
    }
}

/// The table.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The columns.
    pub columns: Vec<Column>,
    /// The rows, by run index.
    pub rows: Vec<Vec<Cell>>,
}

/// The first columns: the run's index and noise seed.
pub const RUN: &str = "run";
/// The scenario's noise seed in the run.
pub const NOISE_SEED: &str = "noise_seed";
/// The last column: why a run failed (empty when it did not).
pub const ERROR: &str = "error";

/// The columns of `sweep`'s table.
pub fn columns(sweep: &Sweep) -> Vec<Column> {
    let col = |name: &str, ty, nullable| Column {
        name: name.into(),
        ty,
        nullable,
    };
    let mut c = vec![
        col(RUN, ColumnType::Int, false),
        col(NOISE_SEED, ColumnType::Int, false),
    ];
    for p in &sweep.params {
        let ty = if p.numeric() {
            ColumnType::Float
        } else {
            ColumnType::Text
        };
        c.push(col(&p.name, ty, false));
    }
    for m in METRICS {
        let ty = match m.kind {
            Kind::Count => ColumnType::Int,
            Kind::Fraction | Kind::Value => ColumnType::Float,
        };
        c.push(col(m.name, ty, true));
    }
    c.push(col(ERROR, ColumnType::Text, true));
    c
}

/// One run's row: its index, noise seed, parameter values and metric values (`None` for a
/// failed run, with its error).
pub fn row(
    k: u64,
    noise_seed: u64,
    values: &[Value],
    metrics: Option<&[Option<f64>]>,
    error: Option<&str>,
) -> Vec<Cell> {
    let mut r = vec![Cell::Int(k as i64), Cell::Int(noise_seed as i64)];
    r.extend(values.iter().map(|v| match v {
        Value::Number(x) => Cell::Float(*x),
        Value::Text(t) => Cell::Text(t.clone()),
    }));
    for (i, m) in METRICS.iter().enumerate() {
        let v = metrics.and_then(|ms| ms[i]);
        r.push(match (v, m.kind) {
            (None, _) => Cell::Null,
            (Some(x), Kind::Count) => Cell::Int(x.round() as i64),
            (Some(x), _) => Cell::Float(x),
        });
    }
    r.push(error.map_or(Cell::Null, |e| Cell::Text(e.to_string())));
    r
}

fn csv_field(out: &mut String, cell: &Cell) {
    use std::fmt::Write;
    match cell {
        Cell::Int(i) => {
            let _ = write!(out, "{i}");
        }
        Cell::Float(f) => {
            let _ = write!(out, "{f:?}");
        }
        Cell::Text(t) => csv_text(out, t),
        Cell::Null => {}
    }
}

fn csv_text(out: &mut String, t: &str) {
    // Quoted always, so an empty text differs from a null.
    out.push('"');
    out.push_str(&t.replace('"', "\"\""));
    out.push('"');
}

impl Table {
    /// Runs that failed (an error instead of metrics in the last column).
    pub fn failed(&self) -> u64 {
        self.rows
            .iter()
            .filter(|r| r.last() != Some(&Cell::Null))
            .count() as u64
    }

    /// The table as CSV (RFC 4180, `\n` line ends, a header row).
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        for (i, c) in self.columns.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            csv_text(&mut out, &c.name);
        }
        out.push('\n');
        for r in &self.rows {
            for (i, cell) in r.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                csv_field(&mut out, cell);
            }
            out.push('\n');
        }
        out
    }

    /// Reads a table written by [`Table::to_csv`] with `columns`; the error says which
    /// line and column do not fit.
    pub fn from_csv(text: &str, columns: Vec<Column>) -> Result<Self, String> {
        let records = split_csv(text)?;
        let Some((header, body)) = records.split_first() else {
            return Err("empty; expected a header row".into());
        };
        let names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
        let got: Vec<&str> = header.iter().map(|(t, _)| t.as_str()).collect();
        if got != names {
            return Err(format!(
                "line 1: the columns {got:?}; expected this sweep's {names:?}"
            ));
        }
        let mut rows = Vec::with_capacity(body.len());
        for (li, rec) in body.iter().enumerate() {
            if rec.len() != columns.len() {
                return Err(format!(
                    "line {}: {} fields; expected {}",
                    li + 2,
                    rec.len(),
                    columns.len()
                ));
            }
            let row = rec
                .iter()
                .zip(&columns)
                .map(|((t, quoted), c)| parse_cell(t, *quoted, c))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|m| format!("line {}: {m}", li + 2))?;
            rows.push(row);
        }
        Ok(Self { columns, rows })
    }

    /// The table as a Parquet file (one row group, uncompressed, no compression codec
    /// built in).
    pub fn to_parquet(&self) -> Result<Vec<u8>, parquet::errors::ParquetError> {
        use parquet::basic::{LogicalType, Repetition, Type as Physical};
        use parquet::schema::types::Type;
        let fields = self
            .columns
            .iter()
            .map(|c| {
                let physical = match c.ty {
                    ColumnType::Int => Physical::INT64,
                    ColumnType::Float => Physical::DOUBLE,
                    ColumnType::Text => Physical::BYTE_ARRAY,
                };
                let rep = if c.nullable {
                    Repetition::OPTIONAL
                } else {
                    Repetition::REQUIRED
                };
                let b = Type::primitive_type_builder(&c.name, physical).with_repetition(rep);
                let b = if c.ty == ColumnType::Text {
                    b.with_logical_type(Some(LogicalType::String))
                } else {
                    b
                };
                b.build().map(Arc::new)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let schema = Type::group_type_builder("runs")
            .with_fields(fields)
            .build()?;
        let props = parquet::file::properties::WriterProperties::builder()
            .set_created_by(format!("vts {}", env!("CARGO_PKG_VERSION")))
            .build();
        let mut buf = Vec::new();
        let mut w = parquet::file::writer::SerializedFileWriter::new(
            &mut buf,
            Arc::new(schema),
            Arc::new(props),
        )?;
        let mut rg = w.next_row_group()?;
        let mut i = 0;
        while let Some(mut col) = rg.next_column()? {
            self.write_parquet_column(i, &mut col)?;
            col.close()?;
            i += 1;
        }
        rg.close()?;
        w.close()?;
        Ok(buf)
    }

    fn write_parquet_column(
        &self,
        i: usize,
        col: &mut parquet::file::writer::SerializedColumnWriter<'_>,
    ) -> Result<(), parquet::errors::ParquetError> {
        use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
        let cells = self.rows.iter().map(|r| &r[i]);
        let defs: Vec<i16> = cells.clone().map(|c| (*c != Cell::Null) as i16).collect();
        let defs = self.columns[i].nullable.then_some(defs.as_slice());
        match self.columns[i].ty {
            ColumnType::Int => {
                let v: Vec<i64> = cells.filter_map(|c| c.number().map(|x| x as i64)).collect();
                col.typed::<Int64Type>().write_batch(&v, defs, None)?;
            }
            ColumnType::Float => {
                let v: Vec<f64> = cells.filter_map(Cell::number).collect();
                col.typed::<DoubleType>().write_batch(&v, defs, None)?;
            }
            ColumnType::Text => {
                let v: Vec<ByteArray> = cells
                    .filter_map(|c| match c {
                        Cell::Text(t) => Some(ByteArray::from(t.as_str())),
                        _ => None,
                    })
                    .collect();
                col.typed::<ByteArrayType>().write_batch(&v, defs, None)?;
            }
        }
        Ok(())
    }
}

fn parse_cell(t: &str, quoted: bool, c: &Column) -> Result<Cell, String> {
    if t.is_empty() && !quoted {
        return if c.nullable {
            Ok(Cell::Null)
        } else {
            Err(format!("{:?} is empty; expected a value", c.name))
        };
    }
    let bad = |what: &str| format!("{:?} = {t:?}; expected {what}", c.name);
    match c.ty {
        ColumnType::Int if !quoted => t.parse().map(Cell::Int).map_err(|_| bad("a whole number")),
        ColumnType::Float if !quoted => t
            .parse::<f64>()
            .ok()
            .filter(|f| f.is_finite())
            .map(Cell::Float)
            .ok_or_else(|| bad("a finite number")),
        ColumnType::Text if quoted => Ok(Cell::Text(t.to_string())),
        ColumnType::Text => Err(bad("quoted text")),
        _ => Err(bad("a number")),
    }
}

/// Splits CSV into records of (field, was quoted).
fn split_csv(text: &str) -> Result<Vec<Vec<(String, bool)>>, String> {
    let mut records = Vec::new();
    let mut record = Vec::new();
    let (mut field, mut quoted) = (String::new(), false);
    let mut chars = text.chars().peekable();
    let mut line = 1;
    while let Some(ch) = chars.next() {
        match ch {
            '"' if field.is_empty() && !quoted => {
                quoted = true;
                loop {
                    match chars.next() {
                        Some('"') if chars.peek() == Some(&'"') => {
                            chars.next();
                            field.push('"');
                        }
                        Some('"') => break,
                        Some(c) => {
                            line += (c == '\n') as usize;
                            field.push(c);
                        }
                        None => return Err(format!("line {line}: a quote that is not closed")),
                    }
                }
            }
            ',' => record.push((std::mem::take(&mut field), std::mem::take(&mut quoted))),
            '\n' => {
                record.push((std::mem::take(&mut field), std::mem::take(&mut quoted)));
                records.push(std::mem::take(&mut record));
                line += 1;
            }
            c if quoted => {
                return Err(format!(
                    "line {line}: {c:?} after a closing quote; expected , or a line end"
                ));
            }
            c => field.push(c),
        }
    }
    if !field.is_empty() || quoted || !record.is_empty() {
        return Err(format!("line {line}: the last line does not end"));
    }
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn cols() -> Vec<Column> {
        vec![
            Column {
                name: "run".into(),
                ty: ColumnType::Int,
                nullable: false,
            },
            Column {
                name: "x, m".into(),
                ty: ColumnType::Float,
                nullable: true,
            },
            Column {
                name: "note".into(),
                ty: ColumnType::Text,
                nullable: true,
            },
        ]
    }

    proptest! {
        #[test]
        fn csv_reads_back_to_the_same_table(
            rows in proptest::collection::vec(
                (any::<i64>(), proptest::option::of(-1e12f64..1e12), proptest::option::of(".{0,12}")),
                0..20,
            )
        ) {
            let t = Table {
                columns: cols(),
                rows: rows
                    .into_iter()
                    .map(|(i, x, s)| vec![
                        Cell::Int(i),
                        x.map_or(Cell::Null, Cell::Float),
                        s.map_or(Cell::Null, Cell::Text),
                    ])
                    .collect(),
            };
            let csv = t.to_csv();
            let back = Table::from_csv(&csv, cols()).expect("reads back");
            prop_assert_eq!(&back, &t);
            prop_assert_eq!(back.to_csv(), csv);
        }
    }

    #[test]
    fn a_spoilt_csv_names_the_line_and_column() {
        let e =
            Table::from_csv("\"run\",\"x, m\",\"note\"\n1,abc,\n", cols()).expect_err("refused");
        assert!(
            e.contains("line 2") && e.contains("x, m") && e.contains("abc"),
            "{e}"
        );
        let e = Table::from_csv("\"run\",\"x\",\"note\"\n", cols()).expect_err("refused");
        assert!(e.contains("line 1"), "{e}");
        let e = Table::from_csv("\"run\",\"x, m\",\"note\"\n,1,\n", cols()).expect_err("refused");
        assert!(e.contains("empty"), "{e}");
    }

    #[test]
    fn parquet_carries_the_rows_and_nulls() {
        let t = Table {
            columns: cols(),
            rows: vec![
                vec![Cell::Int(0), Cell::Float(1.5), Cell::Null],
                vec![Cell::Int(1), Cell::Null, Cell::Text("bad".into())],
            ],
        };
        let bytes = t.to_parquet().expect("parquet");
        assert_eq!(&bytes[..4], b"PAR1");
        assert_eq!(&bytes[bytes.len() - 4..], b"PAR1");
        use parquet::file::reader::{FileReader, SerializedFileReader};
        let mut file = tempfile::tempfile().expect("temp file");
        std::io::Write::write_all(&mut file, &bytes).expect("write");
        let r = SerializedFileReader::new(file).expect("reads");
        assert_eq!(r.metadata().file_metadata().num_rows(), 2);
        let rows: Vec<String> = r
            .get_row_iter(None)
            .expect("rows")
            .map(|row| row.expect("row").to_string())
            .collect();
        assert_eq!(rows[0], "{run: 0, x, m: 1.5, note: null}");
        assert_eq!(rows[1], "{run: 1, x, m: null, note: \"bad\"}");
    }
}
