//! The `wetgran` command line.
pub mod bridge;
pub mod envelope;
pub mod events;
pub mod history;
pub mod network;
pub mod plot;
pub mod replay;

/// Writes one line to standard output. A closed pipe (`wetgran … | head`) comes back as an
/// `io::ErrorKind::BrokenPipe` error, which `main` ends quietly with success: the reader has
/// what it wanted, and nothing is lost (the commands write their files before printing).
pub fn out(line: std::fmt::Arguments) -> std::io::Result<()> {
    use std::io::Write;
    let mut o = std::io::stdout().lock();
    writeln!(o, "{line}")?;
    o.flush()
}

/// True when an error is (or wraps) a closed standard-output pipe.
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// `println!` that returns the write error (see [`out`]).
#[macro_export]
macro_rules! outln {
    ($($t:tt)*) => {
        $crate::cli::out(format_args!($($t)*))?
    };
}
