//! Transparent huge pages for the heap: on Linux with glibc, `raio` runs itself once more with
//! `glibc.malloc.hugetlb=1` added to `GLIBC_TUNABLES`, so that malloc advises `MADV_HUGEPAGE` on
//! the memory it maps. A BVH build then faults its arrays in 2 MiB at a time instead of 4 KiB.
//! `RAIO_HUGE_PAGES=0` turns it off; a `GLIBC_TUNABLES` that already names the tunable is left
//! as it is (which also ends the second run's check).

/// The glibc tunable that makes malloc ask for transparent huge pages (glibc 2.35 and later;
/// older versions ignore it).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const TUNABLE: &str = "glibc.malloc.hugetlb";

/// Runs this executable again, with the same arguments and the tunable set, where that applies
/// and the kernel's transparent huge pages are not off. Returns only where it does not apply or
/// the new run could not start, and `raio` goes on as it is.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub fn rerun_with_huge_pages() {
    use std::os::unix::process::CommandExt;

    if std::env::var_os("RAIO_HUGE_PAGES").is_some_and(|v| v == "0") {
        return;
    }
    let tunables = match std::env::var("GLIBC_TUNABLES") {
        Ok(t) if t.contains(TUNABLE) => return,
        Ok(t) => t,
        Err(std::env::VarError::NotPresent) => String::new(),
        Err(std::env::VarError::NotUnicode(_)) => return,
    };
    let thp = std::fs::read_to_string("/sys/kernel/mm/transparent_hugepage/enabled");
    if !thp.is_ok_and(|modes| !modes.contains("[never]")) {
        return;
    }
    let Ok(exe) = std::env::current_exe() else {
        return;
    };
    let value = if tunables.is_empty() {
        format!("{TUNABLE}=1")
    } else {
        format!("{tunables}:{TUNABLE}=1")
    };
    let mut args = std::env::args_os();
    let mut command = std::process::Command::new(exe);
    if let Some(name) = args.next() {
        command.arg0(name);
    }
    // `exec` replaces this process (same id, same signals) and returns only if it failed.
    let _failed = command.args(args).env("GLIBC_TUNABLES", value).exec();
}

/// Elsewhere malloc is left as it is.
#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub fn rerun_with_huge_pages() {}

/// Whether this process runs with malloc asked for huge pages (by `rerun_with_huge_pages` or
/// the user's own `GLIBC_TUNABLES`), as `raio bench` reports it.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub fn asked() -> bool {
    std::env::var("GLIBC_TUNABLES").is_ok_and(|t| t.contains(&format!("{TUNABLE}=1")))
}

/// Elsewhere malloc is never asked.
#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub fn asked() -> bool {
    false
}
