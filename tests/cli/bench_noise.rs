//! `ashlar bench noise` on a tiny grid: every row is printed with a positive time, rate and
//! ratio, and the paths agree.

use crate::common;

/// The table's row labels, in order.
const LABELS: [&str; 5] = [
    "CPU baseline: one thread writes i mod 256 / 255",
    "CPU, one thread: Noise::fractal in a loop",
    "CPU, all threads: noise_on_cpu",
    "GPU baseline: noise_fill.comp + readback",
    "GPU: noise_on_gpu (noise.comp + readback)",
];

/// The numbers after `label` on its row of the table: time (ms), Msamples/s, ratio.
fn row(out: &str, label: &str) -> [f64; 3] {
    let line = out.lines().find(|l| l.trim_start().starts_with(label)).unwrap_or_else(|| panic!("no row `{label}` in:\n{out}"));
    let rest = &line.trim_start()[label.len()..];
    let nums: Vec<f64> = rest.split_whitespace().filter_map(|w| w.trim_end_matches('x').parse().ok()).collect();
    assert_eq!(nums.len(), 3, "row `{line}`");
    [nums[0], nums[1], nums[2]]
}

#[test]
fn bench_noise_prints_every_row_with_positive_figures() {
    let dir = tempfile::tempdir().unwrap();
    for args in [["--size", "48x40", "--octaves", "4"], ["--size", "12x10x8", "--octaves", "16"]] {
        let mut all = vec!["bench", "noise", "--repeats", "2"];
        all.extend(args);
        let o = common::ashlar(dir.path(), &all);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{out}\n{}", String::from_utf8_lossy(&o.stderr));
        if std::env::var_os("ASHLAR_REQUIRE_VALIDATION").is_some() {
            assert!(out.contains("(validation on"), "the fill shader ran under validation: {out}");
        }
        for label in LABELS {
            let [ms, rate, ratio] = row(&out, label);
            assert!(ms > 0.0 && rate > 0.0 && ratio > 0.0, "{label}: {ms} ms, {rate} Msamples/s, {ratio}x\n{out}");
        }
        // The baselines are their own unit.
        assert_eq!(row(&out, LABELS[0])[2], 1.0);
        assert_eq!(row(&out, LABELS[3])[2], 1.0);
        let gpu_cpu = out.split("max |GPU - CPU| = ").nth(1).and_then(|s| s.split(',').next()).and_then(|s| s.trim().parse::<f64>().ok());
        assert!(gpu_cpu.is_some_and(|d| d < 1e-6), "GPU and CPU agree: {out}");
    }
    // A size whose axis count is not --dims is refused, naming the parameter.
    let o = common::ashlar(dir.path(), &["bench", "noise", "--size", "8x8", "--dims", "3"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--dims"));
}
