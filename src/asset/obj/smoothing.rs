//! OBJ smoothing groups: `s 1`, `s off`, `s 0`, or any non-negative integer, in effect for the
//! faces after it. The spec makes `off` the default, so faces before the first `s` are in
//! group 0. The groups are only used when the file has no `vn` (see `model::normals`).

use std::path::Path;

/// The `s` state of a pass, and each polygon's group once an `s` has been seen.
#[derive(Debug, Default)]
pub struct Smoothing {
    current: u32,
    /// One group per polygon; `None` until the first `s`, so files without any cost nothing.
    groups: Option<Vec<u32>>,
    /// The first unreadable `s` line and how many there were.
    bad: Option<(usize, usize)>,
}

/// The group an `s` statement names: `off` (any case) and `0` are 0; `None` when unreadable.
pub fn group_of(rest: &[u8]) -> Option<u32> {
    let word = rest.split(|b| b.is_ascii_whitespace()).find(|w| !w.is_empty())?;
    if word.eq_ignore_ascii_case(b"off") {
        return Some(0);
    }
    // Plain digits only: `-1`, `1.5` and `on` are not groups.
    if !word.iter().all(u8::is_ascii_digit) {
        return None;
    }
    std::str::from_utf8(word).ok()?.parse().ok()
}

impl Smoothing {
    /// An `s` statement on `line`, after `polygons` polygons. An unreadable one turns smoothing
    /// off (a warning names it): flat is what a file without groups means.
    pub fn statement(&mut self, rest: &[u8], line: usize, polygons: usize) {
        self.current = group_of(rest).unwrap_or_else(|| {
            let bad = self.bad.get_or_insert((line, 0));
            bad.1 += 1;
            0
        });
        self.groups.get_or_insert_with(|| vec![0; polygons]);
    }

    /// Records the group of the polygon just added.
    pub fn polygon(&mut self) {
        if let Some(g) = &mut self.groups {
            g.push(self.current);
        }
    }

    /// The warning about unreadable `s` lines, if any.
    pub fn warning(&self, path: &Path) -> Option<String> {
        self.bad.map(|(line, count)| {
            format!("{}:{line}: {count} `s` statement(s) name no smoothing group (expected `off` or an integer); read as off", path.display())
        })
    }

    /// Each polygon's group (0 = off), or `None` when the file has no `s`.
    pub fn into_groups(self) -> Option<Vec<u32>> {
        self.groups
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn group_forms() {
        assert_eq!(group_of(b" 1"), Some(1));
        assert_eq!(group_of(b" off"), Some(0));
        assert_eq!(group_of(b"\tOFF "), Some(0));
        assert_eq!(group_of(b" 0"), Some(0));
        assert_eq!(group_of(b" 42 7"), Some(42), "the first word counts");
        assert_eq!(group_of(b" 4294967295"), Some(u32::MAX));
        for bad in [&b""[..], b" ", b" on", b" -1", b" 1.5", b" 4294967296"] {
            assert_eq!(group_of(bad), None, "{:?}", String::from_utf8_lossy(bad));
        }
    }

    #[test]
    fn groups_per_polygon_from_the_first_s() {
        let mut s = Smoothing::default();
        s.polygon();
        s.polygon();
        s.statement(b" 3", 5, 2);
        s.polygon();
        s.statement(b" off", 7, 3);
        s.polygon();
        s.statement(b" x", 9, 4);
        s.polygon();
        let w = s.warning(Path::new("a.obj")).unwrap();
        assert!(w.starts_with("a.obj:9: 1 `s`"), "{w}");
        assert_eq!(s.into_groups(), Some(vec![0, 0, 3, 0, 0]), "faces before the first `s` are off");
    }

    #[test]
    fn no_s_means_no_groups() {
        let mut s = Smoothing::default();
        s.polygon();
        assert!(s.warning(Path::new("a.obj")).is_none());
        assert_eq!(s.into_groups(), None);
    }
}
