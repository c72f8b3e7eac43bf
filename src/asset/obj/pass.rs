//! The pass over an OBJ file that runs before tobj: it validates every statement with its line
//! number, resolves relative indices, unwelds face corners, records objects, groups, material
//! ranges, smoothing groups and `mtllib`s, and hands tobj only the `v`, `vt` and `vn` lines.
//!
//! tobj reindexes vertices per model in order of first use, which loses the file's own
//! numbering. So the stream tobj reads ends with one synthetic face that visits every index in
//! order: tobj's output arrays then hold the file's `v`, `vt` and `vn` in file order, and tobj
//! is left with what it does well, parsing the numbers.
//!
//! The pass runs on its own thread and tobj reads its output through a bounded channel, so on
//! a machine with two cores the two overlap instead of adding up.

use std::io::{self, BufRead, Read};
use std::sync::mpsc::{Receiver, SyncSender};
use std::path::PathBuf;

use rustc_hash::FxHashMap;

use super::lines::{rest_text, words, LogicalLines};
use super::smoothing::Smoothing;
use crate::asset::AssetError;

/// "No index": a corner without `vt` or `vn`.
pub const NONE: u32 = u32::MAX;

/// A run of polygons under one object, group and `usemtl` name.
#[derive(Clone, Debug, PartialEq)]
pub struct RawGroup {
    pub object: String,
    pub group: String,
    pub material: Option<String>,
    /// The `usemtl` line, for messages.
    pub material_line: usize,
    pub first: u32,
    pub count: u32,
}

#[derive(Default)]
pub struct PassResult {
    /// Per unwelded vertex: (v, vt, vn), 0-based, `NONE` where absent.
    pub keys: Vec<(u32, u32, u32)>,
    /// Vertex ids of every polygon's corners, concatenated.
    pub corners: Vec<u32>,
    /// Corner count of each polygon.
    pub arities: Vec<u32>,
    /// Line of each polygon, for triangulation warnings.
    pub polygon_lines: Vec<u32>,
    pub groups: Vec<RawGroup>,
    pub mtllibs: Vec<(String, usize)>,
    pub counts: [u32; 3],
    pub any_vt: bool,
    pub any_vn: bool,
    /// `s` statements, and each polygon's group once there has been one.
    pub smoothing: Smoothing,
    pub warnings: Vec<String>,
    /// Time spent in this pass (on its own thread, alongside tobj).
    pub time: std::time::Duration,
}

pub struct Pass<R> {
    lines: LogicalLines<R>,
    path: PathBuf,
    line: Vec<u8>,
    out: Vec<u8>,
    finished: bool,
    map: FxHashMap<(u32, u32, u32), u32>,
    object: String,
    group: String,
    material: Option<(String, usize)>,
    missing_vt_line: Option<usize>,
    missing_vn_line: Option<usize>,
    skipped: Vec<usize>,
    /// Set by `o`, `g` and `usemtl`: the next face may open a new range.
    group_changed: bool,
    /// Reused per face, so a face costs no allocation.
    corners: Vec<(u32, u32, u32)>,
    /// First line referencing `vt`/`vn` when the file had none yet.
    dangling: Option<(usize, &'static str)>,
    pub result: PassResult,
    /// Set when the pass stops on bad input; tobj then sees the stream end early.
    error: Option<AssetError>,
}

/// Bytes that can appear in a decimal float. Anything else (`nan`, `inf`, `1.#IND`, `x`) is
/// caught here with its line; tobj still parses the number itself.
fn numberish(w: &[u8]) -> bool {
    !w.is_empty() && w.iter().all(|b| matches!(b, b'0'..=b'9' | b'.' | b'+' | b'-' | b'e' | b'E'))
}

/// True when `rest` is exactly `count` whitespace-separated tokens of number characters.
fn exact_numbers(rest: &[u8], count: usize) -> bool {
    let (mut tokens, mut in_token) = (0, false);
    for &b in rest {
        match b {
            b' ' | b'\t' => in_token = false,
            b'0'..=b'9' | b'.' | b'+' | b'-' | b'e' | b'E' => {
                if !in_token {
                    tokens += 1;
                    in_token = true;
                }
            }
            _ => return false,
        }
    }
    tokens == count
}

/// Parses `a`, `a/b`, `a//c`, `a/b/c` corners with plain (signed) integers in one pass over the
/// bytes; 0 stands for "absent" (a real 0 index is refused by the general path). `None` for
/// anything unusual, which the general path then reads and reports.
fn fast_corners(rest: &[u8]) -> Option<smallvec::SmallVec<[(i64, i64, i64); 8]>> {
    let mut out = smallvec::SmallVec::new();
    let mut i = 0;
    let int = |i: &mut usize| -> Option<i64> {
        let neg = rest.get(*i) == Some(&b'-');
        if neg {
            *i += 1;
        }
        let start = *i;
        let mut v: i64 = 0;
        while let Some(d @ b'0'..=b'9') = rest.get(*i) {
            v = v * 10 + (d - b'0') as i64;
            *i += 1;
        }
        let len = *i - start;
        (len > 0 && len <= 12 && v != 0).then_some(if neg { -v } else { v })
    };
    loop {
        while matches!(rest.get(i), Some(b' ' | b'\t')) {
            i += 1;
        }
        if i >= rest.len() {
            break;
        }
        let v = int(&mut i)?;
        let (mut vt, mut vn) = (0, 0);
        if rest.get(i) == Some(&b'/') {
            i += 1;
            if rest.get(i) != Some(&b'/') {
                vt = int(&mut i)?;
            }
            if rest.get(i) == Some(&b'/') {
                i += 1;
                vn = int(&mut i)?;
            }
        }
        if !matches!(rest.get(i), None | Some(b' ' | b'\t')) {
            return None;
        }
        out.push((v, vt, vn));
    }
    Some(out)
}

fn parse_index(w: &[u8]) -> Option<i64> {
    let (neg, digits) = match w {
        [b'-', d @ ..] => (true, d),
        [b'+', d @ ..] => (false, d),
        d => (false, d),
    };
    if digits.is_empty() || digits.len() > 12 || !digits.iter().all(u8::is_ascii_digit) {
        return None;
    }
    let v = digits.iter().fold(0i64, |a, &d| a * 10 + (d - b'0') as i64);
    Some(if neg { -v } else { v })
}

impl<R: BufRead> Pass<R> {
    pub fn new(src: R, path: PathBuf) -> Self {
        Self {
            lines: LogicalLines::new(src),
            path,
            line: Vec::with_capacity(256),
            out: Vec::with_capacity(1 << 16),
            finished: false,
            map: FxHashMap::default(),
            object: String::new(),
            group: String::new(),
            material: None,
            missing_vt_line: None,
            missing_vn_line: None,
            skipped: Vec::new(),
            group_changed: true,
            corners: Vec::with_capacity(8),
            dangling: None,
            result: PassResult::default(),
            error: None,
        }
    }

    fn err(&self, line: usize, msg: impl Into<String>) -> AssetError {
        AssetError::new(&self.path, Some(line), msg)
    }

    /// Processes lines until some output is buffered or the file ends.
    fn fill(&mut self) -> Result<(), AssetError> {
        while self.out.len() < (1 << 16) {
            let mut line = std::mem::take(&mut self.line);
            let n = self
                .lines
                .next_into(&mut line)
                .map_err(|e| AssetError::new(&self.path, None, format!("cannot read OBJ file: {e}")))?;
            let r = match n {
                Some(n) => self.statement(&line, n),
                None => {
                    self.line = line;
                    self.finish();
                    return Ok(());
                }
            };
            self.line = line;
            r?;
        }
        Ok(())
    }

    fn statement(&mut self, line: &[u8], n: usize) -> Result<(), AssetError> {
        let start = line.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(line.len());
        let line = &line[start..];
        let kw_len = line.iter().position(u8::is_ascii_whitespace).unwrap_or(line.len());
        // Dispatch on the keyword's bytes directly: this runs once per line of huge files.
        match (kw_len, line.first(), line.get(1)) {
            (0, _, _) => {}
            (1, Some(b'v'), _) => self.coords(line, n, "v", 3, 3)?,
            (2, Some(b'v'), Some(b't')) => self.coords(line, n, "vt", 1, 2)?,
            (2, Some(b'v'), Some(b'n')) => self.coords(line, n, "vn", 3, 3)?,
            (1, Some(b'f'), _) => self.face(line, n)?,
            (1, Some(b'o'), _) => {
                self.object = rest_text(line, kw_len);
                self.group_changed = true;
            }
            (1, Some(b'g'), _) => {
                self.group = rest_text(line, kw_len);
                self.group_changed = true;
            }
            _ if &line[..kw_len] == b"usemtl" => {
                let name = rest_text(line, kw_len);
                self.material = (!name.is_empty()).then_some((name, n));
                self.group_changed = true;
            }
            _ if &line[..kw_len] == b"mtllib" => {
                for name in mtllib_names(&line[kw_len..]) {
                    self.result.mtllibs.push((name, n));
                }
            }
            (1, Some(b's'), _) => self.result.smoothing.statement(&line[kw_len..], n, self.result.arities.len()),
            // Points and lines draw no triangles; free-form geometry is not used.
            _ => {}
        }
        Ok(())
    }

    /// `v`/`vt`/`vn`: at least `min` numbers; the first `keep` go to tobj (a missing `vt` v is 0,
    /// `v`'s w is accepted and not applied, vertex colours are dropped).
    fn coords(&mut self, line: &[u8], n: usize, kw: &str, min: usize, keep: usize) -> Result<(), AssetError> {
        let slot = match kw {
            "v" => 0,
            "vt" => 1,
            _ => 2,
        };
        // The common line (`v 1.0 2.0 3.0`, exactly the numbers tobj takes) goes through as is.
        if exact_numbers(&line[kw.len()..], keep) {
            self.out.extend_from_slice(line);
            self.out.push(b'\n');
            self.result.counts[slot] += 1;
            return Ok(());
        }
        self.out.extend_from_slice(kw.as_bytes());
        let mut count = 0;
        for w in words(line).skip(1) {
            if count < keep {
                if !numberish(w) {
                    let w = crate::asset::quote(w);
                    let lower = w.to_ascii_lowercase();
                    let what = if lower.contains("nan") || lower.contains("inf") || lower.contains("#ind") {
                        format!("`{w}` is NaN or infinite; coordinates must be finite numbers")
                    } else {
                        format!("expected a number, found `{w}`")
                    };
                    return Err(self.err(n, format!("`{kw}`: {what}")));
                }
                self.out.push(b' ');
                self.out.extend_from_slice(w);
            }
            count += 1;
        }
        if count < min {
            return Err(self.err(n, format!("`{kw}`: expected at least {min} numbers, found {count}")));
        }
        for _ in count..keep {
            self.out.extend_from_slice(b" 0");
        }
        self.out.push(b'\n');
        self.result.counts[slot] += 1;
        Ok(())
    }

    fn resolve(&mut self, raw: &[u8], slot: usize, n: usize) -> Result<u32, AssetError> {
        let i = parse_index(raw).ok_or_else(|| {
            let what = ["vertex", "texture coordinate", "normal"][slot];
            self.err(n, format!("`f`: expected a {what} index, found `{}`", crate::asset::quote(raw)))
        })?;
        self.resolve_value(i, slot, n)
    }

    fn resolve_value(&mut self, i: i64, slot: usize, n: usize) -> Result<u32, AssetError> {
        let names = ["vertex", "texture coordinate", "normal"];
        let count = self.result.counts[slot] as i64;
        if slot > 0 && count == 0 {
            // Some exporters write `v//n` with no `vn` at all: treat as absent (normals are
            // generated, texcoords default) rather than refuse the file.
            if self.dangling.is_none() {
                self.dangling = Some((n, names[slot]));
            }
            return Ok(NONE);
        }
        let what = names[slot];
        let abs = match i {
            0 => return Err(self.err(n, format!("`f`: {what} index 0; OBJ indices start at 1 (or -1 for the last)"))),
            i if i < 0 => count + i + 1,
            i => i,
        };
        if abs < 1 || abs > count {
            return Err(self.err(n, format!("`f`: {what} index {i} is out of range; {count} defined so far")));
        }
        Ok(abs as u32 - 1)
    }

    fn face(&mut self, line: &[u8], n: usize) -> Result<(), AssetError> {
        let mut corners = std::mem::take(&mut self.corners);
        corners.clear();
        let parsed = self.corners_of(line, n, &mut corners);
        let r = parsed.map(|()| self.add_polygon(&corners, n));
        self.corners = corners;
        r
    }

    fn corners_of(&mut self, line: &[u8], n: usize, corners: &mut Vec<(u32, u32, u32)>) -> Result<(), AssetError> {
        // Fast path: plain `v`, `v/vt`, `v//vn`, `v/vt/vn` corners; anything else (and every
        // error) takes the general path below, which names the problem.
        if let Some(raw) = fast_corners(&line[1..]) {
            for (v, vt, vn) in raw {
                let v = self.resolve_value(v, 0, n)?;
                let vt = if vt == 0 { NONE } else { self.resolve_value(vt, 1, n)? };
                let vn = if vn == 0 { NONE } else { self.resolve_value(vn, 2, n)? };
                corners.push((v, vt, vn));
            }
            return Ok(());
        }
        corners.clear();
        for w in words(line).skip(1) {
            let mut parts = w.split(|&b| b == b'/');
            let v = self.resolve(parts.next().unwrap_or(b""), 0, n)?;
            let vt = match parts.next() {
                Some(p) if !p.is_empty() => self.resolve(p, 1, n)?,
                _ => NONE,
            };
            let vn = match parts.next() {
                Some(p) if !p.is_empty() => self.resolve(p, 2, n)?,
                _ => NONE,
            };
            if parts.next().is_some() {
                return Err(self.err(n, format!("`f`: `{}` has more than v/vt/vn", crate::asset::quote(w))));
            }
            corners.push((v, vt, vn));
        }
        Ok(())
    }

    fn add_polygon(&mut self, corners: &[(u32, u32, u32)], n: usize) {
        // Fewer than 3 distinct positions is no polygon (quadratic, but faces are small).
        let distinct = (0..corners.len()).filter(|&i| corners[..i].iter().all(|c| c.0 != corners[i].0)).take(3).count();
        if distinct < 3 {
            self.skipped.push(n);
            return;
        }
        for &(_, vt, vn) in corners {
            if vt == NONE {
                self.missing_vt_line.get_or_insert(n);
            } else {
                self.result.any_vt = true;
            }
            if vn == NONE {
                self.missing_vn_line.get_or_insert(n);
            } else {
                self.result.any_vn = true;
            }
        }
        if self.group_changed {
            self.open_group();
        }
        let r = &mut self.result;
        for &key in corners {
            let next = r.keys.len() as u32;
            let id = *self.map.entry(key).or_insert(next);
            if id == next {
                r.keys.push(key);
            }
            r.corners.push(id);
        }
        r.arities.push(corners.len() as u32);
        r.polygon_lines.push(n as u32);
        r.smoothing.polygon();
        r.groups.last_mut().expect("open_group made one").count += 1;
    }

    /// Starts a new range when the object, group or material changed since the last face.
    fn open_group(&mut self) {
        self.group_changed = false;
        let material = self.material.as_ref().map(|m| m.0.clone());
        let same = self.result.groups.last().is_some_and(|g| {
            g.object == self.object && g.group == self.group && g.material == material
        });
        if !same {
            self.result.groups.push(RawGroup {
                object: self.object.clone(),
                group: self.group.clone(),
                material,
                material_line: self.material.as_ref().map_or(0, |m| m.1),
                first: self.result.arities.len() as u32,
                count: 0,
            });
        }
    }

    /// Appends the synthetic face that makes tobj return every attribute in file order.
    fn finish(&mut self) {
        self.finished = true;
        let [nv, nvt, nvn] = self.result.counts;
        let most = nv.max(nvt).max(nvn);
        if nv > 0 {
            self.out.push(b'f');
            let mut b = itoa::Buffer::new();
            for j in 1..=most {
                self.out.push(b' ');
                self.out.extend_from_slice(b.format(j.min(nv)).as_bytes());
                if nvt > 0 || nvn > 0 {
                    self.out.push(b'/');
                }
                if nvt > 0 {
                    self.out.extend_from_slice(b.format(j.min(nvt)).as_bytes());
                }
                if nvn > 0 {
                    self.out.push(b'/');
                    self.out.extend_from_slice(b.format(j.min(nvn)).as_bytes());
                }
            }
            self.out.push(b'\n');
        }
        let r = &mut self.result;
        if r.any_vt {
            if let Some(l) = self.missing_vt_line {
                r.warnings.push(format!("{}:{l}: some corners have no texture coordinate; they get [0, 0]", self.path.display()));
            }
        }
        if r.any_vn {
            if let Some(l) = self.missing_vn_line {
                r.warnings.push(format!("{}:{l}: some corners have no normal; it is generated from the faces at that position", self.path.display()));
            }
        }
        r.warnings.extend(r.smoothing.warning(&self.path));
        if let Some((l, what)) = self.dangling {
            r.warnings.push(format!("{}:{l}: faces reference a {what} but none is defined before them; ignored", self.path.display()));
        }
        if let Some(first) = self.skipped.first() {
            r.warnings.push(format!(
                "{}:{first}: skipped {} face(s) with fewer than 3 distinct vertices",
                self.path.display(),
                self.skipped.len()
            ));
        }
    }
}

impl<R: BufRead> Pass<R> {
    /// Runs the pass to the end, sending the stream for tobj in chunks. Stops early, without
    /// error, when the receiver hangs up (tobj gave up first).
    pub fn run(mut self, tx: SyncSender<Vec<u8>>) -> (PassResult, Option<AssetError>) {
        let t = std::time::Instant::now();
        while !self.finished {
            if let Err(e) = self.fill() {
                self.error = Some(e);
                break;
            }
            let chunk = std::mem::replace(&mut self.out, Vec::with_capacity(1 << 16));
            if !chunk.is_empty() && tx.send(chunk).is_err() {
                break;
            }
        }
        self.result.time = t.elapsed();
        (self.result, self.error)
    }
}

/// The consumer side: tobj reads the chunks as one stream.
pub struct ChunkReader {
    rx: Receiver<Vec<u8>>,
    chunk: Vec<u8>,
    pos: usize,
}

impl ChunkReader {
    pub fn new(rx: Receiver<Vec<u8>>) -> Self {
        Self { rx, chunk: Vec::new(), pos: 0 }
    }
}

impl Read for ChunkReader {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let avail = self.fill_buf()?;
        let n = buf.len().min(avail.len());
        buf[..n].copy_from_slice(&avail[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for ChunkReader {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        while self.pos == self.chunk.len() {
            match self.rx.recv() {
                Ok(c) => {
                    self.chunk = c;
                    self.pos = 0;
                }
                // The pass ended (or failed: its error is reported by the caller).
                Err(_) => return Ok(&[]),
            }
        }
        Ok(&self.chunk[self.pos..])
    }

    fn consume(&mut self, n: usize) {
        self.pos = (self.pos + n).min(self.chunk.len());
    }
}

/// `mtllib` names: several per line, `\ ` escapes a space, and an unescaped space inside a
/// name is kept when the words only end in `.mtl` together (`mtllib my file.mtl`).
pub fn mtllib_names(rest: &[u8]) -> Vec<String> {
    let text = String::from_utf8_lossy(rest);
    let mut words: Vec<String> = Vec::new();
    let mut cur = String::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&' ') => {
                cur.push(' ');
                chars.next();
            }
            c if c.is_whitespace() => {
                if !cur.is_empty() {
                    words.push(std::mem::take(&mut cur));
                }
            }
            c => cur.push(c),
        }
    }
    if !cur.is_empty() {
        words.push(cur);
    }
    let mut names = Vec::new();
    let mut pending: Option<String> = None;
    for w in words {
        let joined = match pending.take() {
            Some(p) => format!("{p} {w}"),
            None => w,
        };
        if joined.to_ascii_lowercase().ends_with(".mtl") {
            names.push(joined);
        } else {
            pending = Some(joined);
        }
    }
    names.extend(pending);
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mtllib_forms() {
        assert_eq!(mtllib_names(b" a.mtl b.mtl"), ["a.mtl", "b.mtl"]);
        assert_eq!(mtllib_names(b" invalid\\ file\\ with\\ spaces.mtl  x.mtl"), ["invalid file with spaces.mtl", "x.mtl"]);
        assert_eq!(mtllib_names(b" my file.MTL"), ["my file.MTL"]);
        assert_eq!(mtllib_names(b" materials"), ["materials"]);
    }

    #[test]
    fn index_parse() {
        assert_eq!(parse_index(b"12"), Some(12));
        assert_eq!(parse_index(b"-3"), Some(-3));
        assert_eq!(parse_index(b"1.5"), None);
        assert_eq!(parse_index(b""), None);
    }
}
