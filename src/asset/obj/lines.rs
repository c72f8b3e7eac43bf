//! Logical lines of an OBJ file: `\` continuations joined, `#` comments cut, any bytes
//! accepted (names are read lossily later), each with the number of the line it starts on.

use std::io::BufRead;

pub struct LogicalLines<R> {
    src: R,
    /// Number of the next physical line to read.
    next: usize,
}

impl<R: BufRead> LogicalLines<R> {
    pub fn new(src: R) -> Self {
        Self { src, next: 1 }
    }

    /// Fills `line` with the next logical line (comment removed, ends trimmed) and returns its
    /// line number, or `None` at the end.
    pub fn next_into(&mut self, line: &mut Vec<u8>) -> std::io::Result<Option<usize>> {
        line.clear();
        let start = self.next;
        loop {
            let from = line.len();
            if self.src.read_until(b'\n', line)? == 0 {
                if start == self.next {
                    return Ok(None);
                }
                break;
            }
            self.next += 1;
            while let [.., b'\n' | b'\r'] = line[from..] {
                line.pop();
            }
            if line.last() == Some(&b'\\') {
                // Continuation: the line goes on on the next one.
                *line.last_mut().unwrap() = b' ';
                continue;
            }
            break;
        }
        if let Some(hash) = line.iter().position(|&b| b == b'#') {
            line.truncate(hash);
        }
        let end = line.iter().rposition(|b| !b.is_ascii_whitespace()).map_or(0, |e| e + 1);
        line.truncate(end);
        Ok(Some(start))
    }
}

/// Splits on ASCII whitespace.
pub fn words(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace()).filter(|w| !w.is_empty())
}

/// The text after the keyword, trimmed, read lossily.
pub fn rest_text(line: &[u8], keyword_len: usize) -> String {
    String::from_utf8_lossy(&line[keyword_len.min(line.len())..]).trim().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(text: &[u8]) -> Vec<(usize, String)> {
        let mut l = LogicalLines::new(text);
        let mut out = Vec::new();
        let mut buf = Vec::new();
        while let Some(n) = l.next_into(&mut buf).unwrap() {
            out.push((n, String::from_utf8_lossy(&buf).into_owned()));
        }
        out
    }

    #[test]
    fn continuations_comments_and_bytes() {
        let got = all(b"v 1 2 \\\n 3 # c\r\nf 1 2 3 # x\n\xff\xfe name\n\n  last");
        assert_eq!(got[0], (1, "v 1 2   3".to_string()));
        assert_eq!(got[1], (3, "f 1 2 3".to_string()));
        assert_eq!(got[2].0, 4);
        assert_eq!(got[3], (5, String::new()));
        assert_eq!(got[4], (6, "  last".to_string()));
    }
}
