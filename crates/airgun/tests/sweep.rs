//! Sweeps: grid order, parallel results equal to single shots, failures in rows.

use airgun::sweep::{csv, sweep, Axis};
use airgun::{fire, Setup, ShotSettings};

#[test]
fn a_failed_point_is_reported_in_its_row_and_the_rest_complete() {
    let base = Setup::benchmark();
    let axes = [Axis::list("chamber.port_diameter_mm=3.0,30,3.4").unwrap()];
    let s = ShotSettings::default();
    let counter = std::sync::atomic::AtomicUsize::new(0);
    let points = sweep(&base, &axes, &s, || {
        counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    });
    assert_eq!(counter.into_inner(), 3);
    assert_eq!(points.len(), 3);
    assert!(points[0].result.is_ok() && points[2].result.is_ok());
    let err = points[1].result.as_ref().unwrap_err();
    assert!(err.contains("port_diameter_mm = 30"), "{err}");
    // The sweep point equals a single shot with the same input.
    let mut one = base.clone();
    one.set("chamber.port_diameter_mm=3.4").unwrap();
    let single = fire(&one.model().unwrap(), &s).unwrap();
    assert_eq!(
        points[2].result.as_ref().unwrap().muzzle_velocity,
        single.muzzle_velocity
    );
    let text = csv(&axes, &points);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[0].starts_with("chamber.port_diameter_mm,outcome,muzzle_velocity_m_s"));
    assert!(lines[2].starts_with("30,") && lines[2].contains(",false,"));
}

#[test]
fn shards_fired_apart_merge_into_the_table_of_one_run() {
    use airgun::sweep::{csv_rows, grid_size, header, merge, sweep_range, Shard};
    let base = Setup::benchmark();
    let axes = [
        Axis::range("chamber.port_diameter_mm=2.5:3.5:4").unwrap(),
        // 30 mm fails: its error message (with commas) must survive the merge.
        Axis::list("barrel.bore_mm=4.5,30").unwrap(),
    ];
    let s = ShotSettings::default();
    let whole = csv(&axes, &sweep(&base, &axes, &s, || {}));
    let total = grid_size(&axes);
    // Three parts, merged out of order.
    let mut parts: Vec<(String, String)> = (1..=3)
        .map(|k| {
            let shard = Shard { k, n: 3 };
            let points = sweep_range(&base, &axes, &s, shard.range(total), || {});
            let text = header(&axes, true) + &csv_rows(&points, Some(total));
            (format!("part {k}"), text)
        })
        .collect();
    parts.reverse();
    assert_eq!(merge(&parts).unwrap(), whole);
    parts.pop();
    let err = merge(&parts).unwrap_err().to_string();
    assert!(err.contains("points missing (the first: 0"), "{err}");
}
