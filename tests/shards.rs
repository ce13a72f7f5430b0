//! Sharded renders: `raio render --shard K/N` parts merged by `raio merge` give the bytes of one
//! render, for N = 1, 3 and 8 and for PNG and EXR (with depth and normal layers), with adaptive
//! anti-aliasing too (its neighbours cross the shards' tiles); merge refuses a
//! missing, duplicated or foreign shard, and a file that is no shard, naming it, with no output.

mod common;

use std::path::Path;

use common::{assert_refused, assert_success, raio};

use raio::film::shard::Shard;

const SCENE_ARGS: [&str; 7] = ["--width", "200", "--height", "120", "--spp", "2", "--quiet"];

fn render(dir: &Path, extra: &[&str], output: &str) {
    let mut args = vec!["render"];
    args.extend(SCENE_ARGS);
    args.extend(extra);
    args.extend(["-o", output]);
    assert_success(&raio(&args, dir), output);
}

#[test]
fn merged_shards_are_byte_identical_to_one_render() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    render(d, &[], "whole.png");
    render(d, &["--aov"], "whole.exr");
    for n in [1u32, 3, 8] {
        let mut parts = Vec::new();
        for k in 0..n {
            let part = format!("part-{n}-{k}.exr");
            render(d, &["--aov", "--shard", &format!("{k}/{n}")], &part);
            parts.push(part);
        }
        // Any order of the parts.
        parts.reverse();
        for (output, whole) in [
            (format!("merged-{n}.png"), "whole.png"),
            (format!("merged-{n}.exr"), "whole.exr"),
        ] {
            let mut args = vec!["merge", "--quiet", "-o", &output];
            args.extend(parts.iter().map(String::as_str));
            assert_success(&raio(&args, d), &output);
            let (a, b) = (
                std::fs::read(d.join(&output)).unwrap(),
                std::fs::read(d.join(whole)).unwrap(),
            );
            assert!(a == b, "{output} differs from {whole}");
        }
        if n > 1 {
            // A lone part is not the image: its other tiles are black.
            let part = std::fs::read(d.join(&parts[0])).unwrap();
            assert!(part != std::fs::read(d.join("whole.exr")).unwrap());
        }
    }
}

#[test]
fn merged_adaptive_shards_are_byte_identical_to_one_adaptive_render() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let adaptive = ["--adaptive", "0.1"];
    render(d, &adaptive, "whole.exr");
    for n in [3u32, 8] {
        let mut args = vec!["merge".to_string(), "--quiet".into(), "-o".into()];
        args.push(format!("merged-{n}.exr"));
        for k in 0..n {
            let part = format!("part-{n}-{k}.exr");
            let shard = format!("{k}/{n}");
            render(d, &[adaptive[0], adaptive[1], "--shard", &shard], &part);
            args.push(part);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_success(&raio(&args, d), "merge");
        let merged = std::fs::read(d.join(format!("merged-{n}.exr"))).unwrap();
        assert!(
            merged == std::fs::read(d.join("whole.exr")).unwrap(),
            "{n} shards"
        );
    }
    // A part of another threshold belongs to another render.
    render(d, &["--adaptive", "0.2", "--shard", "2/3"], "other-2.exr");
    let out = raio(
        &[
            "merge",
            "-o",
            "x.exr",
            "part-3-0.exr",
            "part-3-1.exr",
            "other-2.exr",
        ],
        d,
    );
    assert_refused(
        &out,
        &["belongs to another render"],
        "a part of another threshold",
    );
}

#[test]
fn merge_refuses_parts_that_do_not_make_one_render() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for k in 0..3 {
        render(d, &["--shard", &format!("{k}/3")], &format!("p{k}.exr"));
    }
    render(d, &["--seed", "5", "--shard", "2/3"], "seed-2.exr");
    render(d, &["--shard", "2/4"], "four-2.exr");
    render(d, &[], "plain.exr");
    let cases: [(&[&str], &str); 6] = [
        (&["p0.exr", "p1.exr"], "missing shard 2 of 3"),
        (
            &["p0.exr", "p1.exr", "p1.exr", "p2.exr"],
            "shard 1 of 3 is given twice",
        ),
        (
            &["p0.exr", "p1.exr", "seed-2.exr"],
            "seed-2.exr: belongs to another render",
        ),
        (
            &["p0.exr", "p1.exr", "four-2.exr"],
            "four-2.exr: belongs to another render",
        ),
        (
            &["p0.exr", "p1.exr", "plain.exr"],
            "plain.exr: not a raio shard",
        ),
        (&["p0.exr", "p1.exr", "absent.exr"], "absent.exr"),
    ];
    for (parts, message) in cases {
        let mut args = vec!["merge", "-o", "out.png"];
        args.extend(parts);
        assert_refused(&raio(&args, d), &[message], &format!("{parts:?}"));
        assert!(!d.join("out.png").exists(), "{parts:?} left an output");
    }
    // A shard must be written as EXR, and K/N must make sense.
    for (shard, output, message) in [
        ("1/3", "p.png", ".exr"),
        ("3/3", "p.exr", "K/N"),
        ("1/0", "p.exr", "K/N"),
        ("x", "p.exr", "K/N"),
    ] {
        let out = raio(&["render", "--shard", shard, "-o", output], d);
        assert_refused(&out, &[message], shard);
    }
}

#[test]
fn shards_share_the_tiles_evenly_and_exactly_once() {
    for count in [1u32, 3, 8, 17] {
        let shards: Vec<Shard> = (0..count).map(|index| Shard { index, count }).collect();
        let tiles = 1000;
        let per: Vec<usize> = shards
            .iter()
            .map(|s| (0..tiles).filter(|&t| s.owns(t)).count())
            .collect();
        let (lo, hi) = (per.iter().min().unwrap(), per.iter().max().unwrap());
        assert!(hi - lo <= 1, "{count} shards: {per:?}");
        for t in 0..tiles {
            assert_eq!(shards.iter().filter(|s| s.owns(t)).count(), 1, "tile {t}");
        }
    }
    assert_eq!(Shard::parse("2/8").unwrap(), Shard { index: 2, count: 8 });
    assert!(Shard::parse("8/8").is_err() && Shard::parse("-1/8").is_err());
}
