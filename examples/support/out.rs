//! Standard output of the examples, as the command line writes it: a reader that stops early
//! (`cargo run --example tables | head`) ends the program quietly (exit 0), any other write
//! error is reported on standard error (exit 2). `println!` would panic in both cases.

use std::io::{ErrorKind, Write};

/// Write `args` to standard output.
pub fn write(args: std::fmt::Arguments) {
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(args).and_then(|()| stdout.flush()) {
        if e.kind() == ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("cannot write the output: {e}");
        std::process::exit(2);
    }
}

/// `print!` through [`write`].
#[allow(unused_macros)]
macro_rules! out {
    ($($arg:tt)*) => {
        out::write(format_args!($($arg)*))
    };
}

/// `println!` through [`write`].
#[allow(unused_macros)]
macro_rules! outln {
    () => {
        out::write(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        out::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}
