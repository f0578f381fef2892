//! `supertwist check-gains` prints conditions (32) and (36) with margins for all six channels
//! and a verdict; malformed bounds are usage errors naming the problem.

mod common;
use common::*;

const CHANNELS: [&str; 6] = ["x", "y", "z", "roll φ", "pitch θ", "yaw ψ"];

fn channel_lines(out: &str) -> Vec<&str> {
    out.lines()
        .filter(|l| {
            let first = l.split_whitespace().next().unwrap_or("");
            ["x", "y", "z", "roll", "pitch", "yaw"].contains(&first) && l.contains('|')
        })
        .collect()
}

#[test]
fn the_default_check_prints_six_channels_and_a_verdict() {
    let dir = scratch("check-gains");
    // With the default δ = 0.1, z and yaw (δ_max 0.077) fail: exit code 4.
    let o = supertwist(&dir, &["check-gains"]);
    assert_eq!(o.status.code(), Some(4));
    let (out, _) = text(&o);
    assert!(out.contains("Channels failing (36): z, yaw ψ."), "{out}");
    let lines = channel_lines(&out);
    assert_eq!(lines.len(), 6, "{out}");
    for (l, c) in lines.iter().zip(CHANNELS) {
        assert!(l.starts_with(c), "{l}");
    }
    assert!(out.contains("(32)") && out.contains("(36)"), "{out}");
    assert!(out.contains("Verdict"), "{out}");
}

#[test]
fn given_bounds_are_used_and_large_ones_fail() {
    let dir = scratch("check-gains-delta");
    let o = supertwist(&dir, &["check-gains", "--delta", "50,50,50,50,50,50"]);
    assert_eq!(o.status.code(), Some(4));
    let (out, _) = text(&o);
    assert_eq!(channel_lines(&out).len(), 6);
    assert!(out.contains("NOT met"), "{out}");
    assert!(out.contains("50.0000"), "{out}");
}

#[test]
fn malformed_bounds_are_usage_errors() {
    let dir = scratch("check-gains-bad");
    let o = supertwist(&dir, &["check-gains", "--delta", "1,2,3"]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("expected 6"), "{err}");
    let o = supertwist(&dir, &["check-gains", "--rho", "0,0,0,0,0,2"]);
    assert_eq!(o.status.code(), Some(2));
}
