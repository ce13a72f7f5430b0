//! A render stopped by SIGTERM or SIGINT leaves neither its output nor a temporary file behind:
//! stopped while tracing, and stopped while the image file is being written (when a temporary
//! file exists, which a process killed outright would leave).
#![cfg(unix)]

mod common;

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::file_names;

fn start(args: &[&str], cwd: &Path) -> Child {
    common::cli::command(args, cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start raio")
}

fn signal(child: &Child, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(status.success());
}

/// A large EXR with its layers: long enough to render and to write that both can be caught.
const BIG: [&str; 10] = [
    "render",
    "--width",
    "2500",
    "--height",
    "2500",
    "--spp",
    "1",
    "--no-secondary",
    "--aov",
    "--quiet",
];

#[test]
fn a_signal_while_tracing_leaves_nothing() {
    for name in ["TERM", "INT"] {
        let dir = tempfile::tempdir().unwrap();
        let mut args = BIG.to_vec();
        args.extend(["-o", "out.exr"]);
        let child = start(&args, dir.path());
        std::thread::sleep(Duration::from_millis(150));
        signal(&child, name);
        let out = child.wait_with_output().unwrap();
        assert!(
            !out.status.success(),
            "SIG{name}: the render finished anyway"
        );
        assert!(
            file_names(dir.path()).is_empty(),
            "SIG{name}: {:?}",
            file_names(dir.path())
        );
    }
}

#[test]
fn a_signal_while_writing_removes_the_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut args = BIG.to_vec();
    args.extend(["-o", "out.exr"]);
    let mut child = start(&args, dir.path());
    // Wait for the temporary file of the write, then stop the process.
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut caught = false;
    while Instant::now() < deadline {
        if file_names(dir.path())
            .iter()
            .any(|n| n.contains(".partial"))
        {
            signal(&child, "TERM");
            caught = true;
            break;
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let out = child.wait_with_output().unwrap();
    assert!(
        caught,
        "never saw the temporary file: {:?}",
        file_names(dir.path())
    );
    let stderr = common::stderr(&out);
    let left = file_names(dir.path());
    // Either the signal came in time (nothing is left) or the write had just finished (the
    // complete image, and no temporary file).
    assert!(
        left.is_empty() || (left == ["out.exr"] && out.status.success()),
        "left {left:?}, {:?}: {stderr}",
        out.status
    );
    assert!(
        left.is_empty(),
        "the write finished before the signal: {stderr}"
    );
    assert!(stderr.contains("stopped by signal 15"), "{stderr}");
}
