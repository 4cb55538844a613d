// Records the git revision in the binary so checkpoint headers can name the code that wrote
// them. Outside a git checkout (e.g. a source tarball) the revision is "unknown".
use std::process::Command;

fn main() {
    let rev = Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=WETGRAN_GIT_REV={rev}");
    println!("cargo:rerun-if-changed=.git/HEAD");
    println!("cargo:rerun-if-changed=.git/refs/heads");
    println!(
        "cargo:rustc-env=WETGRAN_TARGET={}",
        std::env::var("TARGET").unwrap_or_default()
    );
}
