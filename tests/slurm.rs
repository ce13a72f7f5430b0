//! `raio farm slurm` on a real one-node Slurm cluster (`.ci/slurm-cluster.sh start`): a still
//! rendered as an 8-task job array and merged equals one render; with one task cancelled,
//! `--wait` names it and fails, and a rerun renders only that shard and completes the same image.
//! Outside CI the test is skipped when no cluster answers; in CI it fails.

mod common;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};

use common::{assert_refused, assert_success, raio, rendered};

fn cluster_up() -> bool {
    let up = Command::new("sinfo")
        .args(["-h", "-o", "%T"])
        .output()
        .is_ok_and(|o| o.status.success() && !o.stdout.is_empty());
    if !up && std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("no Slurm cluster answers: .ci/run starts one with .ci/slurm-cluster.sh");
    }
    if !up {
        eprintln!("note: no Slurm cluster (sinfo); skipping");
    }
    up
}

const RENDER: [&str; 6] = ["--width", "160", "--height", "96", "--spp", "2"];

fn scene() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes/default.toml")
        .display()
        .to_string()
}

fn farm(output: &str, extra: &[&str]) -> Vec<String> {
    let mut args = vec![
        "farm".to_string(),
        "slurm".into(),
        scene(),
        "--shards".into(),
        "8".into(),
        "-o".into(),
        output.into(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    args.push("--".into());
    args.extend(RENDER.iter().map(|s| s.to_string()));
    args
}

fn one_render(dir: &Path, output: &str) -> Vec<u8> {
    let scene = scene();
    let mut args = vec!["render", scene.as_str(), "--quiet", "-o", output];
    args.extend(RENDER);
    rendered(&args, dir)
}

fn ids(line: &str) -> Vec<String> {
    line.split(|c: char| !c.is_ascii_digit())
        .filter(|w| !w.is_empty())
        .map(str::to_string)
        .collect()
}

#[test]
fn an_eight_task_array_merges_into_one_render_and_a_cancelled_task_is_rerun() {
    if !cluster_up() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let single = one_render(d, "single.png");

    // All eight shards through the array, then the merge job.
    let out = raio(&farm("farmed.png", &["--wait"]), d);
    assert_success(&out, "farm --wait");
    assert_eq!(std::fs::read(d.join("farmed.png")).unwrap(), single);

    // Held at submission, task 3 cancelled, the rest released: --wait names task 3.
    let args = farm("cancelled.png", &["--wait", "--sbatch-arg=--hold"]);
    let mut child = common::cli::command(&args, d)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    stderr.read_line(&mut line).unwrap();
    assert!(line.contains("submitted array job"), "{line}");
    let numbers = ids(&line);
    let (array, merge) = (numbers[0].clone(), numbers.last().unwrap().clone());
    let run = |cmd: &str, arg: &str| {
        let status = Command::new(cmd).arg(arg).status().unwrap();
        assert!(status.success(), "{cmd} {arg}");
    };
    run("scancel", &format!("{array}_3"));
    Command::new("scontrol")
        .args(["release", &array])
        .status()
        .unwrap();
    Command::new("scontrol")
        .args(["release", &merge])
        .status()
        .unwrap();
    let status = child.wait().unwrap();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    assert!(!status.success(), "--wait should fail: {rest}");
    assert!(
        rest.contains("array tasks 3 failed or were cancelled"),
        "{rest}"
    );
    assert!(!d.join("cancelled.png").exists());

    // The rerun submits only shard 3, then merges: the same image.
    let out = raio(&farm("cancelled.png", &["--wait"]), d);
    assert_success(&out, "rerun");
    let said = common::stderr(&out);
    assert!(said.contains("(1 of 8 tasks: 3)"), "{said}");
    assert_eq!(std::fs::read(d.join("cancelled.png")).unwrap(), single);
}

#[test]
fn dry_run_prints_the_scripts_and_submits_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = raio(&farm("dry.png", &["--dry-run"]), d);
    assert_success(&out, "dry run");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("--shard 7/8") && text.contains("merge") && text.contains("--array=0-7"),
        "{text}"
    );
    assert!(!d.join("dry.png.farm").exists(), "a dry run writes nothing");
    // Bad render options are refused before anything is submitted.
    let scene = scene();
    let out = raio(
        &[
            "farm", "slurm", &scene, "--shards", "4", "-o", "x.png", "--", "--spp", "zero",
        ],
        d,
    );
    assert_refused(&out, &["render options"], "--spp zero");
}
