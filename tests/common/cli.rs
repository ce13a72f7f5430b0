//! Running the `raio` binary from a test: the command, the checks on how it ended (success, or a
//! refusal that names the problem), and the files it reads and writes.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `raio` binary with `args`, to run in `cwd`: for a test that sets more (environment, pipes)
/// before it runs.
pub fn command<S: AsRef<OsStr>>(args: &[S], cwd: &Path) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_raio"));
    command.args(args).current_dir(cwd);
    command
}

/// Runs the `raio` binary with `args` in `cwd`.
pub fn raio<S: AsRef<OsStr>>(args: &[S], cwd: &Path) -> Output {
    command(args, cwd).output().expect("run raio")
}

/// The words of `line`, split at white space: a command line written as it is typed, for
/// arguments without spaces or quotes.
pub fn words(line: &str) -> Vec<&str> {
    line.split_whitespace().collect()
}

/// The command's standard error, as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Fails with the command's standard error unless it succeeded.
#[track_caller]
pub fn assert_success(out: &Output, what: &str) {
    assert!(
        out.status.success(),
        "{what}: exit {:?}\nstderr: {}",
        out.status.code(),
        stderr(out)
    );
}

/// Fails unless the command failed, without a panic, with every one of `words` in its standard
/// error; returns the standard error.
#[track_caller]
pub fn assert_refused(out: &Output, words: &[&str], what: &str) -> String {
    let said = stderr(out);
    assert!(!out.status.success(), "{what}: accepted\nstderr: {said}");
    assert!(!said.contains("panicked"), "{what}: raio panicked: {said}");
    for word in words {
        assert!(said.contains(word), "{what}: no '{word}' in: {said}");
    }
    said
}

/// Runs `raio args` in `cwd`, fails unless it succeeded, and returns the bytes of the file it
/// wrote: the one `-o` names, relative to `cwd`.
#[track_caller]
pub fn rendered(args: &[&str], cwd: &Path) -> Vec<u8> {
    let what = args.join(" ");
    let output = args
        .iter()
        .position(|a| *a == "-o")
        .and_then(|i| args.get(i + 1))
        .unwrap_or_else(|| panic!("{what}: no -o FILE"));
    assert_success(&raio(args, cwd), &what);
    std::fs::read(cwd.join(output)).unwrap_or_else(|e| panic!("{what}: {output}: {e}"))
}

/// Writes `contents` to the file `name` in `dir`; its path.
pub fn write(dir: &Path, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

/// The names of what `dir` holds, in the order the file system lists them.
pub fn file_names(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}
