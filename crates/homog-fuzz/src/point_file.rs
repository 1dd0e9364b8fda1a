//! Target `point_file`: the correspondence reader of the CLI (`homog_cli::input`) — text
//! tables (whitespace or commas, `#` comments, a header line, BOM, CRLF) and JSON
//! `{"src", "dst"}` — with the column options `--columns` and `--quality-column`.
//!
//! The first byte picks the options; the rest is the file, written to a temp file and read by
//! `read_correspondences` (the JSON parser is reached only through it, by the leading `{`).

use homog_cli::input::{read_correspondences, Column, InputPath};

use crate::check;
use crate::temp::TempFile;

/// The column selections tried: none, indices, header names, a quality column by index or name.
fn options(selector: u8) -> (Option<Vec<Column>>, Option<Column>) {
    let cols = |specs: &[&str]| Some(specs.iter().map(|s| Column::parse(s)).collect());
    match selector % 8 {
        0 | 1 => (None, None),
        2 => (None, Some(Column::Index(4))),
        3 => (None, Some(Column::Name("q".into()))),
        4 => (cols(&["0", "1", "3", "4"]), Some(Column::Index(2))),
        5 => (
            cols(&["x1", "y1", "x2", "y2"]),
            Some(Column::Name("q".into())),
        ),
        6 => (cols(&["3", "2", "1", "0"]), None),
        _ => (cols(&["0", "1", "2"]), Some(Column::Index(99))),
    }
}

/// Read `data[1..]` as a point file with the options picked by `data[0]`.
pub fn point_file(data: &[u8]) {
    let Some((&selector, body)) = data.split_first() else {
        return;
    };
    let (columns, quality) = options(selector);
    let file = TempFile::new(body, "txt");
    let input = InputPath::File(file.path().to_path_buf());
    match read_correspondences(&input, columns.as_deref(), quality.as_ref()) {
        Ok(c) => {
            assert!(!c.src.is_empty(), "Ok with no correspondences");
            assert_eq!(c.src.len(), c.dst.len(), "src/dst lengths differ");
            for p in c.src.iter().chain(&c.dst) {
                check::finite_point(*p, "point file");
            }
            match (&c.quality, &quality) {
                (Some(q), Some(_)) => {
                    assert_eq!(q.len(), c.src.len(), "quality length");
                    assert!(q.iter().all(|x| x.is_finite()), "non-finite quality {q:?}");
                }
                (None, None) => {}
                (got, asked) => panic!("quality {got:?} for --quality-column {asked:?}"),
            }
        }
        Err(e) => {
            check::error(&e);
            let name = input.name();
            assert!(
                format!("{e:#}").contains(&name),
                "error does not name the file: {e:#}"
            );
        }
    }
}
