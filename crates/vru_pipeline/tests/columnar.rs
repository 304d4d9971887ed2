//! `cases.parquet` holds exactly the table of `cases.csv`: read back with the `parquet`
//! crate's own reader (record API) and compared cell by cell with the CSV.

use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use vru_pipeline::batch;
use vru_pipeline::config::{default_config_text, StudyConfig};
use vru_pipeline::results::{self, column_names, Cell, Kind, COLUMN_KINDS};
use vru_pipeline::sim::Study;

/// A reader over the bytes (through a temporary file: `File` is a parquet `ChunkReader`).
fn reader_of(bytes: &[u8]) -> SerializedFileReader<std::fs::File> {
    use std::io::{Seek, Write};
    let mut f = tempfile::tempfile().unwrap();
    f.write_all(bytes).unwrap();
    f.rewind().unwrap();
    SerializedFileReader::new(f).unwrap()
}

fn demo_results(d: u8) -> Vec<batch::CaseResult> {
    let cfg = StudyConfig::from_toml(default_config_text(d).unwrap(), "demo").unwrap();
    let study = Study::new(cfg).unwrap();
    let cases = batch::build_cases(&study, &[]).unwrap();
    batch::run(&study, &cases, &|_, _| {}).unwrap()
}

#[test]
fn row_cells_have_the_declared_column_kinds() {
    let res = demo_results(4);
    for r in &res {
        for (c, k) in results::row(r).iter().zip(COLUMN_KINDS) {
            let got = match c {
                Cell::Text(_) => Kind::Text,
                Cell::Num(_) => Kind::Num,
                Cell::Flag(_) => Kind::Flag,
            };
            assert_eq!(got, k);
        }
    }
    assert_eq!(column_names().count(), COLUMN_KINDS.len());
}

#[test]
fn parquet_file_equals_the_csv_table() {
    let res = demo_results(4);
    let mut csv_buf = Vec::new();
    results::write_cases_csv(&mut csv_buf, &res).unwrap();
    let mut pq = Vec::new();
    vru_pipeline::columnar::write_cases_parquet(&mut pq, &res).unwrap();
    assert_eq!(&pq[..4], b"PAR1");
    assert_eq!(&pq[pq.len() - 4..], b"PAR1");

    let reader = reader_of(&pq);
    let meta = reader.metadata();
    assert_eq!(meta.file_metadata().num_rows() as usize, res.len());
    let names: Vec<String> =
        meta.file_metadata().schema_descr().columns().iter().map(|c| c.name().to_string()).collect();
    assert_eq!(names, column_names().collect::<Vec<_>>());

    let mut csv = csv::Reader::from_reader(&csv_buf[..]);
    let csv_rows: Vec<csv::StringRecord> = csv.records().map(|r| r.unwrap()).collect();
    let mut n = 0;
    for (row, rec) in reader.get_row_iter(None).unwrap().zip(&csv_rows) {
        let row = row.unwrap();
        for ((name, field), text) in row.get_column_iter().zip(rec.iter()) {
            match field {
                Field::Str(s) => assert_eq!(s, text, "{name}"),
                Field::Double(x) => {
                    let y: f64 = text.parse().unwrap();
                    assert!(
                        x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
                        "{name}: {x} vs {text}"
                    );
                }
                Field::Bool(b) => assert_eq!(if *b { "1" } else { "0" }, text, "{name}"),
                other => panic!("{name}: unexpected field {other:?}"),
            }
        }
        n += 1;
    }
    assert_eq!(n, res.len());
    assert!(n > 100);
}

#[test]
fn empty_table_is_a_valid_parquet_file() {
    let mut pq = Vec::new();
    vru_pipeline::columnar::write_cases_parquet(&mut pq, &[]).unwrap();
    let reader = reader_of(&pq);
    assert_eq!(reader.metadata().file_metadata().num_rows(), 0);
}
