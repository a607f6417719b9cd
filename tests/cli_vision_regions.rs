//! `sacpid vision-eval --realism --regions FILE`: every region judged on every frame, one CSV
//! row each, consistent with the report's counts; and `scripts/presence-misses.sh` over it.

mod common;

use common::{sacpid, stderr};

#[test]
fn the_regions_file_holds_every_region_judged_and_agrees_with_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "vision-eval",
        "--realism",
        "--samples",
        "100",
        "--seed",
        "1",
        "--condition",
        "clean,mixed",
        "--json",
        "--regions",
        "regions.csv",
    ];
    let o = sacpid(dir.path(), &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("regions.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|&h| h == name).unwrap();
    let (cond, frame, verdict, on_line) = (
        col("condition"),
        col("frame"),
        col("verdict"),
        col("on_line"),
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.iter().all(|r| r.len() == header.len()));
    for c in v["conditions"].as_array().unwrap() {
        let name = c["condition"].as_str().unwrap();
        let of = |kind: &'static str| {
            rows.iter()
                .filter(move |r| r[cond] == name && r[frame] == kind)
        };
        // A frame is found (or read as a line) where one of its regions was taken for tape,
        // and then that region was the last one judged.
        let taken = |kind: &'static str| of(kind).filter(|r| r[verdict] == "tape").count();
        assert_eq!(taken("tape") as u64, c["found"].as_u64().unwrap(), "{name}");
        assert_eq!(
            taken("bare") as u64,
            c["false_lines"].as_u64().unwrap(),
            "{name}"
        );
        // On a tape frame a region lies on the line or not; on a bare floor there is none.
        assert!(of("tape").all(|r| ["0", "1"].contains(&r[on_line])));
        assert!(of("bare").all(|r| r[on_line].is_empty()));
        // On clean frames the region taken for tape is the line (near a fork, now and
        // then a branch).
        if name == "clean" {
            let on = of("tape")
                .filter(|r| r[verdict] == "tape" && r[on_line] == "1")
                .count();
            assert!(
                on as f64 >= 0.95 * taken("tape") as f64,
                "{on} of {}",
                taken("tape")
            );
        }
    }
    // The script counts the misses from the file: as many as the report's.
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/presence-misses.sh");
    let out = std::process::Command::new("bash")
        .arg(script)
        .arg(dir.path().join("regions.csv"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let missed: u64 = text
        .split(", ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{text}"));
    let report_missed: u64 = v["conditions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["tape_frames"].as_u64().unwrap() - c["found"].as_u64().unwrap())
        .sum();
    // Frames with no region judged at all have no row: at most the report's misses.
    assert!(missed <= report_missed, "{text} vs {report_missed}");
}
