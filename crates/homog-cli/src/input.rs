//! Reading correspondences, points and H files from a FILE or standard input.
//!
//! Text tables: whitespace- or comma-separated columns (a line with a comma is split on
//! commas), `#` starts a comment, blank lines are skipped, and a first line that is not all
//! numbers is a header naming the columns. Column indices are 0-based everywhere. NumPy's
//! `np.savetxt` output is such a table. JSON input is detected by a leading `{`.
//!
//! Every error names the input (`<stdin>` for standard input) and, when it applies, the
//! 1-based line: `points.csv:17: expected 4 numbers, found 3`.

use std::fmt;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use homog_core::{Homography, Point2};
use serde_json::{Map, Value};

/// The name standard input goes by in messages.
pub const STDIN_NAME: &str = "<stdin>";
/// H files larger than this are refused (a real one is a few hundred bytes).
const MAX_H_FILE_BYTES: u64 = 1 << 20;

/// A buffered reader over a file or standard input.
pub type Reader = BufReader<Box<dyn Read>>;

/// Where an input comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum InputPath {
    /// Standard input (`-` or no argument).
    Stdin,
    /// A file.
    File(PathBuf),
}

impl InputPath {
    /// `None` and `-` mean standard input.
    pub fn from_arg(path: Option<&Path>) -> Self {
        match path {
            None => InputPath::Stdin,
            Some(p) if p == Path::new("-") => InputPath::Stdin,
            Some(p) => InputPath::File(p.to_path_buf()),
        }
    }

    /// The name used in messages.
    pub fn name(&self) -> String {
        match self {
            InputPath::Stdin => STDIN_NAME.to_string(),
            InputPath::File(p) => p.display().to_string(),
        }
    }

    /// Whether this is standard input.
    pub fn is_stdin(&self) -> bool {
        matches!(self, InputPath::Stdin)
    }

    /// Open for reading.
    pub fn open(&self) -> Result<Reader> {
        match self {
            InputPath::Stdin => Ok(BufReader::new(Box::new(io::stdin().lock()))),
            InputPath::File(p) => {
                let name = self.name();
                let meta = std::fs::metadata(p).with_context(|| name.clone())?;
                if meta.is_dir() {
                    bail!("{name}: is a directory");
                }
                Ok(BufReader::new(
                    open_file(p, &meta).with_context(|| name.clone())?,
                ))
            }
        }
    }

    /// Read the whole input as text, refusing more than `limit` bytes (a whole-file format:
    /// scene, ellipse, floor and calibration files are a few kB).
    pub fn read_to_string_limited(&self, limit: u64, what: &str) -> Result<String> {
        let name = self.name();
        let mut text = String::new();
        self.open()?
            .take(limit + 1)
            .read_to_string(&mut text)
            .with_context(|| name.clone())?;
        if text.len() as u64 > limit {
            bail!("{name}: not {what} (larger than {} MiB)", limit >> 20);
        }
        Ok(text)
    }
}

/// Open a file for reading. A FIFO is opened without waiting for a writer (a plain open
/// blocks until one appears, which hangs on a FIFO nobody writes to): with no writer it reads
/// as empty, with one it is read as it arrives.
#[cfg(unix)]
fn open_file(p: &Path, meta: &std::fs::Metadata) -> io::Result<Box<dyn Read>> {
    use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
    if meta.file_type().is_fifo() {
        let f = std::fs::OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NONBLOCK)
            .open(p)?;
        return Ok(Box::new(Fifo {
            file: f,
            opened: std::time::Instant::now(),
            got_data: false,
        }));
    }
    Ok(Box::new(File::open(p)?))
}

#[cfg(not(unix))]
fn open_file(p: &Path, _meta: &std::fs::Metadata) -> io::Result<Box<dyn Read>> {
    Ok(Box::new(File::open(p)?))
}

/// How long a FIFO that has no writer yet is waited for before it reads as empty.
#[cfg(unix)]
const FIFO_WRITER_WAIT: std::time::Duration = std::time::Duration::from_secs(2);

/// A FIFO opened non-blocking, read as a blocking stream: "no data yet" (`WouldBlock`) waits
/// a millisecond and retries; end of file before any data (no writer has opened it yet) is
/// retried for [`FIFO_WRITER_WAIT`], so that a writer started just after homog is not missed;
/// after that, or after data, end of file is the end.
#[cfg(unix)]
struct Fifo {
    file: File,
    opened: std::time::Instant,
    got_data: bool,
}

#[cfg(unix)]
impl Read for Fifo {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        loop {
            match self.file.read(buf) {
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => {}
                Ok(0)
                    if !buf.is_empty()
                        && !self.got_data
                        && self.opened.elapsed() < FIFO_WRITER_WAIT => {}
                Ok(n) => {
                    self.got_data |= n > 0;
                    return Ok(n);
                }
                other => return other,
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
    }
}

/// A column chosen by header name or 0-based index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Column {
    /// 0-based index.
    Index(usize),
    /// Header name.
    Name(String),
}

impl Column {
    /// A spec that parses as an unsigned integer is an index, anything else a name.
    pub fn parse(spec: &str) -> Column {
        let s = spec.trim();
        s.parse::<usize>()
            .map_or_else(|_| Column::Name(unquote(s).to_string()), Column::Index)
    }
}

impl fmt::Display for Column {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Column::Index(i) => write!(f, "{i}"),
            Column::Name(n) => write!(f, "\"{n}\""),
        }
    }
}

/// Correspondences read from an input.
#[derive(Debug, Clone, Default)]
pub struct Correspondences {
    /// Source points.
    pub src: Vec<Point2>,
    /// Destination points.
    pub dst: Vec<Point2>,
    /// Per-match quality (higher is better), when a quality column was asked for.
    pub quality: Option<Vec<f64>>,
}

/// The part of a line before any `#`, trimmed.
fn content(line: &str) -> &str {
    line.find('#').map_or(line, |i| &line[..i]).trim()
}

/// Split a (comment-free) line into fields: on commas when it has one, else on whitespace.
/// One trailing comma ends the line, it does not open an empty last field (`1,2,3,4,` is four
/// fields, as spreadsheet exports write them).
fn split_fields(s: &str) -> Vec<&str> {
    if s.contains(',') {
        let s = s.strip_suffix(',').unwrap_or(s);
        s.split(',').map(str::trim).collect()
    } else {
        s.split_whitespace().collect()
    }
}

fn unquote(s: &str) -> &str {
    let t = s.trim();
    if t.len() >= 2
        && ((t.starts_with('"') && t.ends_with('"')) || (t.starts_with('\'') && t.ends_with('\'')))
    {
        &t[1..t.len() - 1]
    } else {
        t
    }
}

/// Skip leading whitespace and return the first other byte without consuming it; counts the
/// newlines skipped so that line numbers stay right.
pub fn peek_first_byte<R: BufRead>(r: &mut R, newlines: &mut usize) -> io::Result<Option<u8>> {
    loop {
        let buf = match r.fill_buf() {
            Ok(b) => b,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if buf.is_empty() {
            return Ok(None);
        }
        let skip = buf.iter().take_while(|b| b.is_ascii_whitespace()).count();
        *newlines += buf
            .iter()
            .take(skip)
            .fold(0, |n, b| n + usize::from(*b == b'\n'));
        let first = buf.get(skip).copied();
        r.consume(skip);
        if first.is_some() {
            return Ok(first);
        }
    }
}

/// A text table read line by line: header detection, comments, blank lines.
pub struct Table<R> {
    name: String,
    reader: R,
    line_no: usize,
    buf: String,
    header: Option<Vec<String>>,
    started: bool,
    peeked: bool,
}

impl<R: BufRead> Table<R> {
    /// A table over `reader`, whose first line is line `lines_before + 1`.
    pub fn new(name: impl Into<String>, reader: R, lines_before: usize) -> Self {
        Table {
            name: name.into(),
            reader,
            line_no: lines_before,
            buf: String::new(),
            header: None,
            started: false,
            peeked: false,
        }
    }

    /// The input's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The underlying reader (e.g. to see whether a complete line is buffered).
    pub fn reader(&self) -> &R {
        &self.reader
    }

    fn next_content(&mut self) -> Result<bool> {
        loop {
            self.buf.clear();
            let n = self
                .reader
                .read_line(&mut self.buf)
                .with_context(|| format!("{}:{}", self.name, self.line_no + 1))?;
            if n == 0 {
                return Ok(false);
            }
            if self.line_no == 0 && self.buf.starts_with('\u{feff}') {
                // A UTF-8 byte-order mark (some spreadsheet exports) is not part of the data.
                self.buf.drain(..'\u{feff}'.len_utf8());
            }
            self.line_no += 1;
            if !content(&self.buf).is_empty() {
                return Ok(true);
            }
        }
    }

    /// The header's column names, if the first line is one (reads up to the first line).
    pub fn header(&mut self) -> Result<Option<&[String]>> {
        if !self.started {
            self.started = true;
            if self.next_content()? {
                let fields = split_fields(content(&self.buf));
                if fields.iter().all(|f| f.parse::<f64>().is_ok()) {
                    self.peeked = true;
                } else {
                    self.header = Some(fields.iter().map(|f| unquote(f).to_string()).collect());
                }
            }
        }
        Ok(self.header.as_deref())
    }

    /// The next data line: its 1-based number and its comment-free content.
    pub fn next_row(&mut self) -> Result<Option<(usize, &str)>> {
        self.header()?;
        if self.peeked {
            self.peeked = false;
        } else if !self.next_content()? {
            return Ok(None);
        }
        Ok(Some((self.line_no, content(&self.buf))))
    }
}

/// Which fields of a row to read, resolved against the header.
#[derive(Debug, Clone)]
pub struct Plan {
    picks: Vec<usize>,
    labels: Vec<String>,
    exact: Option<usize>,
    min_fields: usize,
}

fn resolve_column(col: &Column, header: Option<&[String]>, flag: &str) -> Result<usize> {
    match col {
        Column::Index(i) => Ok(*i),
        Column::Name(n) => match header {
            None => bail!("{flag}: column \"{n}\" needs a header line naming the columns, and the input has none"),
            Some(h) => h
                .iter()
                .position(|x| x == n)
                .ok_or_else(|| anyhow!("{flag}: no column named \"{n}\" (the header has: {})", h.join(", "))),
        },
    }
}

impl Plan {
    /// Read `want` data columns (`columns` when given, else all columns) plus an optional
    /// `extra` column (`--quality-column`). Without `columns` a row must have exactly
    /// `want` (+1 with `extra`) fields.
    pub fn new(
        header: Option<&[String]>,
        columns: Option<&[Column]>,
        want: usize,
        extra: Option<&Column>,
    ) -> Result<Plan> {
        let extra_idx = extra
            .map(|c| resolve_column(c, header, "--quality-column"))
            .transpose()?;
        let (mut picks, exact) = if let Some(cols) = columns {
            if cols.len() != want {
                bail!("--columns: expected {want} columns, got {}", cols.len());
            }
            let picks = cols
                .iter()
                .map(|c| resolve_column(c, header, "--columns"))
                .collect::<Result<Vec<_>>>()?;
            (picks, None)
        } else {
            let total = want + usize::from(extra_idx.is_some());
            if let Some(q) = extra_idx {
                if q >= total {
                    bail!(
                            "--quality-column: column {q} is out of range: without --columns the input has \
                             {total} columns; pick the data columns with --columns"
                        );
                }
            }
            (
                (0..total).filter(|i| Some(*i) != extra_idx).collect(),
                Some(total),
            )
        };
        picks.extend(extra_idx);
        let labels = picks
            .iter()
            .map(|&i| match header.and_then(|h| h.get(i)) {
                Some(n) => format!("\"{n}\""),
                None => i.to_string(),
            })
            .collect();
        let min_fields = picks.iter().max().map_or(0, |m| m + 1);
        Ok(Plan {
            picks,
            labels,
            exact,
            min_fields,
        })
    }

    /// Parse one (comment-free) line into `out`: the picked values, in pick order, all finite.
    pub fn parse_into(&self, line: &str, out: &mut Vec<f64>) -> Result<(), String> {
        let fields = split_fields(line);
        match self.exact {
            Some(n) if fields.len() != n => {
                let hint = if fields.len() > n {
                    " (pick the columns to read with --columns, e.g. --columns 0,1,2,3, and a \
                     quality column with --quality-column)"
                } else {
                    ""
                };
                return Err(format!(
                    "expected {n} numbers, found {}{hint}",
                    fields.len()
                ));
            }
            None if fields.len() < self.min_fields => {
                return Err(format!(
                    "expected at least {} columns, found {}",
                    self.min_fields,
                    fields.len()
                ));
            }
            _ => {}
        }
        out.clear();
        for (&i, label) in self.picks.iter().zip(&self.labels) {
            let Some(&f) = fields.get(i) else {
                return Err(format!("column {label}: missing field"));
            };
            let v: f64 = f.parse().map_err(|_| {
                if f.is_empty() {
                    format!("column {label}: empty field")
                } else {
                    format!("column {label}: {f:?} is not a number")
                }
            })?;
            if !v.is_finite() {
                return Err(format!("column {label}: non-finite value {f:?}"));
            }
            out.push(v);
        }
        Ok(())
    }
}

/// Read correspondences (`x_src y_src x_dst y_dst` rows, or JSON `{"src", "dst"}`).
pub fn read_correspondences(
    input: &InputPath,
    columns: Option<&[Column]>,
    quality: Option<&Column>,
) -> Result<Correspondences> {
    let name = input.name();
    let mut reader = input.open()?;
    let mut skipped = 0;
    let first = peek_first_byte(&mut reader, &mut skipped).with_context(|| name.clone())?;
    if first == Some(b'[') {
        bail!(
            "{name}: a JSON array is not a correspondence file (give an object \
             {{\"src\": [[x, y], …], \"dst\": […]}} or rows of 4 numbers)"
        );
    }
    if first == Some(b'{') {
        if columns.is_some() {
            bail!("{name}: --columns does not apply to JSON input");
        }
        let mut text = String::new();
        reader
            .read_to_string(&mut text)
            .with_context(|| name.clone())?;
        return parse_json_correspondences(&name, &text, skipped, quality);
    }
    read_table_correspondences(Table::new(name, reader, skipped), columns, quality)
}

/// Read correspondences from a text table.
pub fn read_table_correspondences<R: BufRead>(
    mut table: Table<R>,
    columns: Option<&[Column]>,
    quality: Option<&Column>,
) -> Result<Correspondences> {
    let name = table.name().to_string();
    let header = table.header()?.map(<[String]>::to_vec);
    let plan = Plan::new(header.as_deref(), columns, 4, quality).with_context(|| name.clone())?;
    let mut out = Correspondences {
        quality: quality.map(|_| Vec::new()),
        ..Correspondences::default()
    };
    let mut vals = Vec::with_capacity(5);
    while let Some((line, s)) = table.next_row()? {
        plan.parse_into(s, &mut vals)
            .map_err(|e| anyhow!("{name}:{line}: {e}"))?;
        let [x, y, u, v, rest @ ..] = vals.as_slice() else {
            bail!("{name}:{line}: expected 4 numbers, found {}", vals.len());
        };
        out.src.push(Point2::new(*x, *y));
        out.dst.push(Point2::new(*u, *v));
        if let Some(q) = &mut out.quality {
            let Some(w) = rest.first() else {
                bail!("{name}:{line}: no quality value");
            };
            q.push(*w);
        }
    }
    if out.src.is_empty() {
        bail!("{name}: no correspondences (the input has no data lines)");
    }
    Ok(out)
}

/// `name:LINE: malformed JSON: …` with the line shifted by the lines skipped before the `{`.
pub fn json_error(name: &str, e: &serde_json::Error, line_offset: usize) -> anyhow::Error {
    let msg = e.to_string();
    let msg = msg.rfind(" at line ").map_or(msg.as_str(), |i| &msg[..i]);
    anyhow!("{name}:{}: malformed JSON: {msg}", e.line() + line_offset)
}

/// The `[x, y]` pairs under `key`.
pub fn points_of(obj: &Map<String, Value>, key: &str) -> Result<Vec<Point2>, String> {
    let arr = obj
        .get(key)
        .ok_or_else(|| format!("missing key \"{key}\""))?
        .as_array()
        .ok_or_else(|| format!("\"{key}\" must be an array of [x, y] pairs"))?;
    arr.iter()
        .enumerate()
        .map(|(i, p)| match p.as_array().map(Vec::as_slice) {
            Some([x, y]) => match (x.as_f64(), y.as_f64()) {
                (Some(x), Some(y)) => Ok(Point2::new(x, y)),
                _ => Err(format!("\"{key}\"[{i}]: expected [x, y] with two numbers")),
            },
            _ => Err(format!("\"{key}\"[{i}]: expected [x, y] with two numbers")),
        })
        .collect()
}

/// The numbers under `key`.
pub fn numbers_of(obj: &Map<String, Value>, key: &str) -> Result<Vec<f64>, String> {
    let arr = obj
        .get(key)
        .ok_or_else(|| format!("missing key \"{key}\""))?
        .as_array()
        .ok_or_else(|| format!("\"{key}\" must be an array of numbers"))?;
    arr.iter()
        .enumerate()
        .map(|(i, v)| {
            v.as_f64()
                .ok_or_else(|| format!("\"{key}\"[{i}]: expected a number"))
        })
        .collect()
}

/// Check that two per-point arrays have the same length.
pub fn check_lengths(a: (&str, usize), b: (&str, usize)) -> Result<(), String> {
    if a.1 == b.1 {
        Ok(())
    } else {
        Err(format!(
            "length mismatch: \"{}\" has {} entries, \"{}\" has {}",
            a.0, a.1, b.0, b.1
        ))
    }
}

fn parse_json_correspondences(
    name: &str,
    text: &str,
    line_offset: usize,
    quality: Option<&Column>,
) -> Result<Correspondences> {
    let v: Value = serde_json::from_str(text).map_err(|e| json_error(name, &e, line_offset))?;
    let obj = v
        .as_object()
        .ok_or_else(|| anyhow!("{name}: expected a JSON object with \"src\" and \"dst\""))?;
    let src = points_of(obj, "src").map_err(|e| anyhow!("{name}: {e}"))?;
    let dst = points_of(obj, "dst").map_err(|e| anyhow!("{name}: {e}"))?;
    check_lengths(("src", src.len()), ("dst", dst.len())).map_err(|e| anyhow!("{name}: {e}"))?;
    let quality = match quality {
        None => None,
        Some(Column::Name(key)) => {
            let q = numbers_of(obj, key).map_err(|e| anyhow!("{name}: --quality-column: {e}"))?;
            check_lengths((key, q.len()), ("src", src.len()))
                .map_err(|e| anyhow!("{name}: {e}"))?;
            Some(q)
        }
        Some(Column::Index(_)) => {
            bail!("{name}: --quality-column must name a key of the JSON input")
        }
    };
    Ok(Correspondences { src, dst, quality })
}

/// Read an H file: JSON with an `"H"` key (3 rows of 3 numbers, or 9 numbers), a bare JSON
/// array of the same, or a text file of 3 lines of 3 numbers.
pub fn read_homography(input: &InputPath) -> Result<Homography> {
    let name = input.name();
    let reader = input.open()?;
    let mut text = String::new();
    reader
        .take(MAX_H_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .with_context(|| name.clone())?;
    if text.len() as u64 > MAX_H_FILE_BYTES {
        bail!("{name}: not an H file (larger than 1 MiB)");
    }
    parse_homography(&name, &text)
}

/// Parse the text of an H file (see [`read_homography`]): also a bare JSON array, 3 rows of
/// 3 numbers or 9 numbers (`json.dump(H.tolist(), f)`).
pub fn parse_homography(name: &str, text: &str) -> Result<Homography> {
    let trimmed = text.trim_start();
    let rows = if trimmed.starts_with('[') {
        let skipped = text[..text.len() - trimmed.len()].matches('\n').count();
        let v: Value = serde_json::from_str(trimmed).map_err(|e| json_error(name, &e, skipped))?;
        json_rows(&v).ok_or_else(|| {
            anyhow!(
                "{name}: not an H file: a JSON array must be 3 rows of 3 numbers (or 9 numbers)"
            )
        })?
    } else if trimmed.starts_with('{') {
        let skipped = text[..text.len() - trimmed.len()].matches('\n').count();
        let v: Value = serde_json::from_str(trimmed).map_err(|e| json_error(name, &e, skipped))?;
        let h = v
            .get("H")
            .ok_or_else(|| anyhow!("{name}: not an H file: no \"H\" key"))?;
        json_rows(h)
            .ok_or_else(|| anyhow!("{name}: not an H file: \"H\" must be 3 rows of 3 numbers"))?
    } else {
        text_rows(name, text)?
    };
    Homography::from_rows(rows).map_err(|e| {
        let why = match e {
            homog_core::Error::Degenerate { reason } => reason,
            other => other.to_string(),
        };
        anyhow!("{name}: not a valid homography: {why}")
    })
}

fn json_rows(h: &Value) -> Option<[[f64; 3]; 3]> {
    let arr = h.as_array()?;
    let flat: Vec<f64> = if arr.len() == 3 && arr.iter().all(Value::is_array) {
        let mut flat = Vec::with_capacity(9);
        for row in arr {
            let row = row.as_array()?;
            if row.len() != 3 {
                return None;
            }
            for v in row {
                flat.push(v.as_f64()?);
            }
        }
        flat
    } else if arr.len() == 9 {
        arr.iter().map(Value::as_f64).collect::<Option<_>>()?
    } else {
        return None;
    };
    let [a, b, c, d, e, f, g, h, i]: [f64; 9] = flat.try_into().ok()?;
    Some([[a, b, c], [d, e, f], [g, h, i]])
}

fn text_rows(name: &str, text: &str) -> Result<[[f64; 3]; 3]> {
    let mut rows = Vec::with_capacity(3);
    for (i, line) in text.lines().enumerate() {
        let s = content(line);
        if s.is_empty() {
            continue;
        }
        let fields = split_fields(s);
        if fields.len() != 3 {
            bail!(
                "{name}:{}: expected 3 numbers, found {}",
                i + 1,
                fields.len()
            );
        }
        let mut row = [0.0; 3];
        for (slot, f) in row.iter_mut().zip(&fields) {
            let v: f64 = f
                .parse()
                .map_err(|_| anyhow!("{name}:{}: {f:?} is not a number", i + 1))?;
            if !v.is_finite() {
                bail!("{name}:{}: non-finite value {f:?}", i + 1);
            }
            *slot = v;
        }
        rows.push(row);
    }
    match <[[f64; 3]; 3]>::try_from(rows) {
        Ok(r) => Ok(r),
        Err(rows) => bail!(
            "{name}: not an H file: expected 3 rows of 3 numbers, found {} rows",
            rows.len()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> Table<&[u8]> {
        Table::new("t.txt", text.as_bytes(), 0)
    }

    #[test]
    fn header_comments_and_commas() {
        let t = table("# made by hand\nx1, y1, x2, y2, q\n\n1,2,3,4,0.5 # first\n5,6,7,8,0.25\n");
        let c = read_table_correspondences(t, None, Some(&Column::Name("q".into()))).unwrap();
        assert_eq!(c.src, vec![Point2::new(1.0, 2.0), Point2::new(5.0, 6.0)]);
        assert_eq!(c.dst[1], Point2::new(7.0, 8.0));
        assert_eq!(c.quality, Some(vec![0.5, 0.25]));
    }

    #[test]
    fn savetxt_scientific_notation_and_column_picks() {
        let t = table("1.000000000000000000e+00 2.5e-01 9 3.0e+00 4.0e+00\n");
        let cols: Vec<Column> = ["0", "1", "3", "4"]
            .iter()
            .map(|s| Column::parse(s))
            .collect();
        let c = read_table_correspondences(t, Some(&cols), None).unwrap();
        assert_eq!(c.src[0], Point2::new(1.0, 0.25));
        assert_eq!(c.dst[0], Point2::new(3.0, 4.0));
    }

    #[test]
    fn row_errors_name_the_line() {
        let e = read_table_correspondences(table("1 2 3 4\n\n1 2 3\n"), None, None).unwrap_err();
        assert_eq!(format!("{e:#}"), "t.txt:3: expected 4 numbers, found 3");
        let e = read_table_correspondences(table("1 2 3 4\n1 nan 3 4\n"), None, None).unwrap_err();
        assert_eq!(
            format!("{e:#}"),
            "t.txt:2: column 1: non-finite value \"nan\""
        );
        let e = read_table_correspondences(table("a,b,c,d\n1,2,,4\n"), None, None).unwrap_err();
        assert_eq!(format!("{e:#}"), "t.txt:2: column \"c\": empty field");
    }

    #[test]
    fn byte_order_mark_is_skipped() {
        let c =
            read_table_correspondences(table("\u{feff}1 2 3 4\n5 6 7 8\n"), None, None).unwrap();
        assert_eq!(c.src.len(), 2);
    }

    #[test]
    fn unknown_column_name() {
        let cols: Vec<Column> = ["x1", "y1", "x2", "zz"]
            .iter()
            .map(|s| Column::parse(s))
            .collect();
        let e = read_table_correspondences(table("x1 y1 x2 y2\n1 2 3 4\n"), Some(&cols), None)
            .unwrap_err();
        assert!(format!("{e:#}").contains("no column named \"zz\""), "{e:#}");
    }

    #[test]
    fn h_files() {
        let h = parse_homography(
            "h",
            "{\"H\": [[2, 0, 0], [0, 2, 0], [0, 0, 2]], \"method\": \"dlt\"}",
        )
        .unwrap();
        assert_eq!(h.to_rows()[0][0], 1.0);
        let h = parse_homography("h", "# H\n1 0 5\n0 1 0\n0 0 1\n").unwrap();
        assert_eq!(h.to_rows()[0][2], 5.0);
        assert!(parse_homography("h", "1,0,0\n0,1,0\n").is_err());
        let e = parse_homography("h", "1 0 0\n2 0 0\n0 0 1\n").unwrap_err();
        assert!(format!("{e:#}").contains("singular"), "{e:#}");
        let e = parse_homography("h", "{\"H\": [1, 2]}").unwrap_err();
        assert!(format!("{e:#}").contains("3 rows of 3 numbers"), "{e:#}");
    }

    #[test]
    fn peek_counts_skipped_lines() {
        let mut r: &[u8] = b"\n\n  {\"a\": 1}";
        let mut n = 0;
        assert_eq!(peek_first_byte(&mut r, &mut n).unwrap(), Some(b'{'));
        assert_eq!(n, 2);
    }
}
