//! How an error leaves `homog`: its exit code (the table in `main.rs`) and its message as one
//! line. `main.rs` prints every error with these; `homog batch` (a code per problem) and the
//! API of `homog serve` (an HTTP status per request) use them for their own replies.

use std::io;

/// True when the error is a write to a closed pipe.
fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|c| {
        c.downcast_ref::<io::Error>()
            .is_some_and(|e| e.kind() == io::ErrorKind::BrokenPipe)
    })
}

/// The exit code of an error: 0 for a broken pipe, 1 for a core "no model" error, else 2.
pub fn exit_code_of(err: &anyhow::Error) -> u8 {
    if is_broken_pipe(err) {
        return 0;
    }
    let no_model = err.chain().any(|c| {
        c.downcast_ref::<homog_core::Error>()
            .is_some_and(homog_core::Error::is_no_model)
    });
    if no_model {
        1
    } else {
        2
    }
}

/// Messages are one line.
pub fn one_line(msg: &str) -> String {
    msg.split(['\n', '\r'])
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    #[test]
    fn exit_codes() {
        let no_model = anyhow::Error::new(homog_core::Error::NoConsensus {
            iterations: 5,
            needed: 5,
        });
        assert_eq!(exit_code_of(&no_model), 1);
        let degenerate: anyhow::Result<()> =
            Err(homog_core::Error::Degenerate { reason: "x".into() }.into());
        assert_eq!(exit_code_of(&degenerate.context("pts.txt").unwrap_err()), 1);
        let few = anyhow::Error::new(homog_core::Error::TooFewPoints { needed: 4, got: 3 });
        assert_eq!(exit_code_of(&few), 2);
        assert_eq!(exit_code_of(&anyhow::anyhow!("pts.txt:3: bad")), 2);
        let pipe =
            anyhow::Error::new(io::Error::from(io::ErrorKind::BrokenPipe)).context("writing");
        assert_eq!(exit_code_of(&pipe), 0);
    }

    #[test]
    fn messages_are_one_line() {
        assert_eq!(one_line("a\n  b\r\n\nc"), "a b c");
    }
}
