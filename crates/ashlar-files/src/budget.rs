//! The host memory budget: every size a file or parameter asks for is multiplied out here,
//! in 128-bit arithmetic, and checked before anything is allocated, so an absurd request is
//! an error that names the parameter, the figure and the limit, never an abort.
//!
//! On lavapipe the device's memory is host memory too: callers count a GPU upload's bytes in
//! the same sum (the README's Memory section gives each command's cost model).

use std::fmt;

/// How much host memory one command may use, in bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryBudget {
    /// The limit, in bytes.
    pub bytes: u64,
    /// Where the limit came from, for the message ("--max-memory", "half of physical RAM").
    pub origin: &'static str,
}

/// A request over the budget, or one too large to count.
#[derive(Debug, thiserror::Error)]
#[error("{what}: needs {} ({parts}), above the memory budget of {} ({origin}; change it with --max-memory or ASHLAR_MAX_MEMORY)", bytes(*.needed), bytes(*.limit))]
pub struct BudgetError {
    /// The parameter or file that asked, e.g. "`cubemap test-pattern:16384`".
    pub what: String,
    /// The bytes it needs (saturated at u64::MAX).
    pub needed: u64,
    /// The budget.
    pub limit: u64,
    /// Where the budget came from.
    pub origin: &'static str,
    /// The product, written out, e.g. "6 faces × 16384² texels × 64 bytes".
    pub parts: String,
}

impl MemoryBudget {
    /// No limit beyond the machine's (for hosts that budget memory themselves).
    pub const UNLIMITED: MemoryBudget = MemoryBudget { bytes: u64::MAX, origin: "unlimited" };

    /// A budget of `bytes` from `origin`.
    pub fn new(bytes: u64, origin: &'static str) -> Self {
        Self { bytes, origin }
    }

    /// Checks the product of `factors` (each a count and what it counts, e.g. `(6, "faces")`)
    /// against the budget. The product is taken in u128, so no factor can overflow it.
    pub fn check(&self, what: impl fmt::Display, factors: &[(u64, &str)]) -> Result<u64, BudgetError> {
        let product = factors.iter().fold(1u128, |p, &(n, _)| p.saturating_mul(n as u128));
        let needed = u64::try_from(product).unwrap_or(u64::MAX);
        if needed <= self.bytes {
            return Ok(needed);
        }
        let parts = factors.iter().map(|(n, unit)| format!("{n} {unit}")).collect::<Vec<_>>().join(" × ");
        Err(BudgetError { what: what.to_string(), needed, limit: self.bytes, origin: self.origin, parts })
    }

    /// Checks a sum of terms, each a product as in [`MemoryBudget::check`].
    pub fn check_sum(&self, what: impl fmt::Display, terms: &[&[(u64, &str)]]) -> Result<u64, BudgetError> {
        let product = |f: &[(u64, &str)]| f.iter().fold(1u128, |p, &(n, _)| p.saturating_mul(n as u128));
        let total: u128 = terms.iter().map(|t| product(t)).fold(0u128, |a, b| a.saturating_add(b));
        let needed = u64::try_from(total).unwrap_or(u64::MAX);
        if needed <= self.bytes {
            return Ok(needed);
        }
        let parts = terms
            .iter()
            .filter(|t| product(t) > 0)
            .map(|t| t.iter().map(|(n, unit)| format!("{n} {unit}")).collect::<Vec<_>>().join(" × "))
            .collect::<Vec<_>>()
            .join(" + ");
        Err(BudgetError { what: what.to_string(), needed, limit: self.bytes, origin: self.origin, parts })
    }
}

impl Default for MemoryBudget {
    fn default() -> Self {
        Self::UNLIMITED
    }
}

/// Parses a size such as `2G`, `512M`, `1.5GiB` or `4096` (bytes); K, M, G and T are powers
/// of 1024, as `free -h` and cgroups count.
pub fn parse_bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let scale: u64 = match unit.trim().to_ascii_uppercase().trim_end_matches("IB").trim_end_matches('B') {
        "" => 1,
        "K" => 1 << 10,
        "M" => 1 << 20,
        "G" => 1 << 30,
        "T" => 1 << 40,
        _ => return Err(format!("`{s}`: expected a size such as 2G, 512M or 4096 (bytes)")),
    };
    let n: f64 = num.trim().parse().map_err(|_| format!("`{s}`: expected a size such as 2G, 512M or 4096 (bytes)"))?;
    let b = n * scale as f64;
    if !(b.is_finite() && b >= 1.0 && b < u64::MAX as f64) {
        return Err(format!("`{s}`: a memory budget is at least 1 byte and finite"));
    }
    Ok(b as u64)
}

/// `bytes` for a person: 1.5 GiB, 300 MiB, 12 KiB or 17 bytes.
pub fn bytes(b: u64) -> String {
    const UNITS: [(&str, u64); 4] = [("TiB", 1 << 40), ("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)];
    if b == u64::MAX {
        return "more than 16 EiB".into();
    }
    for (name, size) in UNITS {
        if b >= size {
            return format!("{:.1} {name}", b as f64 / size as f64);
        }
    }
    format!("{b} bytes")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_past_u64_are_refused_not_wrapped() {
        let b = MemoryBudget::new(1 << 30, "test");
        assert_eq!(b.check("x", &[(1024, "rows"), (1024, "bytes")]).unwrap(), 1 << 20);
        let e = b.check("`--size 4294967295`", &[(u32::MAX as u64, "texels"), (u32::MAX as u64, "texels"), (32, "bytes")]).unwrap_err();
        assert_eq!(e.needed, u64::MAX);
        let m = e.to_string();
        assert!(m.contains("--size 4294967295") && m.contains("above the memory budget of 1.0 GiB") && m.contains("32 bytes"), "{m}");
        assert!(b.check_sum("y", &[&[(1 << 29, "a")], &[(1 << 29, "b")], &[(1, "c")]]).is_err());
    }

    #[test]
    fn sizes_parse_as_people_write_them() {
        assert_eq!(parse_bytes("2G").unwrap(), 2 << 30);
        assert_eq!(parse_bytes("512MiB").unwrap(), 512 << 20);
        assert_eq!(parse_bytes("1.5g").unwrap(), 3 << 29);
        assert_eq!(parse_bytes("4096").unwrap(), 4096);
        for bad in ["", "G", "-1G", "2X", "NaN", "inf"] {
            assert!(parse_bytes(bad).is_err(), "{bad}");
        }
    }
}
