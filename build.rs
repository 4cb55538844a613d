// Records the git revision in the binary so checkpoint headers can name the code that wrote
// them. Outside a git checkout (e.g. a source tarball) the revision is "unknown".
use std::process::Command;

fn main() {
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let rev = git(&["rev-parse", "--short=12", "HEAD"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=WETGRAN_GIT_REV={rev}");
    // Ask git where HEAD and the branch refs live: in a worktree `.git` is a file, and a
    // watched path that does not exist makes cargo rerun this script (and rebuild the
    // crate) on every call.
    match (
        git(&["rev-parse", "--git-dir"]),
        git(&["rev-parse", "--git-common-dir"]),
    ) {
        (Some(dir), Some(common)) => {
            println!("cargo:rerun-if-changed={dir}/HEAD");
            println!("cargo:rerun-if-changed={common}/refs/heads");
        }
        _ => println!("cargo:rerun-if-changed=build.rs"),
    }
    println!(
        "cargo:rustc-env=WETGRAN_TARGET={}",
        std::env::var("TARGET").unwrap_or_default()
    );
}
