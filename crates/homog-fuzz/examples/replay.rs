//! Run one fuzz input through its target on stable, to debug a crash without nightly:
//! `cargo run -p homog-fuzz --example replay -- <target> <file>…`.
#![allow(clippy::expect_used)] // a debugging tool: a bad argument ends it with the message

fn main() {
    let mut args = std::env::args().skip(1);
    let target = args.next().expect("usage: replay <target> <file>…");
    for file in args {
        let data = std::fs::read(&file).expect("cannot read the input");
        println!("{target}: {file} ({} bytes)", data.len());
        homog_fuzz::run(&target, &data);
    }
}
