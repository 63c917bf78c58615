//! CSV tables written atomically.

use std::path::Path;

use super::{atomic_write, IoError};

/// A CSV table: a header and rows of already formatted fields.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    pub fn new(header: &[&str]) -> Self {
        Self {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    pub fn push(&mut self, row: Vec<String>) {
        debug_assert_eq!(row.len(), self.header.len());
        self.rows.push(row);
    }

    pub fn to_csv(&self) -> Result<Vec<u8>, csv::Error> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.header)?;
        for r in &self.rows {
            w.write_record(r)?;
        }
        w.into_inner().map_err(|e| e.into_error().into())
    }

    pub fn write(&self, path: &Path) -> Result<(), IoError> {
        let bytes = self.to_csv().map_err(|source| IoError::Csv {
            path: path.to_path_buf(),
            source,
        })?;
        atomic_write(path, &bytes)
    }

    pub fn read(path: &Path) -> Result<Table, IoError> {
        let mut r = csv::Reader::from_path(path).map_err(|source| IoError::Csv {
            path: path.to_path_buf(),
            source,
        })?;
        let csv_err = |source| IoError::Csv {
            path: path.to_path_buf(),
            source,
        };
        let header = r
            .headers()
            .map_err(csv_err)?
            .iter()
            .map(String::from)
            .collect();
        let mut rows = Vec::new();
        for rec in r.records() {
            rows.push(rec.map_err(csv_err)?.iter().map(String::from).collect());
        }
        Ok(Table { header, rows })
    }

    /// Column index by name.
    pub fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// Shortest representation that parses back to the same `f64`.
pub fn f(x: f64) -> String {
    format!("{x:e}")
}
