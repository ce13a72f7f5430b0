//! `raio farm slurm`: render a still in shards, or an animation's frames, as a Slurm job array,
//! with a merge job that waits for it (`--dependency=afterok`). Run again, it submits only the
//! shards or frames that are missing. The scene and the render options are checked here, before
//! anything is submitted.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};

use raio::film::merge::fingerprint;
use raio::job::farm::{
    Task, Work, array_list, array_script, farm_dir, is_done, merge_script, tasks,
};

use super::render::{RenderArgs, parse_frames, prepare};

/// `raio farm`'s arguments.
#[derive(Args)]
pub struct FarmArgs {
    #[command(subcommand)]
    scheduler: Scheduler,
}

#[derive(Subcommand)]
enum Scheduler {
    /// Submit to Slurm with sbatch: a job array (SLURM_ARRAY_TASK_ID picks a shard or a chunk
    /// of frames) and, for shards, a merge job after it.
    Slurm(SlurmArgs),
}

/// `raio farm slurm`'s arguments.
#[derive(Args)]
pub struct SlurmArgs {
    /// Scene file (.gltf, .glb or .toml).
    scene: PathBuf,
    /// Render one still in N shards and merge them into OUT.
    #[arg(long, value_name = "N", conflicts_with = "frames")]
    shards: Option<u32>,
    /// Render frames A to B of the animation (OUT names each with a run of #).
    #[arg(long, value_name = "A..B", value_parser = parse_frames)]
    frames: Option<(u32, u32)>,
    /// Frames per second of --frames.
    #[arg(long, default_value_t = 24.0)]
    fps: f32,
    /// Frames per array task.
    #[arg(long, default_value_t = 1)]
    frames_per_task: u32,
    /// The image (shards) or the frame-name template (frames).
    #[arg(short, long)]
    output: PathBuf,
    /// Wait for the jobs; exit non-zero, naming the failed tasks, if any failed.
    #[arg(long)]
    wait: bool,
    /// Print the batch scripts and the sbatch commands instead of submitting.
    #[arg(long)]
    dry_run: bool,
    /// An argument for sbatch (e.g. --sbatch-arg=--partition=long); repeatable.
    #[arg(long = "sbatch-arg", value_name = "ARG", allow_hyphen_values = true)]
    sbatch_args: Vec<String>,
    /// Render options for every task, after `--` (raio farm slurm S --shards 8 -o a.png -- --spp 64).
    #[arg(last = true)]
    render: Vec<String>,
}

/// `raio render`'s options, parsed on their own to check them before submitting.
#[derive(Parser)]
struct RenderOptions {
    #[command(flatten)]
    render: RenderArgs,
}

/// Runs `raio farm`.
pub fn run(args: &FarmArgs) -> Result<()> {
    match &args.scheduler {
        Scheduler::Slurm(a) => slurm(a),
    }
}

fn absolute(path: &Path) -> Result<PathBuf> {
    std::path::absolute(path)
        .with_context(|| format!("{}: cannot resolve the path", path.display()))
}

/// What one `raio farm slurm` run submits, worked out before anything is written.
struct Plan {
    work: Work,
    /// The image or the frame-name template, absolute.
    output: PathBuf,
    /// The render's fingerprint, which a finished shard records.
    fingerprint: String,
    /// Every task of the work.
    all: Vec<Task>,
    /// The tasks whose outputs are missing (or from another render).
    missing: Vec<Task>,
    /// The folder of the scripts, and its folder of logs.
    farm: PathBuf,
    logs: PathBuf,
    /// The job array's script, and the merge job's (shards only).
    array: String,
    merge: Option<String>,
    /// The missing tasks' indices as sbatch's --array list.
    list: String,
    /// The job array's sbatch arguments.
    array_cmd: Vec<String>,
}

impl Plan {
    /// The path of log file `name`.
    fn log(&self, name: &str) -> String {
        self.logs.join(name).display().to_string()
    }
}

/// The job ids that one run submitted.
struct Jobs {
    array: Option<String>,
    merge: Option<String>,
}

/// `raio farm slurm`: plans the tasks, writes the scripts and submits them, and waits with
/// `--wait`.
fn slurm(args: &SlurmArgs) -> Result<()> {
    let plan = plan(args)?;
    if args.dry_run {
        print_dry_run(&plan);
        return Ok(());
    }
    let jobs = submit(args, &plan)?;
    if !announce(&plan, &jobs) || !args.wait {
        return Ok(());
    }
    wait(&plan, jobs)
}

/// The shards or frames that `args` ask for.
fn work(args: &SlurmArgs) -> Result<Work> {
    Ok(match (args.shards, args.frames) {
        (Some(count), None) if (1..=raio::film::shard::MAX_SHARDS).contains(&count) => {
            Work::Shards { count }
        }
        (Some(count), None) => bail!(
            "--shards {count}: expected 1..={}",
            raio::film::shard::MAX_SHARDS
        ),
        (None, Some((first, last))) => {
            if !(args.fps.is_finite() && args.fps > 0.0) || args.frames_per_task == 0 {
                bail!("--fps must be > 0 and --frames-per-task at least 1");
            }
            Work::Frames {
                first,
                last,
                fps: args.fps,
                per_task: args.frames_per_task,
            }
        }
        _ => bail!("say what to farm: --shards N (one still) or --frames A..B (an animation)"),
    })
}

/// Checks the work, the render options and the scene, and works out the tasks still missing,
/// the scripts and the job array's sbatch command.
fn plan(args: &SlurmArgs) -> Result<Plan> {
    let work = work(args)?;
    let scene = absolute(&args.scene)?;
    let output = absolute(&args.output)?;
    let raio = std::env::current_exe().context("cannot find the raio executable")?;
    // The render options every task gets, checked as `raio render` would check them.
    let mut words = vec!["raio".to_string(), scene.display().to_string()];
    words.extend(args.render.iter().cloned());
    let options = RenderOptions::try_parse_from(&words)
        .map_err(|e| anyhow::anyhow!("the render options after --: {e}"))?;
    let render = &options.render;
    if render.shard.is_some() || render.frames.is_some() || render.job.time.is_some() {
        bail!(
            "the render options after -- must not set --shard, --frames or --time: the farm sets them"
        );
    }
    if render.output != Path::new("raio.png") {
        bail!("give the output with -o before --, not among the render options");
    }
    let probe = match work {
        Work::Shards { .. } => output.clone(),
        Work::Frames { first, .. } => {
            raio::job::farm::frame_path(&output, first).with_context(|| {
                format!(
                    "--frames: -o {} needs a run of # for the frame number",
                    output.display()
                )
            })?
        }
    };
    super::render::check_output(&probe, render.aov)?;
    let job = prepare(&render.job.spec(render.aov)?, true)?;
    let fingerprint = fingerprint(&job);

    let all = tasks(&work, &output);
    let missing: Vec<Task> = all
        .iter()
        .filter(|t| !is_done(&work, t, &fingerprint))
        .cloned()
        .collect();
    let mut render_words = vec![scene.display().to_string()];
    render_words.extend(args.render.iter().cloned());
    let farm = farm_dir(&output);
    let logs = farm.join("logs");
    let array = array_script(&raio, &render_words, &missing);
    let merge = matches!(work, Work::Shards { .. }).then(|| merge_script(&raio, &all, &output));
    let indices: Vec<u32> = missing.iter().map(|t| t.index).collect();
    let list = array_list(&indices);
    let mut array_cmd: Vec<String> = vec![
        "--parsable".into(),
        format!("--array={list}"),
        "--job-name=raio".into(),
        format!("--output={}", logs.join("raio-%A_%a.out").display()),
    ];
    array_cmd.extend(args.sbatch_args.iter().cloned());
    array_cmd.push(farm.join("array.sh").display().to_string());
    Ok(Plan {
        work,
        output,
        fingerprint,
        all,
        missing,
        farm,
        logs,
        array,
        merge,
        list,
        array_cmd,
    })
}

/// `--dry-run`: prints the scripts and the sbatch commands instead of submitting.
fn print_dry_run(plan: &Plan) {
    println!(
        "# {} of {} tasks to run; scripts in {}",
        plan.missing.len(),
        plan.all.len(),
        plan.farm.display()
    );
    println!("# --- array.sh ---\n{}", plan.array);
    if let Some(merge) = &plan.merge {
        println!("# --- merge.sh ---\n{merge}");
    }
    if !plan.missing.is_empty() {
        println!("sbatch {}", plan.array_cmd.join(" "));
    }
    if plan.merge.is_some() {
        println!(
            "sbatch --parsable --dependency=afterok:<array job> --job-name=raio-merge --output={} {}",
            plan.log("raio-merge-%j.out"),
            plan.farm.join("merge.sh").display()
        );
    }
}

/// Writes script `name` into the farm folder `farm`; returns its path.
fn write_script(farm: &Path, name: &str, text: &str) -> Result<PathBuf> {
    let path = farm.join(name);
    std::fs::write(&path, text).with_context(|| format!("{}: cannot write", path.display()))?;
    Ok(path)
}

/// Writes each script and submits it: the job array if any task is missing, then the merge job
/// (shards only) after it.
fn submit(args: &SlurmArgs, plan: &Plan) -> Result<Jobs> {
    if Command::new("sbatch").arg("--version").output().is_err() {
        bail!(
            "sbatch not found: run raio farm slurm on a Slurm cluster's login node (or --dry-run)"
        );
    }
    std::fs::create_dir_all(&plan.logs)
        .with_context(|| format!("{}: cannot create the folder", plan.logs.display()))?;
    let array = if plan.missing.is_empty() {
        None
    } else {
        write_script(&plan.farm, "array.sh", &plan.array)?;
        Some(sbatch(&plan.array_cmd)?)
    };
    let merge = match &plan.merge {
        Some(text) => {
            let script = write_script(&plan.farm, "merge.sh", text)?;
            let mut cmd = vec!["--parsable".to_string()];
            if let Some(id) = &array {
                cmd.push(format!("--dependency=afterok:{id}"));
            }
            cmd.extend([
                "--job-name=raio-merge".to_string(),
                format!("--output={}", plan.log("raio-merge-%j.out")),
            ]);
            cmd.extend(args.sbatch_args.iter().cloned());
            cmd.push(script.display().to_string());
            Some(sbatch(&cmd)?)
        }
        None => None,
    };
    Ok(Jobs { array, merge })
}

/// Says what was submitted; false when nothing was (every frame is done).
fn announce(plan: &Plan, jobs: &Jobs) -> bool {
    let (missing, all, list) = (plan.missing.len(), plan.all.len(), &plan.list);
    match (&jobs.array, &jobs.merge) {
        (Some(a), Some(m)) => eprintln!(
            "raio farm: submitted array job {a} ({missing} of {all} tasks: {list}) and merge job {m} after it"
        ),
        (Some(a), None) => {
            eprintln!("raio farm: submitted array job {a} ({missing} of {all} tasks: {list})")
        }
        (None, Some(m)) => eprintln!("raio farm: every shard is done; submitted merge job {m}"),
        (None, None) => {
            eprintln!("raio farm: every frame is done; nothing to submit");
            return false;
        }
    }
    true
}

/// `--wait`: waits for the job array, then the merge job; an error names the tasks that failed
/// (cancelling the merge job) or a merge that wrote nothing.
fn wait(plan: &Plan, jobs: Jobs) -> Result<()> {
    // First the array; the merge job can only start (or never will) once it is over.
    if let Some(a) = &jobs.array {
        while queued(a)? {
            std::thread::sleep(Duration::from_millis(500));
        }
    }
    let failed: Vec<u32> = plan
        .missing
        .iter()
        .filter(|t| !is_done(&plan.work, t, &plan.fingerprint))
        .map(|t| t.index)
        .collect();
    if !failed.is_empty() {
        if let Some(m) = &jobs.merge {
            let _ = Command::new("scancel").arg(m).status();
        }
        bail!(
            "array tasks {} failed or were cancelled (logs in {}); run the same command again to render only those",
            array_list(&failed),
            plan.logs.display()
        );
    }
    if let Some(m) = &jobs.merge {
        while queued(m)? {
            std::thread::sleep(Duration::from_millis(500));
        }
    }
    if plan.merge.is_some() && !plan.output.exists() {
        bail!(
            "the merge job {} did not write {} (log in {})",
            jobs.merge.unwrap_or_default(),
            plan.output.display(),
            plan.logs.display()
        );
    }
    eprintln!("raio farm: done -> {}", plan.output.display());
    Ok(())
}

/// Submits with sbatch --parsable; returns the job id.
fn sbatch(args: &[String]) -> Result<String> {
    let out = Command::new("sbatch")
        .args(args)
        .output()
        .context("cannot run sbatch")?;
    if !out.status.success() {
        bail!(
            "sbatch {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let id = text
        .trim()
        .split(';')
        .next()
        .unwrap_or_default()
        .to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!("sbatch printed no job id: {text}");
    }
    Ok(id)
}

/// True while the job (or any of its array tasks) is pending or running.
fn queued(job: &str) -> Result<bool> {
    let out = Command::new("squeue")
        .args(["-h", "-o", "%i", "-j", job])
        .output()
        .context("cannot run squeue")?;
    // squeue fails for job ids it no longer knows: nothing of them is queued.
    Ok(out.status.success() && !String::from_utf8_lossy(&out.stdout).trim().is_empty())
}
