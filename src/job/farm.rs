//! Planning a render for a batch scheduler: which array tasks a sharded still or an animation
//! needs, which of them are already done (a part of the same render, a frame file that exists),
//! and the batch scripts a Slurm job array and its merge job run. Submitting is the command
//! line's (`raio farm slurm`); nothing here starts a process.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::film::merge::read_part;

/// What the array computes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Work {
    /// One still in `count` shards, merged at the end.
    Shards { count: u32 },
    /// Frames `first..=last` of an animation at `fps`, `per_task` frames per array task.
    Frames {
        first: u32,
        last: u32,
        fps: f32,
        per_task: u32,
    },
}

/// One array task: its index and the raio arguments it runs (after the scene and the user's
/// render options).
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// The array index (SLURM_ARRAY_TASK_ID).
    pub index: u32,
    /// The arguments that make this task's part of the work.
    pub args: Vec<String>,
    /// The files the task writes; it is done when they are all there.
    pub outputs: Vec<PathBuf>,
}

/// Where a farmed render keeps its files: beside the output, in `OUTPUT.farm/`.
pub fn farm_dir(output: &Path) -> PathBuf {
    let mut name = output.file_name().unwrap_or_default().to_os_string();
    name.push(".farm");
    output.with_file_name(name)
}

/// The part file of shard `index`.
pub fn part_path(farm: &Path, index: u32) -> PathBuf {
    farm.join(format!("part-{index}.exr"))
}

/// The file of frame `frame`: the last run of `#` in `template` replaced by the frame number,
/// zero-padded to the run's length (`None` without a run of `#`).
pub fn frame_path(template: &Path, frame: u32) -> Option<PathBuf> {
    let text = template.to_str()?;
    let end = text.rfind('#')? + 1;
    let start = text[..end].trim_end_matches('#').len();
    let number = format!("{frame:0width$}", width = end - start);
    Some(PathBuf::from(format!(
        "{}{number}{}",
        &text[..start],
        &text[end..]
    )))
}

/// Every task of the work, in array order.
pub fn tasks(work: &Work, output: &Path) -> Vec<Task> {
    let farm = farm_dir(output);
    match *work {
        Work::Shards { count } => (0..count)
            .map(|k| {
                let part = part_path(&farm, k);
                Task {
                    index: k,
                    args: vec![
                        "--shard".into(),
                        format!("{k}/{count}"),
                        "-o".into(),
                        part.display().to_string(),
                    ],
                    outputs: vec![part],
                }
            })
            .collect(),
        Work::Frames {
            first,
            last,
            fps,
            per_task,
        } => {
            let per_task = per_task.max(1);
            (0..=(last - first) / per_task)
                .map(|i| {
                    let a = first + i * per_task;
                    let b = (a + per_task - 1).min(last);
                    Task {
                        index: i,
                        args: vec![
                            "--frames".into(),
                            format!("{a}..{b}"),
                            "--fps".into(),
                            fps.to_string(),
                            "-o".into(),
                            output.display().to_string(),
                        ],
                        outputs: (a..=b).filter_map(|f| frame_path(output, f)).collect(),
                    }
                })
                .collect()
        }
    }
}

/// True when the task's outputs are all there: for a shard, a part of the render with
/// `fingerprint` (a part of other settings is redone); for frames, the files.
pub fn is_done(work: &Work, task: &Task, fingerprint: &str) -> bool {
    task.outputs.iter().all(|path| match work {
        Work::Shards { .. } => {
            read_part(path).is_ok_and(|(_, info)| info.fingerprint == fingerprint)
        }
        Work::Frames { .. } => path.exists(),
    })
}

/// A word for a POSIX shell: single-quoted unless it is plainly safe.
pub fn shell_word(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+%@".contains(c));
    if plain {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

fn command_line(words: impl IntoIterator<Item = String>) -> String {
    words
        .into_iter()
        .map(|w| shell_word(&w))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The job array's batch script: each array index runs its task's `raio render`.
pub fn array_script(raio: &Path, render: &[String], tasks: &[Task]) -> String {
    let mut script = String::from(
        "#!/bin/sh\n# raio farm: one task of the job array; SLURM_ARRAY_TASK_ID picks which.\nset -e\ncase \"$SLURM_ARRAY_TASK_ID\" in\n",
    );
    for task in tasks {
        let words = std::iter::once(raio.display().to_string())
            .chain(std::iter::once("render".to_string()))
            .chain(render.iter().cloned())
            .chain(task.args.iter().cloned())
            .chain(std::iter::once("--quiet".to_string()));
        let _ = writeln!(script, "  {}) exec {} ;;", task.index, command_line(words));
    }
    script.push_str("  *) echo \"raio farm: no task $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n");
    script
}

/// The merge job's batch script: every part into the output.
pub fn merge_script(raio: &Path, tasks: &[Task], output: &Path) -> String {
    let words = [raio.display().to_string(), "merge".to_string()]
        .into_iter()
        .chain(
            tasks
                .iter()
                .flat_map(|t| t.outputs.iter().map(|p| p.display().to_string())),
        )
        .chain(["-o".to_string(), output.display().to_string()]);
    format!(
        "#!/bin/sh\n# raio farm: merge the parts once every array task has succeeded.\nset -e\nexec {}\n",
        command_line(words)
    )
}

/// Array indices as Slurm's --array list: runs collapsed (`0-3,5,7-8`).
pub fn array_list(indices: &[u32]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let start = indices[i];
        let mut end = start;
        while i + 1 < indices.len() && indices[i + 1] == end + 1 {
            i += 1;
            end = indices[i];
        }
        parts.push(if start == end {
            start.to_string()
        } else {
            format!("{start}-{end}")
        });
        i += 1;
    }
    parts.join(",")
}
